#include "learn/sequence_chips.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "core/error.h"
#include "core/mot_io.h"
#include "learn/market.h"
#include "tracker/sequence.h"

namespace skytrack::learn {
namespace fs = std::filesystem;
namespace {

struct Candidate {
  int frame = 0;
  BoundingBox box;
};

}  // namespace

bool SequenceChipsOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& f, const std::string& v, const std::string& rule) {
    *error = f + ": " + v + ": " + rule;
    return false;
  };
  if (sequences.empty()) return fail("sequences", "none", "give at least one sequence folder");
  if (out_dir.empty()) return fail("--out", "\"\"", "required");
  if (cameras < 2 || cameras > 9) return fail("--cameras", std::to_string(cameras), "must be in [2, 9]");
  if (chips_per_camera < 2 || chips_per_camera > 100)
    return fail("--chips-per-camera", std::to_string(chips_per_camera), "must be in [2, 100]");
  if (!(min_height_px >= 2 && min_height_px <= 10000))
    return fail("--min-height", std::to_string(min_height_px), "must be in [2, 10000]");
  if (!(min_visibility >= 0 && min_visibility <= 1))
    return fail("--min-visibility", std::to_string(min_visibility), "must be in [0, 1]");
  return true;
}

SequenceChipsSummary CutSequenceChips(const SequenceChipsOptions& o) {
  std::string error;
  if (!o.IsValid(&error)) throw InputError("skytrack dataset reid-from-sequences", error);
  const fs::path out(o.out_dir);
  std::error_code ec;
  for (const char* split : {kTrainDir, kGalleryDir, kQueryDir}) {
    fs::create_directories(out / split, ec);
    if (!fs::is_directory(out / split)) throw InputError((out / split).string(), "cannot create the dataset folder");
    for (const auto& e : fs::directory_iterator(out / split))
      if (e.is_regular_file()) fs::remove(e.path(), ec);
  }
  SequenceChipsSummary sum;
  std::vector<FrameColour> colours;
  nlohmann::json sources = nlohmann::json::array(), identities = nlohmann::json::array(),
                 cameras_json = nlohmann::json::array();
  int next_id = 1;
  for (size_t s = 0; s < o.sequences.size(); ++s) {
    const fs::path dir(o.sequences[s]);
    const SequenceInfo info = ReadSequenceInfo((dir / "seqinfo.ini").string());
    const std::vector<GroundTruthBox> gt = ReadGroundTruth((dir / "gt" / "gt.txt").string());
    const int frames = std::max(1, info.length_frames);
    auto part_of = [&](int frame) { return std::clamp((frame - 1) * o.cameras / frames, 0, o.cameras - 1) + 1; };
    // Candidates per (truth id, part), in frame order.
    std::map<std::pair<int, int>, std::vector<Candidate>> cand;
    std::map<int, std::vector<double>> person_heights;  // part -> heights
    for (const GroundTruthBox& b : gt) {
      const bool person = b.class_id == 1;
      if (person && b.consider && b.visibility > 0) person_heights[part_of(b.frame)].push_back(b.box.h_px);
      if (!b.consider || (!person && !o.vehicles) || b.visibility < o.min_visibility || b.box.h_px < o.min_height_px)
        continue;
      if (b.box.x_px < 1 || b.box.y_px < 1 || b.box.x_px + b.box.w_px > info.image_width_px - 1 ||
          b.box.y_px + b.box.h_px > info.image_height_px - 1)
        continue;
      cand[{b.id, part_of(b.frame)}].push_back({b.frame, b.box});
    }
    for (auto& [key, list] : cand)
      std::stable_sort(list.begin(), list.end(), [](const Candidate& a, const Candidate& b) { return a.frame < b.frame; });
    // Kept chips, read frame by frame.
    std::map<int, std::set<int>> parts_of;  // truth id -> parts with a chip
    for (const auto& [key, list] : cand) parts_of[key.first].insert(key.second);
    std::map<int, std::vector<std::pair<int, BoundingBox>>> wanted;  // frame -> (truth id, box)
    std::map<std::pair<int, int>, std::vector<int>> kept_frames;     // (truth id, part) -> frames
    for (const auto& [key, list] : cand) {
      if (parts_of[key.first].size() < 2) continue;
      const int n = static_cast<int>(list.size());
      for (int at : EvenlySpread(n, std::min(n, o.chips_per_camera))) {
        wanted[list[size_t(at)].frame].emplace_back(key.first, list[size_t(at)].box);
        kept_frames[key].push_back(list[size_t(at)].frame);
      }
    }
    std::map<int, int> id_of;  // truth id -> dataset identity
    for (const auto& [truth, parts] : parts_of) {
      if (parts.size() < 2) {
        ++sum.dropped_identities;
        continue;
      }
      id_of[truth] = next_id++;
      ++sum.identities;
      identities.push_back({{"id", id_of[truth]}, {"sequence", int(s) + 1}, {"truth_id", truth}, {"group", int(s) + 1}});
    }
    for (const auto& [frame, boxes] : wanted) {
      char name[32];
      std::snprintf(name, sizeof name, "%06d", frame);
      const fs::path path = dir / info.image_dir / (std::string(name) + info.image_ext);
      const cv::Mat image = cv::imread(path.string(), cv::IMREAD_COLOR);
      if (image.empty()) throw InputError(path.string(), "cannot read the frame image");
      const cv::Scalar mean = tracker::FrameMeanBgr(image);
      for (const auto& [truth, box] : boxes) {
        const int part = part_of(frame);
        const std::vector<int>& fr = kept_frames[{truth, part}];
        const bool query = fr.size() >= 2 && fr[fr.size() / 2] == frame;
        MarketName n;
        n.identity = id_of.at(truth);
        n.camera = part;
        n.sequence = 1;
        n.frame = frame;
        n.box = 1;
        const std::string file = FormatMarketName(n);
        WriteChipJpeg((out / (query ? kQueryDir : kGalleryDir) / file).string(), tracker::CutChipPixels(image, box));
        colours.push_back({file, mean});
        ++(query ? sum.query_chips : sum.gallery_chips);
      }
    }
    for (auto& [part, h] : person_heights) {
      std::sort(h.begin(), h.end());
      cameras_json.push_back({{"group", int(s) + 1}, {"camera", part}, {"person_height_px", h[h.size() / 2]}});
    }
    sources.push_back({{"sequence", dir.string()}, {"frames", info.length_frames}});
  }
  WriteFrameColours(o.out_dir, colours);
  const nlohmann::json manifest = {
      {"format", "skytrack-reid-sequences-1"},
      {"layout", "Market-1501"},
      {"options", {{"cameras", o.cameras}, {"chips_per_camera", o.chips_per_camera},
                   {"min_height_px", o.min_height_px}, {"min_visibility", o.min_visibility},
                   {"vehicles", o.vehicles}}},
      {"summary", {{"identities", sum.identities}, {"dropped_identities", sum.dropped_identities},
                   {"query_chips", sum.query_chips}, {"gallery_chips", sum.gallery_chips}}},
      {"sources", sources},
      {"identities", identities},
      {"cameras", cameras_json}};
  std::ofstream m(out / "manifest.json", std::ios::binary);
  m << manifest.dump(2) << '\n';
  if (!m) throw InputError((out / "manifest.json").string(), "cannot write");
  return sum;
}

}  // namespace skytrack::learn
