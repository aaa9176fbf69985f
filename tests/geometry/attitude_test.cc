#include "geometry/attitude.h"

#include <cmath>
#include <random>

#include <Eigen/LU>
#include <gtest/gtest.h>

namespace skytrack::geometry {
namespace {

Eigen::Vector3d Nose_W(const PlatformAttitude& a) { return BodyRotation_WB(a).col(0); }

TEST(AttitudeTest, HeadingIsClockwiseFromNorth) {
  EXPECT_LT((Nose_W({0, 0, 0}) - Eigen::Vector3d(0, 1, 0)).norm(), 1e-12);   // north
  EXPECT_LT((Nose_W({90, 0, 0}) - Eigen::Vector3d(1, 0, 0)).norm(), 1e-12);  // east
  EXPECT_LT((Nose_W({180, 0, 0}) - Eigen::Vector3d(0, -1, 0)).norm(), 1e-12);
}

TEST(AttitudeTest, PitchUpRaisesTheNoseRollRightLowersTheRightWing) {
  EXPECT_GT(Nose_W({0, 10, 0}).z(), 0.0);
  const Eigen::Matrix3d R_WB = BodyRotation_WB({0, 0, 20});
  EXPECT_LT(R_WB.col(1).z(), 0.0);  // right wing (body y) points below the horizon
  EXPECT_NEAR(R_WB.col(1).z(), -std::sin(20 * M_PI / 180), 1e-12);
}

TEST(AttitudeTest, GimbalAnglesPointTheOpticalAxis) {
  const PlatformAttitude level{0, 0, 0};
  // Zero angles: along the nose (north); camera x (image right) = right wing (east).
  Eigen::Matrix3d R = CameraRotation_WC(level, {0, 0, 0});
  EXPECT_LT((R.col(2) - Eigen::Vector3d(0, 1, 0)).norm(), 1e-12);
  EXPECT_LT((R.col(0) - Eigen::Vector3d(1, 0, 0)).norm(), 1e-12);
  EXPECT_LT((R.col(1) - Eigen::Vector3d(0, 0, -1)).norm(), 1e-12);  // image down = world down
  // Azimuth 90: off the right wing (east). Elevation -90: straight down.
  R = CameraRotation_WC(level, {90, 0, 0});
  EXPECT_LT((R.col(2) - Eigen::Vector3d(1, 0, 0)).norm(), 1e-12);
  R = CameraRotation_WC(level, {0, -90, 0});
  EXPECT_LT((R.col(2) - Eigen::Vector3d(0, 0, -1)).norm(), 1e-12);
  // Elevation -30: 30 degrees below the horizon.
  R = CameraRotation_WC(level, {0, -30, 0});
  EXPECT_NEAR(R.col(2).z(), -0.5, 1e-12);
  // Roll +10 about the line of sight, clockwise seen from behind: image right tips down.
  R = CameraRotation_WC(level, {0, 0, 10});
  EXPECT_NEAR(R.col(0).z(), -std::sin(10 * M_PI / 180), 1e-12);
}

TEST(AttitudeTest, PlatformAnglesRoundTrip) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> h(0, 360), p(-80, 80), r(-179, 179);
  for (int i = 0; i < 200; ++i) {
    const PlatformAttitude a{h(rng), p(rng), r(rng)};
    const PlatformAttitude b = PlatformAttitudeFromBody(BodyRotation_WB(a));
    EXPECT_NEAR(b.heading_deg, a.heading_deg, 1e-9);
    EXPECT_NEAR(b.pitch_deg, a.pitch_deg, 1e-9);
    EXPECT_NEAR(b.roll_deg, a.roll_deg, 1e-9);
  }
}

// angles -> R_WC -> angles, for random platform and gimbal angles away from gimbal lock.
TEST(AttitudeTest, GimbalAnglesRoundTripThroughCameraRotation) {
  std::mt19937_64 rng(9);
  std::uniform_real_distribution<double> h(0, 360), p(-15, 15), r(-40, 40), az(-179, 179),
      el(-89, 29), gr(-20, 20);
  for (int i = 0; i < 500; ++i) {
    const PlatformAttitude platform{h(rng), p(rng), r(rng)};
    const GimbalAngles g{az(rng), el(rng), gr(rng)};
    const Eigen::Matrix3d R_WC = CameraRotation_WC(platform, g);
    EXPECT_LT((R_WC.transpose() * R_WC - Eigen::Matrix3d::Identity()).norm(), 1e-12);
    EXPECT_NEAR(R_WC.determinant(), 1.0, 1e-12);
    const GimbalAngles back = GimbalAnglesFromCamera(R_WC, platform);
    EXPECT_NEAR(back.azimuth_deg, g.azimuth_deg, 1e-8);
    EXPECT_NEAR(back.elevation_deg, g.elevation_deg, 1e-8);
    EXPECT_NEAR(back.roll_deg, g.roll_deg, 1e-8);
  }
}

TEST(AttitudeTest, GimbalLockStillReproducesTheRotation) {
  const PlatformAttitude platform{123, 3, -25};
  const GimbalAngles nadir{40, -90, 15};
  const Eigen::Matrix3d R_WC = CameraRotation_WC(platform, nadir);
  const GimbalAngles back = GimbalAnglesFromCamera(R_WC, platform);
  EXPECT_NEAR(back.elevation_deg, -90, 1e-6);
  EXPECT_LT((CameraRotation_WC(platform, back) - R_WC).norm(), 1e-9);
}

TEST(AttitudeTest, WrapAngles) {
  EXPECT_DOUBLE_EQ(Wrap360(-90), 270);
  EXPECT_DOUBLE_EQ(Wrap360(720), 0);
  EXPECT_DOUBLE_EQ(Wrap180(270), -90);
  EXPECT_DOUBLE_EQ(Wrap180(180), 180);
  EXPECT_DOUBLE_EQ(Wrap180(-180), 180);
  EXPECT_GE(Wrap360(-1e-18), 0.0);
  EXPECT_LT(Wrap360(-1e-18), 360.0);
  EXPECT_FALSE(std::signbit(Wrap360(-0.0)));
  EXPECT_FALSE(std::signbit(Wrap180(-0.0)));
}

}  // namespace
}  // namespace skytrack::geometry
