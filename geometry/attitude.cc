#include "geometry/attitude.h"

#include <cmath>

namespace skytrack::geometry {
namespace {

constexpr double kPi = 3.14159265358979323846;
double Deg2Rad(double d) { return d * kPi / 180.0; }
double Rad2Deg(double r) { return r * 180.0 / kPi; }

}  // namespace

double Wrap360(double deg) {
  double w = std::fmod(deg, 360.0);
  if (w < 0) w += 360.0;
  if (w >= 360.0) w -= 360.0;  // fmod of a tiny negative number
  return w + 0.0;              // -0 -> +0 (written to CSV files)
}

double Wrap180(double deg) {
  double w = Wrap360(deg);
  if (w > 180.0) w -= 360.0;
  return w;
}

Eigen::Matrix3d RotationFromEulerZYX(const EulerZYX& e) {
  const double ca = std::cos(e.yaw_rad), sa = std::sin(e.yaw_rad);
  const double cb = std::cos(e.pitch_rad), sb = std::sin(e.pitch_rad);
  const double cc = std::cos(e.roll_rad), sc = std::sin(e.roll_rad);
  Eigen::Matrix3d R;
  R << ca * cb, ca * sb * sc - sa * cc, ca * sb * cc + sa * sc,  //
      sa * cb, sa * sb * sc + ca * cc, sa * sb * cc - ca * sc,   //
      -sb, cb * sc, cb * cc;
  return R;
}

EulerZYX EulerZYXFromRotation(const Eigen::Matrix3d& R) {
  EulerZYX e;
  // cos(pitch) from the first column; atan2 keeps pitch accurate near +-90 deg (asin does not).
  const double cb = std::hypot(R(0, 0), R(1, 0));
  if (cb > 1e-12) {
    e.yaw_rad = std::atan2(R(1, 0), R(0, 0));
    e.roll_rad = std::atan2(R(2, 1), R(2, 2));
    e.pitch_rad = std::atan2(-R(2, 0), cb);
  } else {
    // Gimbal lock: only yaw +/- roll is defined; put it all in yaw (R01 = -sin(yaw), R11 = cos).
    e.pitch_rad = std::copysign(0.5 * kPi, -R(2, 0));
    e.roll_rad = 0;
    e.yaw_rad = std::atan2(-R(0, 1), R(1, 1));
  }
  return e;
}

Eigen::Matrix3d R_WN() {
  Eigen::Matrix3d R;
  R << 0, 1, 0,  //
      1, 0, 0,   //
      0, 0, -1;
  return R;
}

Eigen::Matrix3d R_GC() {
  // Columns: camera x (right) = G y, camera y (down) = G z, camera z (forward) = G x.
  Eigen::Matrix3d R;
  R << 0, 0, 1,  //
      1, 0, 0,   //
      0, 1, 0;
  return R;
}

Eigen::Matrix3d BodyRotation_WB(const PlatformAttitude& a) {
  return R_WN() * RotationFromEulerZYX({Deg2Rad(a.heading_deg), Deg2Rad(a.pitch_deg),
                                        Deg2Rad(a.roll_deg)});
}

PlatformAttitude PlatformAttitudeFromBody(const Eigen::Matrix3d& R_WB) {
  const EulerZYX e = EulerZYXFromRotation(R_WN().transpose() * R_WB);
  return {Wrap360(Rad2Deg(e.yaw_rad)), Rad2Deg(e.pitch_rad), Wrap180(Rad2Deg(e.roll_rad))};
}

Eigen::Matrix3d GimbalRotation_BG(const GimbalAngles& g) {
  return RotationFromEulerZYX(
      {Deg2Rad(g.azimuth_deg), Deg2Rad(g.elevation_deg), Deg2Rad(g.roll_deg)});
}

GimbalAngles GimbalAnglesFromRotation(const Eigen::Matrix3d& R_BG) {
  const EulerZYX e = EulerZYXFromRotation(R_BG);
  return {Wrap180(Rad2Deg(e.yaw_rad)), Rad2Deg(e.pitch_rad), Wrap180(Rad2Deg(e.roll_rad))};
}

Eigen::Matrix3d CameraRotation_WC(const PlatformAttitude& platform, const GimbalAngles& gimbal) {
  return BodyRotation_WB(platform) * GimbalRotation_BG(gimbal) * R_GC();
}

GimbalAngles GimbalAnglesFromCamera(const Eigen::Matrix3d& R_WC,
                                    const PlatformAttitude& platform) {
  const Eigen::Matrix3d R_BG = BodyRotation_WB(platform).transpose() * R_WC * R_GC().transpose();
  return GimbalAnglesFromRotation(R_BG);
}

}  // namespace skytrack::geometry
