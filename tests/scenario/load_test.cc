// The scenario format: defaults, strictness (each error class by its exact message), the resolve
// round trip, and the committed scenarios.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "core/error.h"
#include "scenario/load.h"
#include "scenario/scenario.h"
#include "tests/common/error_of.h"

namespace skytrack::scenario {
namespace {

namespace fs = std::filesystem;

// A scratch tree: ROOT/scenarios (where the fixture "file" lives) and ROOT/scenes with every
// default asset (empty files: the loader checks existence only), so the default assets_dir
// "../scenes" resolves as it does in the repository.
class ScenarioFiles : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    std::string tmpl = (fs::temp_directory_path() / "skytrack_scenario_XXXXXX").string();
    root_ = mkdtemp(tmpl.data());
    fs::create_directories(root_ / "scenarios");
    fs::create_directories(root_ / "scenes");
    for (const char* f :
         {"person.gltf", "car.gltf", "truck.gltf", "building.gltf", "tree.gltf", "wall.gltf"})
      std::ofstream(root_ / "scenes" / f) << "{}";
  }
  static void TearDownTestSuite() { fs::remove_all(root_); }

  static std::string Dir() { return (root_ / "scenarios").string(); }
  static std::string Scenes() { return (root_ / "scenes").string(); }

  static Scenario Parse(const std::string& yaml) { return ParseScenario(yaml, "x.yaml", Dir()); }

  // The message of the InputError that parsing raises ("" when it parses).
  static std::string ErrorOf(const std::string& yaml) {
    return skytrack::testing::ErrorOf([&] { Parse(yaml); });
  }

  static fs::path root_;
};
fs::path ScenarioFiles::root_;

// The smallest valid scenario; tests append to it (so its lines are 1-5).
const char* const kMinimal =
    "origin: {latitude_deg: 51.5, longitude_deg: -1.25}\n"
    "entities:\n"
    "  - id: a\n"
    "    waypoints:\n"
    "      - position_m: [0, 0]\n";

TEST_F(ScenarioFiles, MinimalScenarioGetsEveryDefault) {
  const Scenario s = Parse(kMinimal);
  Scenario expected;
  expected.name = "x";  // the stem of the source name
  expected.assets_dir = Scenes();
  expected.origin.latitude_deg = 51.5;
  expected.origin.longitude_deg = -1.25;
  EntitySpec a;
  a.id = "a";
  a.mesh = "person.gltf";
  a.speed_mps = 1.4;
  a.waypoints.resize(1);
  expected.entities = {a};
  EXPECT_EQ(s, expected);
  EXPECT_EQ(s.source_file, "x.yaml");
  EXPECT_EQ(s.frame_rate_hz, 10);
  EXPECT_EQ(s.image.width_px, 1280);
  EXPECT_EQ(s.platform.pattern, FlightPattern::kOrbit);
}

TEST_F(ScenarioFiles, KindDefaultsForSpeedAndMesh) {
  const Scenario s = Parse(std::string(kMinimal) +
                           "  - {id: r, kind: runner, waypoints: [{position_m: [1, 0]}]}\n"
                           "  - {id: v, kind: vehicle, waypoints: [{position_m: [2, 0]}]}\n"
                           "  - {id: w, speed_mps: 2.5, mesh: truck.gltf, kind: vehicle,\n"
                           "     waypoints: [{position_m: [3, 0]}]}\n"
                           "occluders:\n"
                           "  - {id: b}\n"
                           "  - {id: t, kind: tree}\n"
                           "  - {id: l, kind: wall}\n");
  EXPECT_EQ(s.entities[1].speed_mps, 3.5);
  EXPECT_EQ(s.entities[1].mesh, "person.gltf");
  EXPECT_EQ(s.entities[2].speed_mps, 8.0);
  EXPECT_EQ(s.entities[2].mesh, "car.gltf");
  EXPECT_EQ(s.entities[3].speed_mps, 2.5);
  EXPECT_EQ(s.entities[3].mesh, "truck.gltf");
  EXPECT_EQ(s.occluders[0].mesh, "building.gltf");
  EXPECT_EQ(s.occluders[1].mesh, "tree.gltf");
  EXPECT_EQ(s.occluders[2].mesh, "wall.gltf");
  EXPECT_EQ(DefaultMesh(OccluderKind::kWall), "wall.gltf");
  EXPECT_EQ(DefaultSpeed(EntityKind::kRunner), 3.5);
}

TEST_F(ScenarioFiles, NameGivenInTheFileWins) {
  EXPECT_EQ(Parse(std::string(kMinimal) + "name: field_day\n").name, "field_day");
}

