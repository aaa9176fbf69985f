#pragma once
// Pixel EKF signature comparator: a constant-velocity Kalman filter on the box centre and size in
// pixels (the paper's "EKF (pixel-based)" kinematic comparator, section 3.1 and section 5).
//
//   state       x = [cx, cy, w, h, vcx, vcy, vw, vh]   (px, px/s)
//   transition  x' = F x,  F = [I4 dt*I4; 0 I4]
//   measurement z = H x = [cx, cy, w, h] of the detection box, H = [I4 0]
//
// Noise standard deviations scale with the box height (a box twice as tall moves, and is measured,
// twice as coarsely in pixels; cf. Wojke et al. 2017, DeepSORT), each as base + frac * h_ref with
// h_ref = max(h, 1 px) of the state being propagated or predicted (with per_axis_noise the
// horizontal axes cx, w use the width instead; off by default: it scored worse on simulated
// walkers, whose widths swing with the gait):
//   R = diag(s_p^2, s_p^2, s_s^2, s_s^2)                     measurement noise
//   Q = per axis, discrete white-noise acceleration with std a (Bar-Shalom, Li, Kirubarajan 2001,
//       "Estimation with Applications to Tracking and Navigation", sec. 6.3.2):
//       [dt^4/4, dt^3/2; dt^3/2, dt^2] * a^2   for the (position, velocity) pair of each axis
//
// Score (paper section 3.1): log_likelihood = log N(nu; 0, S), nu = z - H x_pred, S = H P H' + R.
// log_likelihood_null = log of the clutter density: a false detection's centre is uniform over
// the image (1 / (W*H)) and its size uniform over [0, W] x [0, H] (another 1 / (W*H)), so
//   log_likelihood_null = -2 log(W*H)   (W, H from the frame context; documented choice).
// Gate: Mahalanobis distance nu' S^-1 nu <= gate_chi2 (default 13.2767, chi-square 4 dof, p 0.99).
// Gate region (GateRegion): for any vector nu, nu' S^-1 nu >= nu_i^2 / S_ii (Cauchy-Schwarz in
// the S^-1 inner product), so a detection in the gate has |nu_x| <= sqrt(gate_chi2 S_xx) and
// |nu_y| <= sqrt(gate_chi2 S_yy): the box bounds the ellipse, it never excludes a gated centre.
// Covariance trouble (not positive definite, non-finite) is repaired and counted, never fatal.
#include <memory>
#include <string>

#include <Eigen/Core>

#include "tracker/comparator.h"
#include "tracker/gaussian.h"
#include "tracker/options.h"

namespace skytrack::tracker {

using Vector8d = Eigen::Matrix<double, 8, 1>;
using Matrix8d = Eigen::Matrix<double, 8, 8>;
using Vector4d = Eigen::Matrix<double, 4, 1>;
using Matrix4d = Eigen::Matrix<double, 4, 4>;

struct PixelEkfOptions {
  // Measurement noise std: base px + frac * box height.
  double meas_pos_std_px = 1.0, meas_pos_std_frac = 0.05;
  double meas_size_std_px = 2.0, meas_size_std_frac = 0.15;
  // Process noise (white acceleration) std: base px/s^2 + frac * box height per s^2.
  double accel_pos_std_px_s2 = 10.0, accel_pos_std_frac_s2 = 2.0;
  double accel_size_std_px_s2 = 2.0, accel_size_std_frac_s2 = 0.5;
  // Initial velocity std of a new track: base px/s + frac * box height per s.
  double init_vel_std_px_s = 20.0, init_vel_std_frac_s = 2.0;
  double init_size_rate_std_px_s = 5.0, init_size_rate_std_frac_s = 0.3;
  // When true, the horizontal axes (cx, w) scale with the box width and the vertical ones (cy, h)
  // with the height; when false all four scale with the height.
  bool per_axis_noise = false;
  // Gate on the squared Mahalanobis distance (chi-square, 4 dof). The option is its probability,
  // gate_probability (GateChi2FromProbability); IsValid reads it back as
  // GateProbabilityOfChi2(gate_chi2), so gate_chi2 must be in [3.3567, 33.3768], the gates of
  // gate_probability in [0.5, 0.999999].
  double gate_chi2 = kChi2Dof4P99;

