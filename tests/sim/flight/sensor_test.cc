#include "sim/flight/sensor.h"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "geometry/metadata.h"
#include "sim/flight/flight.h"

namespace skytrack::sim::flight {
namespace {

scenario::Scenario OrbitScenario() {
  scenario::Scenario s;
  s.origin = {47.3769, 8.5417, 408.0};
  s.image = {1280, 720};
  s.frame_rate_hz = 10;
  s.platform.pattern = scenario::FlightPattern::kOrbit;
  s.platform.radius_m = 280;
  s.platform.altitude_m = 220;
  s.platform.airspeed_mps = 24;
  s.platform.wind = {4.0, 200.0};
  s.gimbal.mode = scenario::GimbalMode::kStare;
  s.gimbal.stare_point_m = {15, 10, 0};
  s.gimbal.jitter_deg = 0.3;  // metadata must describe the jittered view exactly
  s.camera.hfov_deg = 25;
  s.camera.zoom = {{3.0, 25.0}, {6.0, 8.0}};
  return s;
}

TEST(SensorTest, TimeStampsCountMicrosecondsFromTheScenarioEpoch) {
  EXPECT_EQ(kScenarioEpochUs, 1704067200000000LL);  // 2024-01-01T00:00:00Z
  EXPECT_EQ(PrecisionTimeStampUs(0), kScenarioEpochUs);
  EXPECT_EQ(PrecisionTimeStampUs(0.1), kScenarioEpochUs + 100000);
  EXPECT_EQ(PrecisionTimeStampUs(12.3456789), kScenarioEpochUs + 12345679);
}

TEST(SensorTest, CameraSitsAtTheAircraftAndLooksAlongTheGimbal) {
  PlatformState p;
  p.p_W = {10, 20, 300};
  p.heading_deg = 90;
  const geometry::PinholeCamera cam = AssembleCamera(p, {0, -90, 0}, 30, 640, 480);
  EXPECT_LT((cam.pose().p_WC - p.p_W).norm(), 1e-12);
  EXPECT_LT((cam.OpticalAxis_W() - Eigen::Vector3d(0, 0, -1)).norm(), 1e-12);
  const geometry::PinholeCamera offset =
      AssembleCamera(p, {0, -90, 0}, 30, 640, 480, Eigen::Vector3d(1, 0, 0.5));
  // Body x = nose = east, body z = down.
  EXPECT_LT((offset.pose().p_WC - Eigen::Vector3d(11, 20, 299.5)).norm(), 1e-12);
}

// Metadata consistent with the view: the frame-centre latitude/longitude projects to the
// image centre and the slant range is the distance from the camera to the frame centre,
// through the camera the tracker rebuilds from the row alone.
TEST(SensorTest, MetadataIsConsistentWithTheView) {
  const scenario::Scenario sc = OrbitScenario();
  const FlightModel model(sc);
  FlightState state = InitialFlightState(model, std::nullopt);
  std::mt19937_64 rng(sc.seed);
  const GroundRayCaster ground = FlatGround();
  for (int frame = 1; frame <= 120; ++frame) {
    if (frame > 1) Step(model, std::nullopt, &state, 1.0 / sc.frame_rate_hz);
    const FrameView view = View(model, state, frame, &rng, ground);
    const FrameMetadata& md = view.metadata;
    EXPECT_EQ(md.frame, frame);
    EXPECT_EQ(md.precision_time_stamp_us, PrecisionTimeStampUs((frame - 1) * 0.1));
    EXPECT_NEAR(md.sensor_hfov_deg, model.zoom.HfovDeg(state.platform.t_s), 1e-9);
    EXPECT_GE(md.platform_heading_deg, 0);
    EXPECT_LT(md.platform_heading_deg, 360);
    EXPECT_GE(md.sensor_relative_azimuth_deg, 0);
    EXPECT_LT(md.sensor_relative_azimuth_deg, 360);
    EXPECT_LT(md.sensor_relative_elevation_deg, 0);
    const geometry::PinholeCamera cam =
        geometry::CameraFromMetadata(md, model.local_frame, sc.image.width_px, sc.image.height_px);
    const Eigen::Vector3d fc = model.local_frame.ToEnu(
        md.frame_center_latitude_deg, md.frame_center_longitude_deg, md.frame_center_elevation_m);
    EXPECT_NEAR(fc.z(), 0.0, 1e-6);  // on the flat ground
    Eigen::Vector2d uv;
    ASSERT_TRUE(cam.Project(fc, &uv));
    EXPECT_LT((uv - Eigen::Vector2d(640, 360)).norm(), 0.5) << "frame " << frame;
    EXPECT_NEAR(md.slant_range_m, (fc - cam.pose().p_WC).norm(), 1e-3);
    EXPECT_NEAR(md.sensor_vfov_deg, cam.intrinsics().vfov_deg(), 1e-9);
    // The rebuilt camera is the simulator's camera.
    EXPECT_LT((cam.pose().p_WC - view.camera.pose().p_WC).norm(), 1e-6);
    EXPECT_LT((cam.pose().R_WC - view.camera.pose().R_WC).norm(), 1e-9);
  }
}

TEST(SensorTest, FrameCentreOnAHeightFieldLiesOnTheTerrain) {
  auto hills = [](double e, double n) { return 6.0 * std::sin(e / 40.0) * std::cos(n / 55.0) + 4; };
  PlatformState p;
  p.p_W = {-200, 50, 250};
  p.heading_deg = 80;
  p.bank_deg = 12;
  const geometry::LocalFrame frame(40, -105, 1600);
  const geometry::GimbalAngles pointing{95, -50, 0};
  const geometry::PinholeCamera cam = AssembleCamera(p, pointing, 20, 800, 600);
  const FrameMetadata md =
      MakeFrameMetadata(3, 0.2, p, pointing, cam, frame, HeightFieldGround(hills));
  const Eigen::Vector3d fc = frame.ToEnu(md.frame_center_latitude_deg,
                                         md.frame_center_longitude_deg, md.frame_center_elevation_m);
  EXPECT_NEAR(fc.z(), hills(fc.x(), fc.y()), 1e-4);
  Eigen::Vector2d uv;
  ASSERT_TRUE(geometry::CameraFromMetadata(md, frame, 800, 600).Project(fc, &uv));
  EXPECT_LT((uv - Eigen::Vector2d(400, 300)).norm(), 0.5);
  EXPECT_NEAR(md.slant_range_m, (fc - p.p_W).norm(), 1e-3);
  EXPECT_NEAR(md.sensor_relative_azimuth_deg, 95, 1e-12);
  EXPECT_NEAR(md.platform_roll_deg, 12, 1e-12);
}

TEST(SensorTest, LookingAboveTheHorizonHasNoFrameCentre) {
  PlatformState p;
  p.p_W = {0, 0, 200};
  const geometry::LocalFrame frame(0, 0, 0);
  const geometry::PinholeCamera cam = AssembleCamera(p, {0, 5, 0}, 20, 800, 600);
  const FrameMetadata md = MakeFrameMetadata(1, 0, p, {0, 5, 0}, cam, frame, FlatGround());
  EXPECT_TRUE(std::isnan(md.slant_range_m));
  EXPECT_TRUE(std::isnan(md.frame_center_latitude_deg));
  EXPECT_NEAR(md.sensor_true_altitude_m, 200, 1e-6);
}

TEST(SensorTest, FlightModelRejectsAnUnknownFollowEntity) {
  scenario::Scenario sc = OrbitScenario();
  sc.gimbal.mode = scenario::GimbalMode::kFollow;
  sc.gimbal.follow_entity = "nobody";
  EXPECT_THROW(FlightModel{sc}, std::invalid_argument);
  scenario::EntitySpec e;
  e.id = "nobody";
  sc.entities.push_back(e);
  EXPECT_EQ(FlightModel(sc).follow_entity_index, 0);
}

// StepToFrame is Step by one frame period with the clock on the frame time exactly: the same
// aircraft and gimbal, while a clock summed from 10 ms sub-steps drifts off (f - 1) / rate.
TEST(SensorTest, StepToFrameKeepsTheClockOnTheFrameTimes) {
  scenario::Scenario sc = OrbitScenario();
  sc.frame_rate_hz = 30;
  const FlightModel model(sc);
  EXPECT_EQ(model.frame_period_s, 1.0 / 30);
  FlightState by_frame = InitialFlightState(model, std::nullopt);
  FlightState by_dt = by_frame;
  bool drifted = false;
  for (int f = 2; f <= 300; ++f) {
    StepToFrame(model, std::nullopt, &by_frame, f);
    Step(model, std::nullopt, &by_dt, model.frame_period_s);
    ASSERT_EQ(by_frame.platform.t_s, (f - 1) * (1.0 / 30)) << "frame " << f;
    EXPECT_EQ(FrameTime_s(model, f), by_frame.platform.t_s);
    EXPECT_EQ(by_frame.gimbal.t_s, by_frame.platform.t_s);
    EXPECT_EQ(by_frame.platform.p_W, by_dt.platform.p_W);
    EXPECT_NEAR(by_frame.gimbal.angles.azimuth_deg, by_dt.gimbal.angles.azimuth_deg, 1e-9);
    drifted = drifted || by_dt.platform.t_s != by_frame.platform.t_s;
  }
  EXPECT_TRUE(drifted) << "the summed clock happened to stay exact; the test shows nothing";
  EXPECT_THROW(StepToFrame(model, std::nullopt, &by_frame, 1), std::invalid_argument);
}

TEST(SensorTest, SameSeedSameMetadata) {
  const scenario::Scenario sc = OrbitScenario();
  const FlightModel model(sc);
  auto run = [&]() {
    FlightState s = InitialFlightState(model, std::nullopt);
    std::mt19937_64 rng(7);
    std::vector<double> out;
    for (int f = 1; f <= 30; ++f) {
      if (f > 1) Step(model, std::nullopt, &s, 0.1);
      const FrameMetadata md = View(model, s, f, &rng, FlatGround()).metadata;
      out.insert(out.end(), {md.sensor_latitude_deg, md.sensor_relative_azimuth_deg,
                             md.frame_center_longitude_deg, md.slant_range_m});
    }
    return out;
  };
  EXPECT_EQ(run(), run());
}

}  // namespace
}  // namespace skytrack::sim::flight