// ---- unknown keys ----

TEST_F(ScenarioFiles, UnknownTopLevelKeyIsAnError) {
  EXPECT_EQ(ErrorOf(std::string(kMinimal) + "frame_rate: 10\n"),
            "x.yaml:6:1: error: frame_rate: 10: unknown key (known keys here: name, assets_dir, "
            "origin, seed, frame_rate_hz, frame_count, image, terrain, roads, occluders, "
            "entities, platform, gimbal, camera, detector, lighting, events)");
}

TEST_F(ScenarioFiles, UnknownNestedKeyNamesItsPath) {
  EXPECT_EQ(ErrorOf("origin: {latitude_deg: 1, longitude_deg: 2, elevation_m: 3}\n"
                    "entities: [{id: a, waypoints: [{position_m: [0, 0]}]}]\n"),
            "x.yaml:1:45: error: origin.elevation_m: 3: unknown key (known keys here: "
            "latitude_deg, longitude_deg, altitude_m)");
  EXPECT_EQ(ErrorOf(std::string(kMinimal) + "    appearance: {shirt_colour: [0, 0, 0]}\n"),
            "x.yaml:6:18: error: entities[0].appearance.shirt_colour: [...]: unknown key (known keys "
            "here: shirt, trousers, skin, hat, hat_colour, long_sleeves, bag, bag_colour, hair, hair_colour, "
            "shoes, height_m, build, body)");
}

TEST_F(ScenarioFiles, DuplicateKeyIsAnError) {
  EXPECT_EQ(ErrorOf(std::string(kMinimal) + "seed: 1\nseed: 2\n"),
            "x.yaml:7:1: error: seed: 2: duplicate key (first given on line 6)");
}

// ---- wrong types ----

TEST_F(ScenarioFiles, StringWhereANumberIsExpected) {
  EXPECT_EQ(ErrorOf(std::string(kMinimal) + "frame_rate_hz: fast\n"),
            "x.yaml:6:16: error: frame_rate_hz: fast: must be a number");
  EXPECT_EQ(ErrorOf(std::string(kMinimal) + "frame_rate_hz: \"10\"\n"),
            "x.yaml:6:16: error: frame_rate_hz: \"10\": must be a number");
  EXPECT_EQ(ErrorOf(std::string(kMinimal) + "frame_rate_hz: .inf\n"),
            "x.yaml:6:16: error: frame_rate_hz: .inf: must be a number");
}

TEST_F(ScenarioFiles, MapWhereAListIsExpected) {
  EXPECT_EQ(ErrorOf(std::string(kMinimal) + "roads: {id: r}\n"),
            "x.yaml:6:8: error: roads: {...}: must be a list");
}

TEST_F(ScenarioFiles, ListWhereAMapIsExpected) {
  EXPECT_EQ(ErrorOf(std::string(kMinimal) + "image: [640, 480]\n"),
            "x.yaml:6:8: error: image: [...]: must be a map of keys");
}

TEST_F(ScenarioFiles, OtherWrongTypes) {
  EXPECT_EQ(ErrorOf(std::string(kMinimal) + "frame_count: 12.5\n"),
            "x.yaml:6:14: error: frame_count: 12.5: must be an integer");
  EXPECT_EQ(ErrorOf(std::string(kMinimal) + "seed: -3\n"),
            "x.yaml:6:7: error: seed: -3: must be a non-negative integer");
  EXPECT_EQ(ErrorOf(std::string(kMinimal) + "    target: yes\n"),
            "x.yaml:6:13: error: entities[0].target: yes: must be true or false");
  EXPECT_EQ(ErrorOf(std::string(kMinimal) + "    kind: cyclist\n"),
            "x.yaml:6:11: error: entities[0].kind: cyclist: must be one of: walker, runner, "
            "vehicle");
  EXPECT_EQ(ErrorOf(std::string(kMinimal) + "    appearance: {shirt: [0, 0]}\n"),
            "x.yaml:6:25: error: entities[0].appearance.shirt: [...]: must be a list of 3 "
            "numbers");
  EXPECT_EQ(ErrorOf(std::string(kMinimal) + "    id: {name: a}\n"),
            "x.yaml:6:5: error: entities[0].id: {...}: duplicate key (first given on line 3)");
  EXPECT_EQ(ErrorOf("origin: {latitude_deg: 1, longitude_deg: 2}\n"
                    "entities: [{id: [a], waypoints: [{position_m: [0, 0]}]}]\n"),
            "x.yaml:2:17: error: entities[0].id: [...]: must be a string");
  EXPECT_EQ(ErrorOf("- just\n- a list\n"),
            "x.yaml:1:1: error: [...]: the top level of a scenario must be a map of keys");
}

