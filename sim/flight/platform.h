#pragma once
// Fixed-wing platform kinematics and pattern guidance (orbit, racetrack, waypoints).
//
// Model / state split (STYLE.md): PlatformModel is built once from scenario::PlatformSpec and is
// const; PlatformState is a plain value; Step(model, &state, dt) advances it.
//
// Kinematics (Beard & McLain, Small Unmanned Aircraft, 2012, sections 9.2 and 10.2):
//   air velocity  v_a = V_a (sin psi, cos psi)  in (east, north); psi = heading, clockwise from N
//   ground velocity = v_a + wind                 (the heading crabs into a cross wind)
//   coordinated turn: psi_dot = g tan(phi) / V_a, phi = bank (right wing down positive)
//   bank command phi_c = atan(V_a psi_dot_c / g), clamped to +-max_bank_deg, reached at a
//   limited roll rate; so the turn rate is limited to g tan(max_bank) / V_a.
//   altitude: climbs/descends towards the target at <= max_climb_rate_mps; pitch = flight-path
//   angle asin(climb / V_a) (angle of attack ignored), 0 in level flight.
// Guidance: a vector field gives the desired course direction (Nelson et al., "Vector Field Path
// Following for Miniature Air Vehicles", IEEE T-RO 23(3), 2007): for an orbit of radius r about
// c, chi_d = tangent rotated inward by atan(k (d - r) / r); for a line, the line direction rotated
// towards it by atan(e / chase_m). The heading that flies that course in the wind follows from the
// wind triangle; a proportional heading loop plus the orbit's feed-forward turn rate gives
// psi_dot_c.
// Patterns:
//   orbit:     centre_m, radius_m, direction; starts on the circle at initial_phase_deg
//              (counter-clockwise from east), already on course and banked.
//   racetrack: two straights of racetrack_length_m along racetrack_heading_deg, radius_m apart
//              x2, joined by semicircles of radius_m, centred on centre_m; direction = the sense
//              of circulation seen from above. Starts where the ray from the centre at
//              initial_phase_deg meets the track.
//   waypoints: starts at waypoint 0 heading for waypoint 1, follows the straight legs between
//              consecutive waypoints and loops back from the last to the first. A waypoint is
//              passed when the aircraft is within the acceptance radius of it or beyond the
//              perpendicular through it. Each waypoint's up component is the altitude (above
//              the ENU origin) flown towards it; altitude_m is used by orbit and racetrack.
#include <cstddef>
#include <stdexcept>

#include <Eigen/Core>

#include "geometry/attitude.h"
#include "scenario/scenario.h"

namespace skytrack::sim::flight {

struct PlatformModel {
  scenario::PlatformSpec spec;
  // Aircraft constants not in the scenario (documented defaults).
  double gravity_mps2 = 9.80665;
  double max_roll_rate_dps = 30;      // bank changes at most this fast
  double max_climb_rate_mps = 3;      // altitude changes at most this fast
  double altitude_gain_per_s = 0.3;   // climb rate command = gain * altitude error (then limited)
  double heading_gain_per_s = 0.8;    // psi_dot_c = ff + gain * heading error
  double orbit_gain = 3.0;            // k of the orbit vector field
  double max_substep_s = 0.01;        // Step integrates in sub-steps no longer than this

  // Throws std::invalid_argument on values the scenario validator must reject (non-positive
  // airspeed or radius, fewer than 2 waypoints for the waypoint pattern, ...).
  static PlatformModel FromSpec(const scenario::PlatformSpec& spec);

  // Wind velocity (where it blows TO) in (east, north), m/s.
  Eigen::Vector2d Wind_EN() const;
  // Smallest radius the aircraft can turn at max bank in still air: V_a^2 / (g tan(max_bank)).
  double MinTurnRadius_m() const;
};

struct PlatformState {
  double t_s = 0;
  Eigen::Vector3d p_W = Eigen::Vector3d::Zero();  // aircraft position, ENU
  double heading_deg = 0;                         // of the nose / air velocity, [0, 360)
  double bank_deg = 0;                            // right wing down positive
  double pitch_deg = 0;                           // flight-path angle, nose up positive
  double airspeed_mps = 0;
  double climb_rate_mps = 0;
  size_t waypoint_index = 1;                      // waypoints: the waypoint being flown to
};

// Start of the pattern (see the header comment), on course for the wind, banked for the
// feed-forward turn rate.
PlatformState InitialPlatformState(const PlatformModel& model);

// Advance by dt_s >= 0 (sub-stepped).
void Step(const PlatformModel& model, PlatformState* state, double dt_s);

// MISB platform angles (heading clockwise from north, pitch nose up, roll right wing down).
geometry::PlatformAttitude AttitudeOf(const PlatformState& state);
// Ground velocity (east, north, up), m/s: air velocity + wind.
Eigen::Vector3d GroundVelocity_W(const PlatformModel& model, const PlatformState& state);
// Course over the ground, degrees clockwise from north, [0, 360).
double CourseDeg(const PlatformModel& model, const PlatformState& state);

// Heading (degrees clockwise from north) that flies the ground course `course_dir_EN` (unit) at
// airspeed_mps in wind_EN; *ground_speed_mps receives the resulting speed over the ground.
// When the cross wind exceeds the airspeed the aircraft points straight across it.
// Wind triangle: Beard & McLain eq. 2.12.
double CrabHeadingDeg(const Eigen::Vector2d& course_dir_EN, double airspeed_mps,
                      const Eigen::Vector2d& wind_EN, double* ground_speed_mps = nullptr);

}  // namespace skytrack::sim::flight
