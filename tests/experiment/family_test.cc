// Scenario families (experiment/family.h) and their expansion into a plan (experiment/sweep.h),
// without running anything: strict reading (each bad range by its exact message), what each knob
// sets, the grid's size and order, deterministic seeded draws, and the plan file's round trip.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <set>
#include <string>

#include "core/error.h"
#include "experiment/family.h"
#include "experiment/sweep.h"
#include "scenario/load.h"
#include "tests/common/error_of.h"

namespace skytrack::experiment {
namespace {

namespace fs = std::filesystem;

// The base scenario every family here varies.
const char* const kBase =
    "origin: {latitude_deg: 51.5, longitude_deg: -1.25}\n"
    "frame_rate_hz: 10\n"
    "frame_count: 50\n"
    "entities:\n"
    "  - id: a\n"
    "    appearance: {shirt: [0.6, 0.2, 0.2]}\n"
    "    waypoints: [{position_m: [-10, 0]}, {position_m: [10, 0]}]\n"
    "  - id: b\n"
    "    appearance: {shirt: [0.2, 0.2, 0.6]}\n"
    "    waypoints: [{position_m: [0, -10]}, {position_m: [0, 10]}]\n"
    "occluders:\n"
    "  - {id: wall, kind: wall, position_m: [0, 5], size_m: [6, 0.4, 3]}\n"
    "camera:\n"
    "  zoom: [{t_s: 0, hfov_deg: 30}, {t_s: 2, hfov_deg: 10}]\n"
    "events:\n"
    "  - {kind: detection_gap, first_frame: 20, last_frame: 25, entities: [a]}\n"
    "  - {kind: motion_blur, first_frame: 30, last_frame: 32, blur_px: 3}\n";

class Families : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = fs::path(::testing::TempDir()) / ("skytrack_family_test_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
    std::ofstream(dir_ / "base.yaml") << kBase;
  }
  static void TearDownTestSuite() { fs::remove_all(dir_); }

  // "base: base.yaml" then the given lines (so the family's own lines start at 2).
  static Family Parse(const std::string& rest) {
    return ParseFamily("base: base.yaml\n" + rest, "fam.yaml", dir_.string());
  }
  static std::string ErrorOf(const std::string& rest) {
    return skytrack::testing::ErrorOf([&] { Parse(rest); });
  }

  static std::string RawErrorOf(const std::string& text) {
    return skytrack::testing::ErrorOf([&] { ParseFamily(text, "fam.yaml", dir_.string()); });
  }

