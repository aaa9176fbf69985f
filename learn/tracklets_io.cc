#include "learn/tracklets_io.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "core/error.h"
#include "core/file_io.h"
#include "core/mot_io.h"
#include "tracker/observation.h"

namespace skytrack::learn {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;

bool SplitFromString(const std::string& s, Split* out) {
  for (Split v : {Split::kTrain, Split::kValidation, Split::kTest})
    if (s == ToString(v)) {
      *out = v;
      return true;
    }
  return false;
}

struct Where {
  const std::string& file;
  int line;
  [[noreturn]] void Fail(const std::string& field, const std::string& value, const std::string& rule) const {
    throw InputError({file, line, 0}, field, value.empty() ? "\"\"" : value, rule);
  }
};

double ParseNumber(const Where& at, const std::string& field, const std::string& text) {
  if (text.empty()) at.Fail(field, text, "must be a number");
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(text.c_str(), &end);
  if (end != text.c_str() + text.size() || errno == ERANGE) at.Fail(field, text, "must be a number");
  if (!std::isfinite(v)) at.Fail(field, text, "must be finite");
  return v;
}

int ParseInt(const Where& at, const std::string& field, const std::string& text) {
  const double v = ParseNumber(at, field, text);
  if (v != std::floor(v) || v < -2e9 || v > 2e9) at.Fail(field, text, "must be an integer");
  return static_cast<int>(v);
}

}  // namespace

