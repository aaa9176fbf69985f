#include "report/overlay.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <set>
#include <sstream>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/mot_io.h"

namespace skytrack::report {
namespace fs = std::filesystem;
namespace {

cv::Scalar IdColour(int id) {
  int b, g, r;
  IdColourBgr(id, &b, &g, &r);
  return cv::Scalar(b, g, r);
}

// Text with a dark outline, readable on any background.
void Label(cv::Mat& img, const std::string& text, cv::Point at, double scale, cv::Scalar colour) {
  cv::putText(img, text, at, cv::FONT_HERSHEY_SIMPLEX, scale, cv::Scalar(0, 0, 0), 3, cv::LINE_AA);
  cv::putText(img, text, at, cv::FONT_HERSHEY_SIMPLEX, scale, colour, 1, cv::LINE_AA);
}

// One tile: the background scaled to the tile size, a title strip, the boxes.
template <typename Row>
cv::Mat Tile(const cv::Mat& background, double scale, const std::string& title, int frame,
             const std::vector<const Row*>& rows, const std::set<int>& highlighted) {
  cv::Mat tile;
  cv::resize(background, tile, cv::Size(), scale, scale, cv::INTER_AREA);
  for (const Row* row : rows) {
    const cv::Rect box(static_cast<int>(std::lround(row->box.x_px * scale)),
                       static_cast<int>(std::lround(row->box.y_px * scale)),
                       std::max(1, static_cast<int>(std::lround(row->box.w_px * scale))),
                       std::max(1, static_cast<int>(std::lround(row->box.h_px * scale))));
    const cv::Scalar c = IdColour(row->id);
    const int thick = highlighted.count(row->id) ? 3 : 1;
    cv::rectangle(tile, box, c, thick, cv::LINE_AA);
    Label(tile, std::to_string(row->id), cv::Point(box.x, std::max(10, box.y - 3)), 0.4, c);
  }
  cv::rectangle(tile, cv::Rect(0, 0, tile.cols, 18), cv::Scalar(40, 40, 40), cv::FILLED);
  cv::putText(tile, title + "  frame " + std::to_string(frame), cv::Point(4, 13),
              cv::FONT_HERSHEY_SIMPLEX, 0.42, cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
  return tile;
}

}  // namespace

std::string CheckOverlayOptions(const OverlayOptions& o) {
  if (o.max_frames < 1 || o.max_frames > 100000)
    return "max_frames: " + std::to_string(o.max_frames) + ": must be in [1, 100000]";
  if (o.tile_width_px < 64 || o.tile_width_px > 4096)
    return "tile_width_px: " + std::to_string(o.tile_width_px) + ": must be in [64, 4096]";
  if (o.jpeg_quality < 1 || o.jpeg_quality > 100)
    return "jpeg_quality: " + std::to_string(o.jpeg_quality) + ": must be in [1, 100]";
  if (o.columns < 1 || o.columns > 16)
    return "columns: " + std::to_string(o.columns) + ": must be in [1, 16]";
  return "";
}

std::string DescribeEvent(const EventRecord& e) {
  std::ostringstream s;
  s << ToString(e.kind) << ' ' << e.first_frame << '-' << e.last_frame;
  if (e.entities.empty()) {
    s << " all";
  } else {
    s << " entit" << (e.entities.size() == 1 ? "y" : "ies");
    for (size_t i = 0; i < e.entities.size(); ++i) s << (i ? "," : " ") << e.entities[i];
  }
  if (!e.params.empty()) {
    s << " (";
    for (size_t i = 0; i < e.params.size(); ++i)
      s << (i ? " " : "") << e.params[i].first << '=' << e.params[i].second;
    s << ')';
  }
  return s.str();
}

void IdColourBgr(int id, int* b, int* g, int* r) {
  const double h = std::fmod(0.11 + 0.6180339887498949 * static_cast<double>(id), 1.0);
  cv::Mat hsv(1, 1, CV_8UC3, cv::Scalar(static_cast<int>(h * 180) % 180, 210, 255)), bgr;
  cv::cvtColor(hsv, bgr, cv::COLOR_HSV2BGR);
  const cv::Vec3b v = bgr.at<cv::Vec3b>(0, 0);
  *b = v[0];
  *g = v[1];
  *r = v[2];
}

std::vector<OverlayFrame> RenderOverlay(const std::string& sequence_dir,
                                        const std::vector<GroundTruthBox>& truth,
                                        const std::vector<OverlayTracks>& tracks,
                                        const std::vector<EventRecord>& events,
                                        const OverlayOptions& options) {
  const SequenceInfo info = ReadSequenceInfo((fs::path(sequence_dir) / "seqinfo.ini").string());
  const int w = std::max(16, info.image_width_px), h = std::max(16, info.image_height_px);
  const double scale = std::min(1.0, static_cast<double>(options.tile_width_px) / w);
  const int length = info.length_frames;
  const int step = std::max(1, (length + options.max_frames - 1) / options.max_frames);

  std::map<int, std::vector<const GroundTruthBox*>> truth_by_frame;
  for (const GroundTruthBox& g : truth) truth_by_frame[g.frame].push_back(&g);
  std::vector<std::map<int, std::vector<const TrackBox*>>> tracks_by_frame(tracks.size());
  for (size_t c = 0; c < tracks.size(); ++c)
    for (const TrackBox& t : tracks[c].rows) tracks_by_frame[c][t.frame].push_back(&t);

  const fs::path image_dir = fs::path(sequence_dir) / info.image_dir;
  const cv::Mat grey(h, w, CV_8UC3, cv::Scalar(96, 96, 96));
  const int ntiles = 1 + static_cast<int>(tracks.size());
  const int cols = std::min(options.columns, ntiles);
  std::vector<OverlayFrame> out;
  for (int f = 1; f <= length; f += step) {
    char name[32];
    std::snprintf(name, sizeof name, "%06d", f);
    const fs::path image_path = image_dir / (std::string(name) + info.image_ext);
    cv::Mat background;
    std::error_code ec;
    if (fs::is_regular_file(image_path, ec)) background = cv::imread(image_path.string(), cv::IMREAD_COLOR);
    if (background.empty() || background.cols != w || background.rows != h) background = grey;

    OverlayFrame of;
    of.frame = f;
    std::set<int> concerned;
    for (const EventRecord& e : events)
      if (e.first_frame <= f && f <= e.last_frame) {
        of.active_events.push_back(DescribeEvent(e));
        concerned.insert(e.entities.begin(), e.entities.end());
      }
    std::vector<cv::Mat> tiles;
    {
      cv::Mat t = Tile<GroundTruthBox>(background, scale, "truth", f, truth_by_frame[f], concerned);
      int y = t.rows - 6 - 14 * (static_cast<int>(of.active_events.size()) - 1);
      for (const std::string& text : of.active_events) {
        Label(t, text, cv::Point(4, y), 0.4, cv::Scalar(80, 230, 255));
        y += 14;
      }
      tiles.push_back(t);
    }
    for (size_t c = 0; c < tracks.size(); ++c)
      tiles.push_back(Tile<TrackBox>(background, scale, tracks[c].name, f, tracks_by_frame[c][f], {}));
    const int tw = tiles[0].cols, th = tiles[0].rows;
    const int rows = (ntiles + cols - 1) / cols;
    cv::Mat canvas(rows * th + (rows - 1) * 2, cols * tw + (cols - 1) * 2, CV_8UC3,
                   cv::Scalar(255, 255, 255));
    for (int i = 0; i < ntiles; ++i)
      tiles[i].copyTo(canvas(cv::Rect((i % cols) * (tw + 2), (i / cols) * (th + 2), tw, th)));
    std::vector<uchar> buf;
    cv::imencode(".jpg", canvas, buf, {cv::IMWRITE_JPEG_QUALITY, options.jpeg_quality});
    of.jpeg.assign(buf.begin(), buf.end());
    out.push_back(std::move(of));
  }
  return out;
}

}  // namespace skytrack::report
