// The resolve round trip: Emit -> Parse gives the same scenario, Emit again the same bytes; and
// the committed scenarios load and say what the simulator issue asks of them.
#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <iterator>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <string>
#include <vector>

#include "core/error.h"
#include "scenario/load.h"
#include "scenario/scenario.h"

namespace skytrack::scenario {
namespace {

namespace fs = std::filesystem;

class RoundTrip : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    std::string tmpl = (fs::temp_directory_path() / "skytrack_roundtrip_XXXXXX").string();
    root_ = mkdtemp(tmpl.data());
    fs::create_directories(root_ / "a" / "scenarios");
    fs::create_directories(root_ / "b");
    fs::create_directories(root_ / "art");
    for (const char* f : {"person.gltf", "car.gltf", "building.gltf", "tree.gltf", "wall.gltf",
                          "bus.gltf", "hut.gltf"})
      std::ofstream(root_ / "art" / f) << "{}";
  }
  static void TearDownTestSuite() { fs::remove_all(root_); }
  static fs::path root_;
};
fs::path RoundTrip::root_;

// Every key of every struct set to a value that is NOT its default (so a key the schema forgot
// to read or write shows up as a difference).
const char* const kEverything = R"(
name: everything
assets_dir: ../../art
origin: {latitude_deg: 51.0751, longitude_deg: -1.7953, altitude_m: 123.25}
seed: 18446744073709551615
frame_rate_hz: 4
frame_count: 124
image: {width_px: 640, height_px: 360}
terrain:
  kind: height_field
  size_m: [600, 500]
  grid_spacing_m: 2.5
  hill_amplitude_m: 4.5
  hill_wavelength_m: 90
  colour: [0.31, 0.46, 0.21]
  texture: dirt
roads:
  - {id: lane, points_m: [[-100, 0], [0, 3.5], [100, 0]], width_m: 5.5, colour: [0.2, 0.2, 0.2]}
occluders:
  - {id: oak, kind: tree, position_m: [10, -20], yaw_deg: 15, size_m: [6, 6, 9],
     colour: [0.2, 0.5, 0.2], mesh: hut.gltf}
entities:
  - id: ann
    kind: runner
    mesh: person.gltf
    appearance:
      shirt: [0.02, 0.02, 0.02]
      trousers: [0.5, 0.4, 0.3]
      skin: [0.6, 0.45, 0.35]
      hat: true
      hat_colour: [0.1, 0.1, 0.9]
      height_m: 1.62
      build: 0.9
      body: [0.1, 0.9, 0.1]
    target: false
    speed_mps: 3.1
    start_s: 1.5
    end_s: 29.75
    waypoints:
      - {position_m: [0, 0], t_s: 1.5, pause_s: 2}
      - {position_m: [10, 0.1], t_s: 7}
    loop: false
  - id: ben
    kind: vehicle
    mesh: bus.gltf
    speed_mps: 7
    waypoints:
      - {position_m: [-50, 0], speed_mps: 6.5}
      - {position_m: [50, 0], pause_s: 1}
    loop: true
  - id: cat
    follow: {entity: ann, offset_m: [-1.2, 0.8]}
platform:
  pattern: racetrack
  centre_m: [12, -7]
  radius_m: 250
  direction: clockwise
  racetrack_length_m: 800
  racetrack_heading_deg: 45
  waypoints_m: [[0, 0, 200], [100, 0, 210]]
  altitude_m: 220
  airspeed_mps: 22
  max_bank_deg: 30
  initial_phase_deg: 90
  wind: {speed_mps: 4, from_deg: 200}
gimbal:
  mode: follow
  stare_point_m: [1, 2, 0.5]
  follow_entity: ann
  follow_lag_s: 0.25
  script: [{t_s: 0, pan_deg: 10, tilt_deg: -30, roll_deg: 1}, {t_s: 5, pan_deg: -10},
           {t_s: 7, aim_m: [20, -30, 1.5], roll_deg: 2}]
  pan_min_deg: -170
  pan_max_deg: 170
  tilt_min_deg: -85
  tilt_max_deg: 5
  slew_rate_dps: 45
  jitter_deg: 0.05
