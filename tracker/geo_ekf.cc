#include "tracker/geo_ekf.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <Eigen/LU>

#include "geometry/metadata.h"
#include "geometry/ray.h"

namespace skytrack::tracker {
namespace {

constexpr double kMinEig = 1e-9;

const GeoEkfState& AsGeo(const SignatureState& s) { return static_cast<const GeoEkfState&>(s); }

double ImageArea(const FrameContext& frame) {
  double a = static_cast<double>(frame.image_width_px) * frame.image_height_px;
  return a > 0 ? a : 1.0;
}

}  // namespace

const OptionTable<GeoEkfOptions>& GeoEkfOptionTable() {
  using O = GeoEkfOptions;
  const OptionRange std_range = OptionRange::AtLeast(0), positive = OptionRange::Above(0);
  static const auto t = OptionTable<O>()
      .Real("accel_std_m_s2", &O::accel_std_m_s2, std_range, "white acceleration on the ground, m/s^2")
      .Real("size_rate_std_m_sqrt_s", &O::size_rate_std_m_sqrt_s, std_range, "random walk of the size in metres, per sqrt(s)")
      .Real("init_speed_std_m_s", &O::init_speed_std_m_s, positive, "initial speed std per axis of a new track of a person, m/s")
      .Real("init_speed_std_vehicle_m_s", &O::init_speed_std_vehicle_m_s, positive, "the same for a track started by a vehicle-class detection (MOT17 classes 3-6), m/s")
      .Real("max_range_m", &O::max_range_m, positive, "placement range when the foot ray misses the ground, m")
      .Real("meas_pos_std_px", &O::meas_pos_std_px, positive, "measurement noise of the foot point, px")
      .Real("meas_pos_std_frac", &O::meas_pos_std_frac, std_range, "... plus this fraction of the box height")
      .Real("meas_size_std_px", &O::meas_size_std_px, positive, "measurement noise of the size, px")
      .Real("meas_size_std_frac", &O::meas_size_std_frac, std_range, "... plus this fraction of the box height")
      .RealVia("gate_probability", 0.99, GateProbabilityRange(), kGateProbabilityDoc,
               [](O* o, double p) { o->gate_chi2 = GateChi2FromProbability(p); },
               [](const O& o) { return GateProbabilityOfChi2(o.gate_chi2); });
  return t;
}

bool GeoEkfOptions::IsValid(std::string* error) const {
  return GeoEkfOptionTable().Check(*this, error);
}

bool IsVehicleClass(int class_id) { return class_id >= 3 && class_id <= 6; }

Vector4d BoxToFootMeasurement(const BoundingBox& box) {
  return Vector4d(box.x_px + 0.5 * box.w_px, box.y_px + box.h_px, box.w_px, box.h_px);
}

BoundingBox FootMeasurementToBox(const Vector4d& z) {
  BoundingBox b;
  b.w_px = std::max(z(2), 0.0);
  b.h_px = std::max(z(3), 0.0);
  b.x_px = z(0) - 0.5 * b.w_px;
  b.y_px = z(1) - b.h_px;
  return b;
}

GeoEkfComparator::GeoEkfComparator(GeoEkfOptions options,
                                   std::optional<geometry::Geodetic> anchor)
    : options_(options) {
  std::string error;
  if (!options_.IsValid(&error)) throw std::invalid_argument("GeoEkfOptions: " + error);
  if (anchor) local_frame_.emplace(*anchor);
}

Matrix6d GeoEkfComparator::Transition(double dt_s) {
  Matrix6d F = Matrix6d::Identity();
  F(0, 2) = dt_s;
  F(1, 3) = dt_s;
  return F;
}

Matrix6d GeoEkfComparator::ProcessNoise(double dt_s) const {
  const double a2 = options_.accel_std_m_s2 * options_.accel_std_m_s2;
  const double dt2 = dt_s * dt_s, dt3 = dt2 * dt_s, dt4 = dt3 * dt_s;
  Matrix6d Q = Matrix6d::Zero();
  for (int i = 0; i < 2; ++i) {
    Q(i, i) = 0.25 * dt4 * a2;
    Q(i, i + 2) = Q(i + 2, i) = 0.5 * dt3 * a2;
    Q(i + 2, i + 2) = dt2 * a2;
  }
  const double s2 = options_.size_rate_std_m_sqrt_s * options_.size_rate_std_m_sqrt_s * dt_s;
  Q(4, 4) = Q(5, 5) = s2;
  return Q;
}

Matrix4d GeoEkfComparator::MeasurementNoise(double h_ref_px) const {
  const double h = std::max(h_ref_px, 1.0);
  const double sp = options_.meas_pos_std_px + options_.meas_pos_std_frac * h;
  const double ss = options_.meas_size_std_px + options_.meas_size_std_frac * h;
  return Vector4d(sp * sp, sp * sp, ss * ss, ss * ss).asDiagonal();
}

bool GeoEkfComparator::Measure(const Vector6d& x, double ground_z_m,
                               const geometry::PinholeCamera& camera, Vector4d* z, Matrix46d* H) {
  const Eigen::Vector3d p_W(x(0), x(1), ground_z_m);
  Eigen::Vector2d uv;
  if (!camera.Project(p_W, &uv)) return false;
  const Eigen::Vector3d a_W = camera.OpticalAxis_W();
  const double d = a_W.dot(p_W - camera.pose().p_WC);
  const double fx = camera.intrinsics().fx_px, fy = camera.intrinsics().fy_px;
  (*z) << uv, fx * x(4) / d, fy * x(5) / d;
  if (H) {
    H->setZero();
    const Eigen::Matrix<double, 2, 3> J = camera.ProjectJacobian(p_W);
    H->block<2, 2>(0, 0) = J.leftCols<2>();
    // Size rows: w_px = fx w_m / d, d(d)/d(p_W) = a_W^T.
    H->block<1, 2>(2, 0) = (-fx * x(4) / (d * d)) * a_W.head<2>().transpose();
    H->block<1, 2>(3, 0) = (-fy * x(5) / (d * d)) * a_W.head<2>().transpose();
    (*H)(2, 4) = fx / d;
    (*H)(3, 5) = fy / d;
  }
  return true;
}

const geometry::PinholeCamera* GeoEkfComparator::CameraFor(const FrameContext& frame) const {
  if (!frame.metadata) {
    if (last_no_metadata_frame_ != frame.frame) {
      last_no_metadata_frame_ = frame.frame;
      ++no_metadata_frames_;
    }
    return nullptr;
  }
  if (camera_frame_ == frame.frame && camera_) return &*camera_;
  const FrameMetadata& md = *frame.metadata;
  const bool has_centre = std::isfinite(md.frame_center_latitude_deg) &&
                          std::isfinite(md.frame_center_longitude_deg) &&
                          std::isfinite(md.frame_center_elevation_m);
  if (!has_centre && last_no_centre_frame_ != frame.frame) {
    last_no_centre_frame_ = frame.frame;
    ++no_frame_center_frames_;
  }
  if (!local_frame_) {
    // Nothing anchors the local frame yet: like a frame without metadata.
    if (!has_centre) return nullptr;
    local_frame_.emplace(md.frame_center_latitude_deg, md.frame_center_longitude_deg,
                         md.frame_center_elevation_m);
  }
  // The ground height under the image centre; carried over from the last frame that had one when
  // the optical axis misses the ground.
  if (has_centre) {
    ground_z_m_ = local_frame_
                      ->ToEnu(md.frame_center_latitude_deg, md.frame_center_longitude_deg,
                              md.frame_center_elevation_m)
                      .z();
  }
  if (!ground_z_m_) return nullptr;
  camera_.emplace(geometry::CameraFromMetadata(md, *local_frame_, frame.image_width_px,
                                               frame.image_height_px));
  camera_frame_ = frame.frame;
  return &*camera_;
}

std::unique_ptr<SignatureState> GeoEkfComparator::Initiate(const Observation& obs,
                                                           const FrameContext& frame) const {
  auto s = std::make_unique<GeoEkfState>();
  s->frame = frame.frame;
  s->t_s = frame.t_s;
  const geometry::PinholeCamera* cam = CameraFor(frame);
  const Vector4d zm = BoxToFootMeasurement(obs.detection.box);
  const Matrix4d R = MeasurementNoise(zm(3));
  if (!cam) {
    // No camera: an uninformative state; it stays out of every gate until metadata appears.
    s->P = Matrix6d::Identity() * options_.max_range_m * options_.max_range_m;
    return s;
  }
  s->ground_z_m = *ground_z_m_;
  // Foot ray onto the ground plane z_g.
  const Eigen::Vector3d c = cam->pose().p_WC;
  const Eigen::Vector3d dir = cam->RayDirection_W(zm.head<2>());
  Eigen::Vector3d p;
  if (auto hit = geometry::IntersectHorizontalPlane(c, dir, s->ground_z_m)) {
    p = *hit;
    if ((p - c).norm() > options_.max_range_m) {
      ++no_ground_hit_;
      p = c + (p - c).normalized() * options_.max_range_m;
      p.z() = s->ground_z_m;
    }
  } else {
    ++no_ground_hit_;
    Eigen::Vector3d h(dir.x(), dir.y(), 0);
    if (h.norm() < 1e-9) h = Eigen::Vector3d(1, 0, 0);
    p = c + h.normalized() * options_.max_range_m;
    p.z() = s->ground_z_m;
  }
  const Eigen::Vector3d a = cam->OpticalAxis_W();
  double d = a.dot(p - c);
  if (!(d > geometry::PinholeCamera::kMinDepth_m)) d = options_.max_range_m;
  Eigen::Vector2d uv;
  InitialState(*cam, p, d, zm, obs.detection.class_id, cam->Project(p, &uv), &s->x, &s->P);
  RepairCovariance<6>(&s->P, kMinEig, &health_);
  return s;
}

void GeoEkfComparator::InitialState(const geometry::PinholeCamera& cam, const Eigen::Vector3d& p,
                                    double d, const Vector4d& zm, int class_id,
                                    bool with_jacobian, Vector6d* x, Matrix6d* P) const {
  const Matrix4d R = MeasurementNoise(zm(3));
  const double fx = cam.intrinsics().fx_px, fy = cam.intrinsics().fy_px;
  *x << p.x(), p.y(), 0, 0, zm(2) * d / fx, zm(3) * d / fy;
  // Position covariance: pixel noise through the inverse ground-to-image Jacobian.
  P->setZero();
  Eigen::Matrix2d Pp = Eigen::Matrix2d::Identity() * options_.max_range_m;
  if (with_jacobian) {
    const Eigen::Matrix2d Jg = cam.ProjectJacobian(p).leftCols<2>();
    if (std::fabs(Jg.determinant()) > 1e-12) {
      const Eigen::Matrix2d Ji = Jg.inverse();
      Pp = Ji * R.block<2, 2>(0, 0) * Ji.transpose();
    }
  }
  P->block<2, 2>(0, 0) = Pp;
  const double v = IsVehicleClass(class_id) ? options_.init_speed_std_vehicle_m_s
                                            : options_.init_speed_std_m_s;
  const double v2 = v * v;
  (*P)(2, 2) = (*P)(3, 3) = v2;
  (*P)(4, 4) = (d / fx) * (d / fx) * R(2, 2);
  (*P)(5, 5) = (d / fy) * (d / fy) * R(3, 3);
}

void GeoEkfComparator::CachePrediction(GeoEkfState& s, const FrameContext& frame) const {
  s.has_prediction = true;
  s.projectable = false;
  const geometry::PinholeCamera* cam = CameraFor(frame);
  if (!cam) return;
  if (!Measure(s.x, s.ground_z_m, *cam, &s.z_pred, &s.H)) {
    ++behind_camera_;
    return;
  }
  s.S = s.H * s.P * s.H.transpose() + MeasurementNoise(s.z_pred(3));
  if (!Factor<4>(s.S, kMinEig, &health_, &s.S_factor)) return;
  s.projectable = s.z_pred.allFinite();
}

// EKF time update (Bar-Shalom et al. 2001 sec. 10.3.2): x = F x, P = F P F' + Q; then the
// predicted measurement h(x), its Jacobian H and S = H P H' + R for this frame's camera.
void GeoEkfComparator::Predict(SignatureState& state, const FrameContext& frame) const {
  auto& s = static_cast<GeoEkfState&>(state);
  const double dt = frame.t_s - s.t_s;
  if (dt != 0) {
    const Matrix6d F = Transition(dt);
    s.x = F * s.x;
    s.P = F * s.P * F.transpose() + ProcessNoise(std::fabs(dt));
    if (!RepairCovariance<6>(&s.P, kMinEig, &health_))
      s.P = Matrix6d::Identity() * options_.max_range_m;
  }
  s.frame = frame.frame;
  s.t_s = frame.t_s;
  CachePrediction(s, frame);
}

Score GeoEkfComparator::Compare(const SignatureState& state, const Observation& obs,
                                const FrameContext& frame) const {
  const GeoEkfState* s = &AsGeo(state);
  GeoEkfState local;
  if (!s->has_prediction || s->frame != frame.frame) {
    local = *s;
    Predict(local, frame);
    s = &local;
  }
  if (!s->projectable) {
    Score score;
    score.log_likelihood_null = -2.0 * std::log(ImageArea(frame));
    score.in_gate = false;
    score.log_likelihood = -1e9;
    return score;
  }
  return FootMeasurementScore(s->z_pred, s->S_factor, obs.detection.box, frame, options_.gate_chi2);
}

Score FootMeasurementScore(const Vector4d& z, const FactoredCovariance<4>& S, const BoundingBox& box,
                           const FrameContext& frame, double gate_chi2) {
  gate_chi2 = std::min(gate_chi2, frame.gate_cap_chi2_dof4);
  Score score;
  score.log_likelihood_null = -2.0 * std::log(ImageArea(frame));
  const Vector4d nu = BoxToFootMeasurement(box) - z;
  const double d2 = S.Mahalanobis2(nu);
  score.log_likelihood = S.LogDensity(nu);
  score.in_gate = std::isfinite(d2) && d2 <= gate_chi2;
  return score;
}

// EKF measurement update (Bar-Shalom et al. 2001 sec. 10.3.2), Joseph form:
//   K = P H' S^-1, x = x + K (z - h(x)), P = (I - K H) P (I - K H)' + K R K'.
std::unique_ptr<SignatureState> GeoEkfComparator::Update(const SignatureState& predicted,
                                                         const Observation& obs,
                                                         const FrameContext& frame) const {
  auto s = std::make_unique<GeoEkfState>(AsGeo(predicted));
  if (!s->has_prediction || s->frame != frame.frame) Predict(*s, frame);
  if (!s->projectable) {
    // The old state cannot explain any detection: restart from this one (counted where found).
    auto fresh = Initiate(obs, frame);
    return fresh;
  }
  const Vector4d nu = BoxToFootMeasurement(obs.detection.box) - s->z_pred;
  const Matrix4d R = MeasurementNoise(s->z_pred(3));
  // K' = S^-1 H P via the Cholesky factor of S.
  const Eigen::Matrix<double, 4, 6> HP = s->H * s->P;
  Eigen::Matrix<double, 4, 6> Kt = s->S_factor.L.triangularView<Eigen::Lower>().solve(HP);
  Kt = s->S_factor.L.transpose().triangularView<Eigen::Upper>().solve(Kt);
  const Eigen::Matrix<double, 6, 4> K = Kt.transpose();
  s->x += K * nu;
  const Matrix6d IKH = Matrix6d::Identity() - K * s->H;
  s->P = IKH * s->P * IKH.transpose() + K * R * K.transpose();
  if (!s->x.allFinite()) {
    ++health_.non_finite;
    return Initiate(obs, frame);
  }
  if (!RepairCovariance<6>(&s->P, kMinEig, &health_)) return Initiate(obs, frame);
  s->has_prediction = false;
  s->projectable = false;
  return s;
}

bool GeoEkfComparator::PredictedBox(const SignatureState& state, BoundingBox* box) const {
  const auto& s = AsGeo(state);
  if (!s.has_prediction || !s.projectable) return false;
  *box = FootMeasurementToBox(s.z_pred);
  return true;
}

std::map<std::string, double> GeoEkfComparator::Counters() const {
  return {{"geo_ekf_no_metadata_frames", static_cast<double>(no_metadata_frames_)},
          {"geo_ekf_no_frame_center_frames", static_cast<double>(no_frame_center_frames_)},
          {"geo_ekf_no_ground_hit", static_cast<double>(no_ground_hit_)},
          {"geo_ekf_behind_camera", static_cast<double>(behind_camera_)}};
}

bool GeoEkfComparator::GateRegion(const SignatureState& predicted, const FrameContext& frame,
                                  BoundingBox* region) const {
  const GeoEkfState& s = AsGeo(predicted);
  if (!s.has_prediction || s.frame != frame.frame || !s.projectable) return false;
  return FootGateRegion(s.z_pred, s.S_factor, std::min(options_.gate_chi2, frame.gate_cap_chi2_dof4),
                        region);
}

bool FootGateRegion(const Vector4d& z, const FactoredCovariance<4>& S, double gate_chi2,
                    BoundingBox* region) {
  const Matrix4d& L = S.L;
  const auto sii = [&L](int i) {
    double v = 0;
    for (int j = 0; j <= i; ++j) v += L(i, j) * L(i, j);
    return v;
  };
  // The rounding of the triangular solve only adds non-negative terms (as PixelEkfComparator's
  // region): a relative 1e-9 on the half-widths and the edges keeps every gated centre inside.
  constexpr double kRel = 1e-9;
  const double hx = std::sqrt(gate_chi2 * sii(0)) * (1 + kRel);
  const double hy = std::sqrt(gate_chi2 * sii(1)) * (1 + kRel);
  const double hh = std::sqrt(gate_chi2 * sii(3)) * (1 + kRel);
  const double x0 = z(0) - hx, x1 = z(0) + hx;
  const double y0 = z(1) - hy - 0.5 * (z(3) + hh), y1 = z(1) + hy - 0.5 * (z(3) - hh);
  const double mx = kRel * (std::fabs(x0) + std::fabs(x1) + hx);
  const double my = kRel * (std::fabs(y0) + std::fabs(y1) + hy + hh);
  region->x_px = x0 - mx;
  region->y_px = y0 - my;
  region->w_px = (x1 + mx) - region->x_px;
  region->h_px = (y1 + my) - region->y_px;
  return std::isfinite(region->x_px) && std::isfinite(region->y_px) &&
         std::isfinite(region->w_px) && std::isfinite(region->h_px) && region->w_px >= 0 &&
         region->h_px >= 0;
}

}  // namespace skytrack::tracker
