// Tracker configurations: the registry, the unknown-name message, and RunTracker end to end on
// small written sequences.
#include "tracker/configurations.h"

#include <algorithm>
#include <cmath>
#include <set>

#include <gtest/gtest.h>

#include "core/error.h"
#include "core/mot_io.h"
#include "geometry/geodesy.h"
#include "geometry/metadata.h"
#include "tracker/geo_ekf.h"
#include "test_sequence_util.h"

namespace skytrack::tracker {
namespace {

using testing::Det;
using testing::FreshDir;
using testing::WriteSequence;

TEST(Configurations, TheDocumentedNamesAreRegistered) {
  const auto names = ListConfigurations();
  for (const char* n : {"greedy-ekf", "mht-ekf", "mht-ekf-ssd", "mht-geoekf-ssd"}) {
    EXPECT_NE(std::find(names.begin(), names.end(), n), names.end()) << n;
    EXPECT_FALSE(DescribeConfiguration(n).empty()) << n;
    SequenceInfo info;
    info.image_width_px = 640;
    info.image_height_px = 480;
    EXPECT_NE(MakeTracker(n, info, false), nullptr) << n;
  }
}

TEST(Configurations, TheAssociatorsNameIsTheConfigurationsName) {
  SequenceInfo info;
  info.image_width_px = 640;
  info.image_height_px = 480;
  const auto names = ListConfigurations();
  ASSERT_GE(names.size(), 4u);
  for (const std::string& n : names) {
    if (n.rfind("test-", 0) == 0) continue;  // test-only parts other tests of this binary register
    const auto tracker = MakeTracker(n, info, /*has_metadata=*/true);
    ASSERT_NE(tracker, nullptr) << n;
    EXPECT_EQ(tracker->name(), n);
  }
  // Without metadata mht-geoekf-ssd runs, and says it runs, the pixel EKF.
  EXPECT_EQ(MakeTracker("mht-geoekf-ssd", info, /*has_metadata=*/false)->name(), "mht-ekf-ssd");
}

TEST(Configurations, AnUnknownNameIsAnInputErrorListingTheValidNames) {
  try {
    MakeTracker("mht-ekf-sdd", SequenceInfo{}, false);
    FAIL() << "no error";
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("mht-ekf-sdd"), std::string::npos) << m;
    for (const char* n : {"greedy-ekf", "mht-ekf", "mht-ekf-ssd", "mht-geoekf-ssd"})
      EXPECT_NE(m.find(n), std::string::npos) << m;
  }
  // RunTracker checks the name before touching the sequence.
  EXPECT_THROW(RunTracker("nope", "/does/not/exist"), InputError);
}

// Two targets moving in parallel for 40 frames.
std::vector<Detection> TwoTargets() {
  std::vector<Detection> d;
  for (int f = 1; f <= 40; ++f) {
    d.push_back(Det(f, 100 + 2.0 * f, 100));
    d.push_back(Det(f, 400 - 2.0 * f, 300));
  }
  return d;
}

TEST(Configurations, EachConfigurationTracksTwoTargetsOnAWrittenSequence) {
  const auto dir = WriteSequence(FreshDir(), 40, TwoTargets());
  for (const std::string& n : ListConfigurations()) {
    if (n.rfind("test-", 0) == 0) continue;  // test-only configurations (options_test.cc)
    const TrackerRun run = RunTracker(n, dir.string());
    EXPECT_EQ(run.frames, 40) << n;
    std::set<int> ids;
    for (const TrackBox& t : run.tracks) ids.insert(t.id);
    EXPECT_EQ(ids.size(), 2u) << n;
    EXPECT_GE(run.tracks.size(), 70u) << n;
    EXPECT_EQ(run.stats.count("geo_ekf_fallback_pixel"), n.rfind("mht-geoekf-ssd", 0) == 0 ? 1u : 0u) << n;
    EXPECT_GT(run.tracking_fps(), 0) << n;
  }
}

TEST(Configurations, RunsAreDeterministic) {
  const auto dir = WriteSequence(FreshDir(), 40, TwoTargets());
  const TrackerRun a = RunTracker("mht-ekf-ssd", dir.string());
  const TrackerRun b = RunTracker("mht-ekf-ssd", dir.string());
  ASSERT_EQ(a.tracks.size(), b.tracks.size());
  for (size_t i = 0; i < a.tracks.size(); ++i) {
    EXPECT_EQ(a.tracks[i].id, b.tracks[i].id);
    EXPECT_EQ(a.tracks[i].box.x_px, b.tracks[i].box.x_px);
  }
}

// A sequence with metadata: the aircraft flies east at 25 m/s while the gimbal keeps the origin in
// view and the zoom steps 2x at frame 31; two people walk on the ground. Detections are the
// projections of their boxes.
TEST(Configurations, GeoEkfConfigurationTracksThroughTheMetadataCamera) {
  const auto dir = FreshDir();
  const geometry::LocalFrame origin(47.0, 8.0, 400.0);
  const int kW = 640, kH = 360, kFrames = 60;
  std::vector<FrameMetadata> rows;
  std::vector<Detection> dets;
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
    m.sensor_hfov_deg = f > 30 ? 4 : 8;  // a zoom step
    m.sensor_vfov_deg = m.sensor_hfov_deg * kH / kW;
    m.frame_center_latitude_deg = 47.0;
    m.frame_center_longitude_deg = 8.0;
    m.frame_center_elevation_m = 400.0;
    rows.push_back(m);
    const geometry::PinholeCamera cam = geometry::CameraFromMetadata(m, origin, kW, kH);
    for (const Eigen::Vector3d& target : {Eigen::Vector3d(-4 + 1.4 * t, 0, 0),
                                         Eigen::Vector3d(4, -3 + 1.0 * t, 0)}) {
      Vector6d x;
      x << target.x(), target.y(), 0, 0, 0.5, 1.75;
      Vector4d z;
      ASSERT_TRUE(GeoEkfComparator::Measure(x, 0, cam, &z, nullptr));
      Detection d;
      d.frame = f;
      d.box = FootMeasurementToBox(z);
      dets.push_back(d);
    }
  }
  WriteSequence(dir, kFrames, dets, kW, kH, 10);
  WriteMetadata((dir / "metadata.csv").string(), rows);
  const TrackerRun run = RunTracker("mht-geoekf-ssd", dir.string());
  std::set<int> ids;
  for (const TrackBox& b : run.tracks) ids.insert(b.id);
  EXPECT_EQ(ids.size(), 2u);
  EXPECT_GE(run.tracks.size(), 110u);
  EXPECT_EQ(run.stats.count("geo_ekf_fallback_pixel"), 0u);
  EXPECT_EQ(run.stats.at("geo_ekf_behind_camera"), 0);
  EXPECT_EQ(run.stats.at("geo_ekf_no_metadata_frames"), 0);
  // The same sequence through the pixel EKF: the zoom step looks like a jump and breaks the ids
  // (the associator's; re-acquisition, which joins them again through the metadata camera, off).
  TrackerSetup associator_only;
  associator_only.settings.push_back({"reacquire.enabled", "false", {"test", 0, 0}});
  const TrackerRun pixel = RunTracker("mht-ekf-ssd", dir.string(), nullptr, associator_only);
  std::set<int> pixel_ids;
  for (const TrackBox& b : pixel.tracks) pixel_ids.insert(b.id);
  EXPECT_GT(pixel_ids.size(), 2u);
}

}  // namespace
}  // namespace skytrack::tracker
