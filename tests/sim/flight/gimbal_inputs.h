#pragma once
// Gimbal inputs shared by the gimbal tests (gimbal_test.cc, aim_test.cc). Header-only.
#include <Eigen/Core>

#include "geometry/attitude.h"
#include "sim/flight/gimbal.h"

namespace skytrack::sim::flight::test_support {

// The aircraft level, heading north, its camera at p_WC, at time t_s.
inline GimbalInputs LevelNorthAt(double t_s, const Eigen::Vector3d& p_WC) {
  GimbalInputs in;
  in.t_s = t_s;
  in.R_WB = geometry::BodyRotation_WB({0, 0, 0});
  in.p_WC = p_WC;
  return in;
}

}  // namespace skytrack::sim::flight::test_support