// ---- out-of-range values ----

struct RangeCase {
  std::string yaml;      // appended to kMinimal (line 6 onwards)
  std::string message;   // the whole error
};

class RangeTest : public ScenarioFiles, public ::testing::WithParamInterface<RangeCase> {};

TEST_P(RangeTest, OutOfRangeValueIsAnErrorNamingTheRule) {
  EXPECT_EQ(ErrorOf(std::string(kMinimal) + GetParam().yaml), GetParam().message);
}

INSTANTIATE_TEST_SUITE_P(
    EveryRangeKind, RangeTest,
    ::testing::Values(
        RangeCase{"    appearance:\n      height_m: 3.5\n",
                  "x.yaml:7:17: error: entities[0].appearance.height_m: 3.5: must be in [1.0, "
                  "2.3]"},
        RangeCase{"    appearance: {build: 0.5}\n",
                  "x.yaml:6:25: error: entities[0].appearance.build: 0.5: must be in [0.6, 1.5]"},
        RangeCase{"    appearance: {shirt: [0, 1.2, 0]}\n",
                  "x.yaml:6:29: error: entities[0].appearance.shirt[1]: 1.2: must be in [0.0, "
                  "1.0]"},
        RangeCase{"image: {width_px: 8}\n",
                  "x.yaml:6:19: error: image.width_px: 8: must be in [16, 8192]"},
        RangeCase{"frame_rate_hz: 0\n",
                  "x.yaml:6:16: error: frame_rate_hz: 0: must be in (0.0, 240.0]"},
        RangeCase{"frame_count: 0\n",
                  "x.yaml:6:14: error: frame_count: 0: must be in [1, 1000000]"},
        RangeCase{"camera: {hfov_deg: 120}\n",
                  "x.yaml:6:20: error: camera.hfov_deg: 120: must be in (0.5, 120.0)"},
        RangeCase{"    start_s: -1\n",
                  "x.yaml:6:14: error: entities[0].start_s: -1: must be >= 0.0"},
        RangeCase{"    speed_mps: 61\n",
                  "x.yaml:6:16: error: entities[0].speed_mps: 61: must be in [0.0, 60.0]"},
        RangeCase{"terrain: {texture: sand}\n",
                  "x.yaml:6:20: error: terrain.texture: sand: must be one of: none, grass, dirt, "
                  "asphalt"},
        RangeCase{"terrain: {size_m: [400, 0]}\n",
                  "x.yaml:6:25: error: terrain.size_m[1]: 0: must be in (0.0, 20000.0]"},
        RangeCase{"platform: {altitude_m: 10}\n",
                  "x.yaml:6:24: error: platform.altitude_m: 10: must be in (10.0, 10000.0]"},
        RangeCase{"platform: {max_bank_deg: 75}\n",
                  "x.yaml:6:26: error: platform.max_bank_deg: 75: must be in (0.0, 70.0]"},
        RangeCase{"platform: {wind: {speed_mps: 50}}\n",
                  "x.yaml:6:30: error: platform.wind.speed_mps: 50: must be in [0.0, 40.0]"},
        RangeCase{"gimbal: {jitter_deg: 6}\n",
                  "x.yaml:6:22: error: gimbal.jitter_deg: 6: must be in [0.0, 5.0]"},
        RangeCase{"detector: {pd_max: 1.5}\n",
                  "x.yaml:6:20: error: detector.pd_max: 1.5: must be in [0.0, 1.0]"},
        RangeCase{"lighting: {sun_elevation_deg: 0}\n",
                  "x.yaml:6:31: error: lighting.sun_elevation_deg: 0: must be in (0.0, 90.0]"},
        RangeCase{"events: [{kind: illumination, first_frame: 1, last_frame: 2, gain: 0}]\n",
                  "x.yaml:6:68: error: events[0].gain: 0: must be in (0.0, 10.0]"},
        RangeCase{"events: [{kind: detection_gap, first_frame: 0, last_frame: 2}]\n",
                  "x.yaml:6:45: error: events[0].first_frame: 0: must be in [1, 1000000]"}));

TEST_F(ScenarioFiles, OriginOutOfRange) {
  EXPECT_EQ(ErrorOf("origin: {latitude_deg: 91, longitude_deg: 0}\n"
                    "entities: [{id: a, waypoints: [{position_m: [0, 0]}]}]\n"),
            "x.yaml:1:24: error: origin.latitude_deg: 91: must be in [-90.0, 90.0]");
}

// ---- consistency rules ----

