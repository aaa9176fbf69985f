#include "tracker/sequence.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <stdexcept>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/error.h"
#include "core/file_io.h"
#include "core/mot_io.h"

namespace skytrack::tracker {
namespace fs = std::filesystem;

cv::Mat CutChip(const cv::Mat& image, const BoundingBox& box) {
  const cv::Mat pixels = CutChipPixels(image, box);
  return pixels.empty() ? pixels : NormalizeChip(pixels);
}

cv::Scalar FrameMeanBgr(const cv::Mat& image) {
  if (image.empty()) return cv::Scalar(0, 0, 0);
  const cv::Scalar m = cv::mean(image);
  if (image.channels() == 1) return cv::Scalar(m[0], m[0], m[0]);
  return cv::Scalar(m[0], m[1], m[2]);
}

cv::Mat BalanceChipToFrame(const cv::Mat& chip, const cv::Scalar& frame_mean_bgr) {
  if (chip.type() != CV_8UC3) throw std::invalid_argument("BalanceChipToFrame: the chip must be CV_8UC3");
  cv::Scalar ref = frame_mean_bgr;
  if (!(ref[0] >= 1 && ref[1] >= 1 && ref[2] >= 1)) ref = cv::mean(chip);
  cv::Scalar gain;
  for (int c = 0; c < 3; ++c) gain[c] = kGreyWorldLevel / std::max(1.0, ref[c]);
  cv::Mat out;
  cv::multiply(chip, gain, out);  // per channel, saturating
  return out;
}

cv::Mat CutChipPixels(const cv::Mat& image, const BoundingBox& box) {
  if (image.empty() || !std::isfinite(box.x_px) || !std::isfinite(box.y_px) ||
      !std::isfinite(box.w_px) || !std::isfinite(box.h_px))
    return {};
  // Pixel (i, j) covers [i, i+1) x [j, j+1): take every pixel the box overlaps, clamped.
  // (Clamped in double first: a huge coordinate must not overflow the int conversion.)
  auto clamp_to = [](double v, int hi) {
    return static_cast<int>(std::clamp(v, 0.0, static_cast<double>(hi)));
  };
  const int x0 = clamp_to(std::floor(box.x_px), image.cols);
  const int y0 = clamp_to(std::floor(box.y_px), image.rows);
  const int x1 = clamp_to(std::ceil(box.x_px + box.w_px), image.cols);
  const int y1 = clamp_to(std::ceil(box.y_px + box.h_px), image.rows);
  if (x1 <= x0 || y1 <= y0) return {};
  cv::Mat roi = image(cv::Rect(x0, y0, x1 - x0, y1 - y0));
  cv::Mat colour;
  if (roi.channels() == 1) {
    cv::cvtColor(roi, colour, cv::COLOR_GRAY2BGR);
  } else if (roi.channels() == 4) {
    cv::cvtColor(roi, colour, cv::COLOR_BGRA2BGR);
  } else {
    colour = roi;
  }
  cv::Mat resized;
  cv::resize(colour, resized, cv::Size(kChipSizePx, kChipSizePx), 0, 0, cv::INTER_AREA);
  return resized;
}

bool BackgroundBoxBeside(const BoundingBox& box, const std::vector<BoundingBox>& frame_boxes,
                         int width_px, int height_px, BoundingBox* background) {
  if (!(box.w_px > 0 && box.h_px > 0) || !std::isfinite(box.x_px) || !std::isfinite(box.y_px))
    return false;
  const double dx = 1.5 * box.w_px, dy = 1.5 * box.h_px;
  const BoundingBox candidates[] = {{box.x_px + dx, box.y_px, box.w_px, box.h_px},
                                    {box.x_px - dx, box.y_px, box.w_px, box.h_px},
                                    {box.x_px, box.y_px + dy, box.w_px, box.h_px},
                                    {box.x_px, box.y_px - dy, box.w_px, box.h_px}};
  auto overlaps = [](const BoundingBox& a, const BoundingBox& b) {
    return a.x_px < b.x_px + b.w_px && b.x_px < a.x_px + a.w_px && a.y_px < b.y_px + b.h_px &&
           b.y_px < a.y_px + a.h_px;
  };
  for (const BoundingBox& c : candidates) {
    if (c.x_px < 0 || c.y_px < 0 || c.x_px + c.w_px > width_px || c.y_px + c.h_px > height_px)
      continue;
    bool free = true;
    for (const BoundingBox& o : frame_boxes) free = free && !overlaps(c, o);
    if (!free) continue;
    *background = c;
    return true;
  }
  return false;
}

cv::Mat CutContextPixels(const cv::Mat& image, const BoundingBox& box) {
  if (image.empty() || !std::isfinite(box.x_px) || !std::isfinite(box.y_px) ||
      !std::isfinite(box.w_px) || !std::isfinite(box.h_px))
    return {};
  const double cx = box.x_px + 0.5 * box.w_px, cy = box.y_px + 0.5 * box.h_px;
  if (!(cx >= 0 && cy >= 0 && cx < image.cols && cy < image.rows)) return {};
  const double side = std::min(
      std::max(kContextScale * std::max(box.w_px, box.h_px), kContextMinSide_px),
      4.0 * std::max(image.cols, image.rows));
  const int s = std::max(1, static_cast<int>(std::lround(side)));
  const int x0 = static_cast<int>(std::floor(cx - 0.5 * s)), y0 = static_cast<int>(std::floor(cy - 0.5 * s));
  cv::Mat colour;
  if (image.channels() == 1) {
    cv::cvtColor(image, colour, cv::COLOR_GRAY2BGR);
  } else if (image.channels() == 4) {
    cv::cvtColor(image, colour, cv::COLOR_BGRA2BGR);
  } else {
    colour = image;
  }
  // The square's part inside the image, then the border replicated around it.
  const int ix0 = std::clamp(x0, 0, colour.cols), iy0 = std::clamp(y0, 0, colour.rows);
  const int ix1 = std::clamp(x0 + s, 0, colour.cols), iy1 = std::clamp(y0 + s, 0, colour.rows);
  cv::Mat square;
  cv::copyMakeBorder(colour(cv::Rect(ix0, iy0, ix1 - ix0, iy1 - iy0)), square, iy0 - y0,
                     y0 + s - iy1, ix0 - x0, x0 + s - ix1, cv::BORDER_REPLICATE);
  cv::Mat resized;
  cv::resize(square, resized, cv::Size(kContextSizePx, kContextSizePx), 0, 0, cv::INTER_AREA);
  return resized;
}

cv::Mat NormalizeChip(const cv::Mat& chip_8u) {
  cv::Mat chip;
  chip_8u.convertTo(chip, CV_32FC3);
  // Per-channel zero mean, unit variance.
  cv::Scalar mean, stddev;
  cv::meanStdDev(chip, mean, stddev);
  std::vector<cv::Mat> ch;
  cv::split(chip, ch);
  for (int c = 0; c < 3; ++c) {
    const double sd = stddev[c];
    if (sd * sd < 1e-12) {
      ch[c].setTo(0.0f);
    } else {
      ch[c].convertTo(ch[c], CV_32F, 1.0 / sd, -mean[c] / sd);
    }
  }
  cv::merge(ch, chip);
  return chip;
}

SequenceReader::SequenceReader(std::string sequence_dir) : dir_(std::move(sequence_dir)) {
  const fs::path root(dir_);
  if (!fs::is_directory(root))
    throw InputError(dir_, "not a directory (expected a MOTChallenge sequence directory)");
  const std::string ini = (root / "seqinfo.ini").string();
  if (!fs::exists(ini)) throw InputError(ini, "missing: a sequence directory needs seqinfo.ini");
  info_ = ReadSequenceInfo(ini);
  if (info_.image_width_px <= 0)
    throw InputError({ini, 0, 0}, "imWidth", std::to_string(info_.image_width_px),
                     "must be > 0 (the tracker needs the image size)");
  if (info_.image_height_px <= 0)
    throw InputError({ini, 0, 0}, "imHeight", std::to_string(info_.image_height_px),
                     "must be > 0 (the tracker needs the image size)");

  const std::string det = (root / "det" / "det.txt").string();
  if (!fs::exists(det)) throw InputError(det, "missing: a sequence directory needs det/det.txt");
  detections_ = ReadDetections(det);
  // Sized by the last frame with a detection, not by seqLength: a huge seqLength costs no memory.
  for (size_t i = 0; i < detections_.size(); ++i) {
    const int f = detections_[i].frame;
    if (f > info_.length_frames)
      throw InputError({det, 0, 0}, "frame", std::to_string(f),
                       "beyond seqLength " + std::to_string(info_.length_frames) +
                           " of seqinfo.ini (detection row " + std::to_string(i + 1) + ")");
    if (static_cast<size_t>(f) > detections_by_frame_.size()) detections_by_frame_.resize(f);
    detections_by_frame_[f - 1].push_back(static_cast<int>(i));
  }

  const std::string meta = (root / "metadata.csv").string();
  if (fs::exists(meta)) {
    std::vector<FrameMetadata> rows = ReadMetadata(meta);
    // Fewer rows than frames: name the first frame without a row, sizing nothing by seqLength.
    if (rows.size() < static_cast<size_t>(info_.length_frames)) {
      std::vector<int> frames;
      for (const FrameMetadata& m : rows) frames.push_back(m.frame);
      std::sort(frames.begin(), frames.end());
      int missing = 1;
      for (int f : frames) {
        if (f > missing) break;
        if (f == missing) ++missing;
      }
      throw InputError({meta, 0, 0}, "frame", std::to_string(missing),
                       "no metadata row (every frame 1..seqLength needs one)");
    }
    metadata_.assign(info_.length_frames, {});
    std::vector<bool> seen(info_.length_frames, false);
    for (size_t i = 0; i < rows.size(); ++i) {
      const int f = rows[i].frame;
      // Row i sits on line i + 2 unless the file has blank lines (then the number is a hint).
      const SourceLocation where{meta, static_cast<int>(i) + 2, 0};
      if (f > info_.length_frames)
        throw InputError(where, "frame", std::to_string(f),
                         "beyond seqLength " + std::to_string(info_.length_frames));
      if (seen[f - 1])
        throw InputError(where, "frame", std::to_string(f), "duplicate metadata row");
      seen[f - 1] = true;
      metadata_[f - 1] = rows[i];
    }
    for (int f = 1; f <= info_.length_frames; ++f)
      if (!seen[f - 1])
        throw InputError({meta, 0, 0}, "frame", std::to_string(f),
                         "no metadata row (every frame 1..seqLength needs one)");
  }

  // An image folder is optional, but a file in its place is a broken sequence, not "no images".
  const fs::path images = root / info_.image_dir;
  std::error_code ec;
  if (fs::exists(images, ec) && !fs::is_directory(images, ec))
    throw InputError(images.string(), "imDir of seqinfo.ini names a file, expected the folder "
                                      "of frame images (remove it to run without images)");
  has_images_ = fs::is_directory(images, ec);
}

namespace {
// True when a .jpg/.jpeg file ends with the JPEG end-of-image marker FF D9 (trailing zero
// padding allowed). A file cut part-way lacks it; other formats are not checked here.
bool JpegLooksComplete(const std::string& path) {
  std::string ext = fs::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  if (ext != ".jpg" && ext != ".jpeg") return true;
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) return false;
  unsigned char tail[64] = {};
  size_t n = 0;
  if (std::fseek(f, -static_cast<long>(sizeof tail), SEEK_END) != 0) std::fseek(f, 0, SEEK_SET);
  n = std::fread(tail, 1, sizeof tail, f);
  std::fclose(f);
  while (n > 0 && tail[n - 1] == 0) --n;
  return n >= 2 && tail[n - 2] == 0xFF && tail[n - 1] == 0xD9;
}
}  // namespace

