// Detectors that read the pixels (detect/detect.h): the motion detector on an orbiting camera
// meets its goal on moving people of 15-60 px; it needs the telemetry; HOG finds large people;
// the score counts what it should.
#include "detect/detect.h"

#include <filesystem>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/mot_io.h"
#include "scenario/load.h"
#include "sim/pipeline/simulator.h"

namespace skytrack::detect {
namespace {
namespace fs = std::filesystem;

// Four people walking and running across a square, an aircraft orbiting at 350 m, 250 m up.
scenario::Scenario Walkers(double hfov_deg, int frames, const std::string& stare = "[0, 0, 0]",
                           const std::string& size = "{width_px: 640, height_px: 360}") {
  const std::string text =
      "origin: {latitude_deg: 51.2, longitude_deg: -1.5, altitude_m: 120}\n"
      "seed: 401\nframe_rate_hz: 5\nframe_count: " + std::to_string(frames) + "\n"
      "image: " + size + "\n"
      "terrain: {kind: flat, size_m: [1000, 1000]}\n"
      "entities:\n"
      "  - {id: w1, appearance: {shirt: [0.8, 0.2, 0.2]}, speed_mps: 1.4, waypoints: [{position_m: [-20, 0]}, {position_m: [20, 0]}]}\n"
      "  - {id: w2, appearance: {shirt: [0.2, 0.3, 0.8]}, speed_mps: 1.2, waypoints: [{position_m: [10, -15]}, {position_m: [-10, 15]}]}\n"
      "  - {id: w3, appearance: {shirt: [0.9, 0.9, 0.9]}, speed_mps: 1.5, waypoints: [{position_m: [0, 12]}, {position_m: [25, 12]}]}\n"
      "  - {id: w4, kind: runner, appearance: {shirt: [0.1, 0.1, 0.1]}, speed_mps: 3.0, waypoints: [{position_m: [-25, -8]}, {position_m: [30, -8]}]}\n"
      "platform: {pattern: orbit, centre_m: [0, 0], radius_m: 350, altitude_m: 250, airspeed_mps: 22}\n"
      "gimbal: {mode: stare, stare_point_m: " + stare + "}\n"
      "camera: {hfov_deg: " + std::to_string(hfov_deg) + "}\n";
  return scenario::ParseScenario(text, "walkers.yaml", SKYTRACK_SCENARIOS_DIR);
}

struct Result {
  std::vector<Detection> det;
  std::vector<GroundTruthBox> gt;
};

Result Detect(const scenario::Scenario& sc, bool hog, bool with_metadata = true) {
  Result r;
  MotionDetector motion({}, sc.image.width_px, sc.image.height_px);
  sim::pipeline::SimulateOptions o;
  o.write_images = false;
  o.render_colour = true;
  o.on_frame = [&](const sim::pipeline::SimFrame& f) {
    cv::Mat bgr;
    cv::cvtColor(f.rgb, bgr, cv::COLOR_RGB2BGR);
    const auto d = hog ? DetectHog(f.frame, bgr, {}) : motion.Detect(f.frame, bgr, with_metadata ? &f.metadata : nullptr);
    r.det.insert(r.det.end(), d.begin(), d.end());
    r.gt.insert(r.gt.end(), f.gt.begin(), f.gt.end());
  };
  const fs::path dir = fs::path(::testing::TempDir()) / "skytrack_detect_run";
  sim::pipeline::SimulateToDirectory(sc, o, dir.string());
  return r;
}

TEST(MotionDetector, FindsMovingPeopleOf15To60PixelsFromAnOrbitingCamera) {
  const Result r = Detect(Walkers(4.5, 30), false);
  const DetectionScore s = ScoreDetections(r.det, r.gt);
  // Bands [15, 30) and [30, 60) px: the goal (recall >= 0.7 at precision >= 0.7); the first
  // 2 x 3 frames have no pair of earlier frames to compare with, so recall is at most 0.8 here.
  for (int b : {1, 2}) {
    if (s.bands[size_t(b)].gt == 0) continue;
    EXPECT_GE(s.bands[size_t(b)].recall(), 0.7) << b;
    EXPECT_GE(s.bands[size_t(b)].precision(), 0.7) << b;
  }
  EXPECT_GT(s.bands[1].gt + s.bands[2].gt, 60);
}

TEST(MotionDetector, WithoutTheTelemetryItDetectsNothing) {
  EXPECT_TRUE(Detect(Walkers(4.5, 10), false, false).det.empty());
}

TEST(HogDetector, FindsLargePeople) {
  const Result r = Detect(Walkers(2.2, 60, "[0, 0, 0]", "{width_px: 1280, height_px: 720}"), true);
  const DetectionScore s = ScoreDetections(r.det, r.gt);
  ASSERT_GT(s.bands[3].gt, 0);  // people of 60 px and more
  EXPECT_GE(s.bands[3].recall(), 0.2);  // measured 0.29 here: HOG is trained on upright pedestrians, not oblique views
  EXPECT_GE(s.bands[4].precision(), 0.7);
}

TEST(ScoreDetections, CountsMatchesPerHeightBandOneToOne) {
  std::vector<GroundTruthBox> gt = {{1, 1, {0, 0, 10, 20}}, {1, 2, {100, 0, 20, 40}}};
  std::vector<Detection> det = {{1, {1, 1, 10, 20}, 0.9, 1}, {1, {1, 2, 10, 20}, 0.9, 1},
                                {1, {300, 300, 5, 5}, 0.5, 1}};
  const DetectionScore s = ScoreDetections(det, gt);
  EXPECT_EQ(s.bands[1].gt, 1);          // the 20 px box
  EXPECT_EQ(s.bands[1].gt_matched, 1);
  EXPECT_EQ(s.bands[1].det, 2);         // its match and the duplicate
  EXPECT_EQ(s.bands[1].det_matched, 1);
  EXPECT_EQ(s.bands[2].gt_matched, 0);  // the 40 px box: missed
  EXPECT_EQ(s.bands[0].det, 1);         // the 5 px false alarm
  EXPECT_DOUBLE_EQ(s.bands[4].recall(), 0.5);
  EXPECT_DOUBLE_EQ(s.bands[4].precision(), 1.0 / 3);
}

}  // namespace
}  // namespace skytrack::detect
