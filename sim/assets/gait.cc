#include "sim/assets/gait.h"

#include <algorithm>
#include <cmath>

namespace skytrack::sim::assets {
namespace {

constexpr double kPi = 3.14159265358979323846;

Eigen::Matrix3d RotY(double a) { return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitY()).toRotationMatrix(); }

// Angles of one side at its own phase (the right side runs half a cycle behind the left).
struct Side {
  double hip, knee, shoulder, elbow;
};

Side SideAngles(Gait gait, double phi) {
  const double swing = std::max(0.0, std::cos(phi));  // > 0 while the leg swings forward
  switch (gait) {
    case Gait::kWalk:
      // Hip +-23 deg about 3 deg flexion; knee up to ~55 deg in mid-swing (hip passing
      // neutral, moving forward); arm +-20 deg opposite to the same-side leg.
      return {0.05 + 0.40 * std::sin(phi), 0.10 + 0.85 * swing * swing, -0.35 * std::sin(phi),
              0.30 + 0.12 * (1.0 - std::sin(phi))};
    case Gait::kRun:
      // Larger hip range, knee up to ~95 deg in swing, arms pumping with bent elbows.
      return {0.15 + 0.60 * std::sin(phi), 0.30 + 1.35 * std::pow(swing, 1.5),
              -0.60 * std::sin(phi), 1.35 + 0.15 * std::sin(phi)};
    case Gait::kStand:
      break;
  }
  return {0.0, 0.02, 0.0, 0.10};
}

}  // namespace

std::string ToString(Gait gait) {
  switch (gait) {
    case Gait::kStand: return "stand";
    case Gait::kWalk: return "walk";
    case Gait::kRun: return "run";
  }
  return "?";
}

JointAngles GaitAngles(Gait gait, double phase_rad) {
  const Side l = SideAngles(gait, phase_rad);
  const Side r = SideAngles(gait, phase_rad + kPi);
  JointAngles a;
  a.hip_l_rad = l.hip;
  a.hip_r_rad = r.hip;
  a.knee_l_rad = l.knee;
  a.knee_r_rad = r.knee;
  a.shoulder_l_rad = l.shoulder;
  a.shoulder_r_rad = r.shoulder;
  a.elbow_l_rad = l.elbow;
  a.elbow_r_rad = r.elbow;
  // Two bobs per stride (one per step): lowest at double support.
  switch (gait) {
    case Gait::kWalk:
      a.torso_lean_rad = 0.03;
      a.bob_m = 0.02 * std::cos(2 * phase_rad);
      break;
    case Gait::kRun:
      a.torso_lean_rad = 0.15;
      a.bob_m = 0.04 * std::cos(2 * phase_rad);
      break;
    case Gait::kStand:
      break;
  }
  return a;
}

double StrideLength_m(Gait gait, double height_m) {
  // Stride ~0.83 H walking (1.45 m at 1.75 m: 0.97 strides/s at 1.4 m/s) and ~1.5 H running.
  switch (gait) {
    case Gait::kWalk: return 0.83 * height_m;
    case Gait::kRun: return 1.5 * height_m;
    case Gait::kStand: break;
  }
  return 0.0;
}

double PhaseAdvance_rad(Gait gait, double height_m, double distance_m) {
  const double stride = StrideLength_m(gait, height_m);
  return stride > 0 ? 2 * kPi * distance_m / stride : 0.0;
}

NodeRotations GaitRotations(const JointAngles& a) {
  // Person faces +x with y to the left: R_y(-t) swings a hanging limb forward, R_y(+t) back.
  NodeRotations r;
  r["upper_leg_l"] = RotY(-a.hip_l_rad);
  r["upper_leg_r"] = RotY(-a.hip_r_rad);
  r["lower_leg_l"] = RotY(a.knee_l_rad);
  r["lower_leg_r"] = RotY(a.knee_r_rad);
  r["upper_arm_l"] = RotY(-a.shoulder_l_rad);
  r["upper_arm_r"] = RotY(-a.shoulder_r_rad);
  r["lower_arm_l"] = RotY(-a.elbow_l_rad);
  r["lower_arm_r"] = RotY(-a.elbow_r_rad);
  r["torso"] = RotY(a.torso_lean_rad);
  return r;
}

}  // namespace skytrack::sim::assets