TEST_F(ScenarioFiles, TimedWaypointsAreAllOrNone) {
  EXPECT_EQ(ErrorOf("origin: {latitude_deg: 1, longitude_deg: 2}\n"
                    "entities:\n"
                    "  - id: a\n"
                    "    waypoints:\n"
                    "      - {position_m: [0, 0], t_s: 0}\n"
                    "      - {position_m: [5, 0]}\n"),
            "x.yaml:6:9: error: entities[0].waypoints[1]: t_s is missing: either every waypoint "
            "has t_s or none has");
  EXPECT_EQ(ErrorOf("origin: {latitude_deg: 1, longitude_deg: 2}\n"
                    "entities:\n"
                    "  - id: a\n"
                    "    waypoints:\n"
                    "      - {position_m: [0, 0]}\n"
                    "      - {position_m: [5, 0], t_s: 4}\n"),
            "x.yaml:6:35: error: entities[0].waypoints[1].t_s: 4: either every waypoint has t_s "
            "or none has (waypoints[0] has none)");
}

TEST_F(ScenarioFiles, TimedWaypointsStrictlyIncreaseCountingPauses) {
  EXPECT_EQ(ErrorOf("origin: {latitude_deg: 1, longitude_deg: 2}\n"
                    "entities:\n"
                    "  - id: a\n"
                    "    waypoints:\n"
                    "      - {position_m: [0, 0], t_s: 0, pause_s: 3}\n"
                    "      - {position_m: [5, 0], t_s: 3}\n"),
            "x.yaml:6:35: error: entities[0].waypoints[1].t_s: 3: must be greater than the "
            "previous waypoint's t_s + pause_s (3)");
  EXPECT_EQ(ErrorOf("origin: {latitude_deg: 1, longitude_deg: 2}\n"
                    "entities:\n"
                    "  - id: a\n"
                    "    waypoints:\n"
                    "      - {position_m: [0, 0], t_s: 0}\n"
                    "      - {position_m: [500, 0], t_s: 2}\n"),
            "x.yaml:6:37: error: entities[0].waypoints[1].t_s: 2: implies 250 m/s on the leg "
            "from the previous waypoint; at most 60");
  EXPECT_EQ(ErrorOf("origin: {latitude_deg: 1, longitude_deg: 2}\n"
                    "entities:\n"
                    "  - id: a\n"
                    "    waypoints:\n"
                    "      - {position_m: [0, 0], t_s: 0, speed_mps: 2}\n"
                    "      - {position_m: [5, 0], t_s: 4}\n"),
            "x.yaml:5:49: error: entities[0].waypoints[0].speed_mps: 2: not allowed on a timed "
            "path (the times set the speeds)");
}

TEST_F(ScenarioFiles, EntityPathRules) {
  EXPECT_EQ(ErrorOf("origin: {latitude_deg: 1, longitude_deg: 2}\n"
                    "entities:\n"
                    "  - id: a\n"),
            "x.yaml:3:5: error: entities[0].waypoints: at least 1 waypoint is required unless "
            "follow is set");
  EXPECT_EQ(ErrorOf(std::string(kMinimal) + "    start_s: 5\n    end_s: 5\n"),
            "x.yaml:7:12: error: entities[0].end_s: 5: must be greater than start_s (5)");
  EXPECT_EQ(ErrorOf(std::string(kMinimal) + "    loop: true\n"),
            "x.yaml:6:11: error: entities[0].loop: true: loop needs at least 2 waypoints");
  // Waypoints and follow: the waypoints first (checked as any path), then the leader.
  EXPECT_EQ(ErrorOf(std::string(kMinimal) + "  - {id: b, follow: {entity: a},\n"
                                            "     waypoints: [{position_m: [0, 0]}]}\n"),
            "");
  EXPECT_EQ(ErrorOf(std::string(kMinimal) + "  - {id: b, follow: {entity: a},\n"
                                            "     waypoints: [{position_m: [0, 0], t_s: 1},\n"
                                            "                 {position_m: [5, 0]}]}\n"),
            "x.yaml:8:18: error: entities[1].waypoints[1]: t_s is missing: either every waypoint "
            "has t_s or none has");
  EXPECT_EQ(ErrorOf(std::string(kMinimal) + "  - {id: b, follow: {entity: a}, loop: true,\n"
                                            "     waypoints: [{position_m: [0, 0]}, {position_m: [1, 0]}]}\n"),
            "x.yaml:6:40: error: entities[1].loop: true: an entity with follow cannot loop: it "
            "joins its leader after its last waypoint");
  EXPECT_EQ(ErrorOf(std::string(kMinimal) + "  - {id: b, follow: {entity: b}}\n"),
            "x.yaml:6:30: error: entities[1].follow.entity: b: an entity cannot follow itself");
}

