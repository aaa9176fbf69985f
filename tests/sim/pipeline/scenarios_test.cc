// The shipped scenarios show what they were written for (exits and re-entries, scale change,
// occlusion; see each scenario file's header), checked on their simulated truth
// (full resolution, --no-images: the id pass is what truth needs).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <map>
#include <set>

#include "core/mot_io.h"
#include "scenario/load.h"
#include "sim/pipeline/simulator.h"

namespace skytrack::sim::pipeline {
namespace {
namespace fs = std::filesystem;

struct SimRun {
  std::map<int, std::map<int, GroundTruthBox>> gt;  // frame -> id -> row
  std::vector<FrameMetadata> md;
  scenario::Scenario sc;
  bool Has(int frame, int id) const {
    auto it = gt.find(frame);
    return it != gt.end() && it->second.count(id);
  }
};

SimRun Simulate(const std::string& name) {
  SimRun r;
  r.sc = scenario::LoadScenario(std::string(SKYTRACK_SCENARIOS_DIR) + "/" + name);
  const fs::path out = fs::temp_directory_path() / ("skytrack_scenario_test_" + name);
  fs::remove_all(out);
  SimulateOptions o;
  o.write_images = false;
  SimulateToDirectory(r.sc, o, out.string());
  for (const auto& g : ReadGroundTruth((out / "gt/gt.txt").string())) r.gt[g.frame][g.id] = g;
  r.md = ReadMetadata((out / "metadata.csv").string());
  return r;
}

int IdOf(const scenario::Scenario& sc, const std::string& id) {
  for (size_t i = 0; i < sc.entities.size(); ++i)
    if (sc.entities[i].id == id) return int(i) + 1;
  return 0;
}

TEST(ScenarioTest, ThreeWalkersField) {
  const SimRun r = Simulate("three_walkers_field.yaml");
  ASSERT_EQ(r.sc.frame_count, 124);
  const int black = IdOf(r.sc, "black_shirt"), white = IdOf(r.sc, "white_shirt"), hat = IdOf(r.sc, "hat");
  // Black shirt leaves the view about frames 13-21 and returns.
  for (int f = 1; f <= 12; ++f) EXPECT_TRUE(r.Has(f, black)) << f;
  for (int f = 15; f <= 19; ++f) EXPECT_FALSE(r.Has(f, black)) << f;
  for (int f = 22; f <= 124; ++f) EXPECT_TRUE(r.Has(f, black)) << f;
  // White shirt is out of view for a while and back by frame 64.
  int white_absent = 0;
  for (int f = 25; f <= 60; ++f) white_absent += !r.Has(f, white);
  EXPECT_GE(white_absent, 20);
  for (int f = 64; f <= 124; ++f) EXPECT_TRUE(r.Has(f, white)) << f;
  // Scale change from the orbit: people grow in the image.
  EXPECT_GT(r.gt.at(90).at(hat).box.h_px, 1.3 * r.gt.at(1).at(hat).box.h_px);
  // An illumination change near frame 58.
  bool light = false;
  for (const auto& ev : r.sc.events)
    light |= ev.kind == scenario::EventKind::kIllumination && ev.first_frame <= 58 && ev.last_frame >= 58;
  EXPECT_TRUE(light);
  // Two walkers walk as a group at the end: boxes close in the image.
  const auto& a = r.gt.at(120).at(white).box;
  const auto& b = r.gt.at(120).at(hat).box;
  EXPECT_LT(std::hypot(a.cx_px() - b.cx_px(), a.cy_px() - b.cy_px()), 3.0 * a.h_px);
}

TEST(ScenarioTest, TwoRunnersRoad) {
  const SimRun r = Simulate("two_runners_road.yaml");
  ASSERT_EQ(r.sc.frame_count, 313);
  const int a = IdOf(r.sc, "runner_a"), b = IdOf(r.sc, "runner_b"), car = IdOf(r.sc, "car");
  // Small at first.
  EXPECT_LT(r.gt.at(1).at(a).box.h_px, 16);
  // Overlapping around frame 36.
  double best_iou = 0;
  for (int f = 30; f <= 40; ++f)
    if (r.Has(f, a) && r.Has(f, b)) best_iou = std::max(best_iou, IoU(r.gt.at(f).at(a).box, r.gt.at(f).at(b).box));
  EXPECT_GT(best_iou, 0.3);
  // Out of view for about 10 frames around 40-51, and again later.
  for (int f = 41; f <= 48; ++f) {
    EXPECT_FALSE(r.Has(f, a)) << f;
    EXPECT_FALSE(r.Has(f, b)) << f;
  }
  EXPECT_TRUE(r.Has(38, a) && r.Has(52, a) && r.Has(52, b));
  int later_gap = 0;
  for (int f = 100; f <= 313; ++f) later_gap += !r.Has(f, a) && !r.Has(f, b);
  EXPECT_GE(later_gap, 8);
  // A zoom-in: people much larger at the end.
  EXPECT_GT(r.gt.at(300).at(a).box.h_px, 2.5 * r.gt.at(1).at(a).box.h_px);
  EXPECT_LT(r.md.back().sensor_hfov_deg, 0.5 * r.md.front().sensor_hfov_deg);
  // The vehicle on the road is in view but not a target.
  ASSERT_TRUE(r.Has(20, car));
  EXPECT_FALSE(r.gt.at(20).at(car).consider);
  EXPECT_EQ(r.gt.at(20).at(car).class_id, 3);
  // A large viewpoint change: the line of sight (heading + relative azimuth, roughly its
  // direction over the ground) swings through more than 180 degrees.
  double turned = 0;
  const auto los = [](const FrameMetadata& m) {
    return m.platform_heading_deg + m.sensor_relative_azimuth_deg;
  };
  for (size_t i = 1; i < r.md.size(); ++i) turned += std::remainder(los(r.md[i]) - los(r.md[i - 1]), 360.0);
  EXPECT_GT(std::abs(turned), 200.0);
}

}  // namespace
}  // namespace skytrack::sim::pipeline
