// DeepEKF (tracker/learned/deepekf*.h, learn/deepekf_*.h): the features, the latent likelihood,
// the comparator contract on an untrained model, a tiny training run, and the commands' bad input.
#include <cmath>
#include <limits>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "core/error.h"
#include "geometry/geodesy.h"
#include "learn/deepekf_eval.h"
#include "learn/deepekf_train.h"
#include "learn/tracklets.h"
#include "tests/common/command.h"
#include "tests/learn/test_data.h"
#include "tracker/configurations.h"
#include "tracker/geo_ekf.h"
#include "tracker/learned/deepekf.h"
#include "tracker/learned/deepekf_features.h"
#include "tracker/learned/deepekf_model.h"
#include "tracker/learned/embedder.h"
#include "tracker/learned/learned_parts.h"
#include "tracker/learned/siamese.h"

namespace skytrack::tracker::learned {
namespace {

namespace fs = std::filesystem;

const std::string kReidModel = std::string(SKYTRACK_SOURCE_DIR) + "/models/reid-attn.pt";

LatentGaussian Gaussian(std::vector<float> mean, std::vector<float> log_var) {
  LatentGaussian g;
  g.mean = std::move(mean);
  g.log_var = std::move(log_var);
  return g;
}

TEST(DeepEkfLikelihood, SymmetricInItsTwoGaussiansAndDependsOnTheResidualOnly) {
  const LatentGaussian a = Gaussian({0.5f, -1.0f, 2.0f}, {0.1f, -0.5f, 0.0f});
  const LatentGaussian b = Gaussian({0.0f, 0.3f, 1.0f}, {-1.0f, 0.2f, 0.4f});
  EXPECT_DOUBLE_EQ(LatentLogLikelihood(a, b), LatentLogLikelihood(b, a));
  LatentGaussian a2 = a, b2 = b;
  for (int i = 0; i < 3; ++i) {
    a2.mean[size_t(i)] += 7.0f;
    b2.mean[size_t(i)] += 7.0f;
  }
  EXPECT_NEAR(LatentLogLikelihood(a2, b2), LatentLogLikelihood(a, b), 1e-5);
  // Highest where the means agree, falling with the residual.
  const LatentGaussian same = Gaussian(a.mean, b.log_var);
  EXPECT_GT(LatentLogLikelihood(a, same), LatentLogLikelihood(a, b));
  // The sum of the covariances: exactly log N(r; 0, S_a + S_b).
  const LatentGaussian u = Gaussian({1.0f}, {0.0f}), v = Gaussian({0.0f}, {0.0f});
  EXPECT_NEAR(LatentLogLikelihood(u, v), -0.5 * (1.0 / 2.0 + std::log(2.0) + std::log(2 * M_PI)), 1e-9);
}

TEST(DeepEkfLikelihood, TheScoreAddsTheBoxHeadsDensityOfTheCentreAndFallsAwayFromIt) {
  LatentGaussian projection = Gaussian({0.5f, -1.0f}, {0.1f, -0.5f});
  projection.box_mean = {0.2f, -0.1f, 0.0f, 0.0f};
  projection.box_log_var = {0.0f, std::log(4.0f), 3.0f, 3.0f};  // sd 1 and 2; size ignored
  const LatentGaussian candidate = Gaussian({0.4f, -0.8f}, {0.0f, 0.0f});
  const std::array<float, 4> at_mean = {0.2f, -0.1f, 5.0f, -5.0f};
  const double centre = -0.5 * (std::log(4.0) + 2 * std::log(2 * M_PI));
  EXPECT_NEAR(BoxCentreLogLikelihood(projection, at_mean), centre, 1e-6);  // float log variance
  EXPECT_NEAR(DeepEkfLogLikelihood(candidate, projection, at_mean),
              LatentLogLikelihood(candidate, projection) + centre, 1e-6);
  // One sd off in x (1 box height) costs 0.5, one sd off in y (2 box heights) as much.
  const std::array<float, 4> off_x = {1.2f, -0.1f, 0.0f, 0.0f}, off_y = {0.2f, 1.9f, 0.0f, 0.0f};
  EXPECT_NEAR(BoxCentreLogLikelihood(projection, off_x), centre - 0.5, 1e-6);
  EXPECT_NEAR(BoxCentreLogLikelihood(projection, off_y), centre - 0.5, 1e-6);
  EXPECT_LT(DeepEkfLogLikelihood(candidate, projection, off_x),
            DeepEkfLogLikelihood(candidate, projection, at_mean));
}

// max_log_var bounds each centre axis's log variance; +infinity leaves the head's.
TEST(DeepEkfLikelihood, TheCappedBoxDensityUsesTheSmallerVariancePerAxis) {
  LatentGaussian projection = Gaussian({0.0f}, {0.0f});
  projection.box_mean = {0.0f, 0.0f, 0.0f, 0.0f};
  projection.box_log_var = {std::log(4.0f), std::log(0.25f), 0.0f, 0.0f};  // sd 2 and 0.5
  const std::array<float, 4> target = {1.0f, 0.5f, 0.0f, 0.0f};
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_EQ(BoxCentreLogLikelihood(projection, target, {inf, inf}),
            BoxCentreLogLikelihood(projection, target));
  // x held at sd 1, y's sd 0.5 already below its bound of sd 1.
  const double x = -0.5 * (1.0 + 0.0 + std::log(2 * M_PI));
  const double y = -0.5 * (1.0 + std::log(0.25) + std::log(2 * M_PI));
  EXPECT_NEAR(BoxCentreLogLikelihood(projection, target, {0.0, 0.0}), x + y, 1e-6);
  // A narrower spread scores a detection two sds of the head away lower.
  const std::array<float, 4> far = {4.0f, 0.0f, 0.0f, 0.0f};
  EXPECT_LT(BoxCentreLogLikelihood(projection, far, {0.0, inf}),
            BoxCentreLogLikelihood(projection, far));
}

// A frame view of a camera 300 m south of the ground point (0, 0, 0), 200 m up, looking at it.
FrameMetadata Metadata(double hfov_deg) {
  const geometry::LocalFrame local(51.0, -1.8, 100.0);
  const geometry::Geodetic cam = local.ToGeodetic(Eigen::Vector3d(0, -300, 200));
  FrameMetadata md;
  md.sensor_latitude_deg = cam.latitude_deg;
  md.sensor_longitude_deg = cam.longitude_deg;
  md.sensor_true_altitude_m = cam.altitude_m;
  md.platform_heading_deg = 0;
  md.sensor_relative_azimuth_deg = 0;
  md.sensor_relative_elevation_deg = -std::atan2(200.0, 300.0) * 180 / M_PI;
  md.sensor_hfov_deg = hfov_deg;
  md.sensor_vfov_deg = hfov_deg * 0.75;
  md.slant_range_m = std::hypot(200.0, 300.0);
  md.frame_center_latitude_deg = 51.0;
  md.frame_center_longitude_deg = -1.8;
  md.frame_center_elevation_m = 100.0;
  return md;
}

Detection Det(double cx, double cy, double h, int frame = 1) {
  Detection d;
  d.frame = frame;
  d.box = {cx - 0.2 * h, cy - 0.5 * h, 0.4 * h, h};
  return d;
}

TEST(DeepEkfFeatures, AnchorAgainstItselfIsZeroAndAStaticCameraHasNoEgoMotion) {
  DeepEkfViewBuilder views;
  const FrameMetadata md = Metadata(10);
  const DeepEkfFrameView v1 = views.View(1, 0.0, 640, 480, &md);
  ASSERT_TRUE(v1.camera.has_value());
  const DeepEkfStep anchor = MakeStep(Det(320, 240, 30), v1);
  ASSERT_TRUE(anchor.geo_ok);
  FeatureTrouble trouble;
  const StepFeatureVector f = StepFeatures(anchor, anchor, nullptr, v1, &trouble);
  for (int i : {0, 1, 2, 3, 8, 9}) EXPECT_FLOAT_EQ(f[size_t(i)], 0.0f) << i;
  for (int i : {4, 5, 6}) EXPECT_NEAR(f[size_t(i)], 0.0f, 1e-6) << i;
  EXPECT_FLOAT_EQ(f[7], 1.0f);  // the ego-motion is known
  const DeepEkfFrameView v2 = views.View(2, 0.5, 640, 480, &md);
  const std::array<float, 4> ego = EgoMotion(anchor, v2);
  EXPECT_NEAR(ego[0], 0, 1e-6);
  EXPECT_NEAR(ego[1], 0, 1e-6);
  EXPECT_NEAR(ego[2], 0, 1e-6);
  EXPECT_EQ(trouble.non_finite, 0);
}

TEST(DeepEkfFeatures, AZoomInScalesTheAnchorAndMovesItsFootAwayFromTheCentre) {
  DeepEkfViewBuilder views;
  const FrameMetadata wide = Metadata(10), narrow = Metadata(5);
  const DeepEkfFrameView v1 = views.View(1, 0.0, 640, 480, &wide);
  const DeepEkfStep anchor = MakeStep(Det(400, 300, 20), v1);
  const DeepEkfFrameView v2 = views.View(2, 0.5, 640, 480, &narrow);
  const std::array<float, 4> ego = EgoMotion(anchor, v2);
  EXPECT_EQ(ego[3], 1.0f);
  // fy roughly doubles: log scale ~ log(tan(5 deg) / tan(2.5 deg)).
  EXPECT_NEAR(ego[2], std::log(std::tan(5 * M_PI / 180) / std::tan(2.5 * M_PI / 180)), 1e-3);
  EXPECT_GT(ego[0], 0.0f);  // the foot (right of centre) moves further right
  EXPECT_GT(ego[1], 0.0f);  // and further down
}

// A walker from start_W at v_W on flat ground, seen every 0.5 s on frames 1-9 by the same
// camera: a detection of `height_px` standing on its foot pixel each frame.
void WalkerSteps(DeepEkfViewBuilder& views, const FrameMetadata& md, const Eigen::Vector2d& start_W,
                 const Eigen::Vector2d& v_W, double height_px, std::vector<DeepEkfStep>* steps) {
  for (int f = 1; f <= 9; ++f) {
    const double t = (f - 1) * 0.5;
    const DeepEkfFrameView view = views.View(f, t, 640, 480, &md);
    const Eigen::Vector2d p = start_W + v_W * t;
    Eigen::Vector2d uv;
    ASSERT_TRUE(view.camera->Project(Eigen::Vector3d(p.x(), p.y(), 0.0), &uv));
    steps->push_back(MakeStep(Det(uv.x(), uv.y() - 0.5 * height_px, height_px, f), view));
    ASSERT_TRUE(steps->back().geo_ok);
  }
}

TEST(DeepEkfFeatures, TheGeoEkfPriorFollowsAWalkerIntoTheHorizonAndGrowsItsSpread) {
  DeepEkfViewBuilder views;
  const FrameMetadata md = Metadata(10);
  // A walker at 1.5 m/s north, seen every 0.5 s by the same camera: its foot pixels.
  const Eigen::Vector2d v_W(0.3, 1.5);
  std::vector<DeepEkfStep> steps;
  ASSERT_NO_FATAL_FAILURE(WalkerSteps(views, md, Eigen::Vector2d::Zero(), v_W, 30, &steps));
  std::vector<const DeepEkfStep*> history;
  for (const DeepEkfStep& s : steps) history.push_back(&s);
  FeatureTrouble trouble;
  const GeoPrior prior = FilterGeoPrior(history, &trouble);
  ASSERT_TRUE(prior.known);
  EXPECT_NEAR(prior.x(2), v_W.x(), 0.2);  // the filtered ground velocity
  EXPECT_NEAR(prior.x(3), v_W.y(), 0.2);
  EXPECT_DOUBLE_EQ(prior.t_s, steps.back().t_s);
  // Step by step it is the same filter, number for number (what the comparator's Update does).
  GeoPrior stepped;
  for (const DeepEkfStep& s : steps) FilterGeoPriorStep(&stepped, s, &trouble);
  EXPECT_EQ(stepped.known, prior.known);
  EXPECT_EQ(stepped.x, prior.x);
  EXPECT_EQ(stepped.P, prior.P);
  EXPECT_EQ(stepped.t_s, prior.t_s);
  // One step starts a prior too (at rest, with the speed prior's spread), as the geo EKF does.
  EXPECT_TRUE(FilterGeoPrior({history.back()}, &trouble).known);

  // Two seconds after the anchor, features 8-11 put the box where the walker will be.
  const DeepEkfStep& anchor = steps.back();
  const double t_later = anchor.t_s + 2.0;
  const DeepEkfFrameView later = views.View(13, t_later, 640, 480, &md);
  Eigen::Vector2d uv;
  ASSERT_TRUE(later.camera->Project(Eigen::Vector3d(v_W.x() * t_later, v_W.y() * t_later, 0.0), &uv));
  const DecoderFeatureVector f = DecoderFeatures(anchor, prior, later, nullptr, 4, &trouble);
  EXPECT_FLOAT_EQ(f[12], 1.0f);
  const double cx0 = anchor.box.x_px + 0.5 * anchor.box.w_px, cy0 = anchor.box.y_px + 0.5 * anchor.box.h_px;
  EXPECT_NEAR(f[8], (uv.x() - cx0) / anchor.box.h_px, 0.15);
  EXPECT_NEAR(f[9], (uv.y() - 15 - cy0) / anchor.box.h_px, 0.15);
  EXPECT_LT(f[9], -0.5f);  // walking away from the camera: up the image
  EXPECT_NEAR(f[11], 0.0f, 0.05);  // about the same size
  // The static point (0-3) stays put: the camera does not move.
  EXPECT_NEAR(f[0], 0.0f, 1e-5);
  EXPECT_NEAR(f[1], 0.0f, 1e-5);
  // The spread grows with the horizon.
  const DeepEkfFrameView next = views.View(10, anchor.t_s + 0.5, 640, 480, &md);
  const DecoderFeatureVector f1 = DecoderFeatures(anchor, prior, next, nullptr, 1, &trouble);
  EXPECT_GT(f[13], f1[13]);
  EXPECT_GT(f[14], f1[14]);
  // Without a prior, or in a frame without a camera, 8-16 are zero.
  for (const DecoderFeatureVector& g :
       {DecoderFeatures(anchor, GeoPrior{}, later, nullptr, 4, &trouble),
        DecoderFeatures(anchor, prior, views.View(14, t_later + 0.5, 640, 480, nullptr), nullptr, 5,
                        &trouble)})
    for (int i = 8; i < kDecoderFeatures; ++i) EXPECT_EQ(g[size_t(i)], 0.0f) << i;
  EXPECT_EQ(trouble.non_finite, 0);
}

TEST(DeepEkfFeatures, APriorBoxBeyondTheFeatureClampKeepsWhatTheClampTookOff) {
  DeepEkfViewBuilder views;
  const FrameMetadata md = Metadata(10);
  // A 3 px tall walker at 1.5 m/s east, seen for 4 s: 8 s on, its box is far more than
  // kFeatureClamp anchor heights from the anchor.
  const Eigen::Vector2d v_W(1.5, 0.0);
  std::vector<DeepEkfStep> steps;
  ASSERT_NO_FATAL_FAILURE(WalkerSteps(views, md, Eigen::Vector2d(-40, 0), v_W, 3, &steps));
  std::vector<const DeepEkfStep*> history;
  for (const DeepEkfStep& s : steps) history.push_back(&s);
  FeatureTrouble trouble;
  const GeoPrior prior = FilterGeoPrior(history, &trouble);
  ASSERT_TRUE(prior.known);
  const DeepEkfStep& anchor = steps.back();
  const double t_later = anchor.t_s + 8.0;
  const DeepEkfFrameView later = views.View(25, t_later, 640, 480, &md);
  Eigen::Vector2d uv;
  ASSERT_TRUE(later.camera->Project(Eigen::Vector3d(-40 + v_W.x() * t_later, 0.0, 0.0), &uv));
  std::array<float, 4> excess{1, 1, 1, 1};
  const DecoderFeatureVector f = DecoderFeatures(anchor, prior, later, nullptr, 16, &trouble, &excess);
  ASSERT_FLOAT_EQ(f[12], 1.0f);
  const PriorBox p = PredictGeoPrior(anchor, prior, later, &trouble);
  EXPECT_EQ(excess, p.excess);
  // The feature sits at the clamp; feature plus excess is the prior's box centre.
  EXPECT_FLOAT_EQ(f[8], kFeatureClamp);
  EXPECT_GT(excess[0], 1.0f);
  const double cx0 = anchor.box.x_px + 0.5 * anchor.box.w_px;
  EXPECT_NEAR(f[8] + excess[0], (uv.x() - cx0) / anchor.box.h_px, 2.0);
  // Inside the clamp nothing is kept, exactly (not the float rounding of the mean).
  EXPECT_EQ(excess[1], 0.0f);
  EXPECT_EQ(excess[2], 0.0f);
  EXPECT_EQ(excess[3], 0.0f);
  const DeepEkfFrameView next = views.View(10, anchor.t_s + 0.5, 640, 480, &md);
  DecoderFeatures(anchor, prior, next, nullptr, 1, &trouble, &excess);
  EXPECT_EQ(excess, (std::array<float, 4>{0, 0, 0, 0}));
  // Without a prior: zeros too.
  excess = {1, 1, 1, 1};
  DecoderFeatures(anchor, GeoPrior{}, later, nullptr, 16, &trouble, &excess);
  EXPECT_EQ(excess, (std::array<float, 4>{0, 0, 0, 0}));
  EXPECT_EQ(trouble.non_finite, 0);
}

TEST(DeepEkfFeatures, BoxTargetRoundTrips) {
  DeepEkfFrameView v;
  v.width_px = 640;
  v.height_px = 480;
  const DeepEkfStep anchor = MakeStep(Det(100, 100, 20), v);
  const BoundingBox b{130, 90, 12, 25};
  const BoundingBox back = BoxFromTarget(anchor, BoxTarget(anchor, b));
  EXPECT_NEAR(back.x_px, b.x_px, 1e-4);
  EXPECT_NEAR(back.y_px, b.y_px, 1e-4);
  EXPECT_NEAR(back.w_px, b.w_px, 1e-4);
  EXPECT_NEAR(back.h_px, b.h_px, 1e-4);
  EXPECT_FALSE(anchor.geo_ok);  // no camera, no ground point
}

// An untrained model and the shipped embedding backbone.
struct Untrained {
  std::string dir, model;
  std::shared_ptr<const DeepEkfModel> net;
  std::shared_ptr<const ChipEmbedder> embedder;
};

const Untrained& Net() {
  static const Untrained u = [] {
    Untrained t;
    t.dir = learn::testing::FreshDir("deepekf_untrained");
    t.model = t.dir + "/untrained.pt";
    DeepEkfConfig c;
    c.hidden = 16;
    c.latent = 4;
    c.max_horizon = 5;
    DeepEkfModel::WriteUntrained(t.model, c, 7);
    t.net = DeepEkfModel::Load(t.model);
    t.embedder = ChipEmbedder::Load(kReidModel);
    return t;
  }();
  return u;
}

cv::Mat Chip(int seed) {
  cv::Mat m(kChipSizePx, kChipSizePx, CV_8UC3);
  cv::randu(m, cv::Scalar::all(seed), cv::Scalar::all(seed + 100));
  return m;
}

Observation Obs(double cx, double cy, double h, int index, int seed) {
  Observation o;
  o.detection = Det(cx, cy, h);
  o.chip_pixels = Chip(seed);
  o.context_pixels = cv::Mat(kContextSizePx, kContextSizePx, CV_8UC3, cv::Scalar(40, 90, 60));
  o.index = index;
  return o;
}

FrameContext Frame(int f, const FrameMetadata* md) {
  FrameContext c;
  c.frame = f;
  c.t_s = (f - 1) * 0.5;
  c.dt_s = 0.5;
  c.image_width_px = 640;
  c.image_height_px = 480;
  c.metadata = md;
  return c;
}

// A calibration for the comparator's tests, with the clutter null's density.
DeepEkfLlrMap TestLlrMap() {
  DeepEkfLlrMap m{1.0, 0.5};
  m.negatives_log_density = -4.0;
  m.level_c0 = -6.0;
  m.level_c1 = -6.0;
  m.level_a = 1.0;
  m.level_b = 0.5;
  return m;
}

DeepEkfComparator MakeComparator(double gate_chi2 = 1e6) {
  DeepEkfOptions o;
  o.gate_chi2 = gate_chi2;
  return DeepEkfComparator(o, Net().net, Net().embedder, TestLlrMap());
}

TEST(DeepEkfComparator, MissesAdvanceTheHorizonAndAClonedBranchIsIndependent) {
  const FrameMetadata md = Metadata(10);
  DeepEkfComparator c = MakeComparator();
  auto s = c.Initiate(Obs(320, 240, 30, -1, 1), Frame(1, &md));
  auto& st = static_cast<DeepEkfState&>(*s);
  EXPECT_EQ(st.steps.size(), 1u);
  c.Predict(st, Frame(2, &md));
  EXPECT_EQ(st.horizon.size(), 1u);
  ASSERT_TRUE(st.projection.has_value());
  c.Miss(st, Frame(2, &md));
  c.Predict(st, Frame(3, &md));
  EXPECT_EQ(st.horizon.size(), 2u);  // the miss of frame 2 is bridged, dt = 2 frames
  EXPECT_FLOAT_EQ(st.horizon[1][7], 2.0f / 15.0f);
  const std::unique_ptr<SignatureState> clone = st.Clone();
  auto child = c.Update(*clone, Obs(325, 240, 30, -1, 2), Frame(3, &md));
  const auto& ch = static_cast<const DeepEkfState&>(*child);
  EXPECT_EQ(ch.steps.size(), 2u);
  EXPECT_TRUE(ch.horizon.empty());
  EXPECT_EQ(st.steps.size(), 1u);  // the parent is unchanged
  EXPECT_EQ(st.horizon.size(), 2u);
  // Beyond the model's horizon (5 frames) the hypothesis is not projected and gates nothing.
  for (int f = 4; f <= 9; ++f) c.Predict(st, Frame(f, &md));
  EXPECT_FALSE(st.projection.has_value());
  EXPECT_FALSE(c.Compare(st, Obs(320, 240, 30, -1, 1), Frame(9, &md)).in_gate);
  EXPECT_GE(c.Counters().at("deepekf_beyond_horizon"), 1);
}

TEST(DeepEkfComparator, FrameBatchEqualsOneByOne) {
  const FrameMetadata md = Metadata(10);
  DeepEkfComparator c = MakeComparator();
  std::vector<std::unique_ptr<SignatureState>> states;
  states.push_back(c.Initiate(Obs(300, 240, 30, -1, 1), Frame(1, &md)));
  states.push_back(c.Initiate(Obs(360, 200, 25, -1, 2), Frame(1, &md)));
  states[1] = c.Update(*states[1], Obs(362, 201, 25, -1, 2), Frame(1, &md));
  FrameInput in;
  in.context = Frame(2, &md);
  for (int i = 0; i < 3; ++i) in.observations.push_back(Obs(300 + 30 * i, 230 + 5 * i, 28, i, 10 * i));
  std::vector<std::unique_ptr<SignatureState>> one;
  for (const auto& s : states) one.push_back(s->Clone());
  // One by one, without the frame hook.
  std::vector<Score> single;
  for (auto& s : one) {
    c.Predict(*s, in.context);
    for (const Observation& o : in.observations) single.push_back(c.Compare(*s, o, in.context));
  }
  // The frame's batch.
  DeepEkfComparator b = MakeComparator();
  b.Initiate(Obs(300, 240, 30, -1, 1), Frame(1, &md));  // same view history as `c`
  const double outside_before = b.Counters().at("deepekf_outside_frame");
  b.BeginFrame(in);
  std::vector<SignatureState*> ptrs;
  for (auto& s : states) ptrs.push_back(s.get());
  b.PredictBatch(ptrs, in.context);
  std::vector<const SignatureState*> cptrs(ptrs.begin(), ptrs.end());
  std::vector<ComparePair> pairs;
  for (int s = 0; s < 2; ++s)
    for (int o = 0; o < 3; ++o) pairs.push_back({s, o});
  std::vector<Score> batch;
  b.CompareBatch(cptrs, in.observations, pairs, in.context, &batch);
  ASSERT_EQ(batch.size(), single.size());
  for (size_t k = 0; k < batch.size(); ++k) {
    EXPECT_EQ(batch[k].in_gate, single[k].in_gate) << k;
    EXPECT_NEAR(batch[k].llr(), single[k].llr(), 1e-4) << k;
  }
  EXPECT_EQ(b.Counters().at("deepekf_outside_frame"), outside_before);  // all from the batch
  EXPECT_GT(c.Counters().at("deepekf_outside_frame"), 0);  // embedded one by one
}

// A frame's projections in one batch, horizons of 1 to 5 frames mixed (each row decodes only its
// own frames), equal each projected alone.
TEST(DeepEkfModel, ABatchOfMixedHorizonsEqualsEachRowAlone) {
  const DeepEkfModel& net = *Net().net;
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  std::vector<TrackletInput> tracklets(6);
  for (size_t i = 0; i < tracklets.size(); ++i) {
    for (size_t t = 0; t <= i % 4; ++t) {
      StepFeatureVector f{};
      for (float& x : f) x = u(rng);
      tracklets[i].steps.push_back(f);
      tracklets[i].embeddings.push_back(nullptr);
    }
  }
  const auto enc = net.Encode(tracklets);
  std::vector<ProjectionInput> in(tracklets.size());
  const int lengths[6] = {1, 5, 2, 1, 3, 5};
  for (size_t i = 0; i < in.size(); ++i) {
    in[i].encoding = enc[i].get();
    for (int j = 0; j < lengths[i]; ++j) {
      DecoderFeatureVector d{};
      for (float& x : d) x = u(rng);
      in[i].horizon.push_back(d);
    }
  }
  const std::vector<LatentGaussian> batch = net.Project(in);
  ASSERT_EQ(batch.size(), in.size());
  for (size_t i = 0; i < in.size(); ++i) {
    const std::vector<LatentGaussian> alone = net.Project({in[i]});
    ASSERT_EQ(alone[0].mean.size(), batch[i].mean.size());
    for (size_t k = 0; k < batch[i].mean.size(); ++k) {
      EXPECT_NEAR(batch[i].mean[k], alone[0].mean[k], 1e-5) << i;
      EXPECT_NEAR(batch[i].log_var[k], alone[0].log_var[k], 1e-5) << i;
    }
    for (int k = 0; k < 4; ++k) EXPECT_NEAR(batch[i].box_mean[size_t(k)], alone[0].box_mean[size_t(k)], 1e-5) << i;
  }
}

// The tracker's path (rows read shared contexts and encodings by index, DecodeShared /
// EncodeCandidateShared) computes what training's arithmetic computes on a gathered copy per row:
// leaves of one tracklet and pairs of one detection mixed, horizons of 1 to 5 frames, contexts
// and embeddings present or missing.
TEST(DeepEkfModel, SharedSourcesGiveTheArithmeticOfTraining) {
  const DeepEkfModel& net = *Net().net;
  const DeepEkfConfig& cfg = net.config();
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  auto row = [&](size_t n) {
    auto v = std::make_shared<std::vector<float>>(n);
    for (float& x : *v) x = u(rng);
    return v;
  };
  std::vector<TrackletInput> tracklets(4);
  std::vector<std::shared_ptr<std::vector<float>>> keep;
  for (size_t i = 0; i < tracklets.size(); ++i)
    for (size_t t = 0; t <= (3 * i) % 5; ++t) {
      StepFeatureVector f{};
      for (float& x : f) x = u(rng);
      tracklets[i].steps.push_back(f);
      keep.push_back(row(size_t(cfg.embedding_dim)));
      tracklets[i].embeddings.push_back(t % 2 ? nullptr : keep.back());
    }
  const auto enc = net.Encode(tracklets);
  std::vector<std::shared_ptr<std::vector<float>>> contexts;
  for (int k = 0; k < 3; ++k) contexts.push_back(row(size_t(kContextTokens * cfg.context_channels)));
  std::vector<ProjectionInput> proj;
  std::vector<CandidateInput> cand;
  const int lengths[9] = {1, 5, 2, 1, 3, 5, 4, 1, 2};
  for (int i = 0; i < 9; ++i) {
    ProjectionInput p;
    p.encoding = enc[size_t(i % 4)].get();
    p.anchor_context = i == 7 ? nullptr : contexts[size_t(i % 3)].get();
    for (int j = 0; j < lengths[i]; ++j) {
      DecoderFeatureVector d{};
      for (float& x : d) x = u(rng);
      p.horizon.push_back(d);
    }
    proj.push_back(p);
    CandidateInput c;
    c.encoding = enc[size_t((i * 7) % 4)].get();
    for (float& x : c.step) x = u(rng);
    for (float& x : c.decoder) x = u(rng);
    keep.push_back(row(size_t(cfg.embedding_dim)));
    c.embedding = i == 4 ? nullptr : keep.back().get();
    c.context = i == 2 ? nullptr : contexts[size_t((i + 1) % 3)].get();
    cand.push_back(c);
  }
  auto expect_near = [](const std::vector<LatentGaussian>& a, const std::vector<LatentGaussian>& b) {
    ASSERT_EQ(a.size(), b.size());
    for (size_t i = 0; i < a.size(); ++i) {
      ASSERT_EQ(a[i].mean.size(), b[i].mean.size());
      for (size_t k = 0; k < a[i].mean.size(); ++k) {
        EXPECT_NEAR(a[i].mean[k], b[i].mean[k], 1e-5) << i;
        EXPECT_NEAR(a[i].log_var[k], b[i].log_var[k], 1e-5) << i;
      }
      for (size_t k = 0; k < 4; ++k) {
        EXPECT_NEAR(a[i].box_mean[k], b[i].box_mean[k], 1e-5) << i;
        EXPECT_NEAR(a[i].box_log_var[k], b[i].box_log_var[k], 1e-5) << i;
      }
    }
  };
  expect_near(net.Project(proj), net.ProjectAsTrained(proj));
  expect_near(net.EncodeCandidates(cand), net.EncodeCandidatesAsTrained(cand));
  // A horizon decoded one frame on from a carry of its shorter prefix (a miss's next frame) is
  // the horizon decoded from its first frame; the carry covers the whole horizon.
  std::vector<ProjectionInput> prefix = proj;
  for (ProjectionInput& p : prefix)
    if (p.horizon.size() > 1) p.horizon.pop_back();
  std::vector<std::shared_ptr<const DecoderCarry>> carries, carries2;
  net.Project(prefix, &carries);
  ASSERT_EQ(carries.size(), proj.size());
  std::vector<ProjectionInput> on = proj;
  int carried = 0;
  for (size_t i = 0; i < on.size(); ++i) {
    EXPECT_EQ(carries[i]->steps, int(prefix[i].horizon.size()));
    if (carries[i]->steps < int(on[i].horizon.size())) {
      on[i].carry = carries[i].get();
      ++carried;
    }
  }
  EXPECT_GE(carried, 5);
  expect_near(net.Project(on, &carries2), net.ProjectAsTrained(proj));
  for (size_t i = 0; i < on.size(); ++i) EXPECT_EQ(carries2[i]->steps, int(proj[i].horizon.size()));
  // And it is not the same for any input: another context moves the projection.
  std::vector<ProjectionInput> other = proj;
  other[1].anchor_context = contexts[2].get();
  EXPECT_NE(net.Project(other)[1].mean, net.Project(proj)[1].mean);
}

// The tracker's encoding (rows longest first, packed without padding) is training's padded and
// masked batch: tracklets of 1 to max_steps steps in mixed order, embeddings present or missing.
TEST(DeepEkfModel, EncodingWithoutPaddingIsTrainingsPaddedBatch) {
  const DeepEkfModel& net = *Net().net;
  const DeepEkfConfig& cfg = net.config();
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  std::vector<std::shared_ptr<std::vector<float>>> keep;
  std::vector<TrackletInput> tracklets(13);
  for (size_t i = 0; i < tracklets.size(); ++i) {
    const size_t len = 1 + (i * 5) % size_t(cfg.max_steps);
    for (size_t t = 0; t < len; ++t) {
      StepFeatureVector f{};
      for (float& x : f) x = u(rng);
      tracklets[i].steps.push_back(f);
      keep.push_back(std::make_shared<std::vector<float>>(size_t(cfg.embedding_dim)));
      for (float& x : *keep.back()) x = u(rng);
      tracklets[i].embeddings.push_back((i + t) % 3 == 0 ? nullptr : keep.back());
    }
  }
  const auto fast = net.Encode(tracklets), slow = net.EncodeAsTrained(tracklets);
  ASSERT_EQ(fast.size(), tracklets.size());
  for (size_t i = 0; i < tracklets.size(); ++i) {
    EXPECT_EQ(fast[i]->steps, int(tracklets[i].steps.size()));
    ASSERT_EQ(fast[i]->outputs.size(), slow[i]->outputs.size()) << i;
    for (size_t k = 0; k < fast[i]->h.size(); ++k) {
      EXPECT_NEAR(fast[i]->h[k], slow[i]->h[k], 1e-5) << i;
      EXPECT_NEAR(fast[i]->c[k], slow[i]->c[k], 1e-5) << i;
    }
    for (size_t k = 0; k < fast[i]->outputs.size(); ++k)
      EXPECT_NEAR(fast[i]->outputs[k], slow[i]->outputs[k], 1e-5) << i << " " << k;
  }
  EXPECT_NE(fast[1]->h, fast[2]->h);
  const auto alone = net.Encode({tracklets[4]});
  for (size_t k = 0; k < alone[0]->h.size(); ++k) EXPECT_NEAR(alone[0]->h[k], fast[4]->h[k], 1e-5);
}

// The tracker's context maps (chunks of 8 crops, channels-last memory) are training's (one
// batch, contiguous), for a frame of 19 crops with one missing, and each crop's map is its own.
TEST(DeepEkfModel, ContextMapsInChunksAreTheMapsOfTraining) {
  const DeepEkfModel& net = *Net().net;
  std::mt19937 rng(5);
  std::vector<cv::Mat> crops;
  for (int i = 0; i < 19; ++i) {
    cv::Mat m(kContextSizePx, kContextSizePx, CV_8UC3);
    cv::randu(m, cv::Scalar::all(0), cv::Scalar::all(256));
    m.at<cv::Vec3b>(int(rng() % 64), int(rng() % 64)) = cv::Vec3b(255, 0, 0);
    crops.push_back(i == 11 ? cv::Mat() : m);
  }
  const auto fast = net.ContextFeatures(crops), slow = net.ContextFeaturesAsTrained(crops);
  ASSERT_EQ(fast.size(), crops.size());
  ASSERT_EQ(slow.size(), crops.size());
  const size_t n = size_t(kContextTokens * net.config().context_channels);
  double largest = 0;
  for (size_t i = 0; i < crops.size(); ++i) {
    ASSERT_EQ(fast[i]->size(), n);
    for (size_t k = 0; k < n; ++k) {
      EXPECT_NEAR((*fast[i])[k], (*slow[i])[k], 1e-4) << i << " " << k;
      largest = std::max(largest, double(std::fabs((*slow[i])[k])));
    }
  }
  EXPECT_GT(largest, 0.1);  // the maps are not all zero
  const auto alone = net.ContextFeatures({crops[17]});
  for (size_t k = 0; k < n; ++k) EXPECT_NEAR((*alone[0])[k], (*fast[17])[k], 1e-4) << k;
  EXPECT_NE(*fast[3], *fast[4]);
}

TEST(DeepEkfComparator, WithoutMetadataItCountsTheFramesAndStillScores) {
  DeepEkfComparator c = MakeComparator();
  auto s = c.Initiate(Obs(320, 240, 30, -1, 1), Frame(1, nullptr));
  c.Predict(*s, Frame(2, nullptr));
  const Score sc = c.Compare(*s, Obs(322, 241, 30, -1, 1), Frame(2, nullptr));
  EXPECT_TRUE(sc.in_gate);
  EXPECT_TRUE(std::isfinite(sc.llr()));
  EXPECT_EQ(c.Counters().at("deepekf_no_metadata_frames"), 2);
  EXPECT_EQ(static_cast<const DeepEkfState&>(*s).anchor().geo_ok, false);
}

TEST(DeepEkfComparator, GateRegionHoldsEveryDetectionInTheGate) {
  const FrameMetadata md = Metadata(10);
  DeepEkfComparator c = MakeComparator(/*gate_chi2=*/9.0);
  auto s = c.Initiate(Obs(320, 240, 30, -1, 1), Frame(1, &md));
  c.Predict(*s, Frame(2, &md));
  BoundingBox region;
  ASSERT_TRUE(c.GateRegion(*s, Frame(2, &md), &region));
  int in = 0, out = 0;
  for (int dx = -200; dx <= 200; dx += 10)
    for (int dy = -200; dy <= 200; dy += 10) {
      const Observation o = Obs(320 + dx, 240 + dy, 30, -1, 1);
      const double cx = o.detection.box.x_px + 0.5 * o.detection.box.w_px;
      const double cy = o.detection.box.y_px + 0.5 * o.detection.box.h_px;
      const bool inside = cx >= region.x_px && cx <= region.x_px + region.w_px &&
                          cy >= region.y_px && cy <= region.y_px + region.h_px;
      const bool gated = c.Compare(*s, o, Frame(2, &md)).in_gate;
      if (gated) {
        EXPECT_TRUE(inside) << dx << "," << dy;
      }
      (gated ? in : out)++;
    }
  EXPECT_GT(in, 0);
  EXPECT_GT(out, 0);
}

// prior_steps: a hypothesis of at most that many detections scores as the geo EKF over the same
// detections (its likelihood, null and gate; its gate region), one with more through the network.
TEST(DeepEkfComparator, YoungHypothesesScoreAsTheGeoEkfOverTheirDetections) {
  const FrameMetadata md = Metadata(10);
  DeepEkfOptions o;
  o.prior_steps = 2;
  DeepEkfComparator c(o, Net().net, Net().embedder, TestLlrMap());
  GeoEkfComparator geo;
  std::unique_ptr<SignatureState> d = c.Initiate(Obs(320, 240, 30, -1, 1), Frame(1, &md));
  std::unique_ptr<SignatureState> g = geo.Initiate(Obs(320, 240, 30, -1, 1), Frame(1, &md));
  int compared = 0;
  for (int f = 2; f <= 4; ++f) {
    c.Predict(*d, Frame(f, &md));
    geo.Predict(*g, Frame(f, &md));
    const bool young = static_cast<const DeepEkfState&>(*d).steps.size() <= 2;
    BoundingBox region;
    ASSERT_TRUE(c.GateRegion(*d, Frame(f, &md), &region));
    int differ = 0;
    for (int dx = -60; dx <= 60; dx += 6) {
      for (int dy = -40; dy <= 40; dy += 8) {
        const Observation det = Obs(322 + dx, 241 + dy, 29, -1, 1);
        const Score a = c.Compare(*d, det, Frame(f, &md)), b = geo.Compare(*g, det, Frame(f, &md));
        if (young) {
          EXPECT_EQ(a.in_gate, b.in_gate) << f << " " << dx << "," << dy;
          EXPECT_NEAR(a.llr(), b.llr(), 1e-6 * std::max(1.0, std::abs(b.llr())));
          const double cx = det.detection.box.x_px + 0.5 * det.detection.box.w_px;
          const double cy = det.detection.box.y_px + 0.5 * det.detection.box.h_px;
          if (a.in_gate)
            EXPECT_TRUE(cx >= region.x_px && cx <= region.x_px + region.w_px && cy >= region.y_px &&
                        cy <= region.y_px + region.h_px);
          ++compared;
        } else if (a.in_gate && b.in_gate && std::abs(a.llr() - b.llr()) > 1e-3) {
          ++differ;
        }
      }
    }
    if (!young) EXPECT_GT(differ, 0);  // the network's score
    const Observation next = Obs(322 + 2 * f, 240, 30, -1, f);
    d = c.Update(*d, next, Frame(f, &md));
    g = geo.Update(*g, next, Frame(f, &md));
  }
  EXPECT_EQ(c.Counters().at("deepekf_prior_compared"), compared);
  EXPECT_GT(compared, 0);
}

// max_box_sd_over_prior = k: the box term's centre variance is at most (k sd_prior)^2 + (mu_head -
// mu_prior)^2 per axis; a k that never binds is the head's own spread, and the gate is the
// head's either way.
TEST(DeepEkfComparator, TheBoxSpreadIsHeldAtTheGeoPriorsPlusTheNetworksMoveOfItsMean) {
  const FrameMetadata md = Metadata(10);
  const auto make = [](double k) {
    DeepEkfOptions o;
    o.max_box_sd_over_prior = k;
    o.gate_chi2 = 1e6;  // every detection in the gate, no llr clamped
    o.max_abs_llr = 1e6;
    return DeepEkfComparator(o, Net().net, Net().embedder, TestLlrMap());
  };
  const double k_tight = 0.05;
  DeepEkfComparator off = make(0), loose = make(1e6), tight = make(k_tight);
  std::unique_ptr<SignatureState> s = off.Initiate(Obs(320, 240, 30, -1, 1), Frame(1, &md));
  for (int f = 2; f <= 3; ++f) {
    off.Predict(*s, Frame(f, &md));
    s = off.Update(*s, Obs(320 + 3 * f, 240, 30, -1, f), Frame(f, &md));
  }
  off.Predict(*s, Frame(4, &md));
  const auto& st = static_cast<const DeepEkfState&>(*s);
  ASSERT_FALSE(st.horizon.empty());
  ASSERT_TRUE(st.projection.has_value());
  const DecoderFeatureVector& prior = st.horizon.back();
  ASSERT_GT(prior[12], 0.5f);  // the prior is known
  std::array<double, 2> max_log_var{};
  bool binds = false;
  for (size_t i = 0; i < 2; ++i) {
    const double sd = k_tight * std::exp(double(prior[13 + i]));
    const double moved = double(st.projection->box_mean[i]) - double(prior[8 + i]);
    max_log_var[i] = std::log(sd * sd + moved * moved);
    binds = binds || double(st.projection->box_log_var[i]) > max_log_var[i];
  }
  ASSERT_TRUE(binds);  // the tight k holds the head's spread on at least one axis
  int compared = 0, changed = 0;
  for (int d = -60; d <= 60; d += 12) {
    const Observation det = Obs(332 + d, 240 + d / 2, 30, -1, 4);
    const Score a = off.Compare(*s, det, Frame(4, &md)), b = loose.Compare(*s, det, Frame(4, &md)),
                c = tight.Compare(*s, det, Frame(4, &md));
    EXPECT_EQ(a.in_gate, b.in_gate);
    EXPECT_EQ(a.in_gate, c.in_gate);
    if (!a.in_gate) continue;
    ++compared;
    EXPECT_EQ(a.llr(), b.llr());
    // The latent term is the same; the box term changes by the capped density's difference.
    const std::array<float, 4> target = BoxTarget(st.anchor(), det.detection.box);
    const double expected = BoxCentreLogLikelihood(*st.projection, target, max_log_var) -
                            BoxCentreLogLikelihood(*st.projection, target);
    EXPECT_NEAR(c.llr() - a.llr(), expected, 1e-6 * std::max(1.0, std::abs(expected)));
    if (std::abs(c.llr() - a.llr()) > 1e-3) ++changed;
  }
  EXPECT_GT(compared, 4);
  EXPECT_EQ(changed, compared);  // the held spread scores every pair differently
  EXPECT_EQ(off.Counters().at("deepekf_box_sd_capped"), 0);
  EXPECT_EQ(loose.Counters().at("deepekf_box_sd_capped"), 0);
  EXPECT_EQ(tight.Counters().at("deepekf_box_sd_capped"), compared);
}

// Detections of height `h_px` at x = 324 + dx (dx from -20 to 20 in steps of `step_px`, y 240)
// scored by `base` and `shifted` on `frame`: each in the one's gate is in the other's, and its llr
// under `shifted` is `shift` above `base`'s. Returns how many were in the gate.
int CountLlrShifts(const DeepEkfComparator& base, const DeepEkfComparator& shifted,
                   const SignatureState& s, const FrameContext& frame, double h_px, int step_px,
                   double shift) {
  int compared = 0;
  for (int dx = -20; dx <= 20; dx += step_px) {
    const Observation det = Obs(324 + dx, 240, h_px, -1, frame.frame);
    const Score a = base.Compare(s, det, frame), b = shifted.Compare(s, det, frame);
    EXPECT_EQ(a.in_gate, b.in_gate) << dx;
    if (!a.in_gate || !b.in_gate) continue;
    ++compared;
    EXPECT_NEAR(b.llr() - a.llr(), shift, 1e-9) << dx;
  }
  return compared;
}

// clutter_null: every score rises by log(A / h0^2) + the card's negatives_log_density, A the
// image's area and h0 the anchor's box height, so that a small target in a wide image rises
// most; without the card's density the comparator refuses the option.
TEST(DeepEkfComparator, TheClutterNullRaisesTheScoreByTheImageOverTheNegativesDensity) {
  const FrameMetadata md = Metadata(10);
  DeepEkfLlrMap map = TestLlrMap();
  DeepEkfOptions o;
  o.gate_chi2 = 1e6;
  o.max_abs_llr = 1e6;
  o.clutter_null = false;
  DeepEkfComparator off(o, Net().net, Net().embedder, map);
  o.clutter_null = true;
  DeepEkfComparator on(o, Net().net, Net().embedder, map);
  for (const double h : {8.0, 30.0}) {
    std::unique_ptr<SignatureState> s = off.Initiate(Obs(320, 240, h, -1, 1), Frame(1, &md));
    off.Predict(*s, Frame(2, &md));
    s = off.Update(*s, Obs(322, 240, h, -1, 2), Frame(2, &md));
    off.Predict(*s, Frame(3, &md));
    const double expected = std::log(640.0 * 480.0 / (h * h)) - 4.0;
    EXPECT_GT(CountLlrShifts(off, on, *s, Frame(3, &md), h, 5, expected), 4);
  }
  DeepEkfLlrMap no_density = TestLlrMap();
  no_density.negatives_log_density = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(DeepEkfComparator(o, Net().net, Net().embedder, no_density), std::invalid_argument);
}

// horizon_level: the latent term is taken against the true detection's level at the frames since
// the anchor, c0 + c1 ln h. With the level's a and b equal to the pooled ones, c0 = 0 and
// c1 = -2, the llr rises by b * 2 ln h = ln h (b = 0.5) over the pooled calibration's: 0 on the
// frame after an update, ln 3 two misses later. Without the card's level the option is refused.
TEST(DeepEkfComparator, TheHorizonLevelTakesTheLatentAgainstItsLevelAtTheFramesSinceTheAnchor) {
  const FrameMetadata md = Metadata(10);
  DeepEkfLlrMap map = TestLlrMap();
  map.level_a = map.a;
  map.level_b = map.b;
  map.level_c0 = 0.0;
  map.level_c1 = -2.0;
  DeepEkfOptions o;
  o.gate_chi2 = 1e6;
  o.max_abs_llr = 1e6;
  o.horizon_level = false;
  DeepEkfComparator pooled(o, Net().net, Net().embedder, map);
  o.horizon_level = true;
  DeepEkfComparator level(o, Net().net, Net().embedder, map);
  std::unique_ptr<SignatureState> s = pooled.Initiate(Obs(320, 240, 30, -1, 1), Frame(1, &md));
  pooled.Predict(*s, Frame(2, &md));
  s = pooled.Update(*s, Obs(322, 240, 30, -1, 2), Frame(2, &md));
  for (int f = 3; f <= 5; ++f) {
    pooled.Predict(*s, Frame(f, &md));
    const int h = f - 2;
    EXPECT_GT(CountLlrShifts(pooled, level, *s, Frame(f, &md), 30, 10, std::log(double(h))), 2) << f;
  }
  DeepEkfLlrMap no_level = TestLlrMap();
  no_level.level_c0 = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(DeepEkfComparator(o, Net().net, Net().embedder, no_level), std::invalid_argument);
  o.horizon_level = false;
  EXPECT_NO_THROW(DeepEkfComparator(o, Net().net, Net().embedder, no_level));
}

// prior_box: the box written out on a missed frame (OutputBox) is the geo EKF prior's for the
// frame where it is known; the PredictedBox the MHT's P_D and the closed loop read stays the box
// head's mean; false: the head's mean for both.
TEST(DeepEkfComparator, TheOutputBoxIsThePriorsWhereItIsKnownThePredictedBoxTheHeads) {
  const FrameMetadata md = Metadata(10);
  DeepEkfOptions o;
  DeepEkfComparator with(o, Net().net, Net().embedder, TestLlrMap());
  o.prior_box = false;
  DeepEkfComparator head(o, Net().net, Net().embedder, TestLlrMap());
  std::unique_ptr<SignatureState> s = with.Initiate(Obs(320, 240, 30, -1, 1), Frame(1, &md));
  with.Predict(*s, Frame(2, &md));
  s = with.Update(*s, Obs(324, 240, 30, -1, 2), Frame(2, &md));
  BoundingBox b;
  EXPECT_FALSE(with.OutputBox(*s, &b));  // updated on this frame: nothing projected
  EXPECT_FALSE(with.PredictedBox(*s, &b));
  for (int f = 3; f <= 5; ++f) {  // missed frames
    with.Predict(*s, Frame(f, &md));
    const auto& st = static_cast<const DeepEkfState&>(*s);
    ASSERT_GT(st.horizon.back()[kDecoderPriorKnown], 0.5f);
    std::array<float, 4> prior;
    for (int i = 0; i < 4; ++i) prior[size_t(i)] = st.horizon.back()[size_t(kDecoderPriorBox + i)];
    const BoundingBox expected = BoxFromTarget(st.anchor(), prior),
                      mean = BoxFromTarget(st.anchor(), st.projection->box_mean);
    BoundingBox out, predicted, out_head;
    ASSERT_TRUE(with.OutputBox(*s, &out));
    ASSERT_TRUE(with.PredictedBox(*s, &predicted));
    ASSERT_TRUE(head.OutputBox(*s, &out_head));
    EXPECT_EQ(out.x_px, expected.x_px);
    EXPECT_EQ(out.y_px, expected.y_px);
    EXPECT_EQ(out.w_px, expected.w_px);
    EXPECT_EQ(out.h_px, expected.h_px);
    for (const BoundingBox& m : {predicted, out_head}) {
      EXPECT_EQ(m.x_px, mean.x_px);
      EXPECT_EQ(m.y_px, mean.y_px);
      EXPECT_EQ(m.h_px, mean.h_px);
    }
    EXPECT_GT(std::abs(out.x_px - predicted.x_px) + std::abs(out.y_px - predicted.y_px), 1e-6);
  }
}

TEST(DeepEkfComparator, BoxesBeyondTheFeatureClampGetTheExcessBack) {
  // A 2 px tall target crossing the view fast: a few missed frames on, its prior box is more
  // than kFeatureClamp anchor heights away; both boxes carry what the clamp took off.
  const FrameMetadata md = Metadata(10);
  DeepEkfComparator c(DeepEkfOptions{}, Net().net, Net().embedder, TestLlrMap());
  std::unique_ptr<SignatureState> s = c.Initiate(Obs(100, 240, 2, -1, 1), Frame(1, &md));
  for (int f = 2; f <= 4; ++f) {
    c.Predict(*s, Frame(f, &md));
    s = c.Update(*s, Obs(100 + 8 * (f - 1), 240, 2, -1, f), Frame(f, &md));
  }
  int beyond = 0;
  for (int f = 5; f <= 12; ++f) {
    c.Predict(*s, Frame(f, &md));
    const auto& st = static_cast<const DeepEkfState&>(*s);
    if (!st.projection) break;
    ASSERT_GT(st.horizon.back()[kDecoderPriorKnown], 0.5f);
    std::array<float, 4> prior, mean = st.projection->box_mean;
    for (size_t i = 0; i < 4; ++i) {
      prior[i] = st.horizon.back()[kDecoderPriorBox + i] + st.prior_excess[i];
      mean[i] += st.prior_excess[i];
    }
    if (st.prior_excess[0] != 0.0f) {
      ++beyond;
      EXPECT_FLOAT_EQ(st.horizon.back()[kDecoderPriorBox], kFeatureClamp);
    }
    const BoundingBox want_out = BoxFromTarget(st.anchor(), prior),
                      want_predicted = BoxFromTarget(st.anchor(), mean);
    BoundingBox out, predicted;
    ASSERT_TRUE(c.OutputBox(*s, &out));
    ASSERT_TRUE(c.PredictedBox(*s, &predicted));
    EXPECT_EQ(out.x_px, want_out.x_px) << f;
    EXPECT_EQ(predicted.x_px, want_predicted.x_px) << f;
    EXPECT_EQ(predicted.y_px, want_predicted.y_px) << f;
  }
  EXPECT_GT(beyond, 0);
  // An update starts a new horizon: no excess.
  s = c.Update(*s, Obs(200, 240, 2, -1, 13), Frame(13, &md));
  EXPECT_EQ(static_cast<const DeepEkfState&>(*s).prior_excess, (std::array<float, 4>{0, 0, 0, 0}));
}

TEST(DeepEkfComparator, ConfigurationsAreRegisteredInThePapersOrder) {
  RegisterLearnedParts();
  const auto& paper = PaperConfigurations();
  ASSERT_EQ(paper.size(), 7u);
  for (const std::string& n : paper) EXPECT_NE(FindConfiguration(n), nullptr) << n;
  const std::vector<std::string> ordered = InPaperOrder(ListConfigurations());
  for (size_t i = 0; i < paper.size(); ++i) EXPECT_EQ(ordered[i], paper[i]);
  EXPECT_EQ(FindConfiguration("mht-deepekf-siamese-attn")->kinematic, "deepekf");
}

TEST(DeepEkfCard, ABadCalibrationIsAnInputErrorNamingTheFile) {
  const std::string dir = learn::testing::FreshDir("deepekf_card");
  std::ofstream(dir + "/m.json") << R"({"calibration": {"llr": {"a": 1, "b": -2}}})";
  try {
    ReadDeepEkfLlrMap(dir + "/m.json");
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("m.json"), std::string::npos);
  }
}

TEST(DeepEkfCard, TheBoxTermHasItsOwnWeightAndOlderCardsScaleBothTerms) {
  const std::string dir = learn::testing::FreshDir("deepekf_card_weight");
  std::ofstream(dir + "/new.json") << R"({"calibration": {"llr": {"a": 1, "b": 0.5, "box_weight": 1}}})";
  std::ofstream(dir + "/old.json") << R"({"calibration": {"llr": {"a": 1, "b": 0.5}}})";
  std::ofstream(dir + "/bad.json") << R"({"calibration": {"llr": {"a": 1, "b": 0.5, "box_weight": -1}}})";
  const DeepEkfLlrMap now = ReadDeepEkfLlrMap(dir + "/new.json");
  EXPECT_DOUBLE_EQ(now.Llr(2.0, 3.0), 1 + 0.5 * 2 + 3);
  const DeepEkfLlrMap old = ReadDeepEkfLlrMap(dir + "/old.json");
  EXPECT_DOUBLE_EQ(old.Llr(2.0, 3.0), 1 + 0.5 * (2 + 3));
  try {
    ReadDeepEkfLlrMap(dir + "/bad.json");
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("bad.json"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("box_weight"), std::string::npos);
  }
}

TEST(DeepEkfCard, TheNegativesDensityIsReadWhenPresentAndMustBeFinite) {
  const std::string dir = learn::testing::FreshDir("deepekf_card_density");
  std::ofstream(dir + "/with.json")
      << R"({"calibration": {"llr": {"a": 1, "b": 0.5, "box_weight": 1, "negatives_log_density": -4.5}}})";
  std::ofstream(dir + "/bad.json")
      << R"({"calibration": {"llr": {"a": 1, "b": 0.5, "negatives_log_density": "x"}}})";
  EXPECT_DOUBLE_EQ(ReadDeepEkfLlrMap(dir + "/with.json").negatives_log_density, -4.5);
  std::ofstream(dir + "/without.json") << R"({"calibration": {"llr": {"a": 1, "b": 0.5}}})";
  EXPECT_TRUE(std::isnan(ReadDeepEkfLlrMap(dir + "/without.json").negatives_log_density));
  try {
    ReadDeepEkfLlrMap(dir + "/bad.json");
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("bad.json"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("negatives_log_density"), std::string::npos);
  }
}

TEST(DeepEkfCard, TheHorizonLevelIsReadWhenPresentAndMustBeFiniteWithAPositiveSlope) {
  const std::string dir = learn::testing::FreshDir("deepekf_card_level");
  std::ofstream(dir + "/with.json")
      << R"({"calibration": {"llr": {"a": 1, "b": 0.5, "box_weight": 1, "horizon_level": {"c0": -6, "c1": -6.5, "a": 7, "b": 0.25}}}})";
  std::ofstream(dir + "/without.json") << R"({"calibration": {"llr": {"a": 1, "b": 0.5}}})";
  std::ofstream(dir + "/nan.json")
      << R"({"calibration": {"llr": {"a": 1, "b": 0.5, "horizon_level": {"c0": "x", "c1": -6.5, "a": 7, "b": 0.25}}}})";
  std::ofstream(dir + "/short.json")
      << R"({"calibration": {"llr": {"a": 1, "b": 0.5, "horizon_level": {"c0": -6, "a": 7, "b": 0.25}}}})";
  std::ofstream(dir + "/slope.json")
      << R"({"calibration": {"llr": {"a": 1, "b": 0.5, "horizon_level": {"c0": -6, "c1": -6.5, "a": 7, "b": 0}}}})";
  const DeepEkfLlrMap m = ReadDeepEkfLlrMap(dir + "/with.json");
  ASSERT_TRUE(m.has_horizon_level());
  EXPECT_DOUBLE_EQ(m.LevelLlr(-10.0, 2.0, 1), 7 + 0.25 * (-10 + 6) + 2);
  EXPECT_DOUBLE_EQ(m.LevelLlr(-10.0, 2.0, 4), 7 + 0.25 * (-10 + 6 + 6.5 * std::log(4.0)) + 2);
  EXPECT_DOUBLE_EQ(m.LevelLlr(-10.0, 2.0, 0), m.LevelLlr(-10.0, 2.0, 1));  // h at least 1
  EXPECT_FALSE(ReadDeepEkfLlrMap(dir + "/without.json").has_horizon_level());
  for (const char* bad : {"nan.json", "short.json", "slope.json"}) {
    try {
      ReadDeepEkfLlrMap(dir + "/" + bad);
      FAIL() << "expected InputError for " << bad;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(bad), std::string::npos);
      EXPECT_NE(std::string(e.what()).find("horizon_level"), std::string::npos);
    }
  }
}

