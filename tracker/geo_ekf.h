#pragma once
// Geo EKF signature comparator: the target lives on the ground, the camera model of each frame
// (built from that frame's MISB ST 0601 metadata) maps it into the image. Platform motion, gimbal
// slew and zoom then move the *prediction* in the image, so they are not mistaken for target motion.
//
//   state  x = [e, n, ve, vn, w_m, h_m]    ENU metres and m/s in a local frame anchored at the
//          first metadata row's frame centre (frame_center_latitude/longitude/elevation), plus the
//          box size in metres (a size model in metres explains zoom and range changes)
//   ground p_W = (e, n, z_g): z_g is fixed per track, the ENU height of the frame centre of the
//          frame where the track started (a locally flat ground around each target)
//   motion e' = e + ve dt, n' = n + vn dt (constant velocity, discrete white-noise acceleration
//          with std accel_std_m_s2, Bar-Shalom et al. 2001 sec. 6.3.2); w_m, h_m random walks
//          with std size_rate_std_m_sqrt_s per sqrt(second)
//   measurement z = [u_foot, v_foot, w_px, h_px]: the box bottom-centre (foot point) and size
//          h(x) = [Project(p_W);  fx w_m / d;  fy h_m / d],   d = a_W . (p_W - p_WC)  (depth of
//          the foot point along the optical axis a_W)
//   Jacobian H = dh/dx, analytic: the first two rows are ProjectJacobian(p_W)'s east/north
//          columns; d(w_px)/d(e,n) = -fx w_m / d^2 a_W(e,n), d(w_px)/d(w_m) = fx / d (same for h).
//   EKF: Bar-Shalom et al. 2001 sec. 10.3; update in Joseph form.
// Measurement noise, gate and null density are those of the pixel EKF (pixel_ekf.h): R from the
// predicted box height, gate chi-square 4 dof p = 0.99, log_likelihood_null = -2 log(W*H).
// A new track is placed where the foot pixel's ray meets the ground plane z_g; its position
// covariance is the pixel noise mapped through the inverse of the 2x2 ground-to-image Jacobian.
//
// Counted trouble (Counters()): "geo_ekf_no_metadata_frames" (a frame without metadata: no
// measurement, pairs out of gate), "geo_ekf_no_ground_hit" (the foot ray misses the ground: the
// target is placed at max_range_m along the ray's ground projection), "geo_ekf_behind_camera"
// (the predicted ground point does not project: pairs out of gate, the next update restarts the
// track state from its detection), "geo_ekf_no_frame_center_frames" (a row whose frame centre is
// "nan", the optical axis above the horizon: the ground height carries over from the last row
// that had one; before any such row, the frame counts as one without metadata).
// Without any metadata in a sequence the tracker configurations fall back to the pixel EKF
// (configurations.h); this comparator is for sequences with metadata.csv.
#include <memory>
#include <optional>
#include <string>

#include <Eigen/Core>

#include "geometry/camera.h"
#include "geometry/geodesy.h"
#include "tracker/comparator.h"
#include "tracker/gaussian.h"
#include "tracker/pixel_ekf.h"

namespace skytrack::tracker {

using Vector6d = Eigen::Matrix<double, 6, 1>;
using Matrix6d = Eigen::Matrix<double, 6, 6>;
using Matrix46d = Eigen::Matrix<double, 4, 6>;

// The white-acceleration model lets the position gate grow with the square of a gap, so a target
// unseen for seconds keeps a plausible gate. The defaults were chosen on simulated sequences
// (walkers and runners, 2 and 10 frames/s; the comparison: docs/experiments.md).
struct GeoEkfOptions {
  double accel_std_m_s2 = 1.0;            // white acceleration on the ground
  double size_rate_std_m_sqrt_s = 0.1;    // random walk of w_m, h_m
  double init_speed_std_m_s = 2.0;        // per axis, new tracks of people (walkers, runners)
  // Per axis, new tracks from a vehicle-class detection (MOT17 classes 3-6: car, bicycle,
  // motorbike, non-motorised vehicle). 15 m/s is about the per-axis std of a 20 m/s speed in an
  // unknown direction; with the people's 2 m/s a road vehicle leaves the gate of its second
  // detection and is never confirmed (scenarios/edge/road_speed.yaml; docs/experiments.md).
  double init_speed_std_vehicle_m_s = 15.0;
  double max_range_m = 5000;              // placement when the foot ray misses the ground
  // Measurement noise and gate, as in the pixel EKF.
  double meas_pos_std_px = 1.0, meas_pos_std_frac = 0.05;
  double meas_size_std_px = 2.0, meas_size_std_frac = 0.15;
  double gate_chi2 = kChi2Dof4P99;  // the gate_probability option, as in PixelEkfOptions

