#include "geometry/camera.h"

#include <cmath>
#include <stdexcept>
#include <string>

#include <Eigen/Geometry>

namespace skytrack::geometry {
namespace {

constexpr double kPi = 3.14159265358979323846;
double Deg2Rad(double d) { return d * kPi / 180.0; }
double Rad2Deg(double r) { return r * 180.0 / kPi; }

std::array<float, 16> ToColumnMajorFloat(const Eigen::Matrix4d& m) {
  std::array<float, 16> out{};
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 4; ++r) out[static_cast<size_t>(4 * c + r)] = static_cast<float>(m(r, c));
  return out;
}

}  // namespace

Intrinsics Intrinsics::FromHfov(double hfov_deg, int width_px, int height_px) {
  if (!(hfov_deg > 0 && hfov_deg < 180))
    throw std::invalid_argument("Intrinsics::FromHfov: hfov_deg " + std::to_string(hfov_deg) +
                                " must be in (0, 180)");
  if (width_px <= 0 || height_px <= 0)
    throw std::invalid_argument("Intrinsics::FromHfov: image size " + std::to_string(width_px) +
                                "x" + std::to_string(height_px) + " must be positive");
  Intrinsics k;
  k.width_px = width_px;
  k.height_px = height_px;
  k.cx_px = 0.5 * width_px;
  k.cy_px = 0.5 * height_px;
  k.fx_px = k.cx_px / std::tan(0.5 * Deg2Rad(hfov_deg));
  k.fy_px = k.fx_px;
  return k;
}

double Intrinsics::hfov_deg() const { return Rad2Deg(2.0 * std::atan(0.5 * width_px / fx_px)); }
double Intrinsics::vfov_deg() const { return Rad2Deg(2.0 * std::atan(0.5 * height_px / fy_px)); }

PinholeCamera::PinholeCamera(Intrinsics intrinsics, CameraPose pose)
    : intrinsics_(intrinsics), pose_(pose) {}

Eigen::Vector3d PinholeCamera::ToCamera(const Eigen::Vector3d& p_W) const {
  return pose_.R_WC.transpose() * (p_W - pose_.p_WC);
}

bool PinholeCamera::Project(const Eigen::Vector3d& p_W, Eigen::Vector2d* uv_px) const {
  const Eigen::Vector3d p_C = ToCamera(p_W);
  if (!(p_C.z() > kMinDepth_m)) return false;
  const double inv_z = 1.0 / p_C.z();
  (*uv_px) << intrinsics_.fx_px * p_C.x() * inv_z + intrinsics_.cx_px,
      intrinsics_.fy_px * p_C.y() * inv_z + intrinsics_.cy_px;
  return true;
}

Eigen::Matrix<double, 2, 3> PinholeCamera::ProjectJacobian(const Eigen::Vector3d& p_W) const {
  const Eigen::Vector3d p_C = ToCamera(p_W);
  const double inv_z = 1.0 / p_C.z();
  Eigen::Matrix<double, 2, 3> d_uv_d_pC;
  d_uv_d_pC << intrinsics_.fx_px * inv_z, 0, -intrinsics_.fx_px * p_C.x() * inv_z * inv_z,  //
      0, intrinsics_.fy_px * inv_z, -intrinsics_.fy_px * p_C.y() * inv_z * inv_z;
  return d_uv_d_pC * pose_.R_WC.transpose();
}

Eigen::Vector3d PinholeCamera::RayDirection_W(const Eigen::Vector2d& uv_px) const {
  const Eigen::Vector3d d_C((uv_px.x() - intrinsics_.cx_px) / intrinsics_.fx_px,
                            (uv_px.y() - intrinsics_.cy_px) / intrinsics_.fy_px, 1.0);
  return pose_.R_WC * d_C.normalized();
}

Eigen::Matrix4d PinholeCamera::ViewMatrix() const {
  // GL eye axes in C: x_e = x_C, y_e = -y_C, z_e = -z_C.
  const Eigen::Matrix3d R_EC = Eigen::Vector3d(1, -1, -1).asDiagonal();
  const Eigen::Matrix3d R_EW = R_EC * pose_.R_WC.transpose();
  Eigen::Matrix4d V = Eigen::Matrix4d::Identity();
  V.topLeftCorner<3, 3>() = R_EW;
  V.topRightCorner<3, 1>() = -R_EW * pose_.p_WC;
  return V;
}

Eigen::Matrix4d PinholeCamera::ProjectionMatrix(double near_m, double far_m) const {
  if (!(near_m > 0 && far_m > near_m))
    throw std::invalid_argument("PinholeCamera::GlProjectionMatrix: need 0 < near_m (" +
                                std::to_string(near_m) + ") < far_m (" + std::to_string(far_m) +
                                ")");
  const double W = intrinsics_.width_px, H = intrinsics_.height_px;
  Eigen::Matrix4d P = Eigen::Matrix4d::Zero();
  P(0, 0) = 2.0 * intrinsics_.fx_px / W;
  P(0, 2) = 1.0 - 2.0 * intrinsics_.cx_px / W;
  P(1, 1) = 2.0 * intrinsics_.fy_px / H;
  P(1, 2) = 2.0 * intrinsics_.cy_px / H - 1.0;
  P(2, 2) = -(far_m + near_m) / (far_m - near_m);
  P(2, 3) = -2.0 * far_m * near_m / (far_m - near_m);
  P(3, 2) = -1.0;
  return P;
}

std::array<float, 16> PinholeCamera::GlViewMatrix() const {
  return ToColumnMajorFloat(ViewMatrix());
}

std::array<float, 16> PinholeCamera::GlProjectionMatrix(double near_m, double far_m) const {
  return ToColumnMajorFloat(ProjectionMatrix(near_m, far_m));
}

}  // namespace skytrack::geometry