TEST(DeepEkfTraining, TheHorizonLevelIsTheLeastSquaresLineOnTheLogHorizon) {
  // An exact line in ln h is recovered; h below 1 counts as 1.
  std::vector<int> h{1, 2, 4, 8, 15, 0};
  std::vector<double> lat;
  for (int x : h) lat.push_back(-6.0 - 6.5 * std::log(double(std::max(1, x))));
  const auto [c0, c1] = learn::LatentHorizonLevel(h, lat);
  EXPECT_NEAR(c0, -6.0, 1e-12);
  EXPECT_NEAR(c1, -6.5, 1e-12);
  // One horizon: the mean, no slope. No data or sizes that differ: no level.
  const auto [m0, m1] = learn::LatentHorizonLevel({3, 3}, {-4.0, -8.0});
  EXPECT_DOUBLE_EQ(m0, -6.0);
  EXPECT_DOUBLE_EQ(m1, 0.0);
  EXPECT_TRUE(std::isnan(learn::LatentHorizonLevel({}, {}).first));
  EXPECT_TRUE(std::isnan(learn::LatentHorizonLevel({1, 2}, {-1.0}).first));
}

// A tiny tracklet dataset and a few training steps.
const std::string& TinyTracklets() {
  static const std::string dir = [] {
    const std::string d = learn::testing::FreshDir("tracklets_tiny");
    learn::TrackletDatasetOptions o;
    o.out_dir = d;
    o.assets_dir = SKYTRACK_SCENES_DIR;
    o.sequences = 4;
    o.seed = 3;
    o.frames = 30;
    o.width_px = 320;
    o.height_px = 240;
    o.validation_fraction = 0.25;
    o.test_fraction = 0.25;
    learn::GenerateTrackletDataset(o);
    return d;
  }();
  return dir;
}