  static fs::path dir_;
};
fs::path Families::dir_;

TEST_F(Families, ReadPathsAndKnobsWithTheirValues) {
  const Family f = Parse(
      "family: demo\n"
      "run: {width_px: 320, height_px: 180, frames: 40, trackers: [greedy-ekf]}\n"
      "vary:\n"
      "  - {name: gap, knob: gap_length_frames, event: 0, range: {min: 1, max: 9, step: 2}}\n"
      "  - {path: detector.clutter_per_frame, choices: [0, 0.5, 2]}\n"
      "  - {path: \"occluders[0].position_m[0]\", range: {min: -2, max: 2}}\n"
      "  - {path: seed, range: {min: 1, max: 5}}\n");
  EXPECT_EQ(f.name, "demo");
  EXPECT_EQ(f.run.width_px, 320);
  EXPECT_EQ(f.run.frames, 40);
  EXPECT_EQ(f.run.trackers, std::vector<std::string>{"greedy-ekf"});
  ASSERT_EQ(f.parameters.size(), 4u);
  EXPECT_EQ(f.parameters[0].name, "gap");
  EXPECT_EQ(f.parameters[0].knob, Knob::kGapLengthFrames);
  EXPECT_TRUE(f.parameters[0].domain.integer);
  EXPECT_EQ(f.parameters[0].domain.Values(), (std::vector<double>{1, 3, 5, 7, 9}));
  EXPECT_EQ(f.parameters[1].name, "detector.clutter_per_frame");
  EXPECT_EQ(f.parameters[1].domain.Values(), (std::vector<double>{0, 0.5, 2}));
  EXPECT_FALSE(f.parameters[2].domain.Finite()) << "a real range without a step is continuous";
  EXPECT_TRUE(f.parameters[3].domain.integer) << "seed is an integer field";
  EXPECT_EQ(f.parameters[3].domain.Count(), 5u);
}

TEST_F(Families, SteppedValuesAreTheNumbersAUserWrote) {
  const Family f = Parse("vary:\n  - {path: detector.pd_max, range: {min: 0.1, max: 0.7, step: 0.1}}\n");
  EXPECT_EQ(f.parameters[0].domain.Values(), (std::vector<double>{0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7}));
  EXPECT_EQ(FormatValue(f.parameters[0].domain.Values()[2]), "0.3");
}

TEST_F(Families, TheGridIsTheProductWithTheLastParameterFastest) {
  const Family f = Parse(
      "vary:\n"
      "  - {path: detector.pd_max, choices: [0.5, 0.9]}\n"
      "  - {path: \"events[0].last_frame\", range: {min: 21, max: 23}}\n");
  const auto grid = ExpandGrid(f);
  ASSERT_EQ(grid.size(), 6u);
  EXPECT_EQ(grid[0], (std::vector<double>{0.5, 21}));
  EXPECT_EQ(grid[1], (std::vector<double>{0.5, 22}));
  EXPECT_EQ(grid[2], (std::vector<double>{0.5, 23}));
  EXPECT_EQ(grid[3], (std::vector<double>{0.9, 21}));
  EXPECT_EQ(grid[5], (std::vector<double>{0.9, 23}));
  EXPECT_THROW(ExpandGrid(f, 5), InputError) << "more samples than allowed";
}

TEST_F(Families, AGridNeedsAFiniteSetForEveryParameter) {
  const Family f = Parse("vary:\n  - {name: pd, path: detector.pd_max, range: {min: 0.2, max: 0.9}}\n");
  try {
    ExpandGrid(f);
    FAIL() << "a continuous range has no grid";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()),
              "fam.yaml:3:5: error: pd: --grid needs a finite set of values for every parameter: "
              "give this continuous range a step, or use --samples N");
  }
}

TEST_F(Families, DrawsAreDeterministicAndInsideTheirDomains) {
  const Family f = Parse(
      "vary:\n"
      "  - {path: detector.pd_max, range: {min: 0.2, max: 0.9}}\n"
      "  - {path: \"events[0].last_frame\", range: {min: 21, max: 40, step: 3}}\n"
      "  - {path: detector.clutter_per_frame, choices: [0, 1, 5]}\n");
  const auto a = DrawSamples(f, 200, 7), b = DrawSamples(f, 200, 7), c = DrawSamples(f, 200, 8);
  EXPECT_EQ(a, b);
  EXPECT_NE(a, c);
  std::set<double> clutter, last;
  for (const auto& s : a) {
    EXPECT_GE(s[0], 0.2);
    EXPECT_LE(s[0], 0.9);
    EXPECT_EQ(std::fmod(s[1] - 21, 3), 0) << s[1];
    EXPECT_LE(s[1], 39);
    last.insert(s[1]);
    clutter.insert(s[2]);
  }
  EXPECT_EQ(clutter, (std::set<double>{0, 1, 5})) << "every choice drawn in 200 samples";
  EXPECT_EQ(last.size(), 7u) << "21, 24, ..., 39";
}