TEST_F(ScenarioFiles, FollowCyclesAreForbidden) {
  EXPECT_EQ(ErrorOf(std::string(kMinimal) + "  - {id: b, follow: {entity: c}}\n"
                                            "  - {id: c, follow: {entity: b}}\n"),
            "x.yaml:6:30: error: entities[1].follow.entity: c: forms a follow cycle: b -> c -> b");
}

TEST_F(ScenarioFiles, KeyframesIncrease) {
  EXPECT_EQ(ErrorOf(std::string(kMinimal) +
                    "camera:\n"
                    "  zoom: [{t_s: 0, hfov_deg: 40}, {t_s: 0, hfov_deg: 10}]\n"),
            "x.yaml:7:40: error: camera.zoom[1].t_s: 0: must be greater than the previous "
            "keyframe's t_s (0)");
  EXPECT_EQ(ErrorOf(std::string(kMinimal) +
                    "gimbal:\n"
                    "  mode: scripted\n"
                    "  script:\n"
                    "    - {t_s: 2, tilt_deg: -40}\n"
                    "    - {t_s: 1, tilt_deg: -50}\n"),
            "x.yaml:10:13: error: gimbal.script[1].t_s: 1: must be greater than the previous "
            "keyframe's t_s (2)");
  EXPECT_EQ(ErrorOf(std::string(kMinimal) + "gimbal: {mode: scripted}\n"),
            "x.yaml:6:9: error: gimbal.script: scripted mode needs at least 1 keyframe");
  EXPECT_EQ(ErrorOf(std::string(kMinimal) +
                    "gimbal: {mode: scripted, tilt_max_deg: 0, script: [{t_s: 0, tilt_deg: 5}]}\n"),
            "x.yaml:6:71: error: gimbal.script[0].tilt_deg: 5: must be within [tilt_min_deg, "
            "tilt_max_deg] = [-90, 0]");
}

TEST_F(ScenarioFiles, GimbalLimitsAreOrdered) {
  EXPECT_EQ(ErrorOf(std::string(kMinimal) + "gimbal: {tilt_min_deg: -20, tilt_max_deg: -30}\n"),
            "x.yaml:6:43: error: gimbal.tilt_max_deg: -30: must be greater than tilt_min_deg "
            "(-20)");
  EXPECT_EQ(ErrorOf(std::string(kMinimal) + "gimbal: {pan_min_deg: 10, pan_max_deg: 10}\n"),
            "x.yaml:6:40: error: gimbal.pan_max_deg: 10: must be greater than pan_min_deg (10)");
}

TEST_F(ScenarioFiles, EventFramesLieInTheSequence) {
  EXPECT_EQ(ErrorOf(std::string(kMinimal) +
                    "frame_count: 50\n"
                    "events: [{kind: detection_gap, first_frame: 40, last_frame: 51}]\n"),
            "x.yaml:7:61: error: events[0].last_frame: 51: must be in [1, frame_count] = [1, 50]");
  EXPECT_EQ(ErrorOf(std::string(kMinimal) +
                    "events: [{kind: detection_gap, first_frame: 40, last_frame: 39}]\n"),
            "x.yaml:6:61: error: events[0].last_frame: 39: must be >= first_frame (40)");
  EXPECT_EQ(ErrorOf(std::string(kMinimal) +
                    "events: [{kind: motion_blur, first_frame: 4, last_frame: 5}]\n"),
            "x.yaml:6:10: error: events[0].blur_px: 0: a motion_blur event needs blur_px > 0");
  EXPECT_EQ(ErrorOf(std::string(kMinimal) +
                    "events: [{kind: illumination, first_frame: 4, last_frame: 5, "
                    "entities: [a]}]\n"),
            "x.yaml:6:72: error: events[0].entities: [...]: only detection_gap events name "
            "entities (this is illumination)");
}

TEST_F(ScenarioFiles, OrbitTighterThanTheAircraftCanTurnIsAnError) {
  // v^2 / (g tan 35deg) = 25^2 / (9.80665 * 0.7002) = 91.02 m
  EXPECT_EQ(ErrorOf(std::string(kMinimal) + "platform: {radius_m: 90}\n"),
            "x.yaml:6:22: error: platform.radius_m: 90: must be at least the minimum turn radius "
            "92 m for airspeed_mps + wind speed_mps 25 and max_bank_deg 35");
  EXPECT_EQ(ErrorOf(std::string(kMinimal) + "platform: {radius_m: 92}\n"), "");
}