TEST(DeepEkfTraining, ATinyModelsLossFallsAndTheModelLoads) {
  learn::DeepEkfTrainOptions o;
  o.data_dir = TinyTracklets();
  o.out_path = learn::testing::FreshDir("deepekf_train") + "/tiny.pt";
  o.reid_model = kReidModel;
  o.epochs = 2;
  o.steps_per_epoch = 10;
  o.batch = 16;
  o.learning_rate = 3e-3;
  o.validation_samples = 50;
  o.config.hidden = 16;
  o.config.latent = 4;
  const learn::DeepEkfTrainResult r = learn::TrainDeepEkf(o);
  EXPECT_EQ(r.steps, 20);
  ASSERT_EQ(r.epoch_loss.size(), 2u);
  EXPECT_LT(r.epoch_loss[1], r.epoch_loss[0]);
  ASSERT_GE(r.first_steps_loss.size(), 2u);
  EXPECT_TRUE(std::isfinite(r.llr_a));
  EXPECT_GT(r.llr_b, 0);
  EXPECT_EQ(r.llr_box_weight, 1.0);
  // This tiny set's validation frames hold one entity and no clutter: no density.
  EXPECT_EQ(r.calibration_other, 0);
  EXPECT_TRUE(std::isnan(r.negatives_log_density));
  const auto m = DeepEkfModel::Load(o.out_path);
  EXPECT_EQ(m->config().hidden, 16);
  EXPECT_EQ(m->config().embedding_dim, ChipEmbedder::Load(kReidModel)->dim());
  // Recalibrating the written model on the same validation samples gives the same fit.
  const learn::DeepEkfTrainResult c = learn::RecalibrateDeepEkf(o);
  EXPECT_EQ(c.calibration_true, r.calibration_true);
  EXPECT_EQ(c.calibration_other, r.calibration_other);
  EXPECT_NEAR(c.llr_a, r.llr_a, 1e-6 * (1 + std::abs(r.llr_a)));
  EXPECT_NEAR(c.llr_b, r.llr_b, 1e-6 * (1 + std::abs(r.llr_b)));
  EXPECT_TRUE(std::isnan(c.negatives_log_density));
}

