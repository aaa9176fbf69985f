#include "detect/detect.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

#include <opencv2/imgproc.hpp>
#include <opencv2/objdetect.hpp>

#include "geometry/geodesy.h"
#include "geometry/metadata.h"
#include "geometry/ray.h"

namespace skytrack::detect {
namespace {

bool HasGround(const FrameMetadata& m) {
  return std::isfinite(m.frame_center_latitude_deg) && std::isfinite(m.frame_center_longitude_deg) &&
         std::isfinite(m.frame_center_elevation_m) && std::isfinite(m.sensor_latitude_deg) &&
         std::isfinite(m.sensor_hfov_deg);
}

// The ground-plane homography taking frame `from`'s pixels to frame `to`'s (both cameras from
// their metadata, the plane at `to`'s frame-centre height); false when a corner misses the plane.
bool GroundHomography(const FrameMetadata& from, const FrameMetadata& to, int w, int h, cv::Mat* H) {
  const geometry::LocalFrame local(to.frame_center_latitude_deg, to.frame_center_longitude_deg,
                                   to.frame_center_elevation_m);
  const geometry::PinholeCamera ct = geometry::CameraFromMetadata(to, local, w, h);
  const geometry::PinholeCamera cf = geometry::CameraFromMetadata(from, local, w, h);
  std::vector<cv::Point2f> src, dst;
  const double inset = 0.1;
  for (const auto& [u, v] : std::vector<std::pair<double, double>>{
           {inset * w, inset * h}, {(1 - inset) * w, inset * h}, {(1 - inset) * w, (1 - inset) * h},
           {inset * w, (1 - inset) * h}}) {
    const auto hit = geometry::IntersectHorizontalPlane(ct.pose().p_WC,
                                                        ct.RayDirection_W(Eigen::Vector2d(u, v)), 0.0);
    if (!hit) return false;
    Eigen::Vector2d uv;
    if (!cf.Project(*hit, &uv)) return false;
    src.emplace_back(float(uv.x()), float(uv.y()));
    dst.emplace_back(float(u), float(v));
  }
  *H = cv::getPerspectiveTransform(src, dst);
  return true;
}

// |grey - warp(past)| after the telemetry homography and a phase-correlation touch-up; pixels the
// warp leaves outside the past frame are 0.
cv::Mat RegisteredDifference(const cv::Mat& grey, const cv::Mat& past, const cv::Mat& H) {
  cv::Mat warped, valid;
  cv::warpPerspective(past, warped, H, grey.size(), cv::INTER_LINEAR, cv::BORDER_CONSTANT, 0);
  cv::warpPerspective(cv::Mat(past.size(), CV_8U, cv::Scalar(255)), valid, H, grey.size(),
                      cv::INTER_NEAREST, cv::BORDER_CONSTANT, 0);
  cv::Mat a, b;
  grey.convertTo(a, CV_32F);
  warped.convertTo(b, CV_32F);
  const cv::Point2d shift = cv::phaseCorrelate(b, a);
  if (std::abs(shift.x) < 8 && std::abs(shift.y) < 8) {
    const cv::Mat T = (cv::Mat_<double>(2, 3) << 1, 0, shift.x, 0, 1, shift.y);
    cv::warpAffine(warped, warped, T, grey.size(), cv::INTER_LINEAR, cv::BORDER_CONSTANT, 0);
    cv::warpAffine(valid, valid, T, grey.size(), cv::INTER_NEAREST, cv::BORDER_CONSTANT, 0);
  }
  cv::Mat diff;
  cv::absdiff(grey, warped, diff);
  cv::erode(valid, valid, cv::Mat(), cv::Point(-1, -1), 2);
  diff.setTo(0, valid == 0);
  return diff;
}

}  // namespace

MotionDetector::MotionDetector(MotionOptions options, int width_px, int height_px)
    : options_(options), width_px_(width_px), height_px_(height_px) {}

std::vector<Detection> MotionDetector::Detect(int frame, const cv::Mat& bgr, const FrameMetadata* md) {
  std::vector<Detection> out;
  if (!md || !HasGround(*md) || bgr.empty()) return out;
  cv::Mat grey;
  cv::cvtColor(bgr, grey, cv::COLOR_BGR2GRAY);
  cv::GaussianBlur(grey, grey, cv::Size(3, 3), 0);
  const int b = std::max(1, options_.baseline_frames);
  const Past* p1 = nullptr;
  const Past* p2 = nullptr;
  for (const Past& p : past_) {
    if (p.frame == frame - b) p1 = &p;
    if (p.frame == frame - 2 * b) p2 = &p;
  }
  cv::Mat H1, H2;
  if (p1 && p2 && GroundHomography(p1->md, *md, width_px_, height_px_, &H1) &&
      GroundHomography(p2->md, *md, width_px_, height_px_, &H2)) {
    const cv::Mat d1 = RegisteredDifference(grey, p1->grey, H1);
    const cv::Mat d2 = RegisteredDifference(grey, p2->grey, H2);
    cv::Mat d = cv::min(d1, d2);
    // Robust spread of the difference: median and MAD over the frame.
    std::vector<uchar> v(d.begin<uchar>(), d.end<uchar>());
    std::nth_element(v.begin(), v.begin() + long(v.size() / 2), v.end());
    const double median = v[v.size() / 2];
    for (uchar& x : v) x = uchar(std::abs(int(x) - int(median)));
    std::nth_element(v.begin(), v.begin() + long(v.size() / 2), v.end());
    const double sigma = 1.4826 * std::max<double>(1, v[v.size() / 2]);
    const double thr = std::max(options_.min_threshold, median + options_.threshold_sigmas * sigma);
    cv::Mat mask;
    cv::threshold(d, mask, thr, 255, cv::THRESH_BINARY);
    cv::morphologyEx(mask, mask, cv::MORPH_CLOSE,
                     cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(5, 5)));
    cv::Mat labels, stats, centroids;
    const int n = cv::connectedComponentsWithStats(mask, labels, stats, centroids, 8, CV_32S);
    const double max_area = options_.max_area_fraction * width_px_ * height_px_;
    for (int i = 1; i < n; ++i) {
      const int area = stats.at<int>(i, cv::CC_STAT_AREA);
      if (area < options_.min_area_px || area > max_area) continue;
      const cv::Rect r(stats.at<int>(i, cv::CC_STAT_LEFT), stats.at<int>(i, cv::CC_STAT_TOP),
                       stats.at<int>(i, cv::CC_STAT_WIDTH), stats.at<int>(i, cv::CC_STAT_HEIGHT));
      const double mean = cv::mean(d(r), labels(r) == i)[0];
      Detection det;
      det.frame = frame;
      det.box = {double(r.x), double(r.y), double(r.width), double(r.height)};
      det.score = 1.0 - std::exp(-std::max(0.0, mean - thr) / thr);
      det.class_id = 1;
      out.push_back(det);
    }
  }
  past_.push_back({frame, grey, *md});
  while (!past_.empty() && past_.front().frame < frame - 2 * b) past_.pop_front();
  return out;
}