camera:
  hfov_deg: 42.5
  zoom: [{t_s: 0, hfov_deg: 42.5}, {t_s: 12, hfov_deg: 0.75}]
  interpolation: stepped
detector:
  pd_max: 0.9
  area_half_px2: 80
  min_visibility: 0.25
  jitter_fraction: 0.04
  clutter_per_frame: 1.25
  clutter_size_px: 20
  score_mean: 0.7
  score_sigma: 0.15
  clutter_score_mean: 0.35
  class_confusion: 0.01
  min_box_px: 3
lighting:
  sun_azimuth_deg: 200
  sun_elevation_deg: 35
  sun_intensity: 1.2
  ambient: 0.3
  sky: [0.5, 0.6, 0.8]
events:
  - {kind: detection_gap, first_frame: 40, last_frame: 51, entities: [ann, ben]}
  - {kind: illumination, first_frame: 58, last_frame: 70, gain: 0.55, tint: [1, 0.95, 0.9]}
  - {kind: motion_blur, first_frame: 38, last_frame: 42, blur_px: 9, blur_angle_deg: 30}
  - {kind: sensor_noise, first_frame: 1, last_frame: 124, noise_sigma: 2.5}
)";

TEST_F(RoundTrip, EveryNonDefaultValueSurvivesEmitAndParse) {
  const std::string here = (root_ / "a" / "scenarios").string();
  const Scenario s = ParseScenario(kEverything, here + "/everything.yaml", here);
  EXPECT_EQ(s.seed, 18446744073709551615ull);
  EXPECT_EQ(s.assets_dir, (root_ / "art").string());
  ASSERT_TRUE(s.entities[0].waypoints[0].t_s.has_value());
  EXPECT_EQ(*s.entities[0].end_s, 29.75);
  EXPECT_FALSE(s.entities[1].waypoints[1].speed_mps.has_value());
  EXPECT_EQ(s.entities[2].follow->offset_m, (Vec2{-1.2, 0.8}));
  EXPECT_EQ(s.entities[2].speed_mps, 1.4);

  const std::string text = EmitScenario(s);
  // Read back from another folder: the absolute assets_dir still finds the assets.
  const std::string there = (root_ / "b").string();
  const Scenario back = ParseScenario(text, there + "/resolved.yaml", there);
  EXPECT_EQ(back, s) << text;
  EXPECT_EQ(EmitScenario(back), text);
}

TEST_F(RoundTrip, EveryDefaultIsWrittenOut) {
  const std::string here = (root_ / "a" / "scenarios").string();
  const Scenario s = ParseScenario(
      "origin: {latitude_deg: 1, longitude_deg: 2}\n"
      "assets_dir: ../../art\n"
      "entities: [{id: a, waypoints: [{position_m: [0.1, 0.2]}]}]\n",
      here + "/min.yaml", here);
  const std::string text = EmitScenario(s);
  for (const char* key :
       {"name: \"min\"", "seed: 1", "frame_rate_hz: 10", "frame_count: 100", "width_px: 1280",
        "hill_wavelength_m: 120", "texture: \"grass\"", "roads: []", "occluders: []",
        "mesh: \"person.gltf\"", "speed_mps: 1.4", "end_s: ~", "follow: ~",
        "{position_m: [0.1, 0.2], t_s: ~, speed_mps: ~, pause_s: 0}", "pattern: orbit",
        "direction: counter_clockwise", "from_deg: 270", "mode: stare", "follow_entity: \"\"",
        "tilt_max_deg: 10", "interpolation: smooth", "clutter_per_frame: 0.5",
        "sky: [0.55, 0.7, 0.9]", "events: []"})
    EXPECT_NE(text.find(key), std::string::npos) << key << "\n" << text;
  const Scenario back = ParseScenario(text, here + "/min.yaml", here);
  EXPECT_EQ(back, s);
  EXPECT_EQ(EmitScenario(back), text);
}

