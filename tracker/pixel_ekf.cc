#include "tracker/pixel_ekf.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "tracker/chi_square.h"

namespace skytrack::tracker {
namespace {

// Smallest eigenvalue a repaired covariance keeps (px^2).
constexpr double kMinEigPx2 = 1e-6;

const PixelEkfState& AsPixel(const SignatureState& s) {
  return static_cast<const PixelEkfState&>(s);
}

double HRef(double h_px) { return std::max(h_px, 1.0); }

double ImageArea(const FrameContext& frame) {
  double a = static_cast<double>(frame.image_width_px) * frame.image_height_px;
  return a > 0 ? a : 1.0;
}

}  // namespace

double GateChi2FromProbability(double p) {
  if (!(p > 0 && p < 1)) throw std::invalid_argument("GateChi2FromProbability: p must be in (0, 1)");
  return std::round(Chi2Dof4Quantile(p) * 1e4) / 1e4;
}

double GateProbabilityOfChi2(double q) { return Chi2Dof4Cdf(q); }

OptionRange GateProbabilityRange() { return OptionRange::Closed(0.5, 0.999999); }
const char kGateProbabilityDoc[] =
    "probability that the target's detection falls in the gate; the Mahalanobis gate is its "
    "chi-square (4 dof) quantile rounded to 4 decimals (0.99: 13.2767)";

const OptionTable<PixelEkfOptions>& PixelEkfOptionTable() {
  using O = PixelEkfOptions;
  const OptionRange std_range = OptionRange::AtLeast(0), positive = OptionRange::Above(0);
  static const auto t = OptionTable<O>()
      .Real("meas_pos_std_px", &O::meas_pos_std_px, positive, "measurement noise of the centre, px")
      .Real("meas_pos_std_frac", &O::meas_pos_std_frac, std_range, "... plus this fraction of the box height")
      .Real("meas_size_std_px", &O::meas_size_std_px, positive, "measurement noise of the size, px")
      .Real("meas_size_std_frac", &O::meas_size_std_frac, std_range, "... plus this fraction of the box height")
      .Real("accel_pos_std_px_s2", &O::accel_pos_std_px_s2, std_range, "white acceleration of the centre, px/s^2")
      .Real("accel_pos_std_frac_s2", &O::accel_pos_std_frac_s2, std_range, "... plus this fraction of the box height per s^2")
      .Real("accel_size_std_px_s2", &O::accel_size_std_px_s2, std_range, "white acceleration of the size, px/s^2")
      .Real("accel_size_std_frac_s2", &O::accel_size_std_frac_s2, std_range, "... plus this fraction of the box height per s^2")
      .Real("init_vel_std_px_s", &O::init_vel_std_px_s, std_range, "initial velocity std of a new track, px/s")
      .Real("init_vel_std_frac_s", &O::init_vel_std_frac_s, std_range, "... plus this fraction of the box height per s")
      .Real("init_size_rate_std_px_s", &O::init_size_rate_std_px_s, std_range, "initial size-rate std, px/s")
      .Real("init_size_rate_std_frac_s", &O::init_size_rate_std_frac_s, std_range, "... plus this fraction of the box height per s")
      .Bool("per_axis_noise", &O::per_axis_noise, "horizontal axes scale with the width, vertical with the height")
      .RealVia("gate_probability", 0.99, GateProbabilityRange(), kGateProbabilityDoc,
               [](O* o, double p) { o->gate_chi2 = GateChi2FromProbability(p); },
               [](const O& o) { return GateProbabilityOfChi2(o.gate_chi2); });
  return t;
}

bool PixelEkfOptions::IsValid(std::string* error) const {
  return PixelEkfOptionTable().Check(*this, error);
}

Vector4d BoxToMeasurement(const BoundingBox& box) {
  return Vector4d(box.cx_px(), box.cy_px(), box.w_px, box.h_px);
}

BoundingBox MeasurementToBox(const Vector4d& z) {
  BoundingBox b;
  b.w_px = std::max(z(2), 0.0);
  b.h_px = std::max(z(3), 0.0);
  b.x_px = z(0) - 0.5 * b.w_px;
  b.y_px = z(1) - 0.5 * b.h_px;
  return b;
}

PixelEkfComparator::PixelEkfComparator(PixelEkfOptions options) : options_(options) {
  std::string error;
  if (!options_.IsValid(&error)) throw std::invalid_argument("PixelEkfOptions: " + error);
}

Matrix8d PixelEkfComparator::Transition(double dt_s) {
  Matrix8d F = Matrix8d::Identity();
  F.block<4, 4>(0, 4) = dt_s * Matrix4d::Identity();
  return F;
}

Matrix8d PixelEkfComparator::ProcessNoise(double dt_s, double h_ref_px, double w_ref_px) const {
  const double h = HRef(h_ref_px);
  const double w = options_.per_axis_noise && w_ref_px >= 0 ? HRef(w_ref_px) : h;
  const double dt2 = dt_s * dt_s, dt3 = dt2 * dt_s, dt4 = dt3 * dt_s;
  Matrix8d Q = Matrix8d::Zero();
  // Discrete white-noise acceleration per axis: Gamma = [dt^2/2, dt], Q = Gamma Gamma' a^2.
  // Axes 0 (cx) and 2 (w) are horizontal, 1 (cy) and 3 (h) vertical.
  for (int i = 0; i < 4; ++i) {
    const double ref = (i % 2 == 0) ? w : h;
    const double a = i < 2 ? options_.accel_pos_std_px_s2 + options_.accel_pos_std_frac_s2 * ref
                           : options_.accel_size_std_px_s2 + options_.accel_size_std_frac_s2 * ref;
    const double a2 = a * a;
    Q(i, i) = 0.25 * dt4 * a2;
    Q(i, i + 4) = Q(i + 4, i) = 0.5 * dt3 * a2;
    Q(i + 4, i + 4) = dt2 * a2;
  }
  return Q;
}

Matrix4d PixelEkfComparator::MeasurementNoise(double h_ref_px, double w_ref_px) const {
  const double h = HRef(h_ref_px);
  const double w = options_.per_axis_noise && w_ref_px >= 0 ? HRef(w_ref_px) : h;
  const double sx = options_.meas_pos_std_px + options_.meas_pos_std_frac * w;
  const double sy = options_.meas_pos_std_px + options_.meas_pos_std_frac * h;
  const double sw = options_.meas_size_std_px + options_.meas_size_std_frac * w;
  const double sh = options_.meas_size_std_px + options_.meas_size_std_frac * h;
  return Vector4d(sx * sx, sy * sy, sw * sw, sh * sh).asDiagonal();
}

std::unique_ptr<SignatureState> PixelEkfComparator::Initiate(const Observation& obs,
                                                             const FrameContext& frame) const {
  auto s = std::make_unique<PixelEkfState>();
  const Vector4d z = BoxToMeasurement(obs.detection.box);
  s->x.head<4>() = z;
  s->x.tail<4>().setZero();
  const double h = HRef(z(3));
  const double sv = options_.init_vel_std_px_s + options_.init_vel_std_frac_s * h;
  const double sr = options_.init_size_rate_std_px_s + options_.init_size_rate_std_frac_s * h;
  s->P.setZero();
  s->P.block<4, 4>(0, 0) = MeasurementNoise(h, z(2));
  s->P.block<4, 4>(4, 4) = Vector4d(sv * sv, sv * sv, sr * sr, sr * sr).asDiagonal();
  s->frame = frame.frame;
  s->t_s = frame.t_s;
  s->has_prediction = false;
  return s;
}

void PixelEkfComparator::CachePrediction(PixelEkfState& s) const {
  s.z_pred = s.x.head<4>();
  s.S = s.P.block<4, 4>(0, 0) + MeasurementNoise(s.x(3), s.x(2));
  if (!Factor<4>(s.S, kMinEigPx2, &health_, &s.S_factor)) {
    // Non-finite: reset the state's uncertainty around the last finite box (counted above).
    Vector8d x = s.x.allFinite() ? s.x : Vector8d::Zero();
    s.x = x;
    s.x.tail<4>().setZero();
    s.P = Matrix8d::Identity() * 1e4;
    s.z_pred = s.x.head<4>();
    s.S = s.P.block<4, 4>(0, 0) + MeasurementNoise(s.x(3), s.x(2));
    Factor<4>(s.S, kMinEigPx2, &health_, &s.S_factor);
  }
  s.has_prediction = true;
}

// Time update (Bar-Shalom et al. 2001, eq. 5.2.3-5/7): x = F x, P = F P F' + Q.
void PixelEkfComparator::Predict(SignatureState& state, const FrameContext& frame) const {
  auto& s = static_cast<PixelEkfState&>(state);
  const double dt = frame.t_s - s.t_s;
  if (dt != 0) {
    const Matrix8d F = Transition(dt);
    const Matrix8d Q = ProcessNoise(std::fabs(dt), s.x(3), s.x(2));
    s.x = F * s.x;
    // Coefficient-wise products (Eigen's blocked GEMM costs more than it saves at 8 x 8).
    const Matrix8d FP = F.lazyProduct(s.P);
    s.P = FP.lazyProduct(F.transpose()) + Q;
    if (!RepairCovariance<8>(&s.P, kMinEigPx2, &health_)) s.P = Matrix8d::Identity() * 1e4;
  }
  s.frame = frame.frame;
  s.t_s = frame.t_s;
  CachePrediction(s);
}

Score PixelEkfComparator::Compare(const SignatureState& state, const Observation& obs,
                                  const FrameContext& frame) const {
  const PixelEkfState* s = &AsPixel(state);
  PixelEkfState local;
  if (!s->has_prediction || s->frame != frame.frame) {
    local = *s;
    Predict(local, frame);
    s = &local;
  }
  const Vector4d nu = BoxToMeasurement(obs.detection.box) - s->z_pred;
  Score score;
  const double d2 = s->S_factor.Mahalanobis2(nu);
  score.log_likelihood = s->S_factor.LogDensity(nu);
  score.log_likelihood_null = -2.0 * std::log(ImageArea(frame));
  score.in_gate = std::isfinite(d2) && d2 <= std::min(options_.gate_chi2, frame.gate_cap_chi2_dof4);
  return score;
}

// Measurement update, Joseph form (Bar-Shalom et al. 2001, eq. 5.2.3-18):
//   K = P H' S^-1, x = x + K nu, P = (I - K H) P (I - K H)' + K R K'.
std::unique_ptr<SignatureState> PixelEkfComparator::Update(const SignatureState& predicted,
                                                           const Observation& obs,
                                                           const FrameContext& frame) const {
  auto s = std::make_unique<PixelEkfState>(AsPixel(predicted));
  if (!s->has_prediction || s->frame != frame.frame) Predict(*s, frame);
  const Vector4d nu = BoxToMeasurement(obs.detection.box) - s->z_pred;
  const Matrix4d R = MeasurementNoise(s->x(3), s->x(2));
  // K = P H' S^-1 via the Cholesky factor: solve S K' = H P.
  // Forward then back substitution, column by column (Eigen's blocked triangular solve costs
  // more than it saves at 4 x 8).
  const Matrix4d& L = s->S_factor.L;
  Eigen::Matrix<double, 8, 4> K;
  for (int j = 0; j < 8; ++j) {
    double y[4];
    for (int i = 0; i < 4; ++i) {
      double v = s->P(i, j);
      for (int k = 0; k < i; ++k) v -= L(i, k) * y[k];
      y[i] = v / L(i, i);
    }
    for (int i = 3; i >= 0; --i) {
      double v = y[i];
      for (int k = i + 1; k < 4; ++k) v -= L(k, i) * K(j, k);
      K(j, i) = v / L(i, i);
    }
  }
  s->x += K * nu;
  Matrix8d IKH = Matrix8d::Identity();
  IKH.block<8, 4>(0, 0) -= K;
  const Matrix8d IKHP = IKH.lazyProduct(s->P);
  const Eigen::Matrix<double, 8, 4> KR = K * R.diagonal().asDiagonal();
  s->P = IKHP.lazyProduct(IKH.transpose()) + KR.lazyProduct(K.transpose());
  if (!s->x.allFinite()) {
    ++health_.non_finite;
    s->x.head<4>() = BoxToMeasurement(obs.detection.box);
    s->x.tail<4>().setZero();
    s->P = Matrix8d::Identity() * 1e4;
  }
  if (!RepairCovariance<8>(&s->P, kMinEigPx2, &health_)) s->P = Matrix8d::Identity() * 1e4;
  s->has_prediction = false;
  return s;
}

bool PixelEkfComparator::PredictedBox(const SignatureState& state, BoundingBox* box) const {
  const auto& s = AsPixel(state);
  if (!s.x.allFinite()) return false;
  *box = MeasurementToBox(s.x.head<4>());
  return true;
}

// Gate region: |nu_i| <= sqrt(gate_chi2 * S_ii) for every nu in the gate (see the file header).
// S_ii are read from the factor the gate uses (S = L L', after any repair): S_xx = L00^2,
// S_yy = L10^2 + L11^2. The half-widths and the box edges are widened by a relative 1e-9 so that
// the rounding of the triangular solve (which only adds non-negative terms to y0^2 = nu_x^2 /
// S_xx, and y0^2 + y1^2 for y) and of the box edges can never exclude a centre the gate passes.
bool PixelEkfComparator::GateRegion(const SignatureState& predicted, const FrameContext& frame,
                                    BoundingBox* region) const {
  const PixelEkfState& s = AsPixel(predicted);
  if (!s.has_prediction || s.frame != frame.frame) return false;
  const Matrix4d& L = s.S_factor.L;
  const double sxx = L(0, 0) * L(0, 0);
  const double syy = L(1, 0) * L(1, 0) + L(1, 1) * L(1, 1);
  constexpr double kRel = 1e-9;
  const double gate = std::min(options_.gate_chi2, frame.gate_cap_chi2_dof4);
  const double hx = std::sqrt(gate * sxx) * (1 + kRel);
  const double hy = std::sqrt(gate * syy) * (1 + kRel);
  const double cx = s.z_pred(0), cy = s.z_pred(1);
  const double mx = hx + kRel * (std::fabs(cx) + hx), my = hy + kRel * (std::fabs(cy) + hy);
  region->x_px = cx - mx;
  region->y_px = cy - my;
  region->w_px = 2 * mx;
  region->h_px = 2 * my;
  return std::isfinite(region->x_px) && std::isfinite(region->y_px) &&
         std::isfinite(region->w_px) && std::isfinite(region->h_px);
}

}  // namespace skytrack::tracker
