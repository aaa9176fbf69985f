#pragma once
// What DeepEKF reads (tracker/learned/README.md "DeepEKF"), torch-free and shared by the
// comparator, the trainer (learn/deepekf_train.cc) and the evaluation, so the model sees the same
// numbers in training and in the tracker.
//
// A tracklet is the list of its detected steps, oldest first; its last step is the anchor. Every
// feature is relative to the anchor, in units of the anchor box's height h0 (so it does not
// depend on the target's size in the image, on the zoom or on where it is in the image):
//
// Step features (kStepFeatures), one per detected step (and for a candidate detection):
//   0-3  the box against the anchor: (cx - cx0) / h0, (cy - cy0) / h0, log(w / w0), log(h / h0)
//   4-6  the camera's motion against the anchor (ego-motion): where the anchor's ground point
//        (its box foot ray met with the ground plane of the anchor's frame) appears in this
//        step's camera: (u - u0) / h0, (v - v0) / h0 of the foot pixel, and log of the scale
//        change fy/depth against the anchor's (zoom and range). A static target moves exactly so.
//   7    1 when 4-6 are known (both frames have metadata, the foot ray meets the ground, the
//        point projects), else 0 (4-6 are 0)
//   8    t - t0, seconds (<= 0 in the history, > 0 for a candidate)
//   9    time since the previous step, seconds (0 for the first)
//   10   log(hfov / hfov of the previous step) (0 for the first or without metadata)
//   11   platform heading rate since the previous step, degrees per second / 10
//   12   detector score
//   13-14 anchor centre in the image: cx0 / W - 0.5, cy0 / H - 0.5
//   15   log(h0 / 50 px)
//   16   1 for a person (class 1), 0 otherwise
// Decoder features (kDecoderFeatures), one per frame of the horizon j = 1..dt after the anchor
// (and j = 0 for the candidate's one decoder step):
//   0-3  the ego-motion of frame j as 4-7 above
//   4    t_j - t0, seconds
//   5    log(hfov_j / hfov_{j-1})
//   6    heading rate between frames j-1 and j, degrees per second / 10
//   7    j / 15
//   8-11 the geo EKF prior's box in frame j (GeoPrior below: the ground-frame EKF of
//        tracker/geo_ekf.h run over the tracklet's steps, predicted to frame j through its
//        camera), against the anchor in BoxTarget's units: (cx - cx0) / h0, (cy - cy0) / h0,
//        log(w / w0), log(h / h0)
//   12   1 when 8-11 and 13-16 are known (the prior exists and projects in frame j), else 0 (and
//        they are 0)
//   13-16 the prior's standard deviations in the same units, as logs (clamped to [-7, 5]): of
//        the centre from the foot measurement's covariance S = H P H' + R (centre y = foot y -
//        h / 2), of log w and log h as S_ww / w^2, S_hh / h^2
//        The box head predicts a residual on this prior and a log-variance correction to it
//        (deepekf_net.h): it can only add what the geo EKF misses. Without a prior the box
//        head's prior is the static point (0-3).
// Every feature is clamped to [-kFeatureClamp, kFeatureClamp]; a non-finite one becomes 0 and
// is counted by the caller (numerical trouble).
#include <array>
#include <memory>
#include <optional>
#include <vector>

#include <Eigen/Core>

#include "core/types.h"
#include "geometry/camera.h"
#include "geometry/geodesy.h"
#include "tracker/gaussian.h"

namespace skytrack::tracker::learned {

inline constexpr int kStepFeatures = 17;
inline constexpr int kDecoderFeatures = 17;
// The decoder features of the geo EKF prior (the table above): its box (4 from here), its flag,
// its log standard deviations (4 from here).
inline constexpr int kDecoderPriorBox = 8, kDecoderPriorKnown = 12, kDecoderPriorLogStd = 13;
inline constexpr float kFeatureClamp = 20.0f;
using StepFeatureVector = std::array<float, kStepFeatures>;
using DecoderFeatureVector = std::array<float, kDecoderFeatures>;

// What is known of the camera of one frame.
struct DeepEkfFrameView {
  int frame = 0;
  double t_s = 0;
  int width_px = 0, height_px = 0;
  bool has_metadata = false;
  double hfov_deg = 0, heading_deg = 0;
  std::optional<geometry::PinholeCamera> camera;  // in the view builder's local frame
  double ground_z_m = 0;                         // ground plane height under the frame centre
};

// Builds frame views from metadata rows in one local ENU frame, anchored at the first row that
// has a frame centre (as the geo EKF does). Rows without a frame centre ("nan") keep the last
// ground height.
class DeepEkfViewBuilder {
 public:
  DeepEkfFrameView View(int frame, double t_s, int width_px, int height_px,
                        const FrameMetadata* metadata);

