#include "learn/tracklets_dataset.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <stdexcept>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/error.h"
#include "core/file_io.h"
#include "core/mot_io.h"
#include "learn/scene_randomizer.h"
#include "sim/pipeline/simulator.h"
#include "tracker/observation.h"
#include "tracker/sequence.h"

namespace skytrack::learn {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;

constexpr int kPngCompression = 3;

std::string Num(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

std::string SequenceName(int index) {
  char name[32];
  std::snprintf(name, sizeof name, "seq%05d", index + 1);
  return name;
}

// What the writer keeps of one frame for tracklets.csv.
struct FrameRecord {
  std::vector<GroundTruthBox> gt;
  std::vector<Detection> detections;
  std::vector<int> sources;  // gt id per detection, 0 for clutter
};

// The frame's crops side by side (n * side) x side; black where a crop is empty (a box without
// pixels: the simulator's boxes are clipped to the image and never are).
cv::Mat Strip(const std::vector<cv::Mat>& crops, int side) {
  cv::Mat strip(side, side * int(crops.size()), CV_8UC3, cv::Scalar(0, 0, 0));
  for (size_t i = 0; i < crops.size(); ++i)
    if (!crops[i].empty()) crops[i].copyTo(strip(cv::Rect(side * int(i), 0, side, side)));
  return strip;
}

void WritePng(const fs::path& path, const cv::Mat& image) {
  std::vector<uchar> bytes;
  if (!cv::imencode(".png", image, bytes, {cv::IMWRITE_PNG_COMPRESSION, kPngCompression}))
    throw std::runtime_error("PNG encoding failed for " + path.string());
  WriteFileAtomically(path.string(), std::string(bytes.begin(), bytes.end()));
}

// Removes the frame files (6 digits + ext) of an earlier dataset in `dir`; with remove_dir, the
// folder too when it is then empty.
void ClearFrameFiles(const fs::path& dir, const std::string& ext, bool remove_dir) {
  std::error_code ec;
  if (fs::exists(dir, ec) && !fs::is_directory(dir, ec))
    throw InputError(dir.string(), "exists and is not a folder (the dataset needs it as a folder)");
  if (!fs::is_directory(dir, ec)) return;
  for (const auto& entry : fs::directory_iterator(dir)) {
    const std::string name = entry.path().filename().string();
    if (name.size() == 6 + ext.size() && name.substr(6) == ext) RemoveFileIfPresent(entry.path().string());
  }
  if (remove_dir && fs::is_empty(dir, ec)) fs::remove(dir, ec);
}

std::string TrackletsCsv(const std::vector<FrameRecord>& frames) {
  std::string out = std::string(kTrackletsCsvHeader) + "\n";
  for (size_t f = 0; f < frames.size(); ++f) {
    const FrameRecord& r = frames[f];
    for (const GroundTruthBox& g : r.gt) {
      int det = -1;
      for (size_t i = 0; i < r.sources.size(); ++i)
        if (r.sources[i] == g.id) det = static_cast<int>(i);
      out += std::to_string(g.frame) + "," + std::to_string(g.id) + "," + std::to_string(g.class_id) +
             "," + FormatNumber(g.visibility) + "," + FormatNumber(g.box.x_px) + "," +
             FormatNumber(g.box.y_px) + "," + FormatNumber(g.box.w_px) + "," +
             FormatNumber(g.box.h_px) + "," + std::to_string(det);
      if (det < 0) {
        out += ",,,,,\n";
        continue;
      }
      const Detection& d = r.detections[size_t(det)];
      out += "," + FormatNumber(d.box.x_px) + "," + FormatNumber(d.box.y_px) + "," +
             FormatNumber(d.box.w_px) + "," + FormatNumber(d.box.h_px) + "," +
             FormatNumber(d.score) + "\n";
    }
  }
  return out;
}

json ColourJson(const scenario::Colour& c) { return json::array({c[0], c[1], c[2]}); }

json DrawJson(const TrackletSceneDraw& d, const scenario::Scenario& s) {
  json j = {{"frame_rate_hz", d.frame_rate_hz},
          {"entities", d.entities},
          {"vehicles", d.vehicles},
          {"groups", d.groups},
          {"followers", d.followers},
          {"crossing_pairs", d.crossing_pairs},
          {"lookalikes", d.lookalikes},
          {"late_starts", d.late_starts},
          {"early_ends", d.early_ends},
          {"occluders", d.occluders},
          {"area_radius_m", d.area_radius_m},
          {"person_height_px", d.person_height_px},
          {"slant_range_m", d.slant_range_m},
          {"elevation_deg", d.elevation_deg},
          {"hfov_deg", s.camera.hfov_deg},
          {"flight", scenario::ToString(d.flight)},
          {"wind_mps", s.platform.wind.speed_mps},
          {"gimbal", scenario::ToString(d.gimbal)},
          {"gimbal_slews", d.gimbal_slews},
          {"zoom", d.zoom},
          {"zoom_ratio", d.zoom_ratio},
          {"detection_gaps", d.detection_gaps},
          {"motion_blur", d.motion_blur},
          {"sensor_noise", d.sensor_noise},
          {"illumination_change", d.illumination_change},
          {"pd_max", s.detector.pd_max},
          {"clutter_per_frame", s.detector.clutter_per_frame},
          {"terrain_texture", s.terrain.texture},
          {"terrain_colour", ColourJson(s.terrain.colour)}};
  if (d.road_vehicles > 0) j["road_vehicles"] = d.road_vehicles;
  if (d.hill_amplitude_m > 0) j["hill_amplitude_m"] = d.hill_amplitude_m;
  if (d.small_view) j["small_view_person_height_px"] = d.person_height_px;
  return j;
}

// The split of sequence i: a seeded shuffle of the sequences, test first, then validation.
std::vector<Split> DrawSplits(Rng& rng, const TrackletDatasetOptions& o) {
  const int n = o.sequences;
  int n_test = std::max(1, static_cast<int>(std::lround(n * o.test_fraction)));
  int n_val = o.validation_fraction > 0
                  ? std::max(1, static_cast<int>(std::lround(n * o.validation_fraction)))
                  : 0;
  // At least one training sequence: shrink validation, then test, down to one each.
  while (n_test + n_val > n - 1 && n_val > 1) --n_val;
  while (n_test + n_val > n - 1 && n_test > 1) --n_test;
  std::vector<int> order(static_cast<size_t>(n));
  for (int i = 0; i < n; ++i) order[size_t(i)] = i;
  Shuffle(rng, &order);
  std::vector<Split> split(size_t(n), Split::kTrain);
  for (int k = 0; k < n_test; ++k) split[size_t(order[size_t(k)])] = Split::kTest;
  for (int k = n_test; k < n_test + n_val; ++k) split[size_t(order[size_t(k)])] = Split::kValidation;
  return split;
}

}  // namespace

bool TrackletDatasetOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& field, const std::string& value, const std::string& rule) {
    *error = field + ": " + value + ": " + rule;
    return false;
  };
  if (out_dir.empty()) return fail("--out", "\"\"", "required");
  if (sequences < 3 || sequences > 10000) return fail("--sequences", Num(sequences), "must be in [3, 10000]");
  if (frames < 16 || frames > 5000) return fail("--frames", Num(frames), "must be in [16, 5000]");
  if (width_px < 64 || width_px > 4096) return fail("--width", Num(width_px), "must be in [64, 4096]");
  if (height_px < 64 || height_px > 4096) return fail("--height", Num(height_px), "must be in [64, 4096]");
  if (!(validation_fraction >= 0 && validation_fraction <= 0.5))
    return fail("--validation-fraction", Num(validation_fraction), "must be in [0, 0.5]");
  if (!(test_fraction >= 0.05 && test_fraction <= 0.5))
    return fail("--test-fraction", Num(test_fraction), "must be in [0.05, 0.5]");
  if (!(road_fraction >= 0 && road_fraction <= 1))
    return fail("--road-fraction", Num(road_fraction), "must be in [0, 1]");
  if (!(hill_fraction >= 0 && hill_fraction <= 1))
    return fail("--hill-fraction", Num(hill_fraction), "must be in [0, 1]");
  if (!(small_fraction >= 0 && small_fraction <= 1))
    return fail("--small-fraction", Num(small_fraction), "must be in [0, 1]");
  if (assets_dir.empty() || !fs::is_directory(assets_dir))
    return fail("--assets", "\"" + assets_dir + "\"", "must be a folder with the meshes");
  return true;
}

