#include "learn/reid_dataset.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/error.h"
#include "learn/market.h"
#include "learn/scene_randomizer.h"
#include "scenario/scenario.h"
#include "sim/pipeline/random.h"
#include "sim/pipeline/simulator.h"
#include "tracker/sequence.h"

namespace skytrack::learn {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;
using scenario::Colour;
using scenario::EntityKind;
using sim::pipeline::Uniform01;

constexpr double kPi = 3.14159265358979323846;
constexpr double kMinVisibility = 0.6;
constexpr double kMinChipHeight_px = 6;
constexpr double kCastShare = 0.25;  // cameras with a strong cast (camera_draw "scenarios")

struct Identity {
  int id = 0;
  EntityLook look;   // kind, mesh ("" = default by kind), appearance
  bool test = false;
  int lookalike_of = 0;  // the identity this one copies (0: none)
  int group = 0;
};

struct Camera {
  int group = 0, camera = 0;
  uint64_t scene_seed = 0;
  double person_height_px = 0, slant_range_m = 0, elevation_deg = 0, phase_deg = 0;
  bool clockwise = false;
  double hfov_deg = 0;
  scenario::LightingSpec lighting;
  ImageEffectsDraw effects;
  GroundDraw ground;
};

Identity DrawIdentity(Rng& rng, int id, double vehicle_fraction, LookStyle style) {
  Identity p;
  p.id = id;
  p.look = DrawLook(rng, vehicle_fraction, style);
  return p;
}

Identity LookAlikeIdentity(Rng& rng, const Identity& a, int id, LookStyle style) {
  Identity b = a;
  b.id = id;
  b.lookalike_of = a.id;
  b.look = LookAlike(rng, a.look, style);
  return b;
}

// The draw order (the dataset's bytes depend on it): scene seed, person height, slant range,
// elevation, orbit phase, direction, lighting, image effects, ground.
// (camera_draw "scenarios" only, after the ground: the cast's draw, then its gain and tint.)
Camera DrawCamera(Rng& rng, int group, int camera, int width_px, bool scenario_draw) {
  Camera c;
  c.group = group;
  c.camera = camera;
  c.scene_seed = rng();
  c.person_height_px = scenario_draw ? PersonHeightAtQuantile_px(Uniform01(rng))
                                     : std::exp(U(rng, std::log(10.0), std::log(60.0)));
  c.slant_range_m = U(rng, 200, 600);
  c.elevation_deg = U(rng, 20, 60);
  c.phase_deg = U(rng, 0, 360);
  c.clockwise = Uniform01(rng) < 0.5;
  c.hfov_deg = HfovForPersonHeight_deg(c.person_height_px, c.slant_range_m, width_px);
  c.lighting = DrawLighting(rng);
  c.effects = DrawImageEffects(rng);
  c.ground = DrawGround(rng);
  if (scenario_draw && Uniform01(rng) < kCastShare) {
    // A global light change and colour cast like the edge suite's illumination events (gain
    // 0.35, tint [0.8, 0.9, 1.3]): gain 0.4-1.4, each channel 0.8-1.25.
    c.effects.gain = U(rng, 0.4, 1.4);
    for (double& t : c.effects.tint) t = U(rng, 0.8, 1.25);
  }
  return c;
}

scenario::Scenario BuildScene(const ReidDatasetOptions& o, const Camera& cam,
                              const std::vector<const Identity*>& members, Rng& rng) {
  scenario::Scenario s;
  s.name = "reid_g" + std::to_string(cam.group) + "_c" + std::to_string(cam.camera);
  s.assets_dir = fs::absolute(o.assets_dir).lexically_normal().string();
  s.origin = {51.0751, -1.7953, 120};
  s.seed = cam.scene_seed;
  s.frame_rate_hz = 1;
  s.frame_count = o.frames;
  s.image = {o.width_px, o.height_px};
  s.terrain.size_m = {1600, 1600};
  s.terrain.texture = cam.ground.texture;
  s.terrain.colour = cam.ground.colour;
  // Each identity loops through 4 waypoints within its wander radius of the centre.
  for (const Identity* p : members) {
    scenario::EntitySpec e;
    e.id = "id" + std::to_string(p->id);
    e.kind = p->look.kind;
    e.mesh = p->look.mesh;
    e.appearance = p->look.appearance;
    const bool vehicle = p->look.kind == EntityKind::kVehicle;
    const double r = vehicle ? 14 : 6;
    if (vehicle) e.speed_mps = 3;
    const double a0 = U(rng, 0, 2 * kPi);
    for (int k = 0; k < 4; ++k) {
      const double a = a0 + k * kPi / 2 + U(rng, -0.4, 0.4);
      const double rr = r * U(rng, 0.4, 1.0);
      scenario::Waypoint w;
      w.position_m = {rr * std::cos(a), rr * std::sin(a)};
      e.waypoints.push_back(w);
    }
    e.loop = true;
    s.entities.push_back(e);
  }
  s.platform.pattern = scenario::FlightPattern::kOrbit;
  s.platform.centre_m = {0, 0};
  s.platform.radius_m = cam.slant_range_m * std::cos(cam.elevation_deg * kPi / 180);
  s.platform.altitude_m = cam.slant_range_m * std::sin(cam.elevation_deg * kPi / 180);
  s.platform.airspeed_mps = 20;
  s.platform.direction = cam.clockwise ? scenario::TurnDirection::kClockwise
                                       : scenario::TurnDirection::kCounterClockwise;
  s.platform.initial_phase_deg = cam.phase_deg;
  s.gimbal.mode = scenario::GimbalMode::kStare;
  s.gimbal.stare_point_m = {0, 0, 0};
  s.camera.hfov_deg = cam.hfov_deg;
  s.detector.clutter_per_frame = 0;
  s.lighting = cam.lighting;
  AppendEffectEvents(cam.effects, 1, o.frames, &s.events);
  return s;
}

json ColourJson(const Colour& c) { return json::array({c[0], c[1], c[2]}); }

json IdentityJson(const Identity& p, bool rich) {
  const scenario::Appearance& a = p.look.appearance;
  json j = {{"id", p.id}, {"kind", scenario::ToString(p.look.kind)}, {"split", p.test ? "test" : "train"},
            {"group", p.group}, {"lookalike_of", p.lookalike_of}};
  if (p.look.kind == EntityKind::kVehicle) {
    j["mesh"] = p.look.mesh;
    j["body"] = ColourJson(a.body);
  } else {
    j["shirt"] = ColourJson(a.shirt);
    j["trousers"] = ColourJson(a.trousers);
    j["skin"] = ColourJson(a.skin);
    j["hat"] = a.hat;
    if (a.hat) j["hat_colour"] = ColourJson(a.hat_colour);
    if (rich) {
      j["long_sleeves"] = a.long_sleeves;
      j["bag"] = a.bag;
      if (a.bag) j["bag_colour"] = ColourJson(a.bag_colour);
      j["hair"] = a.hair;
      if (a.hair) j["hair_colour"] = ColourJson(a.hair_colour);
      j["shoes"] = ColourJson(a.shoes);
    }
    j["height_m"] = a.height_m;
    j["build"] = a.build;
  }
  return j;
}

json CameraJson(const Camera& c) {
  return {{"group", c.group}, {"camera", c.camera}, {"scene_seed", c.scene_seed},
          {"person_height_px", c.person_height_px}, {"slant_range_m", c.slant_range_m},
          {"elevation_deg", c.elevation_deg}, {"orbit_phase_deg", c.phase_deg},
          {"clockwise", c.clockwise}, {"hfov_deg", c.hfov_deg},
          {"sun_azimuth_deg", c.lighting.sun_azimuth_deg},
          {"sun_elevation_deg", c.lighting.sun_elevation_deg},
          {"sun_intensity", c.lighting.sun_intensity}, {"ambient", c.lighting.ambient},
          {"blur_px", c.effects.blur_px}, {"blur_angle_deg", c.effects.blur_angle_deg},
          {"noise_sigma", c.effects.noise_sigma}, {"gain", c.effects.gain},
          {"tint", ColourJson(c.effects.tint)}, {"texture", c.ground.texture},
          {"ground", ColourJson(c.ground.colour)}};
}

// One kept chip, before it is written.
struct Chip {
  int identity = 0, camera = 0, frame = 0;
  cv::Mat pixels;
  cv::Scalar frame_mean_bgr;  // of the JPEG frame it was cut from
  cv::Mat mask;  // CV_8U, 255 = the target's pixels
  double box_height_px = 0;
};

void WriteFileOrThrow(const fs::path& path, const std::string& bytes) {
  const fs::path tmp = path.string() + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary);
    out << bytes;
    out.flush();
    if (!out) throw InputError(tmp.string(), "cannot write");
  }
  fs::rename(tmp, path);
}