TEST_F(ScenarioFiles, PlatformWaypointRules) {
  EXPECT_EQ(ErrorOf(std::string(kMinimal) + "platform: {pattern: waypoints}\n"),
            "x.yaml:6:11: error: platform.waypoints_m: pattern waypoints needs at least 2 points");
  EXPECT_EQ(ErrorOf(std::string(kMinimal) +
                    "platform:\n"
                    "  pattern: waypoints\n"
                    "  waypoints_m: [[0, 0, 200], [500, 0, 5]]\n"),
            "x.yaml:8:39: error: platform.waypoints_m[1][2]: 5: must be in (10.0, 10000.0] (the "
            "altitude flown towards this waypoint)");
  EXPECT_EQ(ErrorOf(std::string(kMinimal) +
                    "platform: {pattern: waypoints, waypoints_m: [[0, 0, 200], [500, 0, 200]]}\n"),
            "");
}

TEST_F(ScenarioFiles, RoadsAndTerrainShapes) {
  EXPECT_EQ(ErrorOf(std::string(kMinimal) + "roads: [{id: r, points_m: [[0, 0]]}]\n"),
            "x.yaml:6:27: error: roads[0].points_m: a road needs at least 2 points");
  EXPECT_EQ(ErrorOf(std::string(kMinimal) +
                    "terrain: {kind: height_field, size_m: [20000, 20000], grid_spacing_m: 1}\n"),
            "x.yaml:6:71: error: terrain.grid_spacing_m: 1: gives 400040001 height samples over "
            "size_m [20000, 20000]; at most 4194304 (2048 x 2048)");
  EXPECT_EQ(ErrorOf("origin: {latitude_deg: 1, longitude_deg: 2}\n"
                    "entities: [{id: \"a b\", waypoints: [{position_m: [0, 0]}]}]\n"),
            "x.yaml:2:17: error: entities[0].id: \"a b\": must be a non-empty id of letters, "
            "digits, '_', '-' or '.'");
}

// ---- missing required keys ----

TEST_F(ScenarioFiles, MissingRequiredKeys) {
  EXPECT_EQ(ErrorOf("entities: [{id: a, waypoints: [{position_m: [0, 0]}]}]\n"),
            "x.yaml:1:1: error: origin: missing required key");
  EXPECT_EQ(ErrorOf("origin: {latitude_deg: 1}\n"
                    "entities: [{id: a, waypoints: [{position_m: [0, 0]}]}]\n"),
            "x.yaml:1:9: error: origin.longitude_deg: missing required key");
  EXPECT_EQ(ErrorOf("origin: {latitude_deg: 1, longitude_deg: 2}\n"),
            "x.yaml:1:1: error: entities: missing required key");
  EXPECT_EQ(ErrorOf("origin: {latitude_deg: 1, longitude_deg: 2}\n"
                    "entities: [{waypoints: [{position_m: [0, 0]}]}]\n"),
            "x.yaml:2:12: error: entities[0].id: missing required key");
  EXPECT_EQ(ErrorOf("origin: {latitude_deg: 1, longitude_deg: 2}\n"
                    "entities: []\n"),
            "x.yaml:2:11: error: entities: []: at least 1 entity is required");
  EXPECT_EQ(ErrorOf(std::string(kMinimal) + "events: [{first_frame: 1, last_frame: 2}]\n"),
            "x.yaml:6:10: error: events[0].kind: missing required key");
  EXPECT_EQ(ErrorOf(std::string(kMinimal) + "gimbal: {mode: follow}\n"),
            "x.yaml:6:9: error: gimbal.follow_entity: is required in follow mode");
}

// ---- track mode (closed loop): the controller's options ----
TEST_F(ScenarioFiles, TrackModeNeedsADesignatedEntityThatExists) {
  EXPECT_EQ(ErrorOf(std::string(kMinimal) + "gimbal: {mode: track}\n"),
            "x.yaml:6:9: error: gimbal.designate: is required in track mode (the entity the "
            "operator designates)");
  EXPECT_EQ(ErrorOf(std::string(kMinimal) + "gimbal: {mode: track, designate: bob}\n"),
            "x.yaml:6:34: error: gimbal.designate: bob: no entity has this id");
  const Scenario s = Parse(std::string(kMinimal) + "gimbal: {mode: track, designate: a}\n");
  EXPECT_EQ(s.gimbal.mode, GimbalMode::kTrack);
  EXPECT_EQ(s.gimbal.track, TrackControlSpec{});
}