TEST_F(Families, BadRangesAreRefusedNamingFileLineKeyValueAndRule) {
  EXPECT_EQ(ErrorOf("vary:\n  - {path: detector.pd_max, range: {min: 0.8, max: 0.3}}\n"),
            "fam.yaml:3:52: error: vary[0].range.max: 0.3: must be >= min (0.8)");
  EXPECT_EQ(ErrorOf("vary:\n  - {path: detector.pd_max, range: {min: 0.2, max: high}}\n"),
            "fam.yaml:3:52: error: vary[0].range.max: high: must be a number");
  EXPECT_EQ(ErrorOf("vary:\n  - {path: detector.pd_max, range: {min: 0.2, max: 1.5}}\n"),
            "fam.yaml:3:52: error: vary[0].range.max: 1.5: detector.pd_max must be in [0.0, 1.0]");
  EXPECT_EQ(ErrorOf("vary:\n  - {path: detector.pd_max, range: {min: 0.2, max: 0.9, step: 0}}\n"),
            "fam.yaml:3:63: error: vary[0].range.step: 0: must be > 0");
  EXPECT_EQ(ErrorOf("vary:\n  - {path: detector.clutter_rate, choices: [1]}\n"),
            "fam.yaml:3:12: error: vary[0].path: detector.clutter_rate: not a number of the base "
            "scenario: detector has no key clutter_rate (its keys: kind, pd_max, area_half_px2, "
            "min_visibility, jitter_fraction, clutter_per_frame, clutter_size_px, score_mean, "
            "score_sigma, clutter_score_mean, class_confusion, min_box_px)");
  EXPECT_EQ(ErrorOf("vary:\n  - {path: \"events[0].first_frame\", range: {min: 1.5, max: 4}}\n"),
            "fam.yaml:3:50: error: vary[0].range.min: 1.5: must be an integer "
            "(events[0].first_frame takes integers)");
  // A value the field allows but the base scenario does not (the gap would end after the run).
  EXPECT_EQ(ErrorOf("vary:\n  - {knob: gap_length_frames, event: 0, range: {min: 1, max: 40}}\n"),
            "fam.yaml:3:62: error: vary[0].range.max: 40: gives an invalid base scenario: "
            "events[0].last_frame: 59: must be in [1, frame_count] = [1, 50]");
  EXPECT_EQ(ErrorOf("vary:\n  - {path: detector.pd_max, choices: [0.5, 0.5]}\n"),
            "fam.yaml:3:44: error: vary[0].choices[1]: 0.5: listed twice");
  EXPECT_EQ(ErrorOf("vary:\n  - {path: seed, rnage: {min: 1, max: 2}}\n"),
            "fam.yaml:3:18: error: vary[0].rnage: {...}: unknown key (known keys here: name, path, "
            "knob, range, choices, event, entities, part, keyframe, pivot_m)");
  EXPECT_EQ(ErrorOf("vary:\n  - {knob: gap_length_frames, event: 1, choices: [2]}\n"),
            "fam.yaml:3:38: error: vary[0].event: 1: events[1] is a motion_blur event, not a "
            "detection_gap");
  EXPECT_EQ(ErrorOf("vary:\n  - {knob: gap_length, event: 0, choices: [2]}\n"),
            "fam.yaml:3:12: error: vary[0].knob: gap_length: unknown knob; knobs: gap_length_frames, "
            "crossing_angle_deg, colour_distance, zoom_ratio, frame_rate_same_duration_hz");
  EXPECT_EQ(ErrorOf("vary:\n  - {path: seed, event: 0, choices: [2]}\n"),
            "fam.yaml:3:25: error: vary[0].event: 0: only for knob gap_length_frames (this is a path)");
  EXPECT_NE(ErrorOf("vary:\n  - {path: seed, knob: zoom_ratio, choices: [2]}\n")
                .find("vary[0]: give exactly one of path"), std::string::npos);
  EXPECT_NE(ErrorOf("vary:\n  - {path: seed}\n").find("vary[0]: give exactly one of range"),
            std::string::npos);
  EXPECT_NE(ErrorOf("vary:\n  - {path: seed, choices: [1]}\n  - {path: seed, choices: [2]}\n")
                .find("vary[1].name: seed: another parameter has this name"), std::string::npos);
  EXPECT_NE(ErrorOf("vary: []\n").find("fam.yaml:2:7: error: vary: [...]: must be a list of at least 1 parameter"),
            std::string::npos);
  EXPECT_NE(ErrorOf("run: {trackers: [nope]}\nvary:\n  - {path: seed, choices: [1]}\n")
                .find("run.trackers[0]: nope: unknown tracker configuration"), std::string::npos);
  EXPECT_EQ(RawErrorOf("vary:\n  - {path: seed, choices: [1]}\n"),
            "fam.yaml:1:1: error: base: missing required key (the scenario file this family varies)");
}