// Free text (the name) with every kind of character: escaped where a YAML 1.1 reader would not
// take it back raw (controls, DEL, NEL, the line separators, U+FFFE), UTF-8 otherwise.
TEST_F(RoundTrip, AwkwardTextIsEscapedSoThatItReadsBack) {
  const std::string here = (root_ / "a" / "scenarios").string();
  const Scenario s = ParseScenario(
      "origin: {latitude_deg: 1, longitude_deg: 2}\n"
      "assets_dir: ../../art\n"
      "name: \"q\\\"b\\\\ t\\tn\\n\\x01\\x7f\\u0085\\u00a0\\u00e9\\u2028\\u2029\\ufeff\\ufffe"
      "\\U0001F600\\0\"\n"
      "entities: [{id: a, waypoints: [{position_m: [0, 0]}]}]\n",
      here + "/text.yaml", here);
  EXPECT_EQ(s.name, std::string("q\"b\\ t\tn\n\x01\x7f\u0085\u00a0\u00e9\u2028\u2029\ufeff\ufffe"
                                "\U0001F600") + std::string(1, '\0'));
  const std::string text = EmitScenario(s);
  EXPECT_NE(text.find("name: \"q\\\"b\\\\ t\\tn\\n\\x01\\x7f\\x85\\xa0\u00e9\\u2028\\u2029\\ufeff"
                      "\\ufffe\U0001F600\\x00\"\n"),
            std::string::npos)
      << text;
  const Scenario back = ParseScenario(text, here + "/text.yaml", here);
  EXPECT_EQ(back, s);
  EXPECT_EQ(EmitScenario(back), text);
}

TEST_F(RoundTrip, NumbersAreWrittenInTheShortestExactForm) {
  const std::string here = (root_ / "a" / "scenarios").string();
  Scenario s = ParseScenario(
      "origin: {latitude_deg: 0.1, longitude_deg: -179.99999999999997}\n"
      "assets_dir: ../../art\n"
      "entities: [{id: a, waypoints: [{position_m: [1e-7, 123456.125]}]}]\n",
      here + "/n.yaml", here);
  const std::string text = EmitScenario(s);
  EXPECT_NE(text.find("latitude_deg: 0.1\n"), std::string::npos) << text;
  EXPECT_NE(text.find("longitude_deg: -179.99999999999997\n"), std::string::npos) << text;
  EXPECT_NE(text.find("position_m: [1e-07, 123456.125]"), std::string::npos) << text;
  EXPECT_EQ(ParseScenario(text, "n.yaml", here), s);
}

