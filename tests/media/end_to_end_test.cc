// The way to run skytrack on a real flight's recording (docs/stanag4609.md), end to end on a
// simulated one: export the sequence to .ts, import it (frames and KLV only: no truth), detect
// with the motion detector, track with mht-geoekf-ssd, score against the original truth.
#include <filesystem>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "core/mot_io.h"
#include "detect/detect.h"
#include "eval/evaluate.h"
#include "media/stanag4609.h"
#include "scenario/load.h"
#include "sim/pipeline/simulator.h"
#include "tracker/run.h"

namespace skytrack::media {
namespace {
namespace fs = std::filesystem;

TEST(RealRecordingPath, ExportImportDetectTrackAndScoreAgainstTheOriginalTruth) {
  const fs::path root = fs::path(::testing::TempDir()) / "skytrack_media_e2e";
  fs::remove_all(root);
  const std::string text =
      "origin: {latitude_deg: 51.2, longitude_deg: -1.5, altitude_m: 120}\n"
      "seed: 402\nframe_rate_hz: 5\nframe_count: 40\n"
      "image: {width_px: 640, height_px: 360}\n"
      "terrain: {kind: flat, size_m: [1000, 1000]}\n"
      "entities:\n"
      "  - {id: w1, appearance: {shirt: [0.8, 0.2, 0.2]}, speed_mps: 1.4, waypoints: [{position_m: [-15, 0]}, {position_m: [20, 0]}]}\n"
      "  - {id: w2, appearance: {shirt: [0.2, 0.3, 0.8]}, speed_mps: 1.2, waypoints: [{position_m: [8, -12]}, {position_m: [-8, 12]}]}\n"
      "platform: {pattern: orbit, centre_m: [0, 0], radius_m: 350, altitude_m: 250, airspeed_mps: 22}\n"
      "gimbal: {mode: stare, stare_point_m: [0, 0, 0]}\n"
      "camera: {hfov_deg: 4.5}\n";
  const scenario::Scenario sc = scenario::ParseScenario(text, "e2e.yaml", SKYTRACK_SCENARIOS_DIR);
  const fs::path original = root / "original";
  sim::pipeline::SimulateToDirectory(sc, {}, original.string());

  const fs::path ts = root / "flight.ts";
  ExportSequence(original.string(), ts.string());
  const fs::path flight = root / "flight";
  const ImportSummary imported = ImportFile(ts.string(), flight.string());
  ASSERT_EQ(imported.frames, 40);
  ASSERT_FALSE(fs::exists(flight / "gt"));

  // Detect from the imported pixels and telemetry alone.
  const SequenceInfo info = ReadSequenceInfo((flight / "seqinfo.ini").string());
  const auto md = ReadMetadata((flight / "metadata.csv").string());
  detect::MotionDetector motion({}, info.image_width_px, info.image_height_px);
  std::vector<Detection> det;
  for (int k = 1; k <= info.length_frames; ++k) {
    char name[32];
    std::snprintf(name, sizeof name, "img1/%06d.jpg", k);
    const auto d = motion.Detect(k, cv::imread((flight / name).string()), &md[size_t(k - 1)]);
    det.insert(det.end(), d.begin(), d.end());
  }
  fs::create_directories(flight / "det");
  WriteDetections((flight / "det" / "det.txt").string(), det);
  const tracker::TrackerRun run = tracker::RunTracker("mht-geoekf-ssd", flight.string());

  eval::SequenceInput in;
  in.name = "flight";
  in.gt = ReadGroundTruth((original / "gt" / "gt.txt").string());
  in.tracks = run.tracks;
  const eval::SequenceMetrics m = eval::EvaluateSequence(in);
  // Two walkers tracked through the whole round trip (the first 6 frames have no detection).
  EXPECT_GT(m.hota.HOTA(), 0.4);
  EXPECT_GT(m.identity.idf1, 0.5);
  EXPECT_LE(m.clear.idsw, 2);
}

}  // namespace
}  // namespace skytrack::media