// Writes the chip into dir and, when mask_dir is not empty, its mask as mask_dir/NAME.png; adds
// its frame colour to `colours`.
void WriteChip(const fs::path& dir, const Chip& c, std::vector<FrameColour>* colours,
               const fs::path& mask_dir = {}) {
  MarketName n;
  n.identity = c.identity;
  n.camera = c.camera;
  n.sequence = 1;
  n.frame = c.frame;
  n.box = 1;
  const std::string name = FormatMarketName(n);
  WriteChipJpeg((dir / name).string(), c.pixels);
  colours->push_back({name, c.frame_mean_bgr});
  if (mask_dir.empty() || c.mask.empty()) return;
  std::vector<uchar> png;
  if (!cv::imencode(".png", c.mask, png)) throw std::runtime_error("PNG encoding failed");
  WriteFileOrThrow(mask_dir / (fs::path(name).stem().string() + ".png"),
                   std::string(png.begin(), png.end()));
}

}  // namespace

bool ReidDatasetOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& field, const std::string& value, const std::string& rule) {
    *error = field + ": " + value + ": " + rule;
    return false;
  };
  auto num = [](double v) {
    std::ostringstream s;
    s << v;
    return s.str();
  };
  if (out_dir.empty()) return fail("--out", "\"\"", "required");
  if (identities < 4 || identities > 9999) return fail("--identities", num(identities), "must be in [4, 9999]");
  if (cameras < 2 || cameras > 9) return fail("--cameras", num(cameras), "must be in [2, 9]");
  if (group_size < 1 || group_size > 20) return fail("--group-size", num(group_size), "must be in [1, 20]");
  if (frames < 2 || frames > 1000) return fail("--frames", num(frames), "must be in [2, 1000]");
  if (chips_per_camera < 2 || chips_per_camera > 100)
    return fail("--chips-per-camera", num(chips_per_camera), "must be in [2, 100]");
  if (width_px < 64 || width_px > 4096) return fail("--width", num(width_px), "must be in [64, 4096]");
  if (height_px < 64 || height_px > 4096) return fail("--height", num(height_px), "must be in [64, 4096]");
  if (!(lookalike_fraction >= 0 && lookalike_fraction <= 1))
    return fail("lookalike_fraction", num(lookalike_fraction), "must be in [0, 1]");
  if (!(vehicle_fraction >= 0 && vehicle_fraction <= 1))
    return fail("vehicle_fraction", num(vehicle_fraction), "must be in [0, 1]");
  LookStyle style;
  if (!ParseLookStyle(looks, &style)) return fail("--looks", "\"" + looks + "\"", "must be basic or rich");
  if (camera_draw != "scenarios" && camera_draw != "log-uniform")
    return fail("--camera-draw", "\"" + camera_draw + "\"", "must be scenarios or log-uniform");
  if (lookalikes != "apart" && lookalikes != "same-scene")
    return fail("--lookalikes", "\"" + lookalikes + "\"", "must be apart or same-scene");
  if (assets_dir.empty() || !fs::is_directory(assets_dir))
    return fail("assets_dir", "\"" + assets_dir + "\"", "must be a folder with the meshes");
  return true;
}

