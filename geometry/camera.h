#pragma once
// Pinhole camera model shared by the renderer, the truth extraction and the tracker.
//
// Frames (geometry/README.md "Conventions"):
//   W: local East-North-Up at the scenario origin, metres, z up.
//   C: x right, y down, z forward along the optical axis (OpenCV).
//   X_WC = {R_WC, p_WC}: R_WC's columns are C's axes expressed in W, p_WC the camera centre in W.
// Pixels are continuous; (0,0) is the top-left corner of the top-left pixel, pixel (i,j) covers
// [i,i+1) x [j,j+1), so the image centre is (W/2, H/2). Images are stored top row first.
#include <array>

#include <Eigen/Core>

namespace skytrack::geometry {

struct Intrinsics {
  int width_px = 0, height_px = 0;
  double fx_px = 0, fy_px = 0, cx_px = 0, cy_px = 0;

  // Square pixels, principal point at the image centre: fx = (W/2) / tan(hfov/2), fy = fx,
  // cx = W/2, cy = H/2. hfov_deg must be in (0, 180) and the size positive (checked, throws
  // std::invalid_argument).
  static Intrinsics FromHfov(double hfov_deg, int width_px, int height_px);
  // 2 atan((W/2)/fx) and 2 atan((H/2)/fy), degrees.
  double hfov_deg() const;
  double vfov_deg() const;
};

struct CameraPose {
  Eigen::Matrix3d R_WC = Eigen::Matrix3d::Identity();
  Eigen::Vector3d p_WC = Eigen::Vector3d::Zero();
};

class PinholeCamera final {
 public:
  // Points closer than this in front of the camera (z_C, metres) do not project.
  static constexpr double kMinDepth_m = 1e-6;

  PinholeCamera(Intrinsics intrinsics, CameraPose pose);

  const Intrinsics& intrinsics() const { return intrinsics_; }
  const CameraPose& pose() const { return pose_; }

  // World point in camera coordinates: p_C = R_WC^T (p_W - p_WC).
  Eigen::Vector3d ToCamera(const Eigen::Vector3d& p_W) const;

  // u = fx x/z + cx, v = fy y/z + cy with (x,y,z) = p_C. False (uv untouched) when the point is
  // behind the camera (z_C <= kMinDepth_m). The point need not be inside the image.
  bool Project(const Eigen::Vector3d& p_W, Eigen::Vector2d* uv_px) const;

  // d(uv)/d(p_W), analytic (Hartley & Zisserman, 2nd ed., eq. 6.2 differentiated):
  //   d(uv)/d(p_C) = [fx/z, 0, -fx x/z^2; 0, fy/z, -fy y/z^2],  d(p_C)/d(p_W) = R_WC^T.
  // Valid where Project is true.
  Eigen::Matrix<double, 2, 3> ProjectJacobian(const Eigen::Vector3d& p_W) const;

  // Unit ray direction in W through pixel uv: R_WC * normalise((u-cx)/fx, (v-cy)/fy, 1).
  Eigen::Vector3d RayDirection_W(const Eigen::Vector2d& uv_px) const;

  // Unit optical axis in W (the third column of R_WC).
  Eigen::Vector3d OpticalAxis_W() const { return pose_.R_WC.col(2); }

  // OpenGL view matrix (column-major): world -> GL eye coordinates (x right, y up, looking down
  // -z), i.e. diag(1,-1,-1) * [R_WC^T | -R_WC^T p_WC].
  std::array<float, 16> GlViewMatrix() const;

  // OpenGL projection matrix (column-major) for a viewport of width_px x height_px. With the
  // standard viewport transform x_win = (x_ndc+1) W/2, y_win = (y_ndc+1) H/2 (y up from the
  // bottom row) and the rows flipped to top-first (v = H - y_win), every world point lands on
  // exactly the pixel Project gives:
  //   P = [2fx/W, 0, 1-2cx/W, 0; 0, 2fy/H, 2cy/H-1, 0; 0, 0, -(f+n)/(f-n), -2fn/(f-n); 0,0,-1,0].
  // 0 < near_m < far_m (checked, throws std::invalid_argument).
  std::array<float, 16> GlProjectionMatrix(double near_m, double far_m) const;

  // The same matrices in double precision (row-major Eigen), for tests and CPU-side use.
  Eigen::Matrix4d ViewMatrix() const;
  Eigen::Matrix4d ProjectionMatrix(double near_m, double far_m) const;

 private:
  Intrinsics intrinsics_;
  CameraPose pose_;
};

}  // namespace skytrack::geometry