  // Whether every option keeps its rule in PixelEkfOptionTable(); otherwise false and *error
  // (when not null) is "KEY: VALUE: RULE" of the first that does not.
  bool IsValid(std::string* error) const;
};

// The options of the "pixel-ekf" part (tracker/parts.h), what --set, a tracker file and IsValid
// check.
const OptionTable<PixelEkfOptions>& PixelEkfOptionTable();

// The Mahalanobis gate (4-D measurement) of a gate probability p: the chi-square (4 dof)
// quantile, P(chi2_4 <= q) = 1 - exp(-q/2) (1 + q/2) = p, rounded to 4 decimals as in the standard
// tables, so p = 0.99 gives kChi2Dof4P99 = 13.2767 exactly. Throws std::invalid_argument unless p
// is in (0, 1).
double GateChi2FromProbability(double p);
// Its inverse before rounding, P(chi2_4 <= q) (the gate_probability option of a gate_chi2).
double GateProbabilityOfChi2(double q);
// The gate_probability option of both EKFs: its range and text.
OptionRange GateProbabilityRange();
extern const char kGateProbabilityDoc[];

// Per-hypothesis filter state. Public so that tests and other comparators can read it.
class PixelEkfState final : public SignatureState {
 public:
  std::unique_ptr<SignatureState> Clone() const override {
    return std::make_unique<PixelEkfState>(*this);
  }

  Vector8d x = Vector8d::Zero();
  Matrix8d P = Matrix8d::Identity();
  int frame = 0;   // frame the state refers to
  double t_s = 0;  // its time; Predict advances by frame.t_s - t_s
  // Cached by Predict for Compare/Update on the same frame.
  bool has_prediction = false;
  Vector4d z_pred = Vector4d::Zero();
  Matrix4d S = Matrix4d::Identity();
  FactoredCovariance<4> S_factor;
};

// The box [x, y, w, h] (top-left) as the measurement [cx, cy, w, h].
Vector4d BoxToMeasurement(const BoundingBox& box);
BoundingBox MeasurementToBox(const Vector4d& z);

class PixelEkfComparator final : public SignatureComparator {
 public:
  explicit PixelEkfComparator(PixelEkfOptions options = {});

  std::string name() const override { return "ekf"; }
  std::unique_ptr<SignatureState> Initiate(const Observation& obs,
                                           const FrameContext& frame) const override;
  void Predict(SignatureState& state, const FrameContext& frame) const override;
  Score Compare(const SignatureState& state, const Observation& obs,
                const FrameContext& frame) const override;
  std::unique_ptr<SignatureState> Update(const SignatureState& predicted, const Observation& obs,
                                         const FrameContext& frame) const override;
  bool PredictedBox(const SignatureState& state, BoundingBox* box) const override;
  // The bounding box of the gate ellipse's projection on the centre plane: predicted centre
  // +- sqrt(gate_chi2 * S_xx), +- sqrt(gate_chi2 * S_yy), S = L L' the factored innovation
  // covariance the gate uses, widened by a relative 1e-9 for rounding. False unless `predicted`
  // holds a prediction for `frame` (Compare would predict it first) or the box is not finite.
  bool GateRegion(const SignatureState& predicted, const FrameContext& frame,
                  BoundingBox* region) const override;
  NumericalHealth health() const override { return health_; }

  const PixelEkfOptions& options() const { return options_; }
  // The model matrices (documented in the file header), exposed for tests and reuse.
  static Matrix8d Transition(double dt_s);
  // w_ref_px < 0: use h_ref_px for every axis (also when per_axis_noise is false).
  Matrix8d ProcessNoise(double dt_s, double h_ref_px, double w_ref_px = -1) const;
  Matrix4d MeasurementNoise(double h_ref_px, double w_ref_px = -1) const;

 private:
  // Fills the cached predicted measurement and the factored S of `s`.
  void CachePrediction(PixelEkfState& s) const;

  PixelEkfOptions options_;
  mutable NumericalHealth health_;
};

}  // namespace skytrack::tracker