TEST_F(ScenarioFiles, BadControllerOptionsNameTheField) {
  const std::string track = std::string(kMinimal) + "gimbal:\n  mode: track\n  designate: a\n  track:\n";
  // A key the controller does not have, a value out of its range, a broken rule between two.
  EXPECT_NE(ErrorOf(track + "    gain: 2\n").find("x.yaml:10:5: error: gimbal.track.gain: 2: unknown key"),
            std::string::npos)
      << ErrorOf(track + "    gain: 2\n");
  EXPECT_EQ(ErrorOf(track + "    zoom_rate_max_per_s: 1\n"),
            "x.yaml:10:26: error: gimbal.track.zoom_rate_max_per_s: 1: must be in (1.0, 100.0]");
  EXPECT_EQ(ErrorOf(track + "    height_min_px: 90\n"),
            "x.yaml:10:5: error: gimbal.track.height_max_px: 80: must be greater than "
            "height_min_px (90)");
  EXPECT_EQ(ErrorOf(track + "    search_hfov_deg: 60\n"),
            "x.yaml:10:22: error: gimbal.track.search_hfov_deg: 60: must be within "
            "[hfov_min_deg, hfov_max_deg] = [2, 45]");
  EXPECT_EQ(ErrorOf(track + "    hold_s: -1\n"),
            "x.yaml:10:13: error: gimbal.track.hold_s: -1: must be in [0.0, 60.0]");
  // The controller zooms: no zoom schedule, and a start inside its range.
  EXPECT_EQ(ErrorOf(std::string(kMinimal) +
                    "gimbal: {mode: track, designate: a}\ncamera: {hfov_deg: 60}\n"),
            "x.yaml:7:20: error: camera.hfov_deg: 60: must be within gimbal.track's "
            "[hfov_min_deg, hfov_max_deg] = [2, 45] in track mode");
}

// ---- duplicate ids ----

TEST_F(ScenarioFiles, DuplicateIds) {
  EXPECT_EQ(ErrorOf(std::string(kMinimal) + "  - {id: a, waypoints: [{position_m: [1, 1]}]}\n"),
            "x.yaml:6:10: error: entities[1].id: a: duplicate entity id (also entities[0].id)");
  EXPECT_EQ(ErrorOf(std::string(kMinimal) + "occluders: [{id: a}]\n"),
            "x.yaml:6:18: error: occluders[0].id: a: duplicate id (also entities[0].id); "
            "occluder ids are unique among occluders and entities");
  EXPECT_EQ(ErrorOf(std::string(kMinimal) +
                    "roads:\n"
                    "  - {id: r, points_m: [[0, 0], [1, 0]]}\n"
                    "  - {id: r, points_m: [[0, 1], [1, 1]]}\n"),
            "x.yaml:8:10: error: roads[1].id: r: duplicate road id (also roads[0].id)");
}

// ---- unknown references ----

TEST_F(ScenarioFiles, ReferencesToUnknownEntities) {
  EXPECT_EQ(ErrorOf(std::string(kMinimal) + "gimbal: {mode: follow, follow_entity: bob}\n"),
            "x.yaml:6:39: error: gimbal.follow_entity: bob: no entity has this id");
  EXPECT_EQ(ErrorOf(std::string(kMinimal) + "  - {id: b, follow: {entity: bob}}\n"),
            "x.yaml:6:30: error: entities[1].follow.entity: bob: no entity has this id");
  EXPECT_EQ(ErrorOf(std::string(kMinimal) +
                    "events:\n"
                    "  - {kind: detection_gap, first_frame: 1, last_frame: 2, entities: [a, bob]}\n"),
            "x.yaml:7:72: error: events[0].entities[1]: bob: no entity has this id");
}

// ---- unknown assets ----

TEST_F(ScenarioFiles, MissingMeshNamesTheResolvedFile) {
  EXPECT_EQ(ErrorOf(std::string(kMinimal) + "    mesh: horse.gltf\n"),
            "x.yaml:6:11: error: entities[0].mesh: horse.gltf: asset file not found: " +
                Scenes() + "/horse.gltf");
  EXPECT_EQ(ErrorOf(std::string(kMinimal) + "occluders: [{id: o, mesh: barn.gltf}]\n"),
            "x.yaml:6:27: error: occluders[0].mesh: barn.gltf: asset file not found: " +
                Scenes() + "/barn.gltf");
}

