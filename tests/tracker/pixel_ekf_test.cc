// Pixel EKF: analytic constant-velocity case (prediction, covariance propagation, log-density),
// update, gate, null density, and covariance repair.
#include "tracker/pixel_ekf.h"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

namespace skytrack::tracker {
namespace {

Observation Obs(double cx, double cy, double w, double h) {
  Observation o;
  o.detection.box = {cx - 0.5 * w, cy - 0.5 * h, w, h};
  return o;
}

FrameContext Frame(int f, double fps = 10.0) {
  FrameContext c;
  c.frame = f;
  c.t_s = (f - 1) / fps;
  c.dt_s = 1.0 / fps;
  c.image_width_px = 640;
  c.image_height_px = 480;
  return c;
}

TEST(PixelEkf, PredictionIsConstantVelocityAndCovarianceIsFPFtPlusQ) {
  PixelEkfOptions opt;
  PixelEkfComparator ekf(opt);
  auto st = ekf.Initiate(Obs(100, 200, 20, 40), Frame(1));
  auto& s = static_cast<PixelEkfState&>(*st);
  s.x << 100, 200, 20, 40, 30, -10, 2, 4;  // known velocity
  Matrix8d P0 = Matrix8d::Identity() * 3.0;
  P0(0, 4) = P0(4, 0) = 0.5;
  s.P = P0;
  const double dt = 0.3;  // frame 4 at 10 fps
  ekf.Predict(s, Frame(4));
  // x + v dt exactly.
  EXPECT_DOUBLE_EQ(s.x(0), 100 + 30 * dt);
  EXPECT_DOUBLE_EQ(s.x(1), 200 - 10 * dt);
  EXPECT_DOUBLE_EQ(s.x(2), 20 + 2 * dt);
  EXPECT_DOUBLE_EQ(s.x(3), 40 + 4 * dt);
  EXPECT_DOUBLE_EQ(s.x(4), 30);
  // F P F' + Q by hand: h_ref = 40 (height before the prediction).
  const double a_pos = opt.accel_pos_std_px_s2 + opt.accel_pos_std_frac_s2 * 40;
  const double a_size = opt.accel_size_std_px_s2 + opt.accel_size_std_frac_s2 * 40;
  const double dt2 = dt * dt, dt3 = dt2 * dt, dt4 = dt3 * dt;
  // Axis 0 carries the cross term 0.5 between position and velocity.
  const double p00 = 3 + 2 * dt * 0.5 + dt2 * 3 + 0.25 * dt4 * a_pos * a_pos;
  const double p04 = 0.5 + dt * 3 + 0.5 * dt3 * a_pos * a_pos;
  const double p44 = 3 + dt2 * a_pos * a_pos;
  EXPECT_NEAR(s.P(0, 0), p00, 1e-12);
  EXPECT_NEAR(s.P(0, 4), p04, 1e-12);
  EXPECT_NEAR(s.P(4, 0), p04, 1e-12);
  EXPECT_NEAR(s.P(4, 4), p44, 1e-12);
  // Axis 3 (height): no cross term initially.
  EXPECT_NEAR(s.P(3, 3), 3 + dt2 * 3 + 0.25 * dt4 * a_size * a_size, 1e-12);
  EXPECT_NEAR(s.P(3, 7), dt * 3 + 0.5 * dt3 * a_size * a_size, 1e-12);
  // Different axes stay uncorrelated.
  EXPECT_EQ(s.P(0, 1), 0.0);
  EXPECT_EQ(s.P(0, 5), 0.0);
}

TEST(PixelEkf, ScoreIsTheClosedFormGaussianLogDensityOfTheInnovation) {
  PixelEkfOptions opt;
  PixelEkfComparator ekf(opt);
  auto st = ekf.Initiate(Obs(100, 200, 20, 40), Frame(1));
  auto& s = static_cast<PixelEkfState&>(*st);
  s.x << 100, 200, 20, 40, 0, 0, 0, 0;
  s.P = Matrix8d::Identity() * 4.0;
  ekf.Predict(s, Frame(1));  // dt = 0: only caches the prediction
  // S = P_pos + R, diagonal. R for h = 40.
  const double sp = opt.meas_pos_std_px + opt.meas_pos_std_frac * 40;
  const double ss = opt.meas_size_std_px + opt.meas_size_std_frac * 40;
  const double s_pos = 4 + sp * sp, s_size = 4 + ss * ss;
  const double nu[4] = {3, -2, 1, 0.5};
  const Score score = ekf.Compare(s, Obs(100 + nu[0], 200 + nu[1], 20 + nu[2], 40 + nu[3]),
                                  Frame(1));
  const double d2 = nu[0] * nu[0] / s_pos + nu[1] * nu[1] / s_pos + nu[2] * nu[2] / s_size +
                    nu[3] * nu[3] / s_size;
  const double expected = -0.5 * (4 * std::log(2 * M_PI) +
                                  std::log(s_pos * s_pos * s_size * s_size) + d2);
  EXPECT_NEAR(score.log_likelihood, expected, 1e-10);
  EXPECT_NEAR(score.log_likelihood_null, -2 * std::log(640.0 * 480.0), 1e-12);
  EXPECT_TRUE(score.in_gate);
  EXPECT_NEAR(score.llr(), expected + 2 * std::log(640.0 * 480.0), 1e-10);
}

TEST(PixelEkf, GateRejectsFarDetectionsAndMahalanobisMatchesChiSquareThreshold) {
  PixelEkfComparator ekf;
  auto st = ekf.Initiate(Obs(100, 200, 20, 40), Frame(1));
  auto& s = static_cast<PixelEkfState&>(*st);
  s.P = Matrix8d::Identity();
  ekf.Predict(s, Frame(1));
  // S_00 = 1 + R_00; place the innovation exactly inside / outside the gate along x.
  const double s00 = s.S(0, 0);
  const double edge = std::sqrt(kChi2Dof4P99 * s00);
  EXPECT_TRUE(ekf.Compare(s, Obs(100 + 0.99 * edge, 200, 20, 40), Frame(1)).in_gate);
  EXPECT_FALSE(ekf.Compare(s, Obs(100 + 1.01 * edge, 200, 20, 40), Frame(1)).in_gate);
  EXPECT_FALSE(ekf.Compare(s, Obs(400, 50, 20, 40), Frame(1)).in_gate);
}

TEST(PixelEkf, UpdateMovesTowardTheMeasurementAndShrinksTheCovariance) {
  PixelEkfComparator ekf;
  auto st = ekf.Initiate(Obs(100, 100, 20, 40), Frame(1));
  ekf.Predict(*st, Frame(2));
  const auto& pred = static_cast<const PixelEkfState&>(*st);
  auto upd = ekf.Update(*st, Obs(104, 100, 20, 40), Frame(2));
  const auto& u = static_cast<const PixelEkfState&>(*upd);
  EXPECT_GT(u.x(0), 100);
  EXPECT_LT(u.x(0), 104);
  EXPECT_GT(u.x(4), 0);  // velocity learnt toward +x
  EXPECT_LT(u.P(0, 0), pred.P(0, 0));
  // Scalar check on axis 0: K = P/(P+R) for position; x = x + K nu.
  const double k = pred.P(0, 0) / pred.S(0, 0);
  EXPECT_NEAR(u.x(0), 100 + k * 4, 1e-9);
  EXPECT_NEAR(u.P(0, 0), pred.P(0, 0) * (1 - k), 1e-9);
}

TEST(PixelEkf, TracksAConstantVelocityTarget) {
  PixelEkfComparator ekf;
  auto st = ekf.Initiate(Obs(50, 50, 20, 40), Frame(1));
  for (int f = 2; f <= 30; ++f) {
    ekf.Predict(*st, Frame(f));
    const double t = (f - 1) / 10.0;
    const Observation o = Obs(50 + 40 * t, 50 + 20 * t, 20, 40);
    EXPECT_TRUE(ekf.Compare(*st, o, Frame(f)).in_gate) << "frame " << f;
    st = ekf.Update(*st, o, Frame(f));
  }
  const auto& s = static_cast<const PixelEkfState&>(*st);
  EXPECT_NEAR(s.x(4), 40, 1.0);
  EXPECT_NEAR(s.x(5), 20, 1.0);
  BoundingBox b;
  ekf.Predict(*st, Frame(31));
  ASSERT_TRUE(ekf.PredictedBox(*st, &b));
  EXPECT_NEAR(b.cx_px(), 50 + 40 * 3.0, 0.5);
  EXPECT_EQ(ekf.health().non_positive_definite, 0);
}

TEST(PixelEkf, BrokenCovarianceIsRepairedAndCountedNotFatal) {
  PixelEkfComparator ekf;
  auto st = ekf.Initiate(Obs(100, 100, 20, 40), Frame(1));
  auto& s = static_cast<PixelEkfState&>(*st);
  s.P = -Matrix8d::Identity() * 100;  // negative definite
  ekf.Predict(s, Frame(2));
  EXPECT_GT(ekf.health().non_positive_definite, 0);
  const Score sc = ekf.Compare(s, Obs(100, 100, 20, 40), Frame(2));
  EXPECT_TRUE(std::isfinite(sc.log_likelihood));
  s.P(0, 0) = std::nan("");
  ekf.Predict(s, Frame(3));
  EXPECT_GT(ekf.health().non_finite, 0);
  EXPECT_TRUE(std::isfinite(ekf.Compare(s, Obs(100, 100, 20, 40), Frame(3)).log_likelihood));
}

TEST(PixelEkf, CloneIsIndependent) {
  PixelEkfComparator ekf;
  auto a = ekf.Initiate(Obs(100, 100, 20, 40), Frame(1));
  auto b = a->Clone();
  ekf.Predict(*a, Frame(2));
  auto a2 = ekf.Update(*a, Obs(120, 100, 20, 40), Frame(2));
  EXPECT_EQ(static_cast<const PixelEkfState&>(*b).x(0), 100);
  EXPECT_NE(static_cast<const PixelEkfState&>(*a2).x(0), 100);
}

TEST(PixelEkf, NoiseScalesWithTheHeightOrPerAxis) {
  PixelEkfOptions opt;
  const PixelEkfComparator by_height(opt);
  opt.per_axis_noise = true;
  const PixelEkfComparator per_axis(opt);
  const auto sq = [](double v) { return v * v; };
  const Matrix4d Rh = by_height.MeasurementNoise(40, 10);
  EXPECT_DOUBLE_EQ(Rh(0, 0), sq(opt.meas_pos_std_px + opt.meas_pos_std_frac * 40));
  EXPECT_DOUBLE_EQ(Rh(2, 2), sq(opt.meas_size_std_px + opt.meas_size_std_frac * 40));
  const Matrix4d Ra = per_axis.MeasurementNoise(40, 10);
  EXPECT_DOUBLE_EQ(Ra(0, 0), sq(opt.meas_pos_std_px + opt.meas_pos_std_frac * 10));
  EXPECT_DOUBLE_EQ(Ra(1, 1), sq(opt.meas_pos_std_px + opt.meas_pos_std_frac * 40));
  EXPECT_DOUBLE_EQ(Ra(2, 2), sq(opt.meas_size_std_px + opt.meas_size_std_frac * 10));
  EXPECT_DOUBLE_EQ(Ra(3, 3), sq(opt.meas_size_std_px + opt.meas_size_std_frac * 40));
  const double a = opt.accel_pos_std_px_s2 + opt.accel_pos_std_frac_s2 * 10;
  EXPECT_DOUBLE_EQ(per_axis.ProcessNoise(0.1, 40, 10)(4, 4), 0.01 * a * a);
}

TEST(PixelEkf, InvalidOptionsAreRejected) {
  PixelEkfOptions opt;
  opt.gate_chi2 = -1;
  std::string err;
  EXPECT_FALSE(opt.IsValid(&err));
  EXPECT_NE(err.find("gate_probability"), std::string::npos);  // the option gate_chi2 comes from
  EXPECT_THROW(PixelEkfComparator{opt}, std::invalid_argument);
}


bool CentreIn(const BoundingBox& region, const BoundingBox& box) {
  const double cx = box.cx_px(), cy = box.cy_px();
  return cx >= region.x_px && cx <= region.x_px + region.w_px && cy >= region.y_px &&
         cy <= region.y_px + region.h_px;
}

// Random filters (random boxes, velocities, a few updates, per-axis noise on and off) and random
// detections spread around each prediction, many close to the gate boundary: every detection
// the gate passes has its centre in the gate region, and the region is not trivially the image.
TEST(PixelEkf, GateRegionContainsEveryDetectionCentreThatPassesTheGate) {
  std::mt19937_64 rng(17);
  std::uniform_real_distribution<double> u01(0, 1), upos(0, 1920), usize(4, 300);
  std::normal_distribution<double> n01(0, 1);
  long in_gate = 0, outside_region = 0, pairs = 0;
  for (int c = 0; c < 400; ++c) {
    PixelEkfOptions opt;
    opt.per_axis_noise = c % 2 == 1;
    opt.gate_chi2 = c % 3 == 0 ? kChi2Dof4P999 : kChi2Dof4P99;
    PixelEkfComparator ekf(opt);
    const double w = usize(rng), h = usize(rng);
    double cx = upos(rng), cy = upos(rng) * 0.6;
    const double vx = 30 * n01(rng), vy = 30 * n01(rng);
    auto st = ekf.Initiate(Obs(cx, cy, w, h), Frame(1));
    const int updates = static_cast<int>(u01(rng) * 4);
    int f = 1;
    for (int k = 0; k < updates; ++k) {
      f += 1 + static_cast<int>(u01(rng) * 3);
      cx += vx * 0.1, cy += vy * 0.1;
      ekf.Predict(*st, Frame(f));
      const double nx = n01(rng), ny = n01(rng), nw = n01(rng), nh = n01(rng);  // fixed draw order
      st = ekf.Update(*st, Obs(cx + nx, cy + ny, w + nw, h + nh), Frame(f));
    }
    f += 1 + static_cast<int>(u01(rng) * 5);
    const FrameContext frame = Frame(f);
    ekf.Predict(*st, frame);
    BoundingBox region;
    ASSERT_TRUE(ekf.GateRegion(*st, frame, &region));
    const auto& s = static_cast<const PixelEkfState&>(*st);
    for (int d = 0; d < 50; ++d) {
      // Innovation nu = L y, y random with a norm around the gate radius (0.5 .. 2 of it).
      Vector4d y{n01(rng), n01(rng), n01(rng), n01(rng)};  // braces: drawn left to right
      y *= std::sqrt(opt.gate_chi2) * (0.5 + 1.5 * u01(rng)) / y.norm();
      const Vector4d z = s.z_pred + s.S_factor.L * y;
      Observation o;
      o.detection.box = MeasurementToBox(z);
      const Score sc = ekf.Compare(*st, o, frame);
      ++pairs;
      if (sc.in_gate) {
        ++in_gate;
        EXPECT_TRUE(CentreIn(region, o.detection.box)) << "case " << c << " det " << d;
      }
      if (!CentreIn(region, o.detection.box)) ++outside_region;
    }
  }
  // Both kinds occur: the test is not vacuous and the region is not everything.
  EXPECT_GT(in_gate, pairs / 5);
  EXPECT_GT(outside_region, pairs / 20);
}

// A detection exactly at the gate ellipse's x (and y) extreme, nu = sqrt(chi2 / S_ii) S e_i,
// lies on the boundary (nu' S^-1 nu = chi2): just inside it passes the gate and is in the region;
// just outside it fails the gate and is outside the region too (the box is tight).
TEST(PixelEkf, GateRegionBoundsTheGateEllipseTightlyAtItsBoundary) {
  PixelEkfComparator ekf;
  auto st = ekf.Initiate(Obs(400, 300, 30, 60), Frame(1));
  ekf.Predict(*st, Frame(2));
  st = ekf.Update(*st, Obs(403, 301, 31, 61), Frame(2));
  const FrameContext frame = Frame(3);
  ekf.Predict(*st, frame);
  const auto& s = static_cast<const PixelEkfState&>(*st);
  const Matrix4d S = s.S_factor.L * s.S_factor.L.transpose();
  BoundingBox region;
  ASSERT_TRUE(ekf.GateRegion(*st, frame, &region));
  EXPECT_NEAR(region.w_px, 2 * std::sqrt(kChi2Dof4P99 * S(0, 0)), 1e-6);
  EXPECT_NEAR(region.h_px, 2 * std::sqrt(kChi2Dof4P99 * S(1, 1)), 1e-6);
  EXPECT_NEAR(region.x_px + 0.5 * region.w_px, s.z_pred(0), 1e-9);
  for (int axis = 0; axis < 2; ++axis) {
    for (double sign : {-1.0, 1.0}) {
      const Vector4d extreme = sign * std::sqrt(kChi2Dof4P99 / S(axis, axis)) * S.col(axis);
      for (double scale : {1.0 - 1e-7, 1.0, 1.0 + 1e-7}) {
        Observation o;
        o.detection.box = MeasurementToBox(s.z_pred + scale * extreme);
        const Score sc = ekf.Compare(*st, o, frame);
        const bool in_region = CentreIn(region, o.detection.box);
        if (sc.in_gate) {
          EXPECT_TRUE(in_region) << axis << " " << sign << " " << scale;
        }
        if (scale < 1) {
          EXPECT_TRUE(sc.in_gate && in_region) << axis << " " << sign;
        }
        if (scale > 1) {
          EXPECT_FALSE(sc.in_gate || in_region) << axis << " " << sign;
        }
      }
    }
  }
}

// No region for a state without a prediction for this frame (Compare would predict it first).
TEST(PixelEkf, GateRegionNeedsAPredictionForTheFrame) {
  PixelEkfComparator ekf;
  auto st = ekf.Initiate(Obs(100, 100, 20, 40), Frame(1));
  BoundingBox region;
  EXPECT_FALSE(ekf.GateRegion(*st, Frame(2), &region));
  ekf.Predict(*st, Frame(2));
  EXPECT_TRUE(ekf.GateRegion(*st, Frame(2), &region));
  EXPECT_FALSE(ekf.GateRegion(*st, Frame(3), &region));
}

}  // namespace
}  // namespace skytrack::tracker
