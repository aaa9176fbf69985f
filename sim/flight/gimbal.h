#pragma once
// Pan/tilt/roll gimbal on the aircraft: pointing modes, slew-rate and angle limits, jitter.
//
// Angles are MISB ST 0601 relative angles (geometry/attitude.h): pan = relative azimuth,
// clockwise from the nose; tilt = relative elevation, up positive; roll about the line of sight.
// Each Step:
//   1. aim: stare -> the fixed stare point; follow -> the entity's position (from the caller)
//      through a first-order lag T a' = target - a (T = follow_lag_s), stepped exactly for a
//      target moving linearly over the step, so a target at constant velocity v is trailed by
//      exactly v T;
//      scripted -> keyframe angles, linearly interpolated in time (held before the first and
//      after the last keyframe).
//   2. desired angles: the line of sight from the camera to the aim point expressed in the body
//      frame, d_B = R_WB^T (aim - p_WC): pan = atan2(d_B.y, d_B.x), tilt = atan2(-d_B.z,
//      |d_B.xy|), roll = 0 (stare and follow keep the relative roll at zero).
//   3. limits: the desired angles are clamped to [pan_min, pan_max] x [tilt_min, tilt_max]; each
//      axis then moves towards its target by at most slew_rate_dps * dt. When the pan range is a
//      full turn (max - min >= 360) pan is continuous: it slews the short way and wraps to
//      (-180, 180]; otherwise it never crosses the limits.
// Jitter is not part of the servo state: PointingWithJitter adds one N(0, jitter_deg) draw per
// axis (per frame) from a generator the run owns, on top of the servo angles.
#include <optional>
#include <random>

#include <Eigen/Core>

#include "geometry/attitude.h"
#include "scenario/scenario.h"

namespace skytrack::sim::flight {

struct GimbalModel {
  scenario::GimbalSpec spec;
  // Throws std::invalid_argument on values the scenario validator must reject.
  static GimbalModel FromSpec(const scenario::GimbalSpec& spec);
};

struct GimbalState {
  double t_s = 0;
  geometry::GimbalAngles angles;            // servo angles (no jitter), pan in (-180, 180]
  Eigen::Vector3d aim_W = Eigen::Vector3d::Zero();  // stare/follow: current aim point
  bool aim_valid = false;                   // follow: an aim point has been set
  Eigen::Vector3d target_W = Eigen::Vector3d::Zero();  // follow: the target at the last step
  bool target_valid = false;
};

// What the gimbal needs to know about the rest of the world at the end of a step.
struct GimbalInputs {
  double t_s = 0;                           // time at the end of the step
  Eigen::Matrix3d R_WB = Eigen::Matrix3d::Identity();  // aircraft body in W
  Eigen::Vector3d p_WC = Eigen::Vector3d::Zero();      // camera centre in W
  std::optional<Eigen::Vector3d> follow_target_W;      // follow: the entity now (none: absent)
};

// The servo target angles for the given aim (step 2 and the angle clamp of step 3).
geometry::GimbalAngles DesiredAngles(const GimbalModel& model, const GimbalInputs& in,
                                     const Eigen::Vector3d& aim_W);
// Scripted mode: the keyframe angles at t_s (before clamping).
geometry::GimbalAngles ScriptedAngles(const GimbalModel& model, double t_s);

// Starts already pointing at the target (no initial slew).
GimbalState InitialGimbalState(const GimbalModel& model, const GimbalInputs& in);

// Advances the servo by dt_s (the inputs are those at the end of the step).
void Step(const GimbalModel& model, const GimbalInputs& in, GimbalState* state, double dt_s);

// Servo angles plus jitter; draws exactly 3 normals from rng when jitter_deg > 0, none otherwise
// (rng may be null then). Elevation is kept in [-90, 90].
geometry::GimbalAngles PointingWithJitter(const GimbalModel& model, const GimbalState& state,
                                          std::mt19937_64* rng);

}  // namespace skytrack::sim::flight
