#include "geometry/metadata.h"

#include <random>

#include <gtest/gtest.h>

namespace skytrack::geometry {
namespace {

// A metadata row built from a camera pose gives that pose back.
TEST(CameraFromMetadataTest, ReproducesThePoseTheRowWasBuiltFrom) {
  const LocalFrame frame(47.37, 8.54, 410.0);
  std::mt19937_64 rng(21);
  std::uniform_real_distribution<double> xy(-800, 800), z(100, 600), h(0, 360), p(-10, 10),
      r(-35, 35), az(-179, 179), el(-88, 0), gr(-5, 5), fov(2, 60);
  for (int i = 0; i < 100; ++i) {
    const PlatformAttitude platform{h(rng), p(rng), r(rng)};
    const GimbalAngles gimbal{az(rng), el(rng), gr(rng)};
    CameraPose pose;
    pose.p_WC = {xy(rng), xy(rng), z(rng)};
    pose.R_WC = CameraRotation_WC(platform, gimbal);
    const Intrinsics k = Intrinsics::FromHfov(fov(rng), 1280, 720);

    // Build the row the way the simulator does: angles recovered from the pose.
    FrameMetadata md;
    md.platform_heading_deg = platform.heading_deg;
    md.platform_pitch_deg = platform.pitch_deg;
    md.platform_roll_deg = platform.roll_deg;
    const GimbalAngles rel = GimbalAnglesFromCamera(pose.R_WC, platform);
    md.sensor_relative_azimuth_deg = Wrap360(rel.azimuth_deg);  // MISB range [0, 360)
    md.sensor_relative_elevation_deg = rel.elevation_deg;
    md.sensor_relative_roll_deg = rel.roll_deg;
    const Geodetic g = frame.ToGeodetic(pose.p_WC);
    md.sensor_latitude_deg = g.latitude_deg;
    md.sensor_longitude_deg = g.longitude_deg;
    md.sensor_true_altitude_m = g.altitude_m;
    md.sensor_hfov_deg = k.hfov_deg();
    md.sensor_vfov_deg = k.vfov_deg();

    const PinholeCamera cam = CameraFromMetadata(md, frame, 1280, 720);
    EXPECT_LT((cam.pose().p_WC - pose.p_WC).norm(), 1e-6);
    EXPECT_LT((cam.pose().R_WC - pose.R_WC).norm(), 1e-10);
    EXPECT_NEAR(cam.intrinsics().fx_px, k.fx_px, 1e-8);
    EXPECT_NEAR(cam.intrinsics().vfov_deg(), md.sensor_vfov_deg, 1e-10);
    // And a ground point lands on the same pixel through both cameras.
    const PinholeCamera truth(k, pose);
    const Eigen::Vector3d p_W = pose.p_WC + 300.0 * truth.RayDirection_W({400, 250});
    Eigen::Vector2d a, b;
    ASSERT_TRUE(truth.Project(p_W, &a));
    ASSERT_TRUE(cam.Project(p_W, &b));
    EXPECT_LT((a - b).norm(), 1e-6);
  }
}

}  // namespace
}  // namespace skytrack::geometry