cv::Mat SequenceReader::ReadImage(int frame) const {
  const std::string path = ImagePath(frame);
  std::error_code ec;
  if (!fs::exists(path, ec))
    throw InputError(path, "missing frame image (the image folder exists, so every frame "
                           "needs its image)");
  // A folder, a named FIFO or a device in a frame's place is a broken sequence (exit 2), not an
  // undecodable image (and a FIFO must not block the tracker).
  CheckInputFileType(path);
  cv::Mat image;
  const bool complete = JpegLooksComplete(path);
  if (complete) image = cv::imread(path, cv::IMREAD_COLOR);
  if (image.empty()) {
    ++frames_unreadable_image_;
    std::fprintf(stderr, "warning: %s: %s; frame %d is tracked without image chips\n", path.c_str(),
                 complete ? "cannot decode image" : "JPEG has no end marker (file cut part-way?)",
                 frame);
    return {};
  }
  if (image.cols != info_.image_width_px || image.rows != info_.image_height_px)
    throw InputError(path, "image is " + std::to_string(image.cols) + "x" +
                               std::to_string(image.rows) + " but seqinfo.ini says " +
                               std::to_string(info_.image_width_px) + "x" +
                               std::to_string(info_.image_height_px));
  return image;
}

std::string SequenceReader::ImagePath(int frame) const {
  char name[32];
  std::snprintf(name, sizeof name, "%06d", frame);
  return (fs::path(dir_) / info_.image_dir / (std::string(name) + info_.image_ext)).string();
}