namespace {

// The manifest's "options" (what every sequence and the split were made with).
json OptionsJson(const TrackletDatasetOptions& o) {
  json j = {{"sequences", o.sequences}, {"seed", o.seed}, {"frames", o.frames},
          {"width_px", o.width_px}, {"height_px", o.height_px}, {"write_images", o.write_images},
          {"validation_fraction", o.validation_fraction}, {"test_fraction", o.test_fraction},
          {"jpeg_quality", sim::pipeline::SimulateOptions{}.jpeg_quality},
          {"chip_size_px", tracker::kChipSizePx}, {"context_size_px", tracker::kContextSizePx},
          {"context_scale", tracker::kContextScale},
          {"context_min_side_px", tracker::kContextMinSide_px}};
  // Only when used: a dataset made without them keeps its manifest and sequence keys.
  if (o.road_fraction > 0) j["road_fraction"] = o.road_fraction;
  if (o.hill_fraction > 0) j["hill_fraction"] = o.hill_fraction;
  if (o.small_fraction > 0) j["small_fraction"] = o.small_fraction;
  return j;
}

// What sequence i's files depend on, hashed (FNV-1a 64): its seed and the options that shape
// one sequence (not the count or the split, which only the manifest holds).
std::string SequenceKey(const TrackletDatasetOptions& o, uint64_t seed) {
  json k = OptionsJson(o);
  k.erase("sequences");
  k.erase("validation_fraction");
  k.erase("test_fraction");
  k["sequence_seed"] = seed;
  k["format"] = kTrackletFormat;
  uint64_t h = 1469598103934665603ull;
  for (unsigned char c : k.dump()) h = (h ^ c) * 1099511628211ull;
  char hex[17];
  std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(h));
  return hex;
}