TrackletSequence::TrackletSequence(std::string dir, Split split) : dir_(std::move(dir)), split_(split) {
  const fs::path root(dir_);
  if (!fs::is_directory(root)) throw InputError(dir_, "not a folder (expected a tracklet sequence)");
  const std::string ini = (root / "seqinfo.ini").string();
  if (!fs::exists(ini)) throw InputError(ini, "missing: a tracklet sequence needs seqinfo.ini");
  info_ = ReadSequenceInfo(ini);
  const int n = info_.length_frames;
  if (n < 1) throw InputError({ini, 0, 0}, "seqLength", std::to_string(n), "must be >= 1");

  const std::string det = (root / "det" / "det.txt").string();
  detections_.assign(size_t(n), {});
  std::vector<Detection> rows = ReadDetections(det);
  for (size_t i = 0; i < rows.size(); ++i) {
    if (rows[i].frame > n)
      throw InputError({det, static_cast<int>(i) + 1, 0}, "frame", std::to_string(rows[i].frame),
                       "beyond seqLength " + std::to_string(n) + " of seqinfo.ini");
    if (i > 0 && rows[i].frame < rows[i - 1].frame)
      throw InputError({det, static_cast<int>(i) + 1, 0}, "frame", std::to_string(rows[i].frame),
                       "rows must be in frame order (det_index counts within a frame in file order)");
    detections_[size_t(rows[i].frame - 1)].push_back({rows[i], 0});
  }

  const std::string meta = (root / "metadata.csv").string();
  metadata_ = ReadMetadata(meta);
  if (metadata_.size() != size_t(n))
    throw InputError({meta, 0, 0}, "rows", std::to_string(metadata_.size()),
                     "must be one per frame, seqLength = " + std::to_string(n));
  for (size_t i = 0; i < metadata_.size(); ++i)
    if (metadata_[i].frame != static_cast<int>(i) + 1)
      throw InputError({meta, static_cast<int>(i) + 2, 0}, "frame", std::to_string(metadata_[i].frame),
                       "expected " + std::to_string(i + 1) + " (one row per frame, in order)");

  // tracklets.csv: header, then rows in (frame, id) order with their detection links.
  const std::string path = (root / "tracklets.csv").string();
  CheckReadableFile(path);
  std::ifstream in(path);
  if (!in) throw InputError(path, "cannot open file for reading");
  std::string line;
  int line_no = 0;
  if (!std::getline(in, line) || Trim(line) != kTrackletsCsvHeader)
    throw InputError({path, 1, 0}, "header", Trim(line), std::string("must be ") + kTrackletsCsvHeader);
  ++line_no;
  std::map<int, std::vector<TrackletStep>> by_id;
  int last_frame = 0, last_id = 0;
  while (std::getline(in, line)) {
    ++line_no;
    const Where at{path, line_no};
    if (Trim(line).empty()) continue;
    if (in.eof())
      throw InputError({path, line_no, 0}, "line", "",
                       "last line has no newline: the file looks cut part-way (every row must end "
                       "with a newline)");
    const std::vector<std::string> f = SplitFields(line, ',');
    if (f.size() != 14) at.Fail("columns", std::to_string(f.size()), "expected 14 comma-separated columns");
    TrackletStep s;
    s.frame = ParseInt(at, "frame", f[0]);
    if (s.frame < 1 || s.frame > n)
      at.Fail("frame", f[0], "must be in [1, seqLength] = [1, " + std::to_string(n) + "]");
    s.id = ParseInt(at, "id", f[1]);
    if (s.id < 1) at.Fail("id", f[1], "must be >= 1");
    if (s.frame < last_frame || (s.frame == last_frame && s.id <= last_id))
      at.Fail("id", f[1], "rows must be in frame order, then increasing id (frame " +
                              std::to_string(last_frame) + " id " + std::to_string(last_id) + " came before)");
    last_frame = s.frame;
    last_id = s.id;
    s.class_id = ParseInt(at, "class", f[2]);
    if (s.class_id < 1) at.Fail("class", f[2], "must be >= 1 (MOT17 numbering)");
    s.visibility = ParseNumber(at, "visibility", f[3]);
    if (s.visibility < 0 || s.visibility > 1) at.Fail("visibility", f[3], "must be in [0, 1]");
    s.truth = {ParseNumber(at, "truth_x", f[4]), ParseNumber(at, "truth_y", f[5]),
               ParseNumber(at, "truth_w", f[6]), ParseNumber(at, "truth_h", f[7])};
    if (s.truth.w_px < 0) at.Fail("truth_w", f[6], "must be >= 0");
    if (s.truth.h_px < 0) at.Fail("truth_h", f[7], "must be >= 0");
    s.det_index = ParseInt(at, "det_index", f[8]);
    auto& dets = detections_[size_t(s.frame - 1)];
    if (s.det_index < -1 || s.det_index >= static_cast<int>(dets.size()))
      at.Fail("det_index", f[8], "must be -1 or in [0, " + std::to_string(dets.size()) +
                                      ") (the frame's det.txt rows)");
    static const char* kDetFields[] = {"det_x", "det_y", "det_w", "det_h", "det_score"};
    if (s.det_index < 0) {
      for (int k = 0; k < 5; ++k)
        if (!f[size_t(9 + k)].empty()) at.Fail(kDetFields[k], f[size_t(9 + k)], "must be empty when det_index is -1");
    } else {
      TrackletDetection& d = dets[size_t(s.det_index)];
      const double want[] = {d.detection.box.x_px, d.detection.box.y_px, d.detection.box.w_px,
                             d.detection.box.h_px, d.detection.score};
      for (int k = 0; k < 5; ++k)
        if (ParseNumber(at, kDetFields[k], f[size_t(9 + k)]) != want[k])
          at.Fail(kDetFields[k], f[size_t(9 + k)],
                  "does not match det.txt (row " + std::to_string(s.det_index) + " of frame " +
                      std::to_string(s.frame) + " has " + FormatNumber(want[k]) + ")");
      if (d.entity != 0)
        at.Fail("det_index", f[8], "already the detection of id " + std::to_string(d.entity) +
                                       " in this frame");
      d.entity = s.id;
    }
    by_id[s.id].push_back(s);
  }
  for (auto& [id, steps] : by_id) {
    entity_ids_.push_back(id);
    steps_.push_back(std::move(steps));
  }
}

const std::vector<TrackletStep>& TrackletSequence::steps(int id) const {
  const auto it = std::lower_bound(entity_ids_.begin(), entity_ids_.end(), id);
  if (it == entity_ids_.end() || *it != id)
    throw std::out_of_range("TrackletSequence::steps: no entity " + std::to_string(id) + " in " + dir_);
  return steps_[size_t(it - entity_ids_.begin())];
}