  // Whether every option keeps its rule in GeoEkfOptionTable(); otherwise false and *error
  // (when not null) is "KEY: VALUE: RULE" of the first that does not.
  bool IsValid(std::string* error) const;
};

// The options of the "geo-ekf" part (tracker/parts.h), what --set, a tracker file and IsValid
// check.
const OptionTable<GeoEkfOptions>& GeoEkfOptionTable();

class GeoEkfState final : public SignatureState {
 public:
  std::unique_ptr<SignatureState> Clone() const override {
    return std::make_unique<GeoEkfState>(*this);
  }
  Vector6d x = Vector6d::Zero();
  Matrix6d P = Matrix6d::Identity();
  double ground_z_m = 0;
  int frame = 0;
  double t_s = 0;
  // Cached by Predict (valid when has_prediction and frame matches).
  bool has_prediction = false;
  bool projectable = false;  // the prediction projects into the camera
  Vector4d z_pred = Vector4d::Zero();
  Matrix46d H = Matrix46d::Zero();
  Matrix4d S = Matrix4d::Identity();
  FactoredCovariance<4> S_factor;
};

// True for the MOT17 vehicle classes (3 car, 4 bicycle, 5 motorbike, 6 non-motorised vehicle).
bool IsVehicleClass(int class_id);

// Foot point and size of a box: [x + w/2, y + h, w, h].
Vector4d BoxToFootMeasurement(const BoundingBox& box);
BoundingBox FootMeasurementToBox(const Vector4d& z);

// The gate region of a predicted foot measurement z with innovation covariance S (factored): the
// box holding every detection whose foot measurement has d^2 <= gate_chi2 (GeoEkfComparator::
// GateRegion). False when it is not finite.
bool FootGateRegion(const Vector4d& z, const FactoredCovariance<4>& S, double gate_chi2,
                    BoundingBox* region);

// The score of a detection `box` against a predicted foot measurement z with innovation
// covariance S (factored): log N(foot(box) - z; 0, S) against the null of a detection uniform over
// the image (-2 log of its area), in the gate when d^2 <= min(gate_chi2, frame.gate_cap_chi2_dof4)
// (GeoEkfComparator::Compare).
Score FootMeasurementScore(const Vector4d& z, const FactoredCovariance<4>& S, const BoundingBox& box,
                           const FrameContext& frame, double gate_chi2);

class GeoEkfComparator final : public SignatureComparator {
 public:
  // `anchor`: origin of the local ENU frame; when absent, the first metadata row the comparator
  // sees anchors it (its frame centre).
  explicit GeoEkfComparator(GeoEkfOptions options = {},
                            std::optional<geometry::Geodetic> anchor = std::nullopt);

  std::string name() const override { return "geoekf"; }
  std::unique_ptr<SignatureState> Initiate(const Observation& obs,
                                           const FrameContext& frame) const override;
  void Predict(SignatureState& state, const FrameContext& frame) const override;
  Score Compare(const SignatureState& state, const Observation& obs,
                const FrameContext& frame) const override;
  std::unique_ptr<SignatureState> Update(const SignatureState& predicted, const Observation& obs,
                                         const FrameContext& frame) const override;
  bool PredictedBox(const SignatureState& state, BoundingBox* box) const override;
  // Gate region: the foot measurement's marginal bounds |nu_i| <= sqrt(gate_chi2 * S_ii) (every
  // nu in the 4-d gate meets them), turned into the box centre's range: centre x = foot x, and
  // centre y = foot y - h / 2 with both foot y and h bounded. Conservative, so skipping the
  // detections outside changes no result; none for a state not predicted to this frame or
  // that does not project (every detection is then out of the gate anyway).
  bool GateRegion(const SignatureState& predicted, const FrameContext& frame,
                  BoundingBox* region) const override;
  NumericalHealth health() const override { return health_; }
  std::map<std::string, double> Counters() const override;

  // The measurement function h(x) for ground height z_g through `camera`, and its Jacobian
  // (documented above). False when the ground point does not project (behind the camera).
  static bool Measure(const Vector6d& x, double ground_z_m, const geometry::PinholeCamera& camera,
                      Vector4d* z, Matrix46d* H);
  static Matrix6d Transition(double dt_s);
  // The state and covariance Initiate starts from, for a foot point p_W on the ground at depth
  // depth_m along the optical axis, measured as zm (BoxToFootMeasurement of the box) by a target
  // of class_id; with_jacobian: the position's covariance is the pixel noise through the inverse
  // ground-to-image Jacobian at p_W (else max_range_m on each axis). No covariance repair.
  void InitialState(const geometry::PinholeCamera& camera, const Eigen::Vector3d& p_W,
                    double depth_m, const Vector4d& zm, int class_id, bool with_jacobian,
                    Vector6d* x, Matrix6d* P) const;
  Matrix6d ProcessNoise(double dt_s) const;
  Matrix4d MeasurementNoise(double h_ref_px) const;
  // The camera of a frame (cached for the last frame asked); null without metadata, and while no
  // frame centre has been defined yet (metadata "nan": the optical axis misses the ground; counted
  // in Counters()["geo_ekf_no_frame_center_frames"], the ground height then carries over).
  const geometry::PinholeCamera* CameraFor(const FrameContext& frame) const;
  const std::optional<geometry::LocalFrame>& local_frame() const { return local_frame_; }

 private:
  void CachePrediction(GeoEkfState& s, const FrameContext& frame) const;

  GeoEkfOptions options_;
  mutable std::optional<geometry::LocalFrame> local_frame_;
  mutable int camera_frame_ = -1;
  mutable std::optional<geometry::PinholeCamera> camera_;
  mutable NumericalHealth health_;
  mutable long no_metadata_frames_ = 0, no_ground_hit_ = 0, behind_camera_ = 0;
  mutable int last_no_metadata_frame_ = -1;
  // Ground height (local frame z) under the last defined frame centre.
  mutable std::optional<double> ground_z_m_;
  mutable long no_frame_center_frames_ = 0;
  mutable int last_no_centre_frame_ = -1;
};

}  // namespace skytrack::tracker