ReidDatasetOptions CheckDatasetOptions(const std::string& out_dir, const std::string& assets_dir) {
  ReidDatasetOptions o;
  o.out_dir = out_dir;
  o.assets_dir = assets_dir;
  o.identities = 40;
  o.seed = 4242;
  o.cameras = 3;
  // The draw the set was first made with, so every shipped card's check figures stay comparable.
  o.camera_draw = "log-uniform";
  o.lookalikes = "same-scene";
  return o;
}

const std::vector<std::pair<double, double>>& ScenarioPersonHeightQuantiles() {
  // Measured (learn/README.md): 5 % 20 px, 10 % 24, 25 % 34, median 38, 75 % 39, 90 % 46, 95 % 48,
  // max 77, 2.6 % under 14 px; the knots widen the peak at 34-39 px (the edge suite's default
  // camera) so that other cameras of the same range are drawn as often.
  static const std::vector<std::pair<double, double>> q = {
      {0.0, 12}, {0.05, 18}, {0.10, 23}, {0.25, 31}, {0.50, 37}, {0.75, 42}, {0.90, 48}, {0.97, 58}, {1.0, 72}};
  return q;
}

double PersonHeightAtQuantile_px(double u) {
  const auto& q = ScenarioPersonHeightQuantiles();
  u = std::clamp(u, 0.0, 1.0);
  for (size_t i = 1; i < q.size(); ++i)
    if (u <= q[i].first)
      return q[i - 1].second + (q[i].second - q[i - 1].second) * (u - q[i - 1].first) / (q[i].first - q[i - 1].first);
  return q.back().second;
}

