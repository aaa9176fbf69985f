#include "tracker/learned/deepekf_features.h"

#include <algorithm>
#include <cmath>

#include "geometry/attitude.h"
#include "geometry/metadata.h"
#include "geometry/ray.h"
#include "tracker/gaussian.h"
#include "tracker/geo_ekf.h"

namespace skytrack::tracker::learned {
namespace {

float Clean(double v, FeatureTrouble* trouble) {
  if (!std::isfinite(v)) {
    if (trouble) ++trouble->non_finite;
    return 0.0f;
  }
  return static_cast<float>(std::clamp(v, -double(kFeatureClamp), double(kFeatureClamp)));
}

double SafeHeight(const BoundingBox& b) { return std::max(1.0, b.h_px); }
double SafeWidth(const BoundingBox& b) { return std::max(1.0, b.w_px); }

double HeadingRate(double heading_deg, double previous_deg, double dt_s) {
  if (dt_s <= 1e-9) return 0;
  return geometry::Wrap180(heading_deg - previous_deg) / dt_s / 10.0;
}

double LogRatio(double a, double b) {
  if (!(a > 0) || !(b > 0)) return 0;
  return std::log(a / b);
}

}  // namespace

DeepEkfFrameView DeepEkfViewBuilder::View(int frame, double t_s, int width_px, int height_px,
                                          const FrameMetadata* md) {
  DeepEkfFrameView v;
  v.frame = frame;
  v.t_s = t_s;
  v.width_px = width_px;
  v.height_px = height_px;
  if (!md || width_px <= 0 || height_px <= 0) return v;
  v.has_metadata = true;
  v.hfov_deg = md->sensor_hfov_deg;
  v.heading_deg = md->platform_heading_deg;
  const bool has_centre = std::isfinite(md->frame_center_latitude_deg) &&
                          std::isfinite(md->frame_center_longitude_deg) &&
                          std::isfinite(md->frame_center_elevation_m);
  if (!local_) {
    if (!has_centre) return v;
    local_.emplace(md->frame_center_latitude_deg, md->frame_center_longitude_deg,
                   md->frame_center_elevation_m);
  }
  if (has_centre)
    ground_z_m_ = local_->ToEnu(md->frame_center_latitude_deg, md->frame_center_longitude_deg,
                                md->frame_center_elevation_m)
                      .z();
  if (!ground_z_m_) return v;
  if (!(md->sensor_hfov_deg > 0 && md->sensor_hfov_deg < 180)) return v;
  v.camera.emplace(geometry::CameraFromMetadata(*md, *local_, width_px, height_px));
  v.ground_z_m = *ground_z_m_;
  return v;
}

DeepEkfStep MakeStep(const Detection& d, const DeepEkfFrameView& view) {
  DeepEkfStep s;
  s.frame = view.frame;
  s.t_s = view.t_s;
  s.box = d.box;
  s.score = d.score;
  s.class_id = d.class_id;
  s.width_px = view.width_px;
  s.height_px = view.height_px;
  s.has_metadata = view.has_metadata;
  s.hfov_deg = view.hfov_deg;
  s.heading_deg = view.heading_deg;
  s.camera = view.camera;
  s.foot_px = {d.box.x_px + 0.5 * d.box.w_px, d.box.y_px + d.box.h_px};
  if (view.camera && std::isfinite(s.foot_px.x()) && std::isfinite(s.foot_px.y())) {
    const geometry::PinholeCamera& cam = *view.camera;
    const auto hit = geometry::IntersectHorizontalPlane(cam.pose().p_WC,
                                                        cam.RayDirection_W(s.foot_px),
                                                        view.ground_z_m);
    if (hit) {
      const double depth = cam.ToCamera(*hit).z();
      if (depth > geometry::PinholeCamera::kMinDepth_m) {
        s.geo_ok = true;
        s.foot_W = *hit;
        s.log_px_per_m = std::log(cam.intrinsics().fy_px / depth);
      }
    }
  }
  return s;
}

DeepEkfFrameView ViewOfStep(const DeepEkfStep& step) {
  DeepEkfFrameView v;
  v.frame = step.frame;
  v.t_s = step.t_s;
  v.width_px = step.width_px;
  v.height_px = step.height_px;
  v.has_metadata = step.has_metadata;
  v.hfov_deg = step.hfov_deg;
  v.heading_deg = step.heading_deg;
  v.camera = step.camera;
  return v;
}

std::array<float, 4> EgoMotion(const DeepEkfStep& anchor, const DeepEkfFrameView& view,
                               const Eigen::Vector2d& offset_W_m) {
  if (!anchor.geo_ok || !view.camera) return {0, 0, 0, 0};
  const Eigen::Vector3d point_W =
      anchor.foot_W + Eigen::Vector3d(offset_W_m.x(), offset_W_m.y(), 0.0);
  Eigen::Vector2d uv;
  if (!view.camera->Project(point_W, &uv)) return {0, 0, 0, 0};
  const double depth = view.camera->ToCamera(point_W).z();
  if (!(depth > geometry::PinholeCamera::kMinDepth_m)) return {0, 0, 0, 0};
  const double h0 = SafeHeight(anchor.box);
  const double du = (uv.x() - anchor.foot_px.x()) / h0, dv = (uv.y() - anchor.foot_px.y()) / h0;
  const double ls = std::log(view.camera->intrinsics().fy_px / depth) - anchor.log_px_per_m;
  if (!std::isfinite(du) || !std::isfinite(dv) || !std::isfinite(ls)) return {0, 0, 0, 0};
  auto c = [](double v) {
    return static_cast<float>(std::clamp(v, -double(kFeatureClamp), double(kFeatureClamp)));
  };
  return {c(du), c(dv), c(ls), 1.0f};
}

namespace {

constexpr double kPriorMinEig = 1e-9;

// The geo EKF with its default options: its process and measurement noise.
const GeoEkfComparator& PriorModel() {
  static const GeoEkfComparator model{GeoEkfOptions{}};
  return model;
}

// GeoEkfComparator::Initiate for a step whose foot ray met the ground (foot_W); unknown when
// that point is not in front of the camera (Initiate would put it at max_range_m).
GeoPrior StartPrior(const DeepEkfStep& step) {
  GeoPrior g;
  const geometry::PinholeCamera& cam = *step.camera;
  const Eigen::Vector3d p = step.foot_W;
  const double d = cam.OpticalAxis_W().dot(p - cam.pose().p_WC);
  if (!(d > geometry::PinholeCamera::kMinDepth_m)) return g;
  PriorModel().InitialState(cam, p, d, BoxToFootMeasurement(step.box), step.class_id,
                            /*with_jacobian=*/true, &g.x, &g.P);
  g.ground_z_m = p.z();
  g.t_s = step.t_s;
  g.known = g.x.allFinite() && g.P.allFinite();
  return g;
}

// The time update to t_s.
void PredictPrior(GeoPrior* g, double t_s, NumericalHealth* health) {
  const double dt = t_s - g->t_s;
  if (dt == 0 || !std::isfinite(dt)) return;
  const Matrix6d F = GeoEkfComparator::Transition(dt);
  g->x = F * g->x;
  g->P = F * g->P * F.transpose() + PriorModel().ProcessNoise(std::fabs(dt));
  RepairCovariance<6>(&g->P, kPriorMinEig, health);
  g->t_s = t_s;
}

}  // namespace

void FilterGeoPriorStep(GeoPrior* g, const DeepEkfStep& step, FeatureTrouble* trouble) {
  if (!step.camera) return;
  if (!g->known) {
    if (step.geo_ok) *g = StartPrior(step);
    return;
  }
  NumericalHealth health;
  auto done = [&] {
    if (trouble) trouble->non_finite += health.non_finite;
  };
  GeoPrior next = *g;
  PredictPrior(&next, step.t_s, &health);
  Vector4d z;
  Matrix46d H;
  if (!GeoEkfComparator::Measure(next.x, next.ground_z_m, *step.camera, &z, &H) ||
      !z.allFinite()) {
    if (step.geo_ok) *g = StartPrior(step);  // as the geo EKF: restart from this step
    return done();
  }
  const Matrix4d R = PriorModel().MeasurementNoise(z(3));
  const Matrix4d S = H * next.P * H.transpose() + R;
  FactoredCovariance<4> Sf;
  if (!Factor<4>(S, kPriorMinEig, &health, &Sf)) return done();
  const Vector4d nu = BoxToFootMeasurement(step.box) - z;
  const Eigen::Matrix<double, 4, 6> HP = H * next.P;
  Eigen::Matrix<double, 4, 6> Kt = Sf.L.triangularView<Eigen::Lower>().solve(HP);
  Kt = Sf.L.transpose().triangularView<Eigen::Upper>().solve(Kt);
  const Eigen::Matrix<double, 6, 4> K = Kt.transpose();
  next.x += K * nu;
  const Matrix6d IKH = Matrix6d::Identity() - K * H;
  next.P = IKH * next.P * IKH.transpose() + K * R * K.transpose();
  if (!next.x.allFinite() || !RepairCovariance<6>(&next.P, kPriorMinEig, &health)) {
    ++health.non_finite;
    if (step.geo_ok) *g = StartPrior(step);
    return done();
  }
  *g = next;
  done();
}

GeoPrior FilterGeoPrior(const std::vector<const DeepEkfStep*>& steps, FeatureTrouble* trouble) {
  GeoPrior g;
  for (const DeepEkfStep* step : steps)
    if (step) FilterGeoPriorStep(&g, *step, trouble);
  return g;
}

PriorBox PredictGeoPrior(const DeepEkfStep& anchor, const GeoPrior& prior,
                         const DeepEkfFrameView& view, FeatureTrouble* trouble) {
  PriorBox out;
  if (!prior.known || !view.camera) return out;
  GeoPrior g = prior;
  NumericalHealth health;
  PredictPrior(&g, view.t_s, &health);
  Vector4d z;
  Matrix46d H;
  if (!GeoEkfComparator::Measure(g.x, g.ground_z_m, *view.camera, &z, &H) || !z.allFinite())
    return out;
  const Matrix4d S = H * g.P * H.transpose() + PriorModel().MeasurementNoise(z(3));
  const double h0 = SafeHeight(anchor.box), w0 = SafeWidth(anchor.box);
  const BoundingBox& a = anchor.box;
  const double w = std::max(1.0, z(2)), h = std::max(1.0, z(3));
  const double mean[4] = {(z(0) - (a.x_px + 0.5 * a.w_px)) / h0,
                          (z(1) - 0.5 * z(3) - (a.y_px + 0.5 * a.h_px)) / h0, std::log(w / w0),
                          std::log(h / h0)};
  const double var[4] = {S(0, 0) / (h0 * h0), (S(1, 1) - S(1, 3) + 0.25 * S(3, 3)) / (h0 * h0),
                         S(2, 2) / (w * w), S(3, 3) / (h * h)};
  for (int i = 0; i < 4; ++i) {
    if (!std::isfinite(mean[i]) || !(var[i] > 0) || !std::isfinite(var[i])) {
      if (trouble) ++trouble->non_finite;
      return PriorBox{};
    }
    out.mean[size_t(i)] = Clean(mean[i], nullptr);
    // Exactly zero inside the clamp (not the float rounding of the mean).
    if (std::abs(mean[i]) > double(kFeatureClamp))
      out.excess[size_t(i)] = static_cast<float>(mean[i] - double(out.mean[size_t(i)]));
    out.log_std[size_t(i)] = static_cast<float>(std::clamp(0.5 * std::log(var[i]), -7.0, 5.0));
  }
  if (trouble) trouble->non_finite += health.non_finite;
  out.known = true;
  return out;
}

bool PredictGeoPriorMeasurement(const GeoPrior& prior, const DeepEkfFrameView& view,
                                Vector4d* z, FactoredCovariance<4>* S, FeatureTrouble* trouble) {
  if (!prior.known || !view.camera) return false;
  GeoPrior g = prior;
  NumericalHealth health;
  PredictPrior(&g, view.t_s, &health);
  Matrix46d H;
  bool ok = GeoEkfComparator::Measure(g.x, g.ground_z_m, *view.camera, z, &H) && z->allFinite();
  if (ok) {
    const Matrix4d cov = H * g.P * H.transpose() + PriorModel().MeasurementNoise((*z)(3));
    ok = Factor<4>(cov, kPriorMinEig, &health, S);
  }
  if (trouble) trouble->non_finite += health.non_finite;
  return ok;
}

StepFeatureVector StepFeatures(const DeepEkfStep& anchor, const DeepEkfStep& step,
                               const DeepEkfStep* previous, const DeepEkfFrameView& view,
                               FeatureTrouble* trouble) {
  StepFeatureVector f{};
  const double h0 = SafeHeight(anchor.box), w0 = SafeWidth(anchor.box);
  const BoundingBox& a = anchor.box;
  const BoundingBox& b = step.box;
  f[0] = Clean((b.x_px + 0.5 * b.w_px - (a.x_px + 0.5 * a.w_px)) / h0, trouble);
  f[1] = Clean((b.y_px + 0.5 * b.h_px - (a.y_px + 0.5 * a.h_px)) / h0, trouble);
  f[2] = Clean(std::log(SafeWidth(b) / w0), trouble);
  f[3] = Clean(std::log(SafeHeight(b) / h0), trouble);
  const std::array<float, 4> ego = EgoMotion(anchor, view);
  for (int i = 0; i < 4; ++i) f[size_t(4 + i)] = ego[size_t(i)];
  f[8] = Clean(step.t_s - anchor.t_s, trouble);
  if (previous) {
    const double dt = step.t_s - previous->t_s;
    f[9] = Clean(dt, trouble);
    f[10] = Clean(LogRatio(step.hfov_deg, previous->hfov_deg), trouble);
    f[11] = Clean(HeadingRate(step.heading_deg, previous->heading_deg, dt), trouble);
  }
  f[12] = Clean(step.score, trouble);
  const double W = std::max(1, anchor.width_px), H = std::max(1, anchor.height_px);
  f[13] = Clean((a.x_px + 0.5 * a.w_px) / W - 0.5, trouble);
  f[14] = Clean((a.y_px + 0.5 * a.h_px) / H - 0.5, trouble);
  f[15] = Clean(std::log(h0 / 50.0), trouble);
  f[16] = step.class_id == 1 ? 1.0f : 0.0f;
  return f;
}

DecoderFeatureVector DecoderFeatures(const DeepEkfStep& anchor, const GeoPrior& prior,
                                     const DeepEkfFrameView& view,
                                     const DeepEkfFrameView* previous, int j,
                                     FeatureTrouble* trouble, std::array<float, 4>* prior_excess) {
  DecoderFeatureVector f{};
  if (prior_excess) *prior_excess = {0, 0, 0, 0};
  const std::array<float, 4> ego = EgoMotion(anchor, view);
  for (int i = 0; i < 4; ++i) f[size_t(i)] = ego[size_t(i)];
  f[4] = Clean(view.t_s - anchor.t_s, trouble);
  const double prev_hfov = previous ? previous->hfov_deg : anchor.hfov_deg;
  const double prev_heading = previous ? previous->heading_deg : anchor.heading_deg;
  const double prev_t = previous ? previous->t_s : anchor.t_s;
  if (view.has_metadata) {
    f[5] = Clean(LogRatio(view.hfov_deg, prev_hfov), trouble);
    f[6] = Clean(HeadingRate(view.heading_deg, prev_heading, view.t_s - prev_t), trouble);
  }
  f[7] = Clean(j / 15.0, trouble);
  const PriorBox p = PredictGeoPrior(anchor, prior, view, trouble);
  if (p.known) {
    for (int i = 0; i < 4; ++i) {
      f[size_t(kDecoderPriorBox + i)] = p.mean[size_t(i)];
      f[size_t(kDecoderPriorLogStd + i)] = p.log_std[size_t(i)];
    }
    f[kDecoderPriorKnown] = 1.0f;
    if (prior_excess) *prior_excess = p.excess;
  }
  return f;
}

std::array<float, 4> BoxTarget(const DeepEkfStep& anchor, const BoundingBox& b) {
  const double h0 = SafeHeight(anchor.box), w0 = SafeWidth(anchor.box);
  const BoundingBox& a = anchor.box;
  auto c = [](double v) {
    return std::isfinite(v) ? static_cast<float>(std::clamp(v, -double(kFeatureClamp),
                                                            double(kFeatureClamp)))
                            : 0.0f;
  };
  return {c((b.x_px + 0.5 * b.w_px - (a.x_px + 0.5 * a.w_px)) / h0),
          c((b.y_px + 0.5 * b.h_px - (a.y_px + 0.5 * a.h_px)) / h0),
          c(std::log(SafeWidth(b) / w0)), c(std::log(SafeHeight(b) / h0))};
}

BoundingBox BoxFromTarget(const DeepEkfStep& anchor, const std::array<float, 4>& t) {
  const double h0 = SafeHeight(anchor.box), w0 = SafeWidth(anchor.box);
  const BoundingBox& a = anchor.box;
  const double cx = a.x_px + 0.5 * a.w_px + double(t[0]) * h0;
  const double cy = a.y_px + 0.5 * a.h_px + double(t[1]) * h0;
  const double w = w0 * std::exp(double(t[2])), h = h0 * std::exp(double(t[3]));
  BoundingBox b;
  b.x_px = cx - 0.5 * w;
  b.y_px = cy - 0.5 * h;
  b.w_px = w;
  b.h_px = h;
  return b;
}

}  // namespace skytrack::tracker::learned