 private:
  std::optional<geometry::LocalFrame> local_;
  std::optional<double> ground_z_m_;
};

// One detected step of a tracklet (a detection taken by a hypothesis).
struct DeepEkfStep {
  int frame = 0;
  double t_s = 0;
  BoundingBox box;
  double score = 1;
  int class_id = 1;
  int width_px = 0, height_px = 0;
  bool has_metadata = false;
  double hfov_deg = 0, heading_deg = 0;
  // The foot point on the ground (when the step is an anchor): valid when geo_ok.
  bool geo_ok = false;
  Eigen::Vector3d foot_W = Eigen::Vector3d::Zero();
  Eigen::Vector2d foot_px = Eigen::Vector2d::Zero();
  double log_px_per_m = 0;  // log(fy / depth of the foot point)
  // The step's camera (its frame's view): the ego-motion of a history step against a later
  // anchor needs it.
  std::optional<geometry::PinholeCamera> camera;
  // The chip's embedding (Siamese backbone) and the context crop's feature map; null: zeros.
  std::shared_ptr<const std::vector<float>> embedding;
  std::shared_ptr<const std::vector<float>> context;
};

// A step from a detection on a frame (geometry filled from the view).
DeepEkfStep MakeStep(const Detection& detection, const DeepEkfFrameView& view);
// The view of a step's frame, rebuilt from what the step keeps.
DeepEkfFrameView ViewOfStep(const DeepEkfStep& step);

// Ego-motion of `view` against `anchor`: (du / h0, dv / h0, log scale, known) of the anchor's
// ground point, moved by `offset_W_m` on the ground first.
std::array<float, 4> EgoMotion(const DeepEkfStep& anchor, const DeepEkfFrameView& view,
                               const Eigen::Vector2d& offset_W_m = Eigen::Vector2d::Zero());

// Counts features that were not finite (set to 0).
struct FeatureTrouble {
  long non_finite = 0;
};

// The geo EKF prior of a tracklet: the ground-frame EKF of tracker/geo_ekf.h (its default
// GeoEkfOptions: constant velocity on the ground plane with white acceleration, the box size in
// metres, the measurement the box's foot point and size) run over the tracklet's steps, each
// measured through its own frame's camera. It starts at the first step whose foot ray meets the
// ground (as GeoEkfComparator::Initiate: the speed prior by class), on that step's ground height;
// a step without a camera is skipped, and one whose predicted point does not project restarts
// it. Unknown (known = false) when no step can start it.
struct GeoPrior {
  bool known = false;
  Eigen::Matrix<double, 6, 1> x = Eigen::Matrix<double, 6, 1>::Zero();  // e, n, ve, vn, w_m, h_m
  Eigen::Matrix<double, 6, 6> P = Eigen::Matrix<double, 6, 6>::Identity();
  double ground_z_m = 0;
  double t_s = 0;  // of the last step filtered (the anchor's when it had a camera)
};
// `steps` oldest first, the anchor last. Numerical trouble is counted in *trouble.
GeoPrior FilterGeoPrior(const std::vector<const DeepEkfStep*>& steps, FeatureTrouble* trouble);
// One step of that filter: FilterGeoPrior of steps s_1..s_n is this applied to s_1, ..., s_n in
// turn from GeoPrior{}, so a hypothesis that takes a detection without dropping its oldest step
// extends its parent's prior by one step (the same numbers as filtering them all again).
void FilterGeoPriorStep(GeoPrior* prior, const DeepEkfStep& step, FeatureTrouble* trouble);

// The prior's box in frame `view`, against `anchor` in BoxTarget's units, and the log standard
// deviations (decoder features 8-11 and 13-16); known = false when there is no prior, the view
// has no camera or the predicted point does not project.
// `mean` is clamped as every feature is ([-kFeatureClamp, kFeatureClamp]); `excess` is what the
// clamp took off (the unclamped mean minus `mean`; zero unless the prior's box lies more than
// kFeatureClamp anchor heights from the anchor, as a fast vehicle or a 2 px box cut by the
// image border can over a long horizon). The network reads the clamped features; the boxes it
// predicts add `excess` back (DeepEkfComparator::PredictedBox, OutputBox; eval-deepekf).
struct PriorBox {
  bool known = false;
  std::array<float, 4> mean{}, log_std{}, excess{};
};
PriorBox PredictGeoPrior(const DeepEkfStep& anchor, const GeoPrior& prior,
                         const DeepEkfFrameView& view, FeatureTrouble* trouble);
// The prior's predicted foot measurement in frame `view` and its innovation covariance S = H P
// H' + R, factored: what GeoEkfComparator::Predict caches (z_pred, S_factor) for the geo EKF
// over the same steps. False when there is no prior, the view has no camera, the predicted point
// does not project or S cannot be factored.
bool PredictGeoPriorMeasurement(const GeoPrior& prior, const DeepEkfFrameView& view,
                                Eigen::Vector4d* z, FactoredCovariance<4>* S,
                                FeatureTrouble* trouble);


// Step features of `step` against `anchor`; `previous` is the step before it (null for the
// first); `view` is the step's frame.
StepFeatureVector StepFeatures(const DeepEkfStep& anchor, const DeepEkfStep& step,
                               const DeepEkfStep* previous, const DeepEkfFrameView& view,
                               FeatureTrouble* trouble);
// Decoder features of frame `view` (horizon step j >= 0) after `anchor`, whose tracklet's geo EKF
// prior is `prior`; `previous` is frame j - 1's view (for j = 0 and j = 1: the anchor's values
// are used).
// *prior_excess (when not null): the prior box's PriorBox::excess (zeros without a prior).
DecoderFeatureVector DecoderFeatures(const DeepEkfStep& anchor, const GeoPrior& prior,
                                     const DeepEkfFrameView& view,
                                     const DeepEkfFrameView* previous, int j,
                                     FeatureTrouble* trouble,
                                     std::array<float, 4>* prior_excess = nullptr);

// The box against the anchor as the box head predicts it: ((cx - cx0)/h0, (cy - cy0)/h0,
// log(w/w0), log(h/h0)), and back.
std::array<float, 4> BoxTarget(const DeepEkfStep& anchor, const BoundingBox& box);
BoundingBox BoxFromTarget(const DeepEkfStep& anchor, const std::array<float, 4>& target);

}  // namespace skytrack::tracker::learned