ReidDatasetSummary GenerateReidDataset(const ReidDatasetOptions& o,
                                       const std::function<void(int, int)>& progress) {
  std::string error;
  if (!o.IsValid(&error)) throw InputError("skytrack dataset reid", error);
  std::seed_seq seq{o.seed, uint64_t{0x5e1d}};
  Rng rng(seq);
  LookStyle style = LookStyle::kRich;
  ParseLookStyle(o.looks, &style);

  // 1. Identities, look-alike pairs as consecutive ids among the people.
  const int pairs = static_cast<int>(std::floor(o.identities * o.lookalike_fraction / 2));
  std::vector<Identity> ids;
  int made_pairs = 0;
  while (static_cast<int>(ids.size()) < o.identities) {
    const int id = static_cast<int>(ids.size()) + 1;
    Identity p = DrawIdentity(rng, id, o.vehicle_fraction, style);
    ids.push_back(p);
    if (made_pairs < pairs && p.look.kind != EntityKind::kVehicle &&
        static_cast<int>(ids.size()) < o.identities) {
      ids.push_back(LookAlikeIdentity(rng, p, id + 1, style));
      ++made_pairs;
    }
  }
  // 2. Units (single or pair) alternate train / test in shuffled order.
  std::vector<std::vector<int>> units;  // indices into ids
  for (size_t i = 0; i < ids.size(); ++i) {
    if (ids[i].lookalike_of != 0) units.back().push_back(static_cast<int>(i));
    else units.push_back({static_cast<int>(i)});
  }
  Shuffle(rng, &units);
  for (size_t u = 0; u < units.size(); ++u)
    for (int i : units[u]) ids[size_t(i)].test = (u % 2 == 1);
  // 3. Groups per split.
  std::vector<std::vector<int>> groups;
  for (bool test : {false, true}) {
    std::vector<int> current;
    if (o.lookalikes == "same-scene") {
      for (const auto& unit : units) {
        if (ids[size_t(unit[0])].test != test) continue;
        current.insert(current.end(), unit.begin(), unit.end());
        if (static_cast<int>(current.size()) >= o.group_size) {
          groups.push_back(current);
          current.clear();
        }
      }
    } else {
      // Apart: the first members in the units' order, then the second members; a second whose
      // twin is in the group being filled waits for the next group.
      std::vector<int> order, pending;
      for (const auto& unit : units)
        if (ids[size_t(unit[0])].test == test) order.push_back(unit[0]);
      for (const auto& unit : units)
        if (ids[size_t(unit[0])].test == test && unit.size() > 1) order.push_back(unit[1]);
      auto twin_in = [&](int i, const std::vector<int>& group) {
        for (int j : group)
          if (ids[size_t(j)].lookalike_of == ids[size_t(i)].id || ids[size_t(i)].lookalike_of == ids[size_t(j)].id)
            return true;
        return false;
      };
      auto close_group = [&] {
        groups.push_back(current);
        current.clear();
        std::vector<int> still;
        for (int i : pending) {
          if (!twin_in(i, current) && static_cast<int>(current.size()) < o.group_size) current.push_back(i);
          else still.push_back(i);
        }
        pending = still;
      };
      for (int i : order) {
        if (twin_in(i, current)) pending.push_back(i);
        else current.push_back(i);
        if (static_cast<int>(current.size()) >= o.group_size) close_group();
      }
      while (!pending.empty()) {
        if (current.empty()) {  // only twins of one another could wait: never, but never loop
          current.push_back(pending.front());
          pending.erase(pending.begin());
        }
        close_group();
      }
    }
    if (!current.empty()) groups.push_back(current);
  }
  for (size_t g = 0; g < groups.size(); ++g)
    for (int i : groups[g]) ids[size_t(i)].group = static_cast<int>(g) + 1;

  // Output folders, emptied of earlier images.
  const fs::path out(o.out_dir);
  std::error_code ec;
  for (const char* split : {kTrainDir, kGalleryDir, kQueryDir, kMaskDir}) {
    fs::create_directories(out / split, ec);
    if (!fs::is_directory(out / split))
      throw InputError((out / split).string(), "cannot create the dataset folder");
    for (const auto& e : fs::directory_iterator(out / split))
      if (e.is_regular_file()) fs::remove(e.path(), ec);
  }

  // 4. Render every group with every camera; keep chips per identity and camera.
  ReidDatasetSummary sum;
  sum.chip_height_min_px = 1e9;
  std::vector<Camera> cameras;
  std::map<int, std::vector<Chip>> kept;  // identity -> chips (all cameras)
  const int total = static_cast<int>(groups.size()) * o.cameras;
  for (size_t g = 0; g < groups.size(); ++g) {
    std::vector<const Identity*> members;
    for (int i : groups[g]) members.push_back(&ids[size_t(i)]);
    for (int c = 1; c <= o.cameras; ++c) {
      const Camera cam = DrawCamera(rng, static_cast<int>(g) + 1, c, o.width_px, o.camera_draw == "scenarios");
      cameras.push_back(cam);
      const scenario::Scenario sc = sim::pipeline::ApplyOverrides(BuildScene(o, cam, members, rng), {});
      sim::pipeline::Simulator simulator(sc, /*render_colour=*/true);
      std::map<int, std::vector<Chip>> candidates;  // entity index + 1 -> chips
      for (int f = 1; f <= sc.frame_count; ++f) {
        const sim::pipeline::SimFrame frame = simulator.Next();
        if (frame.rgb.empty()) continue;
        // What the tracker reads: the frame as the simulator's JPEG.
        cv::Mat bgr;
        cv::cvtColor(frame.rgb, bgr, cv::COLOR_RGB2BGR);
        std::vector<uchar> jpeg;
        cv::imencode(".jpg", bgr, jpeg, {cv::IMWRITE_JPEG_QUALITY, sim::pipeline::SimulateOptions{}.jpeg_quality});
        const cv::Mat image = cv::imdecode(jpeg, cv::IMREAD_COLOR);
        const cv::Scalar frame_mean = tracker::FrameMeanBgr(image);
        // The id pass as an image (entity index + 1 per pixel, 0 = none), for the masks.
        const cv::Mat ids(image.rows, image.cols, CV_32S, const_cast<uint32_t*>(frame.ids.data()));
        const bool have_ids = frame.ids.size() == size_t(image.rows) * size_t(image.cols);
        for (const GroundTruthBox& b : frame.gt) {
          if (!b.consider || b.visibility < kMinVisibility || b.box.h_px < kMinChipHeight_px) continue;
          if (b.box.x_px < 1 || b.box.y_px < 1 || b.box.x_px + b.box.w_px > image.cols - 1 ||
              b.box.y_px + b.box.h_px > image.rows - 1)
            continue;  // cut by the border
          Chip chip;
          chip.identity = members[size_t(b.id - 1)]->id;
          chip.camera = c;
          chip.frame = f;
          chip.box_height_px = b.box.h_px;
          chip.pixels = tracker::CutChipPixels(image, b.box);
          chip.frame_mean_bgr = frame_mean;
          if (have_ids && !members[size_t(b.id - 1)]->test) {
            cv::Mat mine = ids == b.id;  // CV_8U 0 / 255
            const cv::Mat cut = tracker::CutChipPixels(mine, b.box);  // BGR, INTER_AREA
            if (!cut.empty()) cv::extractChannel(cut, chip.mask, 0);
          }
          if (!chip.pixels.empty()) candidates[b.id].push_back(std::move(chip));
        }
      }
      // Evenly spread in time.
      for (auto& [entity, list] : candidates) {
        const int n = static_cast<int>(list.size());
        for (int at : EvenlySpread(n, std::min(n, o.chips_per_camera))) {
          Chip& chip = list[size_t(at)];
          if (members[size_t(entity - 1)]->look.kind != EntityKind::kVehicle) {
            sum.chip_height_min_px = std::min(sum.chip_height_min_px, chip.box_height_px);
            sum.chip_height_max_px = std::max(sum.chip_height_max_px, chip.box_height_px);
          }
          kept[chip.identity].push_back(chip);
        }
      }
      ++sum.sequences;
      if (progress) progress(sum.sequences, total);
    }
  }
  if (sum.chip_height_min_px > sum.chip_height_max_px) sum.chip_height_min_px = 0;

  // 5. Write the splits.
  json identities_json = json::array(), lookalikes = json::array();
  std::vector<FrameColour> colours;
  for (const Identity& p : ids) {
    const auto it = kept.find(p.id);
    std::set<int> cams;
    if (it != kept.end())
      for (const Chip& c : it->second) cams.insert(c.camera);
    json j = IdentityJson(p, style == LookStyle::kRich);
    j["cameras_seen"] = static_cast<int>(cams.size());
    j["chips"] = it == kept.end() ? 0 : static_cast<int>(it->second.size());
    if (!p.test) {
      if (it != kept.end() && !it->second.empty()) {
        ++sum.train_identities;
        for (const Chip& c : it->second) WriteChip(out / kTrainDir, c, &colours, out / kMaskDir), ++sum.train_chips;
      }
    } else if (cams.size() < 2) {
      ++sum.dropped_test_identities;
      j["dropped"] = true;
    } else {
      ++sum.test_identities;
      for (int cam : cams) {
        std::vector<const Chip*> mine;
        for (const Chip& c : it->second)
          if (c.camera == cam) mine.push_back(&c);
        for (size_t i = 0; i < mine.size(); ++i) {
          // A camera with one chip gives it to the gallery: every query then has its identity in
          // the gallery of another camera.
          const bool query = mine.size() >= 2 && i == mine.size() / 2;
          WriteChip(out / (query ? kQueryDir : kGalleryDir), *mine[i], &colours);
          ++(query ? sum.query_chips : sum.gallery_chips);
        }
      }
    }
    identities_json.push_back(j);
  }
  // A look-alike identity is either member of a pair (both are scored as look-alikes).
  for (const Identity& p : ids)
    if (p.lookalike_of != 0) lookalikes.push_back(json::array({p.lookalike_of, p.id}));
  json cams_json = json::array();
  for (const Camera& c : cameras) cams_json.push_back(CameraJson(c));
  const json manifest = {
      {"format", "skytrack-reid-dataset-1"},
      {"layout", "Market-1501"},
      {"options",
       {{"identities", o.identities}, {"seed", o.seed}, {"cameras", o.cameras},
        {"group_size", o.group_size}, {"frames", o.frames}, {"frame_rate_hz", 1},
        {"chips_per_camera", o.chips_per_camera}, {"width_px", o.width_px},
        {"height_px", o.height_px}, {"lookalike_fraction", o.lookalike_fraction},
        {"vehicle_fraction", o.vehicle_fraction}, {"looks", o.looks},
        {"camera_draw", o.camera_draw}, {"lookalikes", o.lookalikes},
        {"min_visibility", kMinVisibility},
        {"min_chip_height_px", kMinChipHeight_px}, {"chip_jpeg_quality", kChipJpegQuality},
        {"chip_size_px", tracker::kChipSizePx}, {"reference_height_m", kReferenceHeight_m},
        {"train_masks_dir", kMaskDir}}},
      {"summary",
       {{"train_identities", sum.train_identities}, {"test_identities", sum.test_identities},
        {"dropped_test_identities", sum.dropped_test_identities},
        {"train_chips", sum.train_chips}, {"gallery_chips", sum.gallery_chips},
        {"query_chips", sum.query_chips}, {"sequences", sum.sequences},
        {"person_box_height_min_px", sum.chip_height_min_px},
        {"person_box_height_max_px", sum.chip_height_max_px}}},
      {"lookalike_pairs", lookalikes},
      {"identities", identities_json},
      {"cameras", cams_json}};
  WriteFrameColours(o.out_dir, colours);
  WriteFileOrThrow(out / "manifest.json", manifest.dump(2) + "\n");
  return sum;
}

}  // namespace skytrack::learn
