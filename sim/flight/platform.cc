#include "sim/flight/platform.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "geometry/attitude.h"

namespace skytrack::sim::flight {
namespace {

constexpr double kPi = 3.14159265358979323846;
double Deg2Rad(double d) { return d * kPi / 180.0; }
double Rad2Deg(double r) { return r * 180.0 / kPi; }

// Unit vector in (east, north) of a direction given clockwise from north.
Eigen::Vector2d DirFromHeadingDeg(double heading_deg) {
  return {std::sin(Deg2Rad(heading_deg)), std::cos(Deg2Rad(heading_deg))};
}
double HeadingDegFromDir(const Eigen::Vector2d& d) {
  return geometry::Wrap360(Rad2Deg(std::atan2(d.x(), d.y())));
}
// 90 degrees counter-clockwise (to the left).
Eigen::Vector2d Left(const Eigen::Vector2d& d) { return {-d.y(), d.x()}; }
Eigen::Vector2d Xy(const scenario::Vec3& v) { return {v[0], v[1]}; }
Eigen::Vector2d Xy(const scenario::Vec2& v) { return {v[0], v[1]}; }

// +1 counter-clockwise seen from above, -1 clockwise.
double Sense(scenario::TurnDirection d) {
  return d == scenario::TurnDirection::kCounterClockwise ? 1.0 : -1.0;
}

struct Guidance {
  Eigen::Vector2d course_dir{0, 1};  // desired ground-track direction (unit, east/north)
  double turn_rate_ff_rps = 0;       // feed-forward heading rate, clockwise positive
  double altitude_m = 0;             // target altitude above the ENU origin
};

// Vector field of a circle (Nelson et al. 2007, eq. 8): the tangent turned towards the circle by
// atan(k (d - r) / r). Feed-forward: the course rate on the circle, V_g / r, scaled by how much
// of the desired direction is tangential.
Guidance OrbitField(const PlatformModel& m, const Eigen::Vector2d& p, const Eigen::Vector2d& c,
                    double r) {
  const double sense = Sense(m.spec.direction);
  Eigen::Vector2d d = p - c;
  const double rho = d.norm();
  const Eigen::Vector2d e_r = rho > 1e-9 ? Eigen::Vector2d(d / rho) : Eigen::Vector2d(1, 0);
  const Eigen::Vector2d e_t = sense * Left(e_r);
  const double phi = std::atan(m.orbit_gain * (rho - r) / r);
  Guidance g;
  g.course_dir = std::cos(phi) * e_t - std::sin(phi) * e_r;
  // On the circle the course turns at V_g / r; in wind the heading turns at
  // psi_dot = V_g chi_dot / (V_a cos(chi - psi)) (Beard & McLain eq. 9.16 with psi_dot =
  // g tan(phi) / V_a). Counter-clockwise circling turns the heading (clockwise angle) negative.
  double ground_speed = 0;
  const double psi_deg = CrabHeadingDeg(e_t, m.spec.airspeed_mps, m.Wind_EN(), &ground_speed);
  ground_speed = std::max(ground_speed, 0.0);
  const double cos_crab = std::max(
      std::cos(Deg2Rad(psi_deg) - std::atan2(e_t.x(), e_t.y())), 0.1);
  g.turn_rate_ff_rps =
      -sense * ground_speed * ground_speed / (r * m.spec.airspeed_mps * cos_crab) * std::cos(phi);
  g.altitude_m = m.spec.altitude_m;
  return g;
}

// Vector field of a straight line through p0 along unit u (Nelson et al. 2007, eq. 5 with a
// chase distance): the line direction turned towards the line by atan(e / chase_m).
Guidance LineField(const PlatformModel& m, const Eigen::Vector2d& p, const Eigen::Vector2d& p0,
                   const Eigen::Vector2d& u, double chase_m, double altitude_m) {
  const Eigen::Vector2d n = Left(u);
  const double e = (p - p0).dot(n);  // left of the line positive
  const double phi = std::atan(e / chase_m);
  Guidance g;
  g.course_dir = std::cos(phi) * u - std::sin(phi) * n;
  g.altitude_m = altitude_m;
  (void)m;
  return g;
}

double ChaseDistance_m(const PlatformModel& m) {
  return std::max(2.0 * m.MinTurnRadius_m(), 40.0);
}
double AcceptanceRadius_m(const PlatformModel& m) {
  return std::max(m.MinTurnRadius_m(), 10.0);
}

Guidance RacetrackField(const PlatformModel& m, const Eigen::Vector2d& p) {
  const Eigen::Vector2d c = Xy(m.spec.centre_m);
  const Eigen::Vector2d a = DirFromHeadingDeg(m.spec.racetrack_heading_deg);
  const Eigen::Vector2d b = Left(a);
  const double half = 0.5 * m.spec.racetrack_length_m, r = m.spec.radius_m;
  const double s = (p - c).dot(a), q = (p - c).dot(b);
  if (s > half) return OrbitField(m, p, c + half * a, r);
  if (s < -half) return OrbitField(m, p, c - half * a, r);
  // On a straight: the side the aircraft is on fixes the line and its direction.
  const double side = q < 0 ? -1.0 : 1.0;
  const Eigen::Vector2d u = -side * Sense(m.spec.direction) * a;
  return LineField(m, p, c + side * r * b, u, std::max(r, ChaseDistance_m(m)), m.spec.altitude_m);
}

// Waypoint legs; advances state->waypoint_index past waypoints that have been reached.
Guidance WaypointField(const PlatformModel& m, PlatformState* state) {
  const auto& wps = m.spec.waypoints_m;
  const size_t n = wps.size();
  const Eigen::Vector2d p = state->p_W.head<2>();
  // At most one lap of skips per call (coincident waypoints are passed at once).
  for (size_t k = 0; k < n; ++k) {
    const size_t i = state->waypoint_index % n, prev = (i + n - 1) % n;
    const Eigen::Vector2d to = Xy(wps[i]), from = Xy(wps[prev]);
    const Eigen::Vector2d leg = to - from;
    const double len = leg.norm();
    const bool passed = len < 1e-9 || (p - to).norm() < AcceptanceRadius_m(m) ||
                        (p - to).dot(leg / len) > 0;
    if (!passed) return LineField(m, p, from, leg / len, ChaseDistance_m(m), wps[i][2]);
    state->waypoint_index = (i + 1) % n;
  }
  // Degenerate route (all waypoints within the acceptance radius): head for the current one.
  const size_t i = state->waypoint_index % n;
  Guidance g;
  const Eigen::Vector2d d = Xy(wps[i]) - p;
  g.course_dir = d.norm() > 1e-9 ? Eigen::Vector2d(d.normalized()) : Eigen::Vector2d(0, 1);
  g.altitude_m = wps[i][2];
  return g;
}

Guidance Guide(const PlatformModel& m, PlatformState* state) {
  switch (m.spec.pattern) {
    case scenario::FlightPattern::kOrbit:
      return OrbitField(m, state->p_W.head<2>(), Xy(m.spec.centre_m), m.spec.radius_m);
    case scenario::FlightPattern::kRacetrack:
      return RacetrackField(m, state->p_W.head<2>());
    case scenario::FlightPattern::kWaypoints:
      return WaypointField(m, state);
  }
  return {};
}

// Bank that gives heading rate psi_dot in a coordinated turn, clamped to max bank (radians).
double BankForTurnRate(const PlatformModel& m, double psi_dot_rps) {
  const double phi = std::atan(m.spec.airspeed_mps * psi_dot_rps / m.gravity_mps2);
  const double max_bank = Deg2Rad(m.spec.max_bank_deg);
  return std::clamp(phi, -max_bank, max_bank);
}

// Point where the ray from the racetrack centre at angle phase (counter-clockwise from east)
// meets the track (the set at distance radius from the centre segment): bisection.
Eigen::Vector2d RacetrackPointAtPhase(const PlatformModel& m) {
  const Eigen::Vector2d c = Xy(m.spec.centre_m);
  const Eigen::Vector2d a = DirFromHeadingDeg(m.spec.racetrack_heading_deg);
  const double half = 0.5 * m.spec.racetrack_length_m, r = m.spec.radius_m;
  const double ph = Deg2Rad(m.spec.initial_phase_deg);
  const Eigen::Vector2d u(std::cos(ph), std::sin(ph));
  auto outside = [&](double t) {
    const Eigen::Vector2d d = t * u;
    const double s = std::clamp(d.dot(a), -half, half);
    return (d - s * a).norm() - r;
  };
  double lo = 0, hi = half + r + 1.0;
  for (int it = 0; it < 200 && hi - lo > 1e-9; ++it) {
    const double mid = 0.5 * (lo + hi);
    (outside(mid) > 0 ? hi : lo) = mid;
  }
  return c + 0.5 * (lo + hi) * u;
}

}  // namespace

PlatformModel PlatformModel::FromSpec(const scenario::PlatformSpec& spec) {
  auto fail = [](const std::string& what) {
    throw std::invalid_argument("platform: " + what);
  };
  if (!(spec.airspeed_mps > 0)) fail("airspeed_mps must be > 0");
  if (!(spec.radius_m > 0)) fail("radius_m must be > 0");
  if (!(spec.max_bank_deg > 0 && spec.max_bank_deg < 90)) fail("max_bank_deg must be in (0, 90)");
  if (!(spec.wind.speed_mps >= 0)) fail("wind.speed_mps must be >= 0");
  if (spec.pattern == scenario::FlightPattern::kRacetrack && !(spec.racetrack_length_m > 0))
    fail("racetrack_length_m must be > 0");
  if (spec.pattern == scenario::FlightPattern::kWaypoints && spec.waypoints_m.size() < 2)
    fail("the waypoints pattern needs at least 2 waypoints_m");
  if (spec.pattern == scenario::FlightPattern::kWaypoints)
    for (size_t k = 0; k < spec.waypoints_m.size(); ++k)
      if (!(spec.waypoints_m[k][2] > 10 && spec.waypoints_m[k][2] <= 10000))
        fail("waypoints_m[" + std::to_string(k) + "] up " + std::to_string(spec.waypoints_m[k][2]) +
             " must be in (10, 10000] (it is the altitude flown towards that waypoint)");
  PlatformModel m;
  m.spec = spec;
  return m;
}

Eigen::Vector2d PlatformModel::Wind_EN() const {
  // from_deg is where the wind comes from; it blows towards the opposite direction.
  return -spec.wind.speed_mps * DirFromHeadingDeg(spec.wind.from_deg);
}

double PlatformModel::MinTurnRadius_m() const {
  return spec.airspeed_mps * spec.airspeed_mps /
         (gravity_mps2 * std::tan(Deg2Rad(spec.max_bank_deg)));
}

double CrabHeadingDeg(const Eigen::Vector2d& course_dir_EN, double airspeed_mps,
                      const Eigen::Vector2d& wind_EN, double* ground_speed_mps) {
  const Eigen::Vector2d d = course_dir_EN.normalized();
  const Eigen::Vector2d n = Left(d);
  const double w_along = wind_EN.dot(d), w_cross = wind_EN.dot(n);
  Eigen::Vector2d air;
  double ground_speed = 0;
  if (std::abs(w_cross) < airspeed_mps) {
    // The air velocity cancels the cross wind; the rest of the airspeed goes along the course.
    const double along = std::sqrt(airspeed_mps * airspeed_mps - w_cross * w_cross);
    air = along * d - w_cross * n;
    ground_speed = along + w_along;
  } else {
    air = -(w_cross > 0 ? 1.0 : -1.0) * airspeed_mps * n;
    ground_speed = w_along;
  }
  if (ground_speed_mps) *ground_speed_mps = ground_speed;
  return HeadingDegFromDir(air);
}

PlatformState InitialPlatformState(const PlatformModel& m) {
  PlatformState s;
  s.airspeed_mps = m.spec.airspeed_mps;
  switch (m.spec.pattern) {
    case scenario::FlightPattern::kOrbit: {
      const double ph = Deg2Rad(m.spec.initial_phase_deg);
      s.p_W << Xy(m.spec.centre_m) + m.spec.radius_m * Eigen::Vector2d(std::cos(ph), std::sin(ph)),
          m.spec.altitude_m;
      break;
    }
    case scenario::FlightPattern::kRacetrack:
      s.p_W << RacetrackPointAtPhase(m), m.spec.altitude_m;
      break;
    case scenario::FlightPattern::kWaypoints:
      s.p_W << Xy(m.spec.waypoints_m[0]), m.spec.waypoints_m[0][2];
      s.waypoint_index = 1;
      break;
  }
  const Guidance g = Guide(m, &s);
  s.heading_deg = CrabHeadingDeg(g.course_dir, s.airspeed_mps, m.Wind_EN());
  s.bank_deg = Rad2Deg(BankForTurnRate(m, g.turn_rate_ff_rps));
  return s;
}

void Step(const PlatformModel& m, PlatformState* s, double dt_s) {
  if (!(dt_s >= 0)) throw std::invalid_argument("platform Step: dt_s must be >= 0");
  const int n = std::max(1, static_cast<int>(std::ceil(dt_s / m.max_substep_s - 1e-9)));
  const double h = dt_s / n;
  const Eigen::Vector2d wind = m.Wind_EN();
  const double va = m.spec.airspeed_mps;
  s->airspeed_mps = va;
  for (int k = 0; k < n && h > 0; ++k) {
    const Guidance g = Guide(m, s);
    // Heading loop: feed-forward turn rate plus proportional correction towards the crab heading.
    const double psi_d = CrabHeadingDeg(g.course_dir, va, wind);
    const double err_rad = Deg2Rad(geometry::Wrap180(psi_d - s->heading_deg));
    const double bank_c = BankForTurnRate(m, g.turn_rate_ff_rps + m.heading_gain_per_s * err_rad);
    // Bank follows the command at a limited roll rate.
    const double max_dbank = Deg2Rad(m.max_roll_rate_dps) * h;
    const double bank = Deg2Rad(s->bank_deg) +
                        std::clamp(bank_c - Deg2Rad(s->bank_deg), -max_dbank, max_dbank);
    const double psi_dot = m.gravity_mps2 * std::tan(bank) / va;
    // Altitude: proportional climb command, rate limited; pitch = flight-path angle.
    const double climb = std::clamp(m.altitude_gain_per_s * (g.altitude_m - s->p_W.z()),
                                    -m.max_climb_rate_mps, m.max_climb_rate_mps);
    const double gamma = std::asin(std::clamp(climb / va, -1.0, 1.0));
    // Midpoint rule for the position over the sub-step.
    const double psi_mid = Deg2Rad(s->heading_deg) + 0.5 * psi_dot * h;
    const Eigen::Vector2d v_ground =
        va * std::cos(gamma) * Eigen::Vector2d(std::sin(psi_mid), std::cos(psi_mid)) + wind;
    s->p_W.head<2>() += v_ground * h;
    s->p_W.z() += climb * h;
    s->heading_deg = geometry::Wrap360(s->heading_deg + Rad2Deg(psi_dot * h));
    s->bank_deg = Rad2Deg(bank);
    s->pitch_deg = Rad2Deg(gamma);
    s->climb_rate_mps = climb;
    s->t_s += h;
  }
  // Update the waypoint index for the final position too.
  Guide(m, s);
}

geometry::PlatformAttitude AttitudeOf(const PlatformState& s) {
  return {geometry::Wrap360(s.heading_deg), s.pitch_deg, s.bank_deg};
}

Eigen::Vector3d GroundVelocity_W(const PlatformModel& m, const PlatformState& s) {
  const double gamma = Deg2Rad(s.pitch_deg);
  Eigen::Vector3d v;
  v.head<2>() = s.airspeed_mps * std::cos(gamma) * DirFromHeadingDeg(s.heading_deg) + m.Wind_EN();
  v.z() = s.climb_rate_mps;
  return v;
}

double CourseDeg(const PlatformModel& m, const PlatformState& s) {
  return HeadingDegFromDir(GroundVelocity_W(m, s).head<2>());
}

}  // namespace skytrack::sim::flight