TEST_F(Families, KnobsSetWhatTheySay) {
  const Family f = Parse(
      "vary:\n"
      "  - {knob: gap_length_frames, event: 0, choices: [8]}\n"
      "  - {knob: crossing_angle_deg, entities: [a, b], choices: [45]}\n"
      "  - {knob: colour_distance, entities: [a, b], choices: [0.25]}\n"
      "  - {knob: zoom_ratio, keyframe: 1, choices: [2]}\n");
  const scenario::Scenario s = ApplyParameters(f, {8.0, 45.0, 0.25, 2.0});
  EXPECT_EQ(s.events[0].first_frame, 20);
  EXPECT_EQ(s.events[0].last_frame, 27) << "8 frames: 20..27";
  // b's first leg now points 45 degrees counter-clockwise of a's (east), through the same
  // crossing point (0, 0).
  const auto& b = s.entities[1].waypoints;
  const double angle = std::atan2(b[1].position_m[1] - b[0].position_m[1],
                                  b[1].position_m[0] - b[0].position_m[0]) * 180 / M_PI;
  EXPECT_NEAR(angle, 45, 1e-9);
  EXPECT_NEAR(b[0].position_m[0] * b[1].position_m[1] - b[0].position_m[1] * b[1].position_m[0], 0, 1e-6)
      << "the leg still passes through the origin";
  EXPECT_NEAR(std::hypot(b[0].position_m[0], b[0].position_m[1]), 10, 1e-9) << "same distance to the crossing";
  const auto& ca = s.entities[0].appearance.shirt;
  const auto& cb = s.entities[1].appearance.shirt;
  EXPECT_NEAR(std::sqrt(std::pow(cb[0] - ca[0], 2) + std::pow(cb[1] - ca[1], 2) + std::pow(cb[2] - ca[2], 2)),
              0.25, 1e-9);
  EXPECT_GT(cb[2], ca[2]) << "moved from a's colour towards b's";
  EXPECT_EQ(s.camera.zoom[1].hfov_deg, 15);
}

TEST_F(Families, AFrameRateKnobKeepsTheDurationAndTheEventTimes) {
  const Family f = Parse("vary:\n  - {knob: frame_rate_same_duration_hz, choices: [20, 5]}\n");
  scenario::Scenario s = ApplyParameters(f, {20.0});
  EXPECT_EQ(s.frame_rate_hz, 20);
  EXPECT_EQ(s.frame_count, 99) << "frames 1..50 at 10 Hz span 4.9 s; at 20 Hz that is 99 frames";
  EXPECT_EQ(s.events[0].first_frame, 39) << "t = 1.9 s";
  EXPECT_EQ(s.events[0].last_frame, 49);
  s = ApplyParameters(f, {5.0});
  EXPECT_EQ(s.frame_count, 25);
  EXPECT_EQ(s.events[0].first_frame, 11);
}

TEST_F(Families, ACombinationThatBreaksTheScenarioIsRefusedAtExpansionNamingTheSample) {
  // Each value is fine alone; together first_frame 24 > last_frame 22.
  const Family f = Parse(
      "vary:\n"
      "  - {path: \"events[0].first_frame\", choices: [20, 24]}\n"
      "  - {path: \"events[0].last_frame\", choices: [25, 22]}\n");
  SampleRunSettings run;
  run.trackers = {"greedy-ekf"};
  ExpandOptions grid;
  grid.mode = ExpandOptions::Mode::kGrid;
  try {
    ExpandPlan(f, run, grid);
    FAIL() << "sample 3 is invalid";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()),
              "fam.yaml: error: sample 3: events[0].first_frame=24, events[0].last_frame=22: makes "
              "the base scenario invalid: events[0].last_frame: 22: must be >= first_frame (24)");
  }
}