TEST_F(ScenarioFiles, AssetsDirIsRelativeToTheScenarioFolder) {
  fs::create_directories(fs::path(Dir()) / "empty_assets");
  EXPECT_EQ(ErrorOf(std::string(kMinimal) + "assets_dir: empty_assets\n"),
            "x.yaml:3:5: error: entities[0].mesh: person.gltf: asset file not found: " + Dir() +
                "/empty_assets/person.gltf");
  const Scenario s = Parse(std::string(kMinimal) + "assets_dir: ../scenes/\n");
  EXPECT_EQ(s.assets_dir, Scenes());
  EXPECT_EQ(ResolveAssetPath(s, "person.gltf"), Scenes() + "/person.gltf");
  EXPECT_EQ(ResolveAssetPath(s, "/abs/x.gltf"), "/abs/x.gltf");
  // A scenario made in code: relative assets_dir from the folder of its source file.
  Scenario coded;
  coded.source_file = Dir() + "/y.yaml";
  EXPECT_EQ(ResolveAssetPath(coded, "car.gltf"), Scenes() + "/car.gltf");
}

// ---- YAML syntax ----

TEST_F(ScenarioFiles, YamlSyntaxErrorHasTheSameForm) {
  const std::string e = ErrorOf("origin: {latitude_deg: 1, longitude_deg: 2\nentities: [\n");
  EXPECT_EQ(e.rfind("x.yaml:", 0), 0u) << e;
  EXPECT_NE(e.find(": error: invalid YAML: "), std::string::npos) << e;
  EXPECT_EQ(ErrorOf("a: b: c\n"), "x.yaml:1:5: error: invalid YAML: illegal map value");
  EXPECT_EQ(ErrorOf(""), "x.yaml:1:1: error: the file is empty; a scenario needs at least "
                         "origin and entities");
  EXPECT_EQ(ErrorOf(std::string(kMinimal) + "---\nseed: 2\n"),
            "x.yaml:7:1: error: a scenario file holds exactly one YAML document");
}

TEST_F(ScenarioFiles, UnreadableFileIsAnInputError) {
  try {
    LoadScenario(Dir() + "/nope.yaml");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), Dir() + "/nope.yaml: error: cannot open the scenario file");
  }
}

TEST_F(ScenarioFiles, ValidateScenarioChecksACodeBuiltScenario) {
  Scenario s;
  s.source_file = Dir() + "/coded.yaml";
  s.entities.resize(1);
  s.entities[0].id = "a";
  s.entities[0].waypoints.resize(1);
  EXPECT_NO_THROW(ValidateScenario(s));
  s.entities[0].appearance.height_m = 3.5;
  try {
    ValidateScenario(s);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), Dir() + "/coded.yaml: error: "
              "entities[0].appearance.height_m: 3.5: must be in [1.0, 2.3]");
  }
}

// ---- enums ----

template <class E>
void ExpectNames(std::initializer_list<std::pair<E, const char*>> table) {
  for (const auto& [value, name] : table) {
    EXPECT_STREQ(ToString(value), name);
    E back{};
    ASSERT_TRUE(FromString(name, &back)) << name;
    EXPECT_EQ(back, value) << name;
  }
  E untouched = table.begin()->first;
  EXPECT_FALSE(FromString("Not_A_Name", &untouched));
}

TEST(ScenarioEnums, EveryValueRoundTripsThroughItsName) {
  ExpectNames<TerrainKind>({{TerrainKind::kFlat, "flat"}, {TerrainKind::kHeightField, "height_field"}});
  ExpectNames<OccluderKind>({{OccluderKind::kBuilding, "building"}, {OccluderKind::kTree, "tree"},
                             {OccluderKind::kWall, "wall"}});
  ExpectNames<EntityKind>({{EntityKind::kWalker, "walker"}, {EntityKind::kRunner, "runner"},
                           {EntityKind::kVehicle, "vehicle"}});
  ExpectNames<FlightPattern>({{FlightPattern::kOrbit, "orbit"},
                              {FlightPattern::kRacetrack, "racetrack"},
                              {FlightPattern::kWaypoints, "waypoints"}});
  ExpectNames<TurnDirection>({{TurnDirection::kClockwise, "clockwise"},
                              {TurnDirection::kCounterClockwise, "counter_clockwise"}});
  ExpectNames<GimbalMode>({{GimbalMode::kStare, "stare"}, {GimbalMode::kFollow, "follow"},
                           {GimbalMode::kScripted, "scripted"}});
  ExpectNames<ZoomInterpolation>({{ZoomInterpolation::kSmooth, "smooth"},
                                  {ZoomInterpolation::kStepped, "stepped"}});
  ExpectNames<EventKind>({{EventKind::kDetectionGap, "detection_gap"},
                          {EventKind::kIllumination, "illumination"},
                          {EventKind::kMotionBlur, "motion_blur"},
                          {EventKind::kSensorNoise, "sensor_noise"}});
}

}  // namespace
}  // namespace skytrack::scenario