// The other candidates' density: the whole image for a frame of few detections, the disc out to
// the farthest candidate for one cut at max_candidates; a sample without others is left out.
TEST(DeepEkfTraining, TheNegativesDensityIsPerSquaredBoxHeightOverTheirArea) {
  DeepEkfStep a1, a2;
  a1.box = {300, 200, 8, 20};
  a1.width_px = 640;
  a1.height_px = 480;
  a2.box = {100, 100, 4, 10};
  a2.width_px = 640;
  a2.height_px = 480;
  learn::DeepEkfSample sparse, cut, alone;
  sparse.anchor = &a1;  // 1 true + 3 others of a frame of 4 detections (max 16)
  sparse.candidate_boxes = {{300, 200, 8, 20}, {0, 0, 8, 20}, {600, 400, 8, 20}, {50, 300, 8, 20}};
  cut.anchor = &a2;  // cut at 3: the farthest centre is 100 px from the anchor's
  cut.candidate_boxes = {{100, 100, 4, 10}, {160, 180, 4, 10}, {130, 100, 4, 10}};
  alone.anchor = &a1;
  alone.candidate_boxes = {{300, 200, 8, 20}};
  const double d_sparse = std::log(3.0 / (640.0 * 480.0 / 400.0));
  const double d_cut = std::log(2.0 / (M_PI * 100.0 * 100.0 / 100.0));
  EXPECT_NEAR(learn::NegativesLogDensity({sparse, alone}, 16), d_sparse, 1e-12);
  EXPECT_NEAR(learn::NegativesLogDensity({cut}, 3), d_cut, 1e-12);
  learn::DeepEkfSample sparse2 = sparse;
  sparse2.candidate_boxes.resize(2);  // one other
  const double d_sparse2 = std::log(1.0 / (640.0 * 480.0 / 400.0));
  EXPECT_NEAR(learn::NegativesLogDensity({sparse, sparse2, alone}, 16), 0.5 * (d_sparse + d_sparse2), 1e-12);
  EXPECT_TRUE(std::isnan(learn::NegativesLogDensity({alone}, 16)));
}