TEST_F(Families, ThePlanIsDeterministicAndReadsBack) {
  const Family f = Parse(
      "vary:\n"
      "  - {name: gap, knob: gap_length_frames, event: 0, range: {min: 1, max: 20}}\n"
      "  - {path: detector.pd_max, range: {min: 0.5, max: 0.9}}\n");
  SampleRunSettings run;
  run.trackers = {"greedy-ekf", "mht-ekf"};
  run.width_px = 64;
  run.height_px = 48;
  ExpandOptions o;
  o.samples = 5;
  o.seed = 3;
  const Plan a = ExpandPlan(f, run, o), b = ExpandPlan(f, run, o);
  EXPECT_EQ(PlanToJson(a).dump(), PlanToJson(b).dump());
  ASSERT_EQ(a.entries.size(), 5u);
  const fs::path dir = dir_ / "plan";
  WritePlan(dir.string(), a);
  const Plan back = ReadPlan(dir.string());
  EXPECT_EQ(PlanToJson(back).dump(), PlanToJson(a).dump());
  // Each entry's scenario is the base with the sample's values and the run's size.
  const scenario::Scenario s = scenario::ParseScenario(back.entries[2].scenario_yaml, "x", dir.string());
  EXPECT_EQ(s.image.width_px, 64);
  EXPECT_EQ(s.events[0].last_frame, 20 + static_cast<int>(a.entries[2].values[0]) - 1);
  EXPECT_EQ(s.detector.pd_max, a.entries[2].values[1]);
  // A different draw seed gives a different plan; the keys tie results to their exact sample.
  o.seed = 4;
  EXPECT_NE(PlanToJson(ExpandPlan(f, run, o)).dump(), PlanToJson(a).dump());
  EXPECT_NE(a.entries[0].key, a.entries[1].key);
}

// The shipped families read, and every sample of a few draws is a valid scenario.
TEST(ShippedFamilies, ReadAndExpand) {
  int count = 0;
  for (const auto& entry : fs::directory_iterator(std::string(SKYTRACK_SCENARIOS_DIR) + "/families")) {
    if (entry.path().extension() != ".yaml") continue;
    ++count;
    const Family f = LoadFamily(entry.path().string());
    EXPECT_FALSE(f.parameters.empty()) << entry.path();
    SampleRunSettings run;
    run.trackers = {"greedy-ekf"};
    ExpandOptions o;
    o.samples = 8;
    EXPECT_EQ(ExpandPlan(f, run, o).entries.size(), 8u) << entry.path();
  }
  EXPECT_GE(count, 2) << "at least two families ship (README: breaking points)";
}

// Every key of the family file and every knob is documented in docs/sweeps.md (as `key`).
TEST(ShippedFamilies, EveryKeyAndKnobIsDocumented) {
  std::ifstream in(std::string(SKYTRACK_SOURCE_DIR) + "/docs/sweeps.md");
  ASSERT_TRUE(in) << "docs/sweeps.md is missing";
  const std::string doc((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  for (const char* key : {"family", "base", "run.width_px", "run.height_px", "run.frames",
                          "run.trackers", "vary", "path", "knob", "range", "choices", "name",
                          "event", "entities", "part", "keyframe", "pivot_m"})
    EXPECT_NE(doc.find("`" + std::string(key) + "`"), std::string::npos) << key;
  for (Knob k : {Knob::kGapLengthFrames, Knob::kCrossingAngleDeg, Knob::kColourDistance,
                 Knob::kZoomRatio, Knob::kFrameRateSameDuration})
    EXPECT_NE(doc.find("`" + std::string(KnobName(k)) + "`"), std::string::npos) << KnobName(k);
}

}  // namespace
}  // namespace skytrack::experiment
