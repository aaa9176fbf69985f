// Every named configuration gives, on a fixed synthetic sequence (images, detections with jitter,
// misses and clutter, metadata.csv), exactly the track rows recorded in tests/tracker/data/golden/
// by the code before the shared gate-and-score step (hypothesiser.h) and the configurations
// built from parts: the refactorings changed no output. The sequence is generated from integer
// hashes only (no std:: distributions), so every compiler and standard library draws the same.
// Set SKYTRACK_WRITE_GOLDEN=DIR to write the files instead (only on purpose, with a reason). The
// files were written with this test's sequence by the code of commit 73aca2a; only column 8 was
// rewritten since, from -1 to the track class, when the tracker began writing it (every other
// column compared equal).
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "core/mot_io.h"
#include "geometry/geodesy.h"
#include "geometry/metadata.h"
#include "tracker/configurations.h"
#include "tracker/geo_ekf.h"
#include "test_sequence_util.h"

#ifndef SKYTRACK_SOURCE_DIR
#error "SKYTRACK_SOURCE_DIR must be defined"
#endif

namespace skytrack::tracker {
namespace {

namespace fs = std::filesystem;

// splitmix64: a fixed, portable hash of (a, b, c) to [0, 1).
double Unit(uint64_t a, uint64_t b, uint64_t c) {
  uint64_t z = a * 0x9E3779B97F4A7C15ull ^ (b + 0x632BE59BD9B4E019ull) * 0xBF58476D1CE4E5B9ull ^
               (c + 0x85EBCA77C2B2AE63ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  z ^= z >> 31;
  return static_cast<double>(z >> 11) / 9007199254740992.0;
}

constexpr int kW = 480, kH = 360, kFrames = 50;

// Four people on the ground, two of them crossing, seen from an aircraft flying east with the
// gimbal on the origin and a zoom step at frame 26; detections are their projected boxes with
// jitter, a miss now and then and two clutter boxes per frame; each person has its own colours
// in the images.
fs::path WriteGoldenSequence(const fs::path& dir) {
  const geometry::LocalFrame origin(47.0, 8.0, 400.0);
  std::vector<FrameMetadata> rows;
  std::vector<Detection> dets;
  fs::create_directories(dir / "img1");
  const double ground[4][4] = {{-5, 0, 1.4, 0}, {5, 1.0, -1.4, 0}, {0, -15, 0, 1.0}, {15, 12, 0.3, -0.6}};
  const cv::Vec3b colour[4] = {{40, 40, 200}, {200, 60, 40}, {60, 200, 60}, {180, 180, 40}};
  for (int f = 1; f <= kFrames; ++f) {
    const double t = (f - 1) / 10.0;
    const Eigen::Vector3d p(-60 + 25 * t, -400, 300);
    FrameMetadata m;
    m.frame = f;
    const geometry::Geodetic g = origin.ToGeodetic(p);
    m.sensor_latitude_deg = g.latitude_deg;
    m.sensor_longitude_deg = g.longitude_deg;
    m.sensor_true_altitude_m = g.altitude_m;
    const Eigen::Vector3d los = -p;
    m.sensor_relative_azimuth_deg = std::atan2(los.x(), los.y()) * 180 / M_PI;
    m.sensor_relative_elevation_deg = std::atan2(los.z(), std::hypot(los.x(), los.y())) * 180 / M_PI;
    m.sensor_hfov_deg = f > 25 ? 5 : 8;
    m.sensor_vfov_deg = m.sensor_hfov_deg * kH / kW;
    m.frame_center_latitude_deg = 47.0;
    m.frame_center_longitude_deg = 8.0;
    m.frame_center_elevation_m = 400.0;
    rows.push_back(m);
    const geometry::PinholeCamera cam = geometry::CameraFromMetadata(m, origin, kW, kH);
    // Background: hashed grey noise.
    cv::Mat image(kH, kW, CV_8UC3);
    for (int y = 0; y < kH; ++y)
      for (int x = 0; x < kW; ++x) {
        const auto v = static_cast<uchar>(90 + 60 * Unit(f, y, x));
        image.at<cv::Vec3b>(y, x) = {v, v, v};
      }
    for (int i = 0; i < 4; ++i) {
      Vector6d x;
      x << ground[i][0] + ground[i][2] * t, ground[i][1] + ground[i][3] * t, 0, 0, 0.6, 1.8;
      Vector4d z;
      if (!GeoEkfComparator::Measure(x, 0, cam, &z, nullptr)) continue;
      BoundingBox b = FootMeasurementToBox(z);
      // The person in the image: an upper and a lower colour block.
      for (int yy = std::max(0, static_cast<int>(b.y_px)); yy < std::min(kH, static_cast<int>(b.y_px + b.h_px)); ++yy)
        for (int xx = std::max(0, static_cast<int>(b.x_px)); xx < std::min(kW, static_cast<int>(b.x_px + b.w_px)); ++xx) {
          const bool upper = yy < b.y_px + 0.45 * b.h_px;
          const cv::Vec3b c = upper ? colour[i] : cv::Vec3b(colour[i][1], colour[i][2], colour[i][0]);
          image.at<cv::Vec3b>(yy, xx) = c;
        }
      if (Unit(f, i, 7) < 0.1) continue;  // missed detection
      Detection d;
      d.frame = f;
      d.box = {b.x_px + 2 * (Unit(f, i, 1) - 0.5), b.y_px + 2 * (Unit(f, i, 2) - 0.5),
               b.w_px * (0.95 + 0.1 * Unit(f, i, 3)), b.h_px * (0.95 + 0.1 * Unit(f, i, 4))};
      d.score = 0.5 + 0.5 * Unit(f, i, 5);
      dets.push_back(d);
    }
    for (int k = 0; k < 2; ++k) {
      Detection d;
      d.frame = f;
      const double h = 8 + 20 * Unit(f, 10 + k, 1);
      d.box = {10 + (kW - 40) * Unit(f, 10 + k, 2), 10 + (kH - 40) * Unit(f, 10 + k, 3), 0.4 * h, h};
      d.score = 0.3;
      dets.push_back(d);
    }
    char name[32];
    std::snprintf(name, sizeof name, "%06d.png", f);
    cv::imwrite((dir / "img1" / name).string(), image);
  }
  testing::WriteSequence(dir, kFrames, dets, kW, kH, 10);
  WriteMetadata((dir / "metadata.csv").string(), rows);
  return dir;
}

// The MHT options the rows were recorded with, where the defaults changed since: tracks ended
// after 15 misses (now 20) and only the detection rows were output (now also the bridged missed
// frames), unless `bridged`; without the re-acquisition stage that came later (the rows are
// the associators'); and with a P_D that does not depend on the target's size (now
// mht.detection_half_area_px2 = 150).
TrackerSetup RecordedMhtOptions(bool bridged = false) {
  TrackerSetup setup;
  setup.settings.push_back({"reacquire.enabled", "false", {"golden_tracks_test", 0, 0}});
  setup.settings.push_back({"mht.detection_half_area_px2", "0", {"golden_tracks_test", 0, 0}});
  setup.settings.push_back({"mht.max_consecutive_misses", "15", {"golden_tracks_test", 0, 0}});
  if (!bridged)
    setup.settings.push_back({"mht.output_missed_frames", "false", {"golden_tracks_test", 0, 0}});
  setup.skip_absent_parts = true;
  return setup;
}

std::string TrackText(const std::vector<TrackBox>& rows) {
  std::ostringstream s;
  WriteTracks(s, rows);
  return s.str();
}

std::string ReadText(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(GoldenTracks, EveryNamedConfigurationGivesTheRecordedRows) {
  const fs::path dir = WriteGoldenSequence(testing::FreshDir() / "seq");
  const fs::path golden = fs::path(SKYTRACK_SOURCE_DIR) / "tests" / "tracker" / "data" / "golden";
  const char* write = std::getenv("SKYTRACK_WRITE_GOLDEN");
  for (const char* name : {"greedy-ekf", "mht-ekf", "mht-ekf-ssd", "mht-geoekf-ssd"}) {
    const TrackerRun run = RunTracker(name, dir.string(), nullptr, RecordedMhtOptions());
    if (run.stats.count("mwis_fallbacks")) {
      EXPECT_EQ(run.stats.at("mwis_fallbacks"), 0) << name;
    }
    const std::string text = TrackText(run.tracks);
    if (write) {
      std::ofstream(fs::path(write) / (std::string(name) + ".txt"), std::ios::binary) << text;
      continue;
    }
    ASSERT_GT(run.tracks.size(), 50u) << name;
    EXPECT_EQ(text, ReadText(golden / (std::string(name) + ".txt"))) << name;
  }
}

// The MHT's bridged missed frames (confidence 0) only add rows: with them, the rows with a
// detection are the recorded ones.
TEST(GoldenTracks, BridgedMissedFramesOnlyAddRows) {
  const fs::path dir = WriteGoldenSequence(testing::FreshDir() / "seq");
  const fs::path golden = fs::path(SKYTRACK_SOURCE_DIR) / "tests" / "tracker" / "data" / "golden";
  for (const char* name : {"mht-ekf", "mht-ekf-ssd", "mht-geoekf-ssd"}) {
    const TrackerRun run = RunTracker(name, dir.string(), nullptr, RecordedMhtOptions(true));
    std::vector<TrackBox> detected;
    for (const TrackBox& r : run.tracks) {
      if (r.confidence != 0.0) detected.push_back(r);
    }
    EXPECT_GT(run.tracks.size(), detected.size()) << name;
    EXPECT_EQ(TrackText(detected), ReadText(golden / (std::string(name) + ".txt"))) << name;
  }
}

// Without metadata.csv mht-geoekf-ssd is mht-ekf-ssd (the documented fallback), row for row.
TEST(GoldenTracks, GeoEkfWithoutMetadataGivesThePixelEkfRows) {
  const fs::path dir = WriteGoldenSequence(testing::FreshDir() / "seq");
  fs::remove(dir / "metadata.csv");
  const TrackerRun geo = RunTracker("mht-geoekf-ssd", dir.string(), nullptr, RecordedMhtOptions());
  EXPECT_EQ(geo.stats.at("geo_ekf_fallback_pixel"), 1);
  const fs::path golden = fs::path(SKYTRACK_SOURCE_DIR) / "tests" / "tracker" / "data" / "golden";
  EXPECT_EQ(TrackText(geo.tracks), ReadText(golden / "mht-ekf-ssd.txt"));
}

}  // namespace
}  // namespace skytrack::tracker
