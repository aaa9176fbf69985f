#pragma once
// Pan/tilt/roll gimbal on the aircraft: pointing modes, slew-rate and angle limits, jitter.
//
// Angles are MISB ST 0601 relative angles (geometry/attitude.h): pan = relative azimuth,
// clockwise from the nose; tilt = relative elevation, up positive; roll about the line of sight.
// Each Step:
//   1. aim: stare -> the fixed stare point; follow -> the entity's position (from the caller)
//      through a first-order lag T a' = target - a (T = follow_lag_s), stepped exactly for a
//      target moving linearly over the step, so a target at constant velocity v is trailed by
//      exactly v T; track -> the commanded aim point (sim/flight/flight.h SensorCommand) through
//      the same lag; without a command the aim point is held (it starts at stare_point_m);
//      scripted -> the keyframes, linearly interpolated in time (held before the first and
//      after the last keyframe). An angle keyframe gives body-relative pan/tilt/roll; an aim
//      keyframe gives a point in W (GimbalModel::aim_W) whose line-of-sight angles (step 2) at
//      the current pose are its pan/tilt, so the camera keeps pointing at it however the
//      aircraft turns. Between two aim keyframes the aim point moves linearly from one point to
//      the other and the angles are those of the moving point; between an aim and an angle
//      keyframe the two sets of body angles (the aim keyframe's at the current pose) are
//      interpolated, pan the short way round; between two angle keyframes the angles are
//      interpolated as numbers. Roll is interpolated linearly in every case.
//   2. desired angles: the line of sight from the camera to the aim point expressed in the body
//      frame, d_B = R_WB^T (aim - p_WC): pan = atan2(d_B.y, d_B.x), tilt = atan2(-d_B.z,
//      |d_B.xy|), roll = 0 (stare and follow keep the relative roll at zero).
//   3. limits: the desired angles are clamped to [pan_min, pan_max] x [tilt_min, tilt_max]; each
//      axis then moves towards its target by at most slew_rate_dps * dt. When the pan range is a
//      full turn (max - min >= 360) pan is continuous: it slews the short way and wraps to
//      (-180, 180]; otherwise it never crosses the limits.
// Jitter is not part of the servo state: PointingWithJitter adds one N(0, jitter_deg) draw per
// axis (per frame) from a generator the run owns, on top of the servo angles.
#include <functional>
#include <optional>
#include <random>
#include <vector>

#include <Eigen/Core>

#include "geometry/attitude.h"
#include "scenario/scenario.h"

namespace skytrack::sim::flight {

// Ground height of the terrain at (east_m, north_m), for aim keyframes given as [e, n].
using GroundHeightFn = std::function<double(double east_m, double north_m)>;

struct GimbalModel {
  scenario::GimbalSpec spec;
  // One per script keyframe: the aim point in W of an aim keyframe (up from ground_height_m
  // when aim_m has 2 values), nullopt for an angle keyframe.
  std::vector<std::optional<Eigen::Vector3d>> aim_W;
  // Throws std::invalid_argument on values the scenario validator must reject. ground_height_m:
  // the terrain height for [e, n] aim points (empty: flat ground at up = 0).
  static GimbalModel FromSpec(const scenario::GimbalSpec& spec,
                              const GroundHeightFn& ground_height_m = {});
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
// The line-of-sight angles of aim_W from the camera (step 2, no clamping; roll 0).
geometry::GimbalAngles LineOfSightAngles(const GimbalInputs& in, const Eigen::Vector3d& aim_W);
// Scripted mode: the keyframe angles at in.t_s and the pose of `in` (before clamping).
geometry::GimbalAngles ScriptedAngles(const GimbalModel& model, const GimbalInputs& in);

// Starts already pointing at the target (no initial slew).
GimbalState InitialGimbalState(const GimbalModel& model, const GimbalInputs& in);

// Advances the servo by dt_s (the inputs are those at the end of the step).
void Step(const GimbalModel& model, const GimbalInputs& in, GimbalState* state, double dt_s);

// Servo angles plus jitter; draws exactly 3 normals from rng when jitter_deg > 0, none otherwise
// (rng may be null then). Elevation is kept in [-90, 90].
geometry::GimbalAngles PointingWithJitter(const GimbalModel& model, const GimbalState& state,
                                          std::mt19937_64* rng);

}  // namespace skytrack::sim::flight