// Every key the format has is documented in docs/scenarios.md (as `key`).
TEST_F(RoundTrip, EveryKeyIsDocumented) {
  const std::string here = (root_ / "a" / "scenarios").string();
  const std::string text = EmitScenario(ParseScenario(kEverything, here + "/e.yaml", here));
  std::ifstream in(std::string(SKYTRACK_SOURCE_DIR) + "/docs/scenarios.md");
  ASSERT_TRUE(in) << "docs/scenarios.md is missing";
  const std::string docs((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::set<std::string> keys;
  for (size_t i = 0; i < text.size(); ++i) {
    // A key is a run of [a-z0-9_] directly followed by ':' (values here are never bare words
    // followed by ':').
    if (text[i] == '#') i = text.find('\n', i);  // comments are not keys
    if (i == std::string::npos) break;
    if (text[i] != ':' || i == 0) continue;
    size_t j = i;
    while (j > 0 && (std::islower(static_cast<unsigned char>(text[j - 1])) ||
                     std::isdigit(static_cast<unsigned char>(text[j - 1])) || text[j - 1] == '_'))
      --j;
    if (j < i) keys.insert(text.substr(j, i - j));
  }
  EXPECT_GT(keys.size(), 100u);
  for (const std::string& k : keys)
    EXPECT_NE(docs.find("`" + k + "`"), std::string::npos) << "undocumented key: " << k;
}

// ---- the committed scenarios ----

void ExpectLoadsAndRoundTrips(const std::string& file) {
  const Scenario s = LoadScenario(file);
  const std::string text = EmitScenario(s);
  const Scenario back = ParseScenario(text, "resolved.yaml", fs::temp_directory_path().string());
  EXPECT_EQ(back, s);
  EXPECT_EQ(EmitScenario(back), text);
}

const EventSpec* FindEvent(const Scenario& s, EventKind kind) {
  for (const EventSpec& e : s.events)
    if (e.kind == kind) return &e;
  return nullptr;
}

TEST(CommittedScenarios, ThreeWalkersFieldLoads) {
  const std::string file = std::string(SKYTRACK_SCENARIOS_DIR) + "/three_walkers_field.yaml";
  ASSERT_NO_THROW(ExpectLoadsAndRoundTrips(file));
  const Scenario s = LoadScenario(file);
  EXPECT_EQ(s.frame_count, 124);
  EXPECT_EQ(s.image.width_px, 1280);
  EXPECT_EQ(s.image.height_px, 720);
  int walkers = 0;
  bool black = false, white = false, hat = false, grouped = false;
  for (const EntitySpec& e : s.entities) {
    if (e.kind != EntityKind::kWalker || !e.target) continue;
    ++walkers;
    const Colour& c = e.appearance.shirt;
    black = black || (c[0] < 0.1 && c[1] < 0.1 && c[2] < 0.1);
    white = white || (c[0] > 0.8 && c[1] > 0.8 && c[2] > 0.8);
    hat = hat || e.appearance.hat;
    grouped = grouped || e.follow.has_value();
  }
  EXPECT_EQ(walkers, 3);
  EXPECT_TRUE(black && white && hat);
  const EventSpec* light = FindEvent(s, EventKind::kIllumination);
  ASSERT_NE(light, nullptr);
  EXPECT_LE(std::abs(light->first_frame - 58), 3);
  ASSERT_NE(FindEvent(s, EventKind::kMotionBlur), nullptr);
}

TEST(CommittedScenarios, TwoRunnersRoadLoads) {
  const std::string file = std::string(SKYTRACK_SCENARIOS_DIR) + "/two_runners_road.yaml";
  ASSERT_NO_THROW(ExpectLoadsAndRoundTrips(file));
  const Scenario s = LoadScenario(file);
  EXPECT_EQ(s.frame_count, 313);
  EXPECT_FALSE(s.roads.empty());
  EXPECT_GE(s.camera.zoom.size(), 2u);
  EXPECT_LT(s.camera.zoom.back().hfov_deg, s.camera.zoom.front().hfov_deg);  // a zoom-in
  int runners = 0, non_targets = 0;
  std::vector<const EntitySpec*> runner_specs;
  for (const EntitySpec& e : s.entities) {
    if (e.kind == EntityKind::kRunner && e.target) runner_specs.push_back(&e);
    runners += e.kind == EntityKind::kRunner && e.target;
    non_targets += e.kind == EntityKind::kVehicle && !e.target;
  }
  EXPECT_EQ(runners, 2);
  // Near-identical look: every colour channel within 0.05, heights within 5 cm.
  ASSERT_EQ(runner_specs.size(), 2u);
  const Appearance& a = runner_specs[0]->appearance;
  const Appearance& b = runner_specs[1]->appearance;
  for (int c = 0; c < 3; ++c) {
    EXPECT_NEAR(a.shirt[c], b.shirt[c], 0.05);
    EXPECT_NEAR(a.trousers[c], b.trousers[c], 0.05);
  }
  EXPECT_NEAR(a.height_m, b.height_m, 0.05);
  EXPECT_EQ(non_targets, 1);
  // When the runners drop out (geometry or detection gaps) is the simulator tests' business.
}

}  // namespace
}  // namespace skytrack::scenario