fs::path RecordPath(const TrackletPlan& plan, int index) {
  return fs::path(plan.options.out_dir) / SequenceName(index) / kTrackletSequenceRecordFile;
}

// Sequence i's record when it is complete and of this plan's options; else null.
json ReadRecord(const TrackletPlan& plan, int index) {
  std::ifstream in(RecordPath(plan, index));
  if (!in) return nullptr;
  json r = json::parse(in, nullptr, /*allow_exceptions=*/false);
  if (!r.is_object() || !r.contains("key") ||
      r["key"] != SequenceKey(plan.options, plan.seeds[size_t(index)]) || !r.contains("counts"))
    return nullptr;
  return r;
}

void CheckPlanIndex(const TrackletPlan& plan, int index) {
  if (index < 0 || index >= plan.options.sequences)
    throw std::logic_error("tracklet sequence index " + std::to_string(index) + " out of range");
}

}  // namespace

int TrackletPlan::shards() const { return (options.sequences + shard_size - 1) / shard_size; }

TrackletPlan MakeTrackletPlan(const TrackletDatasetOptions& o, int shard_size) {
  std::string error;
  if (!o.IsValid(&error)) throw InputError("skytrack dataset tracklets", error);
  if (shard_size < 1)
    throw InputError("skytrack dataset tracklets",
                     "--shard-size: " + std::to_string(shard_size) + ": must be 1 or more");
  TrackletPlan plan;
  plan.options = o;
  plan.options.assets_dir = fs::absolute(o.assets_dir).lexically_normal().string();
  plan.options.out_dir = fs::absolute(o.out_dir).lexically_normal().string();
  plan.shard_size = shard_size;
  // Every sequence's seed first (sequence i is the same whatever the count), then the split.
  std::seed_seq seq{o.seed, uint64_t{0x7ac1e75}};
  Rng rng(seq);
  plan.seeds.resize(size_t(o.sequences));
  for (uint64_t& s : plan.seeds) s = rng();
  plan.splits = DrawSplits(rng, o);
  return plan;
}

