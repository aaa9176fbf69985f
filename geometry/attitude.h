#pragma once
// MISB ST 0601 attitudes <-> rotation matrices.
//
// Frames:
//   W  world, East-North-Up.            N  local North-East-Down (same origin).
//   B  aircraft body: x forward (nose), y right wing, z down.
//   G  gimbal line-of-sight frame: x along the optical axis, y right, z down (as B when all
//      gimbal angles are 0: the camera looks along the nose).
//   C  camera, OpenCV: x right, y down, z forward; R_GC = [G_y G_z G_x].
// Platform (MISB tags 5, 6, 7): R_NB = Rz(heading) Ry(pitch) Rx(roll) (aerospace ZYX Euler,
//   heading clockwise from true north, pitch nose up positive, roll right wing down positive).
// Gimbal (MISB tags 18, 19, 20): R_BG = Rz(azimuth) Ry(elevation) Rx(roll), the same ZYX
//   sequence in the body frame: azimuth clockwise from the nose (seen from above), elevation up
//   positive (looking down is negative), roll clockwise about the line of sight seen from behind.
// R_WC = R_WN R_NB R_BG R_GC with R_WN = [0 1 0; 1 0 0; 0 0 -1].
// Reference: MISB ST 0601.17 tags 5-7 and 18-20; Stevens & Lewis, Aircraft Control and
// Simulation, 3rd ed., section 1.3 (ZYX Euler angles).
#include <Eigen/Core>

namespace skytrack::geometry {

struct PlatformAttitude {
  double heading_deg = 0;   // [0, 360) when produced here
  double pitch_deg = 0;     // [-90, 90]
  double roll_deg = 0;      // (-180, 180]
};

struct GimbalAngles {
  double azimuth_deg = 0;    // relative to the nose; any value accepted, (-180, 180] produced
  double elevation_deg = 0;  // [-90, 90]
  double roll_deg = 0;       // (-180, 180]
};

// Z-Y-X Euler angles (radians) of a rotation R = Rz(yaw) Ry(pitch) Rx(roll).
struct EulerZYX {
  double yaw_rad = 0, pitch_rad = 0, roll_rad = 0;
};
Eigen::Matrix3d RotationFromEulerZYX(const EulerZYX& e);
// Inverse of RotationFromEulerZYX. At gimbal lock (|pitch| = 90 deg) roll is set to 0 and yaw
// takes the whole rotation about the vertical, so RotationFromEulerZYX reproduces R.
EulerZYX EulerZYXFromRotation(const Eigen::Matrix3d& R);

// Constant frame changes.
Eigen::Matrix3d R_WN();   // NED -> ENU
Eigen::Matrix3d R_GC();   // camera (OpenCV) axes in the gimbal line-of-sight frame

// Body orientation in W from the platform angles, and back.
Eigen::Matrix3d BodyRotation_WB(const PlatformAttitude& a);
PlatformAttitude PlatformAttitudeFromBody(const Eigen::Matrix3d& R_WB);

// Gimbal frame in the body frame from the relative angles, and back.
Eigen::Matrix3d GimbalRotation_BG(const GimbalAngles& g);
GimbalAngles GimbalAnglesFromRotation(const Eigen::Matrix3d& R_BG);

// Camera orientation in W from platform and gimbal angles.
Eigen::Matrix3d CameraRotation_WC(const PlatformAttitude& platform, const GimbalAngles& gimbal);
// The relative gimbal angles that give camera orientation R_WC on a platform with attitude
// `platform` (inverse of CameraRotation_WC for fixed platform angles).
GimbalAngles GimbalAnglesFromCamera(const Eigen::Matrix3d& R_WC, const PlatformAttitude& platform);

// Wrap an angle in degrees to [0, 360) and to (-180, 180].
double Wrap360(double deg);
double Wrap180(double deg);

}  // namespace skytrack::geometry