std::vector<Detection> DetectHog(int frame, const cv::Mat& bgr, const HogOptions& options) {
  static const cv::HOGDescriptor hog = [] {
    cv::HOGDescriptor h;
    h.setSVMDetector(cv::HOGDescriptor::getDefaultPeopleDetector());
    return h;
  }();
  std::vector<Detection> out;
  if (bgr.empty()) return out;
  // The default window is 64 x 128 with the person ~96 px tall inside: upscale so that people of
  // min_height_px fill it.
  const double up = std::max(1.0, 96.0 / std::max(1, options.min_height_px));
  cv::Mat img;
  if (up > 1) cv::resize(bgr, img, cv::Size(), up, up, cv::INTER_LINEAR); else img = bgr;
  std::vector<cv::Rect> found;
  std::vector<double> weights;
  hog.detectMultiScale(img, found, weights, options.hit_threshold, cv::Size(8, 8), cv::Size(16, 16),
                       options.scale, 2.0, false);
  for (size_t i = 0; i < found.size(); ++i) {
    // The window holds the person with a margin: the box is its middle 3/4 (x) and 3/4 (y).
    const cv::Rect& r = found[i];
    Detection d;
    d.frame = frame;
    d.box = {(r.x + 0.125 * r.width) / up, (r.y + 0.1 * r.height) / up, 0.75 * r.width / up,
             0.8 * r.height / up};
    d.score = 1.0 / (1.0 + std::exp(-2.0 * (i < weights.size() ? weights[i] : 0.0)));
    d.class_id = 1;
    out.push_back(d);
  }
  return out;
}

DetectionScore ScoreDetections(const std::vector<Detection>& det,
                               const std::vector<GroundTruthBox>& gt, double iou, bool) {
  DetectionScore s;
  const std::vector<std::pair<double, double>> edges = {
      {0, 15}, {15, 30}, {30, 60}, {60, std::numeric_limits<double>::infinity()},
      {0, std::numeric_limits<double>::infinity()}};
  for (const auto& [lo, hi] : edges) s.bands.push_back({lo, hi});
  std::map<int, std::vector<const Detection*>> dets;
  std::map<int, std::vector<const GroundTruthBox*>> gts;
  for (const Detection& d : det) dets[d.frame].push_back(&d);
  for (const GroundTruthBox& g : gt)
    if (g.consider) gts[g.id > 0 ? g.frame : 0].push_back(&g);
  const auto band_of = [&](double h, DetectionScore::Band& b) { return h >= b.min_h && h < b.max_h; };
  std::vector<int> frames;
  for (const auto& [f, v] : dets) frames.push_back(f);
  for (const auto& [f, v] : gts) frames.push_back(f);
  std::sort(frames.begin(), frames.end());
  frames.erase(std::unique(frames.begin(), frames.end()), frames.end());
  for (int f : frames) {
    const auto& D = dets[f];
    const auto& G = gts[f];
    struct Pair { double iou; size_t d, g; };
    std::vector<Pair> pairs;
    for (size_t i = 0; i < D.size(); ++i)
      for (size_t j = 0; j < G.size(); ++j) {
        const double o = IoU(D[i]->box, G[j]->box);
        if (o >= iou) pairs.push_back({o, i, j});
      }
    std::sort(pairs.begin(), pairs.end(), [](const Pair& a, const Pair& b) { return a.iou > b.iou; });
    std::vector<int> dm(D.size(), -1), gm(G.size(), -1);
    for (const Pair& p : pairs)
      if (dm[p.d] < 0 && gm[p.g] < 0) dm[p.d] = int(p.g), gm[p.g] = int(p.d);
    for (auto& b : s.bands) {
      for (size_t j = 0; j < G.size(); ++j)
        if (band_of(G[j]->box.h_px, b)) {
          ++b.gt;
          if (gm[j] >= 0) ++b.gt_matched;
        }
      for (size_t i = 0; i < D.size(); ++i) {
        // A detection belongs to the band of the box it matched, else to its own height's.
        const double h = dm[i] >= 0 ? G[size_t(dm[i])]->box.h_px : D[i]->box.h_px;
        if (band_of(h, b)) {
          ++b.det;
          if (dm[i] >= 0) ++b.det_matched;
        }
      }
    }
  }
  return s;
}

}  // namespace skytrack::detect