namespace {

// Creates the dataset folder and removes its manifest (the completeness marker).
void PrepareDatasetFolder(const TrackletPlan& plan) {
  const fs::path out(plan.options.out_dir);
  std::error_code ec;
  if (fs::exists(out, ec) && !fs::is_directory(out, ec))
    throw InputError(out.string(), "exists and is not a folder (the dataset folder)");
  fs::create_directories(out, ec);
  if (!fs::is_directory(out, ec)) throw InputError(out.string(), "cannot create the dataset folder");
  RemoveFileIfPresent((out / "manifest.json").string());
}

}  // namespace

void WriteTrackletPlan(const TrackletPlan& plan) {
  PrepareDatasetFolder(plan);
  const TrackletDatasetOptions& o = plan.options;
  json seqs = json::array();
  for (size_t i = 0; i < plan.seeds.size(); ++i)
    seqs.push_back({{"name", SequenceName(int(i))}, {"seed", plan.seeds[i]}, {"split", ToString(plan.splits[i])}});
  const json j = {{"format", kTrackletPlanFormat},
                  {"options", OptionsJson(o)},
                  {"assets_dir", o.assets_dir},
                  {"shard_size", plan.shard_size},
                  {"shards", plan.shards()},
                  {"sequences", seqs}};
  WriteFileAtomically((fs::path(o.out_dir) / kTrackletPlanFile).string(), j.dump(2) + "\n");
}

TrackletPlan ReadTrackletPlan(const std::string& dir) {
  const std::string file = (fs::path(dir) / kTrackletPlanFile).string();
  CheckReadableFile(file);
  std::ifstream in(file);
  const json j = json::parse(in, nullptr, /*allow_exceptions=*/false);
  auto bad = [&](const std::string& what) {
    return InputError(file, what + " (write it with skytrack dataset tracklets --slurm or --plan-only)");
  };
  if (!j.is_object() || !j.contains("format") || j["format"] != kTrackletPlanFormat)
    throw bad(std::string("not a tracklet dataset plan: format must be \"") + kTrackletPlanFormat + "\"");
  TrackletDatasetOptions o;
  try {
    const json& op = j.at("options");
    o.sequences = op.at("sequences").get<int>();
    o.seed = op.at("seed").get<uint64_t>();
    o.frames = op.at("frames").get<int>();
    o.width_px = op.at("width_px").get<int>();
    o.height_px = op.at("height_px").get<int>();
    o.write_images = op.at("write_images").get<bool>();
    o.validation_fraction = op.at("validation_fraction").get<double>();
    o.test_fraction = op.at("test_fraction").get<double>();
    o.road_fraction = op.value("road_fraction", 0.0);
    o.hill_fraction = op.value("hill_fraction", 0.0);
    o.small_fraction = op.value("small_fraction", 0.0);
    o.assets_dir = j.at("assets_dir").get<std::string>();
  } catch (const json::exception& e) {
    throw bad(std::string("options: ") + e.what());
  }
  o.out_dir = fs::absolute(dir).lexically_normal().string();
  const int shard_size = j.contains("shard_size") && j["shard_size"].is_number_integer() ? j["shard_size"].get<int>() : 0;
  TrackletPlan plan = MakeTrackletPlan(o, shard_size);
  // The seeds are drawn again from the options: a plan edited by hand must not silently differ.
  const json& seqs = j.contains("sequences") ? j["sequences"] : json();
  if (!seqs.is_array() || seqs.size() != plan.seeds.size())
    throw bad("sequences: must list the " + std::to_string(plan.seeds.size()) + " sequences");
  for (size_t i = 0; i < plan.seeds.size(); ++i)
    if (!seqs[i].contains("seed") || seqs[i]["seed"] != plan.seeds[i])
      throw bad("sequences[" + std::to_string(i) + "].seed: does not match the options' draw");
  return plan;
}

