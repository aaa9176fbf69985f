// Gimbal aim keyframes (gimbal.script[k].aim_m): the body angles of the forms and of their
// mixtures, and, through the whole rig (FlightModel, StepToFrame, View) on an orbit over hills,
// the aim point projected into each frame lands at the image centre.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "sim/flight/flight.h"
#include "sim/flight/gimbal.h"
#include "sim/flight/sensor.h"
#include "sim/world/terrain.h"
#include "tests/sim/flight/gimbal_inputs.h"

namespace skytrack::sim::flight {
namespace {

constexpr double kRad2Deg = 180.0 / M_PI;

using test_support::LevelNorthAt;

scenario::GimbalKeyframe Aim(double t_s, std::vector<double> aim_m, double roll_deg = 0) {
  scenario::GimbalKeyframe k;
  k.t_s = t_s;
  k.aim_m = std::move(aim_m);
  k.roll_deg = roll_deg;
  return k;
}

scenario::GimbalKeyframe Angles(double t_s, double pan_deg, double tilt_deg, double roll_deg = 0) {
  scenario::GimbalKeyframe k;
  k.t_s = t_s;
  k.pan_deg = pan_deg;
  k.tilt_deg = tilt_deg;
  k.roll_deg = roll_deg;
  return k;
}

scenario::GimbalSpec Scripted(std::vector<scenario::GimbalKeyframe> script) {
  scenario::GimbalSpec g;
  g.mode = scenario::GimbalMode::kScripted;
  g.script = std::move(script);
  return g;
}

// Camera 100 m up at the origin, level, nose north (body y = east): a point 100 m east on the
// ground is at pan 90, tilt -45.
TEST(GimbalAimTest, AnAimKeyframeIsTheLineOfSightToItsPoint) {
  const GimbalModel m = GimbalModel::FromSpec(Scripted({Aim(0, {100, 0, 0}, 4)}));
  const geometry::GimbalAngles g = ScriptedAngles(m, LevelNorthAt(3, {0, 0, 100}));
  EXPECT_NEAR(g.azimuth_deg, 90, 1e-9);
  EXPECT_NEAR(g.elevation_deg, -45, 1e-9);
  EXPECT_EQ(g.roll_deg, 4);
}

// Two aim keyframes: the point moves on the straight line between them.
TEST(GimbalAimTest, BetweenTwoAimKeyframesThePointMovesLinearly) {
  const GimbalModel m =
      GimbalModel::FromSpec(Scripted({Aim(0, {100, 0, 0}), Aim(2, {0, 100, 0}, 10)}));
  const geometry::GimbalAngles g = ScriptedAngles(m, LevelNorthAt(1, {0, 0, 100}));
  // Aim (50, 50, 0): body (north 50, east 50, down 100).
  EXPECT_NEAR(g.azimuth_deg, 45, 1e-9);
  EXPECT_NEAR(g.elevation_deg, -std::atan2(100, std::hypot(50, 50)) * kRad2Deg, 1e-9);
  EXPECT_NEAR(g.roll_deg, 5, 1e-12);
}

// An aim keyframe and an angle keyframe: their body angles are interpolated, pan the short way
// (90 -> -150 passes through 180, not 0).
TEST(GimbalAimTest, BetweenAnAimAndAnAngleKeyframeTheBodyAnglesAreInterpolated) {
  const GimbalModel m =
      GimbalModel::FromSpec(Scripted({Aim(0, {100, 0, 0}), Angles(2, -150, -15, 6)}));
  const geometry::GimbalAngles g = ScriptedAngles(m, LevelNorthAt(1, {0, 0, 100}));
  EXPECT_NEAR(g.azimuth_deg, 150, 1e-9);
  EXPECT_NEAR(g.elevation_deg, -30, 1e-9);
  EXPECT_NEAR(g.roll_deg, 3, 1e-12);
  const GimbalModel back =
      GimbalModel::FromSpec(Scripted({Angles(0, -150, -15), Aim(2, {100, 0, 0})}));
  EXPECT_NEAR(ScriptedAngles(back, LevelNorthAt(1.5, {0, 0, 100})).azimuth_deg, 120, 1e-9);
  // Two angle keyframes stay numbers interpolated as given (-150 -> 90 through 0).
  const GimbalModel angles = GimbalModel::FromSpec(Scripted({Angles(0, -150, -15), Angles(2, 90, -45)}));
  EXPECT_NEAR(ScriptedAngles(angles, LevelNorthAt(1, {0, 0, 100})).azimuth_deg, -30, 1e-9);
}

TEST(GimbalAimTest, TwoValuesTakeTheGroundHeightThreeTheirOwn) {
  const auto ground = [](double e, double n) { return 0.01 * e + 0.02 * n; };
  const GimbalModel m =
      GimbalModel::FromSpec(Scripted({Aim(0, {100, 50}), Aim(1, {100, 50, 7})}), ground);
  ASSERT_EQ(m.aim_W.size(), 2u);
  EXPECT_EQ(*m.aim_W[0], Eigen::Vector3d(100, 50, 2));
  EXPECT_EQ(*m.aim_W[1], Eigen::Vector3d(100, 50, 7));
  EXPECT_EQ(*GimbalModel::FromSpec(Scripted({Aim(0, {100, 50})})).aim_W[0],
            Eigen::Vector3d(100, 50, 0));  // no height function: flat ground
  scenario::GimbalSpec both = Scripted({Aim(0, {1, 2})});
  both.script[0].pan_deg = 3;
  EXPECT_THROW(GimbalModel::FromSpec(both), std::invalid_argument);
  EXPECT_THROW(GimbalModel::FromSpec(Scripted({Aim(0, {1})})), std::invalid_argument);
}

// The rig on an orbit (wind, banked turns, the heading sweeping through ~290 degrees) over
// 15 m hills, a 5-degree field of view: the aim point held from t = 0 to 20 s (2 values: on the
// drawn terrain), then swept to a second point (3 values) by t = 30 s and held to t = 60 s. In
// every frame the current aim point projects to the image centre within 0.05 px; the ground
// height matters (the same point at up = 0 is far off centre).
TEST(GimbalAimTest, OnAnOrbitTheAimPointStaysAtTheImageCentre) {
  scenario::Scenario s;
  s.origin = {47.3769, 8.5417, 408.0};
  s.image = {1280, 720};
  s.frame_rate_hz = 10;
  s.terrain.kind = scenario::TerrainKind::kHeightField;
  s.terrain.size_m = {800, 800};
  s.terrain.hill_amplitude_m = 15;
  s.platform.pattern = scenario::FlightPattern::kOrbit;
  s.platform.radius_m = 300;
  s.platform.altitude_m = 250;
  s.platform.airspeed_mps = 25;
  s.platform.wind = {5.0, 300.0};
  s.camera.hfov_deg = 5;
  s.gimbal = Scripted({Aim(0, {40, -25}), Aim(20, {40, -25}), Aim(30, {-60, 35, 2.5}),
                       Aim(60, {-60, 35, 2.5})});
  const world::TerrainGrid grid = world::MakeTerrainGrid(s.terrain);
  const Eigen::Vector3d a(40, -25, grid.Height_m(40, -25));
  const Eigen::Vector3d b(-60, 35, 2.5);
  ASSERT_GT(std::abs(a.z()), 3.0) << "the hills are too low to show the ground height";
  auto aim_at = [&](double t_s) {
    if (t_s <= 20) return a;
    if (t_s >= 30) return b;
    return Eigen::Vector3d(a + (t_s - 20) / 10 * (b - a));
  };

  const FlightModel model(s);
  FlightState state = InitialFlightState(model, std::nullopt);
  std::mt19937_64 rng(s.seed);
  const Eigen::Vector2d centre(640, 360);
  double max_px = 0, at_keyframe_px = -1, between_px = -1, flat_px = -1;
  double heading_min = 1e9, heading_max = -1e9;
  for (int f = 1; f <= 600; ++f) {
    if (f > 1) StepToFrame(model, std::nullopt, &state, f);
    const FrameView v = View(model, state, f, &rng, FlatGround());
    const double t = state.platform.t_s;
    Eigen::Vector2d uv;
    ASSERT_TRUE(v.camera.Project(aim_at(t), &uv)) << "frame " << f;
    const double px = (uv - centre).norm();
    max_px = std::max(max_px, px);
    if (f == 201) at_keyframe_px = px;  // t = 20 s: the keyframe where the sweep starts
    if (f == 251) between_px = px;      // t = 25 s: half way between the two points
    if (f == 1) {
      ASSERT_TRUE(v.camera.Project(Eigen::Vector3d(a.x(), a.y(), 0), &uv));
      flat_px = (uv - centre).norm();
    }
    heading_min = std::min(heading_min, state.platform.heading_deg);
    heading_max = std::max(heading_max, state.platform.heading_deg);
  }
  EXPECT_LT(max_px, 0.05);
  EXPECT_GE(at_keyframe_px, 0);
  EXPECT_LT(at_keyframe_px, 0.05);
  EXPECT_GE(between_px, 0);
  EXPECT_LT(between_px, 0.05);
  EXPECT_GT(flat_px, 50) << "the terrain height made no difference";
  EXPECT_GT(heading_max - heading_min, 180) << "the aircraft did not turn";
  RecordProperty("max_aim_error_px", std::to_string(max_px));
  std::printf("aim error: max %.3g px over 600 frames, %.3g px at t = 20 s, %.3g px at t = 25 s;"
              " the point at up = 0 would be %.1f px off\n",
              max_px, at_keyframe_px, between_px, flat_px);
}

}  // namespace
}  // namespace skytrack::sim::flight