TEST(DeepEkfTraining, TheSameSeedAndThreadsGiveTheSameLosses) {
  auto train = [](const std::string& name) {
    learn::DeepEkfTrainOptions o;
    o.data_dir = TinyTracklets();
    o.out_path = learn::testing::FreshDir(name) + "/m.pt";
    o.reid_model = kReidModel;
    o.epochs = 1;
    o.steps_per_epoch = 4;
    o.batch = 8;
    o.validation_samples = 20;
    o.config.hidden = 8;
    o.config.latent = 2;
    o.seed = 5;
    return learn::TrainDeepEkf(o);
  };
  const learn::DeepEkfTrainResult a = train("deepekf_det_a"), b = train("deepekf_det_b");
  EXPECT_EQ(a.first_steps_loss, b.first_steps_loss);
  EXPECT_EQ(a.validation_loss, b.validation_loss);
  EXPECT_EQ(a.llr_a, b.llr_a);
}

TEST(DeepEkfCommands, BadModelFileExitsTwoNamingIt) {
  const std::string dir = learn::testing::FreshDir("deepekf_bad");
  std::ofstream(dir + "/bad.pt") << "not a model";
  const skytrack::testing::CommandResult r = skytrack::testing::RunSkytrack(
      "eval-deepekf --model '" + dir + "/bad.pt' --reid-model '" + kReidModel + "' --data '" +
          TinyTracklets() + "'",
      dir);
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("bad.pt"), std::string::npos) << r.err;
}

TEST(DeepEkfCommands, AnOutFolderThatDoesNotExistExitsTwoNamingIt) {
  const std::string dir = learn::testing::FreshDir("deepekf_no_out");
  const skytrack::testing::CommandResult r = skytrack::testing::RunSkytrack(
      "train deepekf --data '" + TinyTracklets() + "' --reid-model '" + kReidModel + "' --out '" +
          dir + "/missing/m.pt' --epochs 1 --steps-per-epoch 1 --quiet --no-eval",
      dir);
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("--out"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("missing"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace skytrack::tracker::learned
