#include "geometry/camera.h"

#include <cmath>
#include <random>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "geometry/attitude.h"
#include "geometry/ray.h"

namespace skytrack::geometry {
namespace {

// A camera 250 m up, looking down and ahead at an oblique angle, slightly rolled.
PinholeCamera ObliqueCamera(double hfov_deg = 30, int w = 1280, int h = 720) {
  CameraPose pose;
  pose.p_WC = {-120.0, 80.0, 250.0};
  pose.R_WC = CameraRotation_WC({37.0, 2.0, -8.0}, {25.0, -40.0, 3.0});
  return PinholeCamera(Intrinsics::FromHfov(hfov_deg, w, h), pose);
}

TEST(IntrinsicsTest, FromHfovFollowsThePixelConvention) {
  const Intrinsics k = Intrinsics::FromHfov(60.0, 1280, 720);
  EXPECT_DOUBLE_EQ(k.cx_px, 640.0);
  EXPECT_DOUBLE_EQ(k.cy_px, 360.0);
  EXPECT_NEAR(k.fx_px, 640.0 / std::tan(M_PI / 6), 1e-9);
  EXPECT_DOUBLE_EQ(k.fx_px, k.fy_px);
  EXPECT_NEAR(k.hfov_deg(), 60.0, 1e-12);
  EXPECT_NEAR(k.vfov_deg(), 2 * std::atan(360.0 / k.fy_px) * 180 / M_PI, 1e-12);
  EXPECT_LT(k.vfov_deg(), k.hfov_deg());
}

TEST(IntrinsicsTest, FromHfovRejectsBadInput) {
  EXPECT_THROW(Intrinsics::FromHfov(0.0, 640, 480), std::invalid_argument);
  EXPECT_THROW(Intrinsics::FromHfov(180.0, 640, 480), std::invalid_argument);
  EXPECT_THROW(Intrinsics::FromHfov(30.0, 0, 480), std::invalid_argument);
}

TEST(PinholeCameraTest, OpticalAxisPointProjectsToImageCentre) {
  const PinholeCamera cam = ObliqueCamera();
  Eigen::Vector2d uv;
  ASSERT_TRUE(cam.Project(cam.pose().p_WC + 100.0 * cam.OpticalAxis_W(), &uv));
  EXPECT_NEAR(uv.x(), 640.0, 1e-9);
  EXPECT_NEAR(uv.y(), 360.0, 1e-9);
}

TEST(PinholeCameraTest, CameraAxesMapToImageDirections) {
  // Looking straight down with the aircraft heading north: image right = east, image down = south.
  CameraPose pose;
  pose.p_WC = {0, 0, 100};
  pose.R_WC = CameraRotation_WC({0, 0, 0}, {0, -90, 0});
  const PinholeCamera cam(Intrinsics::FromHfov(90, 200, 100), pose);
  Eigen::Vector2d centre, east, north;
  ASSERT_TRUE(cam.Project({0, 0, 0}, &centre));
  ASSERT_TRUE(cam.Project({10, 0, 0}, &east));
  ASSERT_TRUE(cam.Project({0, 10, 0}, &north));
  EXPECT_NEAR(centre.x(), 100, 1e-9);
  EXPECT_NEAR(centre.y(), 50, 1e-9);
  EXPECT_NEAR(east.x(), 110, 1e-9);   // fx = 100, 10 m at 100 m range -> 10 px
  EXPECT_NEAR(east.y(), 50, 1e-9);
  EXPECT_NEAR(north.x(), 100, 1e-9);
  EXPECT_NEAR(north.y(), 40, 1e-9);   // north is up in the image
}

TEST(PinholeCameraTest, PointBehindCameraDoesNotProject) {
  const PinholeCamera cam = ObliqueCamera();
  Eigen::Vector2d uv(-7, -7);
  EXPECT_FALSE(cam.Project(cam.pose().p_WC - 10.0 * cam.OpticalAxis_W(), &uv));
  EXPECT_FALSE(cam.Project(cam.pose().p_WC, &uv));
  EXPECT_EQ(uv, Eigen::Vector2d(-7, -7));
}

// pixel -> ray -> ground-plane intersection -> project back = same pixel.
TEST(PinholeCameraTest, PixelRayGroundRoundTrip) {
  const PinholeCamera cam = ObliqueCamera();
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(0, 1280), v(0, 720);
  for (int i = 0; i < 200; ++i) {
    const double u_px = u(rng), v_px = v(rng);  // fixed draw order (argument order is unspecified)
    const Eigen::Vector2d uv(u_px, v_px);
    const Eigen::Vector3d ray = cam.RayDirection_W(uv);
    EXPECT_NEAR(ray.norm(), 1.0, 1e-12);
    const auto ground = IntersectHorizontalPlane(cam.pose().p_WC, ray, 0.0);
    ASSERT_TRUE(ground.has_value()) << uv.transpose();
    Eigen::Vector2d back;
    ASSERT_TRUE(cam.Project(*ground, &back));
    EXPECT_NEAR(back.x(), uv.x(), 1e-9);
    EXPECT_NEAR(back.y(), uv.y(), 1e-9);
  }
  // Corners of the image too (the pixel convention's extreme values).
  for (const Eigen::Vector2d& uv : {Eigen::Vector2d(0, 0), Eigen::Vector2d(1280, 720)}) {
    const auto ground = IntersectHorizontalPlane(cam.pose().p_WC, cam.RayDirection_W(uv));
    ASSERT_TRUE(ground.has_value());
    Eigen::Vector2d back;
    ASSERT_TRUE(cam.Project(*ground, &back));
    EXPECT_NEAR((back - uv).norm(), 0.0, 1e-9);
  }
}

TEST(PinholeCameraTest, ProjectJacobianMatchesCentralDifference) {
  const PinholeCamera cam = ObliqueCamera(12.0);
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(0, 1280), v(0, 720), range(50, 800);
  for (int i = 0; i < 50; ++i) {
    const double r_m = range(rng), u_px = u(rng), v_px = v(rng);  // fixed draw order
    const Eigen::Vector3d p_W = cam.pose().p_WC + r_m * cam.RayDirection_W({u_px, v_px});
    const Eigen::Matrix<double, 2, 3> J = cam.ProjectJacobian(p_W);
    Eigen::Matrix<double, 2, 3> J_num;
    const double h = 1e-4;
    for (int k = 0; k < 3; ++k) {
      Eigen::Vector3d dp = Eigen::Vector3d::Zero();
      dp(k) = h;
      Eigen::Vector2d plus, minus;
      ASSERT_TRUE(cam.Project(p_W + dp, &plus));
      ASSERT_TRUE(cam.Project(p_W - dp, &minus));
      J_num.col(k) = (plus - minus) / (2 * h);
    }
    EXPECT_LT((J - J_num).cwiseAbs().maxCoeff(), 1e-6 * (1.0 + J.cwiseAbs().maxCoeff()))
        << "J=\n" << J << "\nJ_num=\n" << J_num;
  }
}

// Applies the float GL matrices as the GL pipeline does and converts to top-row-first pixels.
Eigen::Vector2d GlPixel(const std::array<float, 16>& view, const std::array<float, 16>& proj,
                        const Eigen::Vector3d& p_W, int w, int h, double* ndc_z) {
  Eigen::Matrix4d V, P;
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 4; ++r) {
      V(r, c) = view[static_cast<size_t>(4 * c + r)];
      P(r, c) = proj[static_cast<size_t>(4 * c + r)];
    }
  const Eigen::Vector4d clip = P * V * p_W.homogeneous();
  const Eigen::Vector3d ndc = clip.head<3>() / clip.w();
  *ndc_z = ndc.z();
  const double x_win = (ndc.x() + 1.0) * 0.5 * w;
  const double y_win = (ndc.y() + 1.0) * 0.5 * h;  // from the bottom row
  return {x_win, h - y_win};
}

TEST(PinholeCameraTest, GlMatricesReproduceProject) {
  for (const auto& [w, h, hfov] : {std::tuple{1280, 720, 30.0}, std::tuple{640, 480, 75.0},
                                   std::tuple{333, 211, 4.0}}) {
    const PinholeCamera cam = ObliqueCamera(hfov, w, h);
    const double near_m = 1.0, far_m = 5000.0;
    const auto view = cam.GlViewMatrix();
    const auto proj = cam.GlProjectionMatrix(near_m, far_m);
    std::mt19937_64 rng(3);
    std::uniform_real_distribution<double> u(-0.2 * w, 1.2 * w), v(-0.2 * h, 1.2 * h),
        range(20, 2000);
    for (int i = 0; i < 100; ++i) {
      const double r_m = range(rng), u_px = u(rng), v_px = v(rng);  // fixed draw order
      const Eigen::Vector3d p_W = cam.pose().p_WC + r_m * cam.RayDirection_W({u_px, v_px});
      Eigen::Vector2d uv;
      ASSERT_TRUE(cam.Project(p_W, &uv));
      double ndc_z = 0;
      const Eigen::Vector2d gl = GlPixel(view, proj, p_W, w, h, &ndc_z);
      // Float matrices: a few thousandths of a pixel.
      EXPECT_NEAR(gl.x(), uv.x(), 5e-3) << w << "x" << h << " hfov " << hfov;
      EXPECT_NEAR(gl.y(), uv.y(), 5e-3) << w << "x" << h << " hfov " << hfov;
      EXPECT_GT(ndc_z, -1.0);
      EXPECT_LT(ndc_z, 1.0);
    }
    // Depth range: near plane -> -1, far plane -> +1 (double matrices, exact maths).
    const Eigen::Matrix4d PV = cam.ProjectionMatrix(near_m, far_m) * cam.ViewMatrix();
    for (const auto& [d, expect] : {std::pair{near_m, -1.0}, std::pair{far_m, 1.0}}) {
      const Eigen::Vector4d clip = PV * (cam.pose().p_WC + d * cam.OpticalAxis_W()).homogeneous();
      EXPECT_NEAR(clip.z() / clip.w(), expect, 1e-9);
    }
  }
}

TEST(PinholeCameraTest, GlMatricesAreColumnMajor) {
  const PinholeCamera cam = ObliqueCamera();
  const auto view = cam.GlViewMatrix();
  const Eigen::Matrix4d V = cam.ViewMatrix();
  // Translation lives in elements 12..14 of a column-major GL matrix.
  EXPECT_FLOAT_EQ(view[12], static_cast<float>(V(0, 3)));
  EXPECT_FLOAT_EQ(view[13], static_cast<float>(V(1, 3)));
  EXPECT_FLOAT_EQ(view[14], static_cast<float>(V(2, 3)));
  EXPECT_FLOAT_EQ(view[15], 1.0f);
  const auto proj = cam.GlProjectionMatrix(1, 100);
  EXPECT_FLOAT_EQ(proj[11], -1.0f);  // P(3,2)
  EXPECT_EQ(proj[15], 0.0f);
  EXPECT_THROW(cam.GlProjectionMatrix(0, 100), std::invalid_argument);
  EXPECT_THROW(cam.GlProjectionMatrix(10, 5), std::invalid_argument);
}

}  // namespace
}  // namespace skytrack::geometry