void GenerateTrackletSequence(const TrackletPlan& plan, int i) {
  CheckPlanIndex(plan, i);
  const TrackletDatasetOptions& o = plan.options;
  const std::string name = SequenceName(i);
  const fs::path dir = fs::path(o.out_dir) / name;
  const uint64_t seed = plan.seeds[size_t(i)];
  std::error_code ec;
  std::seed_seq scene_seq{uint32_t(seed & 0xffffffffu), uint32_t(seed >> 32), uint32_t{0x5ce7e}};
  Rng scene_rng(scene_seq);
  TrackletSceneOptions so;
  so.name = name;
  so.assets_dir = o.assets_dir;
  so.frames = o.frames;
  so.width_px = o.width_px;
  so.height_px = o.height_px;
  so.road_fraction = o.road_fraction;
  so.hill_fraction = o.hill_fraction;
  so.small_fraction = o.small_fraction;
  const TrackletScene drawn = DrawTrackletScene(scene_rng, so);
  scenario::Scenario sc;
  try {
    sc = sim::pipeline::ApplyOverrides(drawn.scenario, {});
  } catch (const InputError& e) {
    // The randomizer must only draw valid scenes: a failure here is its bug, not bad input.
    throw std::logic_error("the tracklet scene randomizer drew an invalid scene for " + name +
                           " (sequence seed " + std::to_string(seed) + "): " + e.what());
  }

  // The record goes first and comes back last: a sequence without it is incomplete.
  fs::create_directories(dir, ec);
  RemoveFileIfPresent((dir / kTrackletSequenceRecordFile).string());
  // Earlier files of this sequence that SimulateToDirectory does not replace.
  RemoveFileIfPresent((dir / "tracklets.csv").string());
  ClearFrameFiles(dir / "chips", ".png", false);
  ClearFrameFiles(dir / "context", ".png", false);
  if (!o.write_images) ClearFrameFiles(dir / "img1", ".jpg", true);
  for (const char* sub : {"chips", "context"}) {
    fs::create_directories(dir / sub, ec);
    if (!fs::is_directory(dir / sub)) throw InputError((dir / sub).string(), "cannot create folder");
  }

  sim::pipeline::SimulateOptions sim_options;
  sim_options.write_images = o.write_images;
  sim_options.render_colour = true;
  std::vector<FrameRecord> frames;
  frames.reserve(size_t(o.frames));
  sim_options.on_frame = [&](const sim::pipeline::SimFrame& f) {
    FrameRecord r;
    r.gt = f.gt;
    r.detections = f.detections;
    r.sources = f.detection_entities;
    if (!f.detections.empty()) {
      // The frame as the tracker reads it: the simulator's JPEG (same parameters), decoded.
      cv::Mat bgr;
      cv::cvtColor(f.rgb, bgr, cv::COLOR_RGB2BGR);
      std::vector<uchar> jpeg;
      cv::imencode(".jpg", bgr, jpeg,
                   {cv::IMWRITE_JPEG_QUALITY, sim_options.jpeg_quality, cv::IMWRITE_JPEG_OPTIMIZE, 0});
      const cv::Mat image = cv::imdecode(jpeg, cv::IMREAD_COLOR);
      std::vector<cv::Mat> chips, contexts;
      for (const Detection& d : f.detections) {
        chips.push_back(tracker::CutChipPixels(image, d.box));
        contexts.push_back(tracker::CutContextPixels(image, d.box));
      }
      WritePng(dir / "chips" / TrackletFrameFile(f.frame, ".png"), Strip(chips, tracker::kChipSizePx));
      WritePng(dir / "context" / TrackletFrameFile(f.frame, ".png"), Strip(contexts, tracker::kContextSizePx));
    }
    frames.push_back(std::move(r));
  };
  sim::pipeline::SimulateToDirectory(sc, sim_options, dir.string());
  WriteFileAtomically((dir / "tracklets.csv").string(), TrackletsCsv(frames));

  long entity_frames = 0, detections = 0, detected = 0, clutter = 0;
  for (const FrameRecord& r : frames) {
    entity_frames += long(r.gt.size());
    detections += long(r.detections.size());
    for (int s : r.sources) (s == 0 ? clutter : detected) += 1;
  }
  const json record = {{"key", SequenceKey(o, seed)},
                       {"name", name},
                       {"seed", seed},
                       {"scenario_seed", sc.seed},
                       {"drawn", DrawJson(drawn.draw, sc)},
                       {"counts",
                        {{"entity_frames", entity_frames},
                         {"detected_entity_frames", detected},
                         {"detections", detections},
                         {"clutter", clutter}}}};
  WriteFileAtomically((dir / kTrackletSequenceRecordFile).string(), record.dump(1) + "\n");
}