void AddObservations(const std::vector<Detection>& detections, const cv::Mat& image,
                     FrameInput* in) {
  in->observations.reserve(in->observations.size() + detections.size());
  std::vector<BoundingBox> boxes;
  if (!image.empty())
    for (const Detection& d : detections) boxes.push_back(d.box);
  const cv::Scalar frame_mean = !image.empty() && !detections.empty() ? FrameMeanBgr(image) : cv::Scalar(0, 0, 0);
  for (const Detection& d : detections) {
    Observation o;
    o.detection = d;
    if (!image.empty()) {
      o.chip_pixels = CutChipPixels(image, o.detection.box);
      if (!o.chip_pixels.empty()) {
        o.frame_mean_bgr = frame_mean;
        o.chip = NormalizeChip(o.chip_pixels);
        o.context_pixels = CutContextPixels(image, o.detection.box);
        BoundingBox bg;
        if (BackgroundBoxBeside(o.detection.box, boxes, image.cols, image.rows, &bg))
          o.background_pixels = CutChipPixels(image, bg);
      }
    }
    o.index = static_cast<int>(in->observations.size());
    in->observations.push_back(std::move(o));
  }
}

const FrameMetadata* SequenceReader::first_metadata() const {
  for (const FrameMetadata& m : metadata_)
    if (!IsFrameWithoutMetadata(m)) return &m;
  return nullptr;
}

