#include "sim/flight/gimbal.h"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "sim/flight/platform.h"
#include "tests/sim/flight/gimbal_inputs.h"
#include "sim/flight/sensor.h"

namespace skytrack::sim::flight {
namespace {

using test_support::LevelNorthAt;

scenario::GimbalSpec ScriptSpec() {
  scenario::GimbalSpec g;
  g.mode = scenario::GimbalMode::kScripted;
  g.script = {{0.0, 0.0, -30.0, 0.0, std::nullopt}, {1.0, 0.0, -30.0, 0.0, std::nullopt},
              {1.1, 90.0, -80.0, 10.0, std::nullopt}};
  g.slew_rate_dps = 40;
  return g;
}

TEST(GimbalTest, ScriptedAnglesInterpolateAndHold) {
  const GimbalModel m = GimbalModel::FromSpec(ScriptSpec());
  const geometry::GimbalAngles mid = ScriptedAngles(m, LevelNorthAt(1.05, {0, 0, 200}));
  EXPECT_NEAR(mid.azimuth_deg, 45, 1e-9);
  EXPECT_NEAR(mid.elevation_deg, -55, 1e-9);
  EXPECT_NEAR(mid.roll_deg, 5, 1e-9);
  EXPECT_NEAR(ScriptedAngles(m, LevelNorthAt(-5, {0, 0, 200})).elevation_deg, -30, 1e-12);
  EXPECT_NEAR(ScriptedAngles(m, LevelNorthAt(50, {0, 0, 200})).azimuth_deg, 90, 1e-12);
}

TEST(GimbalTest, SlewRateIsRespectedOnEveryAxis) {
  const GimbalModel m = GimbalModel::FromSpec(ScriptSpec());
  const Eigen::Vector3d p(0, 0, 200);
  GimbalState s = InitialGimbalState(m, LevelNorthAt(0, p));
  EXPECT_NEAR(s.angles.elevation_deg, -30, 1e-12);
  const double dt = 0.05;
  double reached_pan_s = -1;
  for (int k = 1; k <= 100; ++k) {
    const geometry::GimbalAngles before = s.angles;
    Step(m, LevelNorthAt(k * dt, p), &s, dt);
    EXPECT_LE(std::abs(s.angles.azimuth_deg - before.azimuth_deg), 40 * dt + 1e-9);
    EXPECT_LE(std::abs(s.angles.elevation_deg - before.elevation_deg), 40 * dt + 1e-9);
    EXPECT_LE(std::abs(s.angles.roll_deg - before.roll_deg), 40 * dt + 1e-9);
    if (reached_pan_s < 0 && std::abs(s.angles.azimuth_deg - 90) < 1e-9) reached_pan_s = k * dt;
  }
  // 90 degrees at 40 deg/s after the script jumps at t = 1 s: about 3.25 s.
  EXPECT_NEAR(reached_pan_s, 1.0 + 90.0 / 40.0, 0.15);
  EXPECT_NEAR(s.angles.elevation_deg, -80, 1e-9);
  EXPECT_NEAR(s.angles.roll_deg, 10, 1e-9);
}

TEST(GimbalTest, StareAnglesAreClampedToTheLimits) {
  scenario::GimbalSpec spec;
  spec.mode = scenario::GimbalMode::kStare;
  spec.pan_min_deg = -90;
  spec.pan_max_deg = 90;
  spec.tilt_min_deg = -80;
  spec.tilt_max_deg = -10;
  spec.stare_point_m = {-100, -100, 0};  // behind-left of a north-flying aircraft: pan -135
  const GimbalModel m = GimbalModel::FromSpec(spec);
  GimbalState s = InitialGimbalState(m, LevelNorthAt(0, {0, 0, 100}));
  EXPECT_NEAR(s.angles.azimuth_deg, -90, 1e-9);
  // Straight below: tilt -90 wanted, clamped at -80.
  spec.stare_point_m = {0, 0, 0};
  const GimbalModel below = GimbalModel::FromSpec(spec);
  s = InitialGimbalState(below, LevelNorthAt(0, {0, 0, 100}));
  EXPECT_NEAR(s.angles.elevation_deg, -80, 1e-9);
  // Slewing from pan +80 towards a target at pan -135 never crosses the +-90 limits (it goes
  // through 0, the long way allowed by the limits, and stops at -90).
  spec.stare_point_m = {-100, -100, 0};
  const GimbalModel m2 = GimbalModel::FromSpec(spec);
  s.angles = {80, -45, 0};
  for (int k = 1; k <= 100; ++k) {
    Step(m2, LevelNorthAt(0.1 * k, {0, 0, 100}), &s, 0.1);
    EXPECT_GE(s.angles.azimuth_deg, -90 - 1e-9);
    EXPECT_LE(s.angles.azimuth_deg, 90 + 1e-9);
  }
  EXPECT_NEAR(s.angles.azimuth_deg, -90, 1e-9);
}

TEST(GimbalTest, FullTurnPanSlewsTheShortWayAcrossTheSeam) {
  scenario::GimbalSpec spec;
  spec.mode = scenario::GimbalMode::kStare;
  spec.stare_point_m = {-10, -100, 0};  // almost straight behind, slightly left: pan ~ -174
  spec.slew_rate_dps = 10;
  const GimbalModel m = GimbalModel::FromSpec(spec);
  GimbalState s = InitialGimbalState(m, LevelNorthAt(0, {0, 0, 100}));
  s.angles.azimuth_deg = 175;  // behind-right
  Step(m, LevelNorthAt(0.1, {0, 0, 100}), &s, 0.1);
  // Short way: 175 -> 176 (through 180), not back through 0.
  EXPECT_NEAR(s.angles.azimuth_deg, 176, 1e-9);
  for (int k = 2; k < 30; ++k) Step(m, LevelNorthAt(0.1 * k, {0, 0, 100}), &s, 0.1);
  EXPECT_NEAR(s.angles.azimuth_deg, std::atan2(-10, -100) * 180 / M_PI, 1e-9);
}

// Orbiting aircraft staring at a ground point: once settled the point stays within 1 px of the
// image centre (no jitter), through the aircraft's bank and the gimbal's slew-rate limit.
TEST(GimbalTest, StareKeepsThePointAtTheImageCentre) {
  scenario::PlatformSpec ps;
  ps.pattern = scenario::FlightPattern::kOrbit;
  ps.centre_m = {0, 0};
  ps.radius_m = 300;
  ps.airspeed_mps = 25;
  ps.altitude_m = 250;
  ps.wind.speed_mps = 5;
  ps.wind.from_deg = 300;
  const PlatformModel pm = PlatformModel::FromSpec(ps);
  scenario::GimbalSpec gs;
  gs.mode = scenario::GimbalMode::kStare;
  gs.stare_point_m = {40, -25, 0};
  gs.slew_rate_dps = 30;
  const GimbalModel gm = GimbalModel::FromSpec(gs);
  PlatformState p = InitialPlatformState(pm);
  auto inputs = [&](const PlatformState& ps_now) {
    GimbalInputs in;
    in.t_s = ps_now.t_s;
    in.R_WB = geometry::BodyRotation_WB(AttitudeOf(ps_now));
    in.p_WC = ps_now.p_W;
    return in;
  };
  GimbalState g = InitialGimbalState(gm, inputs(p));
  g.angles = {0, -10, 0};  // start off target: it must slew there
  double max_px = 0;
  for (int k = 1; k <= 900; ++k) {
    Step(pm, &p, 0.1);
    Step(gm, inputs(p), &g, 0.1);
    if (p.t_s < 10) continue;
    const geometry::PinholeCamera cam = AssembleCamera(p, g.angles, 5.0, 1280, 720);
    Eigen::Vector2d uv;
    ASSERT_TRUE(cam.Project({40, -25, 0}, &uv));
    max_px = std::max(max_px, (uv - Eigen::Vector2d(640, 360)).norm());
  }
  EXPECT_LT(max_px, 1.0);
}

TEST(GimbalTest, FollowAimLagsAMovingTargetByVelocityTimesLag) {
  scenario::GimbalSpec spec;
  spec.mode = scenario::GimbalMode::kFollow;
  spec.follow_entity = "walker";
  spec.follow_lag_s = 0.5;
  const GimbalModel m = GimbalModel::FromSpec(spec);
  const Eigen::Vector3d p(0, -200, 200);
  const Eigen::Vector3d v(1.4, 0, 0);
  GimbalInputs in = LevelNorthAt(0, p);
  in.follow_target_W = Eigen::Vector3d::Zero();
  GimbalState s = InitialGimbalState(m, in);
  EXPECT_LT(s.aim_W.norm(), 1e-12);
  const double dt = 0.1;
  for (int k = 1; k <= 100; ++k) {
    in = LevelNorthAt(k * dt, p);
    in.follow_target_W = v * (k * dt);
    Step(m, in, &s, dt);
  }
  // First-order lag of a ramp: steady-state offset v * lag, behind the target.
  const Eigen::Vector3d lag_W = *in.follow_target_W - s.aim_W;
  EXPECT_NEAR(lag_W.x(), 1.4 * 0.5, 1e-6);
  EXPECT_NEAR(lag_W.y(), 0.0, 1e-12);
  // The camera points at the aim point, not at the target.
  const geometry::GimbalAngles want = DesiredAngles(m, in, s.aim_W);
  EXPECT_NEAR(s.angles.azimuth_deg, want.azimuth_deg, 1e-9);
  EXPECT_NEAR(s.angles.elevation_deg, want.elevation_deg, 1e-9);
}

TEST(GimbalTest, FollowWithoutTargetHoldsItsAngles) {
  scenario::GimbalSpec spec;
  spec.mode = scenario::GimbalMode::kFollow;
  spec.follow_entity = "late";
  const GimbalModel m = GimbalModel::FromSpec(spec);
  GimbalState s = InitialGimbalState(m, LevelNorthAt(0, {0, 0, 100}));
  EXPECT_FALSE(s.aim_valid);
  EXPECT_NEAR(s.angles.elevation_deg, -90, 1e-12);
  const geometry::GimbalAngles before = s.angles;
  Step(m, LevelNorthAt(0.1, {0, 0, 100}), &s, 0.1);
  EXPECT_EQ(s.angles.azimuth_deg, before.azimuth_deg);
  EXPECT_EQ(s.angles.elevation_deg, before.elevation_deg);
}

TEST(GimbalTest, JitterIsSeededAndHasTheConfiguredSpread) {
  scenario::GimbalSpec spec = ScriptSpec();
  spec.jitter_deg = 0.2;
  const GimbalModel m = GimbalModel::FromSpec(spec);
  GimbalState s;
  s.angles = {10, -40, 0};
  std::mt19937_64 a(42), b(42);
  double sum2 = 0;
  const int n = 4000;
  for (int i = 0; i < n; ++i) {
    const geometry::GimbalAngles ja = PointingWithJitter(m, s, &a);
    const geometry::GimbalAngles jb = PointingWithJitter(m, s, &b);
    EXPECT_EQ(ja.azimuth_deg, jb.azimuth_deg);
    EXPECT_EQ(ja.roll_deg, jb.roll_deg);
    sum2 += (ja.elevation_deg + 40) * (ja.elevation_deg + 40);
  }
  EXPECT_NEAR(std::sqrt(sum2 / n), 0.2, 0.01);
  // No jitter: the servo angles exactly, no generator needed.
  const GimbalModel still = GimbalModel::FromSpec(ScriptSpec());
  EXPECT_EQ(PointingWithJitter(still, s, nullptr).azimuth_deg, 10);
  EXPECT_THROW(PointingWithJitter(m, s, nullptr), std::invalid_argument);
}

TEST(GimbalTest, FromSpecRejectsBadLimits) {
  scenario::GimbalSpec spec;
  spec.tilt_min_deg = 0;
  spec.tilt_max_deg = -10;
  EXPECT_THROW(GimbalModel::FromSpec(spec), std::invalid_argument);
  spec = scenario::GimbalSpec();
  spec.mode = scenario::GimbalMode::kScripted;
  EXPECT_THROW(GimbalModel::FromSpec(spec), std::invalid_argument);
}

}  // namespace
}  // namespace skytrack::sim::flight