void GenerateTrackletShard(const TrackletPlan& plan, int shard) {
  if (shard < 0 || shard >= plan.shards())
    throw InputError(SourceLocation{"--index", 0, 0}, "", std::to_string(shard),
                     "must be below " + std::to_string(plan.shards()) + " (the shards of " +
                         (fs::path(plan.options.out_dir) / kTrackletPlanFile).string() + ")");
  const int first = shard * plan.shard_size;
  const int last = std::min(plan.options.sequences, first + plan.shard_size);
  for (int i = first; i < last; ++i)
    if (ReadRecord(plan, i).is_null()) GenerateTrackletSequence(plan, i);
}

std::vector<int> TrackletSequencesToRun(const TrackletPlan& plan) {
  std::vector<int> out;
  for (int i = 0; i < plan.options.sequences; ++i)
    if (ReadRecord(plan, i).is_null()) out.push_back(i);
  return out;
}

std::vector<size_t> TrackletShardsToRun(const TrackletPlan& plan) {
  std::vector<size_t> out;
  for (int i : TrackletSequencesToRun(plan)) {
    const size_t shard = size_t(i / plan.shard_size);
    if (out.empty() || out.back() != shard) out.push_back(shard);
  }
  return out;
}

TrackletMergeResult MergeTrackletDataset(const TrackletPlan& plan) {
  const TrackletDatasetOptions& o = plan.options;
  TrackletMergeResult result;
  TrackletDatasetSummary& sum = result.summary;
  json sequences = json::array();
  for (int i = 0; i < o.sequences; ++i) {
    json r = ReadRecord(plan, i);
    if (r.is_null()) {
      result.missing.push_back(i);
      continue;
    }
    const json& c = r["counts"];
    sum.entity_frames += c["entity_frames"].get<long>();
    sum.detections += c["detections"].get<long>();
    sum.detected_entity_frames += c["detected_entity_frames"].get<long>();
    ++sum.sequences;
    const Split split = plan.splits[size_t(i)];
    ++(split == Split::kTrain ? sum.train_sequences
                              : split == Split::kValidation ? sum.validation_sequences : sum.test_sequences);
    r.erase("key");
    r["split"] = ToString(split);
    sequences.push_back(std::move(r));
  }
  const fs::path manifest_path = fs::path(o.out_dir) / "manifest.json";
  if (!result.missing.empty()) {
    RemoveFileIfPresent(manifest_path.string());
    return result;
  }
  const json manifest = {
      {"format", kTrackletFormat},
      {"options", OptionsJson(o)},
      {"summary",
       {{"sequences", sum.sequences}, {"train_sequences", sum.train_sequences},
        {"validation_sequences", sum.validation_sequences}, {"test_sequences", sum.test_sequences},
        {"entity_frames", sum.entity_frames}, {"detections", sum.detections},
        {"detected_entity_frames", sum.detected_entity_frames}}},
      {"sequences", sequences}};
  WriteFileAtomically(manifest_path.string(), manifest.dump(2) + "\n");
  result.written = true;
  return result;
}

TrackletDatasetSummary GenerateTrackletDataset(const TrackletDatasetOptions& options,
                                               const std::function<void(int, int)>& progress) {
  const TrackletPlan plan = MakeTrackletPlan(options, 1);
  PrepareDatasetFolder(plan);
  for (int i = 0; i < plan.options.sequences; ++i) {
    GenerateTrackletSequence(plan, i);
    if (progress) progress(i + 1, plan.options.sequences);
  }
  const TrackletMergeResult merged = MergeTrackletDataset(plan);
  if (!merged.written) throw std::logic_error("GenerateTrackletDataset: a sequence has no record");
  return merged.summary;
}

}  // namespace skytrack::learn
