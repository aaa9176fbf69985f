#include "sim/flight/platform.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include <gtest/gtest.h>

namespace skytrack::sim::flight {
namespace {

constexpr double kG = 9.80665;
double Deg(double rad) { return rad * 180.0 / M_PI; }
double Rad(double deg) { return deg * M_PI / 180.0; }

scenario::PlatformSpec OrbitSpec() {
  scenario::PlatformSpec s;
  s.pattern = scenario::FlightPattern::kOrbit;
  s.centre_m = {50, -30};
  s.radius_m = 300;
  s.airspeed_mps = 25;
  s.altitude_m = 250;
  s.max_bank_deg = 35;
  s.initial_phase_deg = 30;
  return s;
}

double RadiusOf(const PlatformState& s, const scenario::PlatformSpec& spec) {
  return std::hypot(s.p_W.x() - spec.centre_m[0], s.p_W.y() - spec.centre_m[1]);
}

TEST(PlatformTest, OrbitStartsOnTheCircleAtTheInitialPhase) {
  const PlatformModel m = PlatformModel::FromSpec(OrbitSpec());
  const PlatformState s = InitialPlatformState(m);
  EXPECT_NEAR(RadiusOf(s, m.spec), 300, 1e-9);
  EXPECT_NEAR(Deg(std::atan2(s.p_W.y() + 30, s.p_W.x() - 50)), 30, 1e-9);
  EXPECT_DOUBLE_EQ(s.p_W.z(), 250);
  // Counter-clockwise at phase 30 deg: the tangent points 120 deg counter-clockwise from east,
  // i.e. azimuth 330 (north-north-west).
  EXPECT_NEAR(s.heading_deg, 330, 1e-6);
}

// Coordinated turn on the circle: bank = atan(v^2 / (g r)), radius held to a few metres.
TEST(PlatformTest, OrbitKeepsItsRadiusAndTheCoordinatedTurnBank) {
  for (auto dir : {scenario::TurnDirection::kCounterClockwise, scenario::TurnDirection::kClockwise}) {
    scenario::PlatformSpec spec = OrbitSpec();
    spec.direction = dir;
    const PlatformModel m = PlatformModel::FromSpec(spec);
    PlatformState s = InitialPlatformState(m);
    const double bank = Deg(std::atan(25.0 * 25.0 / (kG * 300.0)));
    const double sign = dir == scenario::TurnDirection::kClockwise ? 1.0 : -1.0;  // right turn +
    double max_err = 0, max_bank_err = 0, swept = 0;
    double prev = std::atan2(s.p_W.y() + 30, s.p_W.x() - 50);
    for (int k = 0; k < 1500; ++k) {  // 150 s at 10 Hz, about two laps
      Step(m, &s, 0.1);
      const double ang = std::atan2(s.p_W.y() + 30, s.p_W.x() - 50);
      swept += std::remainder(ang - prev, 2 * M_PI);
      prev = ang;
      if (s.t_s > 10) {
        max_err = std::max(max_err, std::abs(RadiusOf(s, spec) - 300));
        max_bank_err = std::max(max_bank_err, std::abs(s.bank_deg - sign * bank));
      }
      EXPECT_NEAR(s.p_W.z(), 250, 1e-9);
      EXPECT_NEAR(s.pitch_deg, 0, 1e-9);
    }
    EXPECT_LT(max_err, 2.0);
    EXPECT_LT(max_bank_err, 0.2);
    EXPECT_NEAR(s.t_s, 150, 1e-9);
    // Direction of circulation; 150 s at 25 m/s on r = 300 m is 12.5 rad.
    EXPECT_NEAR(swept, -sign * 150 * 25.0 / 300.0, 0.05);
  }
}

TEST(PlatformTest, OrbitCapturesTheCircleFromFarAway) {
  const PlatformModel m = PlatformModel::FromSpec(OrbitSpec());
  PlatformState s = InitialPlatformState(m);
  s.p_W.head<2>() << 1500, 900;
  s.heading_deg = 200;
  s.bank_deg = 0;
  for (int k = 0; k < 1200; ++k) Step(m, &s, 0.1);
  double max_err = 0;
  for (int k = 0; k < 600; ++k) {
    Step(m, &s, 0.1);
    max_err = std::max(max_err, std::abs(RadiusOf(s, m.spec) - 300));
  }
  EXPECT_LT(max_err, 3.0);
}

TEST(PlatformTest, BankIsLimitedSoATightOrbitIsFlownAtTheMinimumTurnRadius) {
  scenario::PlatformSpec spec = OrbitSpec();
  spec.radius_m = 40;  // needs atan(625 / (9.8 * 40)) = 58 deg > 35
  spec.max_bank_deg = 35;
  const PlatformModel m = PlatformModel::FromSpec(spec);
  PlatformState s = InitialPlatformState(m);
  double max_abs_bank = 0;
  for (int k = 0; k < 1200; ++k) {
    Step(m, &s, 0.1);
    max_abs_bank = std::max(max_abs_bank, std::abs(s.bank_deg));
  }
  EXPECT_LE(max_abs_bank, 35.0 + 1e-9);
  EXPECT_NEAR(max_abs_bank, 35.0, 1e-6);
  EXPECT_NEAR(m.MinTurnRadius_m(), 625.0 / (kG * std::tan(Rad(35))), 1e-9);
}

// Straight-leg waypoint route far downwind of nothing: with a cross wind the nose points into
// the wind by asin(crosswind / airspeed) while the ground track follows the leg.
TEST(PlatformTest, CrossWindMakesHeadingDifferFromCourseByTheCrabAngle) {
  scenario::PlatformSpec spec;
  spec.pattern = scenario::FlightPattern::kWaypoints;
  spec.waypoints_m = {{0, 0, 200}, {0, 20000, 200}};  // leg due north
  spec.airspeed_mps = 25;
  spec.wind.speed_mps = 8;
  spec.wind.from_deg = 270;  // from the west: blows east, a pure cross wind
  const PlatformModel m = PlatformModel::FromSpec(spec);
  PlatformState s = InitialPlatformState(m);
  for (int k = 0; k < 300; ++k) Step(m, &s, 0.1);
  const double crab = Deg(std::asin(8.0 / 25.0));
  EXPECT_NEAR(CourseDeg(m, s), 0.0, 0.05);
  EXPECT_NEAR(geometry::Wrap180(s.heading_deg - CourseDeg(m, s)), -crab, 0.05);  // into the wind
  EXPECT_NEAR(s.p_W.x(), 0.0, 0.5);  // on the line
  EXPECT_NEAR(GroundVelocity_W(m, s).head<2>().norm(), std::sqrt(25.0 * 25 - 64), 0.05);
  EXPECT_NEAR(s.bank_deg, 0.0, 0.05);
}

TEST(PlatformTest, OrbitInWindKeepsACircularGroundTrack) {
  scenario::PlatformSpec spec = OrbitSpec();
  spec.wind.speed_mps = 6;
  spec.wind.from_deg = 45;
  const PlatformModel m = PlatformModel::FromSpec(spec);
  PlatformState s = InitialPlatformState(m);
  double max_err = 0, min_bank = 1e9, max_bank = -1e9;
  for (int k = 0; k < 1800; ++k) {
    Step(m, &s, 0.1);
    if (s.t_s > 30) {
      max_err = std::max(max_err, std::abs(RadiusOf(s, spec) - 300));
      min_bank = std::min(min_bank, s.bank_deg);
      max_bank = std::max(max_bank, s.bank_deg);
    }
  }
  EXPECT_LT(max_err, 1.0);
  // Bank varies with the ground speed round the circle (steeper downwind).
  EXPECT_GT(max_bank - min_bank, 2.0);
}

TEST(PlatformTest, RacetrackFliesItsStraightsAndSemicircles) {
  scenario::PlatformSpec spec;
  spec.pattern = scenario::FlightPattern::kRacetrack;
  spec.centre_m = {100, 200};
  spec.radius_m = 250;
  spec.racetrack_length_m = 800;
  spec.racetrack_heading_deg = 60;
  spec.airspeed_mps = 25;
  spec.initial_phase_deg = 0;
  const PlatformModel m = PlatformModel::FromSpec(spec);
  PlatformState s = InitialPlatformState(m);
  const Eigen::Vector2d c(100, 200), a(std::sin(Rad(60)), std::cos(Rad(60))), b(-a.y(), a.x());
  // Start: on the track along the ray east of the centre (distance r from the centre segment).
  {
    const Eigen::Vector2d d = s.p_W.head<2>() - c;
    const double t = std::clamp(d.dot(a), -400.0, 400.0);
    EXPECT_NEAR((d - t * a).norm(), 250, 1e-6);
    EXPECT_NEAR(d.y(), 0, 1e-6);
  }
  // Check points: the four ends of the straights and the two far points of the semicircles.
  const std::vector<Eigen::Vector2d> points = {
      c + 400 * a + 250 * b, c + 400 * a - 250 * b, c - 400 * a + 250 * b, c - 400 * a - 250 * b,
      c + 650 * a, c - 650 * a};
  std::vector<double> closest(points.size(), std::numeric_limits<double>::infinity());
  double max_track_err = 0;
  const double lap_s = (2 * 800 + 2 * M_PI * 250) / 25.0;
  for (int k = 0; k < static_cast<int>(2.2 * lap_s * 10); ++k) {
    Step(m, &s, 0.1);
    const Eigen::Vector2d d = s.p_W.head<2>() - c;
    for (size_t i = 0; i < points.size(); ++i)
      closest[i] = std::min(closest[i], (s.p_W.head<2>() - points[i]).norm());
    if (s.t_s > 30) {
      const double t = std::clamp(d.dot(a), -400.0, 400.0);
      max_track_err = std::max(max_track_err, std::abs((d - t * a).norm() - 250));
    }
  }
  for (size_t i = 0; i < points.size(); ++i) EXPECT_LT(closest[i], 4.0) << "point " << i;
  // Entering a turn the bank needs about a second to build up (roll-rate limit): small overshoot.
  EXPECT_LT(max_track_err, 8.0);
}

TEST(PlatformTest, WaypointsAreReachedInOrderAndTheRouteLoops) {
  scenario::PlatformSpec spec;
  spec.pattern = scenario::FlightPattern::kWaypoints;
  spec.waypoints_m = {{0, 0, 200}, {1200, 0, 200}, {1200, 1000, 260}, {0, 1000, 260}};
  spec.airspeed_mps = 25;
  spec.max_bank_deg = 35;
  const PlatformModel m = PlatformModel::FromSpec(spec);
  PlatformState s = InitialPlatformState(m);
  EXPECT_EQ(s.waypoint_index, 1u);
  const double accept = std::max(m.MinTurnRadius_m(), 10.0);
  std::vector<size_t> order;
  std::vector<double> closest(4, 1e9);
  double max_climb = 0;
  for (int k = 0; k < 4500; ++k) {  // 450 s: more than two laps of 4400 m
    const size_t before = s.waypoint_index;
    Step(m, &s, 0.1);
    for (size_t i = 0; i < 4; ++i)
      closest[i] = std::min(closest[i], std::hypot(s.p_W.x() - spec.waypoints_m[i][0],
                                                   s.p_W.y() - spec.waypoints_m[i][1]));
    if (s.waypoint_index != before) order.push_back(before);
    max_climb = std::max(max_climb, std::abs(s.climb_rate_mps));
    EXPECT_LE(std::abs(s.bank_deg), 35.0 + 1e-9);
  }
  for (size_t i = 0; i < 4; ++i) EXPECT_LT(closest[i], accept + 1.0) << "waypoint " << i;
  ASSERT_GE(order.size(), 8u);
  for (size_t k = 0; k < order.size(); ++k) EXPECT_EQ(order[k], (k + 1) % 4) << k;
  // Climb to 260 m on the leg to waypoint 2, limited to 3 m/s, descend back on the way to 0.
  EXPECT_LE(max_climb, m.max_climb_rate_mps + 1e-9);
  EXPECT_NEAR(max_climb, m.max_climb_rate_mps, 1e-9);
}

TEST(PlatformTest, StepIsDeterministicAndSubStepped) {
  const PlatformModel m = PlatformModel::FromSpec(OrbitSpec());
  PlatformState a = InitialPlatformState(m), b = a;
  for (int k = 0; k < 100; ++k) Step(m, &a, 0.1);
  for (int k = 0; k < 10; ++k) Step(m, &b, 1.0);
  EXPECT_NEAR(a.t_s, b.t_s, 1e-9);
  EXPECT_LT((a.p_W - b.p_W).norm(), 1e-6);
}

TEST(PlatformTest, AttitudeIsMisb) {
  PlatformState s;
  s.heading_deg = 370;
  s.pitch_deg = 2;
  s.bank_deg = -10;
  const geometry::PlatformAttitude a = AttitudeOf(s);
  EXPECT_NEAR(a.heading_deg, 10, 1e-12);
  EXPECT_EQ(a.pitch_deg, 2);
  EXPECT_EQ(a.roll_deg, -10);
}

TEST(PlatformTest, FromSpecRejectsImpossibleValues) {
  scenario::PlatformSpec bad = OrbitSpec();
  bad.airspeed_mps = 0;
  EXPECT_THROW(PlatformModel::FromSpec(bad), std::invalid_argument);
  bad = OrbitSpec();
  bad.pattern = scenario::FlightPattern::kWaypoints;
  bad.waypoints_m = {{0, 0, 100}};
  EXPECT_THROW(PlatformModel::FromSpec(bad), std::invalid_argument);
  bad.waypoints_m = {{0, 0, 100}, {500, 0, 0}};  // up is the altitude: 0 would fly into the ground
  EXPECT_THROW(PlatformModel::FromSpec(bad), std::invalid_argument);
}

}  // namespace
}  // namespace skytrack::sim::flight
