// The public edge-case suite (scenarios/edge/): every scenario validates, starts with a header
// comment saying what it tests, stays short (<= 60 frames) and, simulated at the regression's
// 640 x 360, has exactly the event kinds it isolates in its events.csv. A scenario added to the
// folder without an entry here fails, so the suite's promise is checked for each one.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>

#include "core/mot_io.h"
#include "scenario/load.h"
#include "sim/pipeline/simulator.h"

namespace skytrack {
namespace {

namespace fs = std::filesystem;

// File stem -> the event kinds its events.csv must hold (no other kind).
const std::map<std::string, std::set<std::string>>& Expected() {
  static const std::map<std::string, std::set<std::string>> kExpected = {
      {"clutter", {}},  // false alarms are not an event kind
      {"convoy_overtake", {"overlap", "occlusion"}},
      {"crossing", {"overlap"}},
      {"detection_gap", {"detection_gap"}},
      {"gimbal_slew", {"gimbal_slew"}},
      {"group_split", {"detection_gap"}},
      {"illumination", {"illumination"}},
      {"lookalikes", {"overlap"}},
      {"motion_blur", {"motion_blur"}},
      {"occlusion_entity", {"occlusion"}},
      {"occlusion_occluder", {"occlusion"}},
      {"out_of_view", {"out_of_view"}},
      {"platform_turn", {"platform_turn"}},
      {"reacquire_lookalikes_return", {"out_of_view"}},
      {"reacquire_slew_away", {"out_of_view", "zoom"}},
      {"reacquire_under_tree", {"occlusion"}},
      {"reacquire_vehicles_out_of_view", {"out_of_view"}},
      {"road_speed", {}},  // fast cars: no event kind either
      {"sensor_noise", {"sensor_noise"}},
      {"stop", {"stop"}},
      {"zoom", {"zoom"}},
  };
  return kExpected;
}

fs::path EdgeDir() { return fs::path(SKYTRACK_SCENARIOS_DIR) / "edge"; }

TEST(EdgeSuite, EveryScenarioOfTheFolderIsListedAndThereAreAtLeastTwelve) {
  std::set<std::string> found;
  for (const auto& e : fs::directory_iterator(EdgeDir()))
    if (e.path().extension() == ".yaml") found.insert(e.path().stem().string());
  std::set<std::string> listed;
  for (const auto& [name, kinds] : Expected()) listed.insert(name);
  EXPECT_EQ(found, listed);
  EXPECT_GE(found.size(), 12u);
}

class EdgeScenario : public ::testing::TestWithParam<std::string> {};

TEST_P(EdgeScenario, ValidatesIsShortSaysWhatItTestsAndShowsItsEvent) {
  const fs::path file = EdgeDir() / (GetParam() + ".yaml");
  std::ifstream in(file);
  std::string first;
  std::getline(in, first);
  EXPECT_EQ(first.rfind("# Edge case: ", 0), 0u) << file << ": the first line must say what it tests";
  const scenario::Scenario s = scenario::LoadScenario(file.string());
  EXPECT_LE(s.frame_count, 60) << file;

  sim::pipeline::SimulateOptions o;
  o.width_px = 640;
  o.height_px = 360;
  o.write_images = false;
  const fs::path out = fs::path(::testing::TempDir()) / ("skytrack_edge_" + GetParam());
  fs::remove_all(out);
  sim::pipeline::SimulateToDirectory(s, o, out.string());
  std::set<std::string> kinds;
  const std::vector<EventRecord> events = ReadEvents((out / "events.csv").string());
  for (const EventRecord& e : events) kinds.insert(ToString(e.kind));
  EXPECT_EQ(kinds, Expected().at(GetParam())) << file;
  // The occlusion scenarios name their blocker.
  for (const EventRecord& e : events) {
    if (e.kind != EventKind::kOcclusion) continue;
    std::string by;
    for (const auto& [k, v] : e.params)
      if (k == "by") by = v;
    if (GetParam() == "occlusion_occluder" || GetParam() == "reacquire_under_tree") {
      EXPECT_EQ(by, "occluder");
    }
    if (GetParam() == "occlusion_entity" || GetParam() == "convoy_overtake") {
      EXPECT_EQ(by, "entity");
    }
  }
  fs::remove_all(out);
}

std::vector<std::string> Names() {
  std::vector<std::string> n;
  for (const auto& [name, kinds] : Expected()) n.push_back(name);
  return n;
}

INSTANTIATE_TEST_SUITE_P(Edge, EdgeScenario, ::testing::ValuesIn(Names()),
                         [](const ::testing::TestParamInfo<std::string>& info) { return info.param; });

}  // namespace
}  // namespace skytrack