FrameInput SequenceReader::ReadFrame(int frame) const {
  if (frame < 1 || frame > info_.length_frames)
    throw std::out_of_range("SequenceReader::ReadFrame: frame " + std::to_string(frame) +
                            " outside 1.." + std::to_string(info_.length_frames));
  FrameInput in;
  in.context.frame = frame;
  in.context.t_s = (frame - 1) / info_.frame_rate_hz;
  in.context.dt_s = frame > 1 ? 1.0 / info_.frame_rate_hz : 0.0;
  in.context.image_width_px = info_.image_width_px;
  in.context.image_height_px = info_.image_height_px;
  in.context.metadata = metadata_.empty() || IsFrameWithoutMetadata(metadata_[frame - 1])
                            ? nullptr
                            : &metadata_[frame - 1];

  cv::Mat image;
  static const std::vector<int> kNone;
  const auto& idx = static_cast<size_t>(frame) <= detections_by_frame_.size()
                        ? detections_by_frame_[frame - 1]
                        : kNone;
  if (has_images_ && !idx.empty()) image = ReadImage(frame);
  std::vector<Detection> dets;
  dets.reserve(idx.size());
  for (int i : idx) dets.push_back(detections_[i]);
  AddObservations(dets, image, &in);
  return in;
}

}  // namespace skytrack::tracker