namespace {
std::vector<cv::Mat> ReadStrip(const std::string& path, size_t count, int side) {
  std::vector<cv::Mat> out;
  if (count == 0) return out;
  std::error_code ec;
  if (!fs::is_regular_file(path, ec))
    throw InputError(path, "missing: the frame has " + std::to_string(count) + " detections");
  const cv::Mat strip = cv::imread(path, cv::IMREAD_COLOR);
  if (strip.empty()) throw InputError(path, "cannot decode the PNG");
  if (strip.rows != side || strip.cols != side * static_cast<int>(count))
    throw InputError(path, "is " + std::to_string(strip.cols) + "x" + std::to_string(strip.rows) +
                               ", expected " + std::to_string(side * static_cast<int>(count)) + "x" +
                               std::to_string(side) + " (" + std::to_string(side) + " px per detection, " +
                               std::to_string(count) + " detections in the frame)");
  for (size_t i = 0; i < count; ++i) out.push_back(strip(cv::Rect(side * int(i), 0, side, side)).clone());
  return out;
}
}  // namespace

std::vector<cv::Mat> TrackletSequence::Chips(int frame) const {
  if (frame < 1 || frame > num_frames())
    throw std::out_of_range("TrackletSequence::Chips: frame " + std::to_string(frame));
  return ReadStrip((fs::path(dir_) / "chips" / TrackletFrameFile(frame, ".png")).string(),
                   detections_[size_t(frame - 1)].size(), tracker::kChipSizePx);
}

std::vector<cv::Mat> TrackletSequence::Contexts(int frame) const {
  if (frame < 1 || frame > num_frames())
    throw std::out_of_range("TrackletSequence::Contexts: frame " + std::to_string(frame));
  return ReadStrip((fs::path(dir_) / "context" / TrackletFrameFile(frame, ".png")).string(),
                   detections_[size_t(frame - 1)].size(), tracker::kContextSizePx);
}

TrackletDataset::TrackletDataset(const std::string& dir) : dir_(dir) {
  const std::string path = (fs::path(dir) / "manifest.json").string();
  std::error_code ec;
  if (!fs::is_regular_file(path, ec))
    throw InputError(path, "missing: not a tracklet dataset (skytrack dataset tracklets writes it last)");
  {
    std::ifstream in(path, std::ios::binary);
    std::ostringstream s;
    s << in.rdbuf();
    manifest_ = s.str();
  }
  json j;
  try {
    j = json::parse(manifest_);
  } catch (const json::exception& e) {
    throw InputError(path, std::string("not valid JSON: ") + e.what());
  }
  if (!j.is_object() || !j.contains("format") || j["format"] != kTrackletFormat)
    throw InputError({path, 0, 0}, "format", j.is_object() && j.contains("format") ? j["format"].dump() : "",
                     std::string("must be \"") + kTrackletFormat + "\"");
  if (!j.contains("sequences") || !j["sequences"].is_array())
    throw InputError({path, 0, 0}, "sequences", "", "must be a list");
  const json& list = j["sequences"];
  for (size_t i = 0; i < list.size(); ++i) {
    const std::string at = "sequences[" + std::to_string(i) + "]";
    const json& e = list[i];
    if (!e.is_object() || !e.contains("name") || !e["name"].is_string())
      throw InputError({path, 0, 0}, at + ".name", "", "must be a string");
    const std::string name = e["name"].get<std::string>();
    if (name.empty() || name.find('/') != std::string::npos || name == "." || name == "..")
      throw InputError({path, 0, 0}, at + ".name", name, "must be a folder name of the dataset");
    Split split;
    if (!e.contains("split") || !e["split"].is_string() || !SplitFromString(e["split"].get<std::string>(), &split))
      throw InputError({path, 0, 0}, at + ".split", e.contains("split") ? e["split"].dump() : "",
                       "must be \"train\", \"validation\" or \"test\"");
    sequences_.push_back({name, split});
  }
}

std::vector<std::string> TrackletDataset::SequenceNames(Split split) const {
  std::vector<std::string> names;
  for (const auto& [name, s] : sequences_)
    if (s == split) names.push_back(name);
  return names;
}

std::vector<TrackletSequence> TrackletDataset::Load(Split split) const {
  std::vector<TrackletSequence> out;
  for (const std::string& name : SequenceNames(split))
    out.emplace_back((fs::path(dir_) / name).string(), split);
  return out;
}

}  // namespace skytrack::learn
