// The closed loop (experiment/closed_loop.h): replay, determinism, a command path that never
// reads the truth, the oracle's centring, and the run folder of a closed-loop scenario.
#include "experiment/closed_loop.h"

#include <filesystem>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>

#include "core/error.h"
#include "experiment/experiment.h"
#include "experiment/regress.h"
#include "scenario/load.h"
#include "sim/flight/commands.h"
#include "sim/pipeline/simulator.h"
#include "tests/common/error_of.h"

namespace skytrack::experiment {
namespace {
namespace fs = std::filesystem;

// A walker walking east then north, a second walker, an orbit; 40 frames at 320x180.
scenario::Scenario LoopScenario() {
  const std::string text =
      "name: loop\n"
      "origin: {latitude_deg: 51.07, longitude_deg: -1.8, altitude_m: 100}\n"
      "seed: 5\n"
      "frame_rate_hz: 5\n"
      "frame_count: 40\n"
      "image: {width_px: 320, height_px: 180}\n"
      "terrain: {kind: flat, size_m: [1000, 1000]}\n"
      "entities:\n"
      "  - id: red\n"
      "    appearance: {shirt: [0.8, 0.15, 0.1]}\n"
      "    speed_mps: 1.4\n"
      "    waypoints: [{position_m: [0, 0]}, {position_m: [6, 0]}, {position_m: [6, 10]}]\n"
      "  - id: blue\n"
      "    appearance: {shirt: [0.1, 0.2, 0.8]}\n"
      "    waypoints: [{position_m: [-12, 8]}, {position_m: [12, 8]}]\n"
      "platform: {pattern: orbit, radius_m: 300, altitude_m: 200, airspeed_mps: 22}\n"
      "gimbal: {mode: track, designate: red, stare_point_m: [0, 0, 0], slew_rate_dps: 30,\n"
      "         track: {height_min_px: 20, height_max_px: 40}}\n"
      "camera: {hfov_deg: 6}\n"
      "detector: {pd_max: 0.97, area_half_px2: 5, clutter_per_frame: 0.2}\n";
  return scenario::ParseScenario(text, "loop.yaml", SKYTRACK_SCENARIOS_DIR);
}

std::string Slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

void ExpectSameSequence(const fs::path& a, const fs::path& b) {
  for (const char* f : {"det/det.txt", "gt/gt.txt", "metadata.csv", "metadata.klv", "events.csv",
                        "seqinfo.ini"})
    EXPECT_EQ(Slurp(a / f), Slurp(b / f)) << f;
  int images = 0;
  for (const auto& e : fs::directory_iterator(a / "img1")) {
    ++images;
    EXPECT_EQ(Slurp(e.path()), Slurp(b / "img1" / e.path().filename())) << e.path();
  }
  EXPECT_EQ(images, 40);
}

fs::path Dir(const std::string& name) {
  const fs::path d = fs::path(::testing::TempDir()) / ("skytrack_closed_loop_" + name);
  fs::remove_all(d);
  return d;
}

TEST(ClosedLoop, TheSameRunTwiceGivesByteIdenticalSequencesCommandsAndTracks) {
  const scenario::Scenario sc = LoopScenario();
  const ClosedLoopRun a = RunClosedLoop(sc, "mht-geoekf-ssd", {}, Dir("same_a").string());
  const ClosedLoopRun b = RunClosedLoop(sc, "mht-geoekf-ssd", {}, Dir("same_b").string());
  ExpectSameSequence(a.sequence_dir, b.sequence_dir);
  EXPECT_EQ(Slurp(a.commands_file), Slurp(b.commands_file));
  ASSERT_EQ(a.tracks.size(), b.tracks.size());
  for (size_t i = 0; i < a.tracks.size(); ++i) {
    EXPECT_EQ(a.tracks[i].id, b.tracks[i].id);
    EXPECT_EQ(a.tracks[i].box.x_px, b.tracks[i].box.x_px);
  }
  // The loop steered: the camera followed the walker (it leaves a fixed stare's view).
  EXPECT_GT(a.metrics.designated_frame, 0);
  EXPECT_GT(a.metrics.time_on_target, 0.9);
}

TEST(ClosedLoop, ItsCommandsReplayedOpenLoopReproduceItsFramesByteForByte) {
  const scenario::Scenario sc = LoopScenario();
  const ClosedLoopRun run = RunClosedLoop(sc, "mht-geoekf-ssd", {}, Dir("replay").string());
  sim::pipeline::SimulateOptions o;
  for (const auto& r : sim::flight::ReadCommands(run.commands_file)) o.commands.push_back(r.command);
  const fs::path replay = Dir("replay_open");
  sim::pipeline::SimulateResolvedToDirectory(sc, o, replay.string());
  ExpectSameSequence(run.sequence_dir, replay);
  // Without the commands the gimbal holds its stare point: other frames.
  const fs::path open = Dir("replay_none");
  sim::pipeline::SimulateResolvedToDirectory(sc, {}, open.string());
  EXPECT_NE(Slurp(fs::path(run.sequence_dir) / "metadata.csv"), Slurp(open / "metadata.csv"));
}

TEST(ClosedLoop, TheCommandPathNeverReadsTheTruth) {
  const scenario::Scenario sc = LoopScenario();
  const fs::path dir = Dir("no_truth");
  const ClosedLoopRun run = RunClosedLoop(sc, "mht-geoekf-ssd", {}, dir.string());
  // The sequence without any truth: no gt/, no events.csv, no scenario; a controller scenario
  // without its entities.
  const fs::path bare = Dir("no_truth_bare");
  fs::create_directories(bare);
  fs::copy(run.sequence_dir, bare, fs::copy_options::recursive);
  fs::remove_all(bare / "gt");
  fs::remove(bare / "events.csv");
  fs::remove(bare / "scenario.resolved.yaml");
  scenario::Scenario controller = sc;
  controller.entities.clear();
  controller.occluders.clear();
  const auto rows = SteerFromSequence(bare.string(), "mht-geoekf-ssd", {}, controller,
                                      ReadDesignation((dir / "designation.json").string()));
  EXPECT_EQ(sim::flight::FormatCommands(rows), Slurp(run.commands_file));
}

TEST(ClosedLoop, GivenThePerfectTrackTheControllerKeepsTheTargetCentred) {
  const ClosedLoopRun oracle = RunClosedLoop(LoopScenario(), kOracle, {}, Dir("oracle").string());
  EXPECT_GE(oracle.metrics.designated_frame, 1);  // the walker's first detection
  EXPECT_LE(oracle.metrics.designated_frame, 3);
  EXPECT_DOUBLE_EQ(oracle.metrics.time_on_target, 1.0);
  EXPECT_EQ(oracle.metrics.lock_losses, 0);
  EXPECT_LT(oracle.metrics.centring_error_px, 4.0);  // a few pixels of 320
  // The zoom brought the walker into the band [20, 40] px.
  EXPECT_GT(oracle.metrics.target_height_px, 17.0);
}

TEST(ClosedLoop, AScenarioInAnotherGimbalModeIsRefused) {
  scenario::Scenario sc = LoopScenario();
  sc.gimbal.mode = scenario::GimbalMode::kStare;
  EXPECT_THROW(RunClosedLoop(sc, "mht-geoekf-ssd", {}, Dir("stare").string()), InputError);
  sim::pipeline::SimulateOptions o;
  o.commands.resize(3);
  EXPECT_THROW(sim::pipeline::SimulateResolvedToDirectory(sc, o, Dir("stare_replay").string()),
               InputError);
}

TEST(ClosedLoop, RunWritesEachConfigurationsSequenceCommandsAndTheLoopMetrics) {
  const fs::path out = Dir("run");
  RunOptions o;
  o.trackers = {"greedy-ekf", "mht-geoekf-ssd"};
  o.quiet = true;
  const RunReport report = RunScenario(LoopScenario(), o, out.string());
  ASSERT_TRUE(report.oracle.has_value());
  std::ifstream in(out / "scores.json");
  const nlohmann::json scores = nlohmann::json::parse(in);
  for (const char* name : {"greedy-ekf", "mht-geoekf-ssd"}) {
    EXPECT_TRUE(fs::is_regular_file(out / "closed_loop" / name / "commands.csv")) << name;
    EXPECT_TRUE(fs::is_regular_file(out / "closed_loop" / name / "sequence" / "seqinfo.ini")) << name;
    const nlohmann::json& cl = scores["configurations"][name]["closed_loop"];
    for (const char* k : {"time_on_target", "centring_error_px", "centring_error_pct",
                          "lock_losses", "relock_time_s", "target_height_px"})
      EXPECT_TRUE(cl.contains(k)) << name << " " << k;
  }
  EXPECT_TRUE(scores["oracle"]["closed_loop"].contains("time_on_target"));
  EXPECT_FALSE(fs::exists(out / "sequence"));
  std::ifstream m(out / kRunManifest);
  for (const auto& f : nlohmann::json::parse(m)["files"])
    EXPECT_TRUE(fs::is_regular_file(out / f.get<std::string>())) << f;
  // The regression baseline holds the loop's time on target beside the scores.
  const nlohmann::json entry = BaselineEntry(report);
  EXPECT_TRUE(entry["mht-geoekf-ssd"].contains("time_on_target"));
}

}  // namespace
}  // namespace skytrack::experiment
