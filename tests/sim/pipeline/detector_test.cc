// Detector model statistics (seeded), gaps and non-targets; truth combination; image effects.
#include "sim/pipeline/detector.h"

#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/imgproc.hpp>

#include "sim/pipeline/effects.h"
#include "sim/pipeline/random.h"
#include "sim/pipeline/truth.h"

namespace skytrack::sim::pipeline {
namespace {

scenario::Scenario TwoPeople() {
  scenario::Scenario s;
  for (const char* id : {"a", "b"}) {
    scenario::EntitySpec e;
    e.id = id;
    s.entities.push_back(e);
  }
  s.detector.clutter_per_frame = 0;
  return s;
}

EntityTruth Truth(int id, double w, double h, double visibility = 1.0, bool target = true) {
  EntityTruth t;
  t.id = id;
  t.target = target;
  t.visible_box = {100, 100, w, h};
  t.full_box = t.visible_box;
  t.visible_px = int64_t(w * h * 0.6);
  t.silhouette_px = int64_t(double(t.visible_px) / visibility);
  t.visibility = visibility;
  return t;
}

double DetectionRate(const DetectorModel& det, const EntityTruth& t, int frames, uint64_t seed) {
  Rng rng(seed);
  int hits = 0;
  for (int f = 1; f <= frames; ++f) hits += int(det.Detect(f, {t}, 1280, 720, rng).size());
  return double(hits) / frames;
}

TEST(DetectorTest, ProbabilityRisesWithVisibleArea) {
  const scenario::Scenario s = TwoPeople();
  const DetectorModel det(s);
  const double small = DetectionRate(det, Truth(1, 4, 10), 4000, 1);     // 24 px
  const double medium = DetectionRate(det, Truth(1, 8, 20), 4000, 2);    // 96 px
  const double large = DetectionRate(det, Truth(1, 30, 80), 4000, 3);    // 1440 px
  const auto pd = [&](double a) { return s.detector.pd_max * a / (a + s.detector.area_half_px2); };
  EXPECT_NEAR(small, pd(24), 0.03);
  EXPECT_NEAR(medium, pd(96), 0.03);
  EXPECT_NEAR(large, pd(1440), 0.03);
  EXPECT_LT(small, medium);
  EXPECT_LT(medium, large);
}

TEST(DetectorTest, LowVisibilityAndNonTargetsAreNeverDetected) {
  const DetectorModel det(TwoPeople());
  EXPECT_EQ(DetectionRate(det, Truth(1, 30, 80, 0.1), 500, 4), 0.0);
  EXPECT_EQ(DetectionRate(det, Truth(1, 30, 80, 1.0, false), 500, 5), 0.0);
  EXPECT_EQ(det.DetectionProbability(1440, 0.1, {0, 0, 30, 80}), 0.0);
  EXPECT_EQ(det.DetectionProbability(2, 1.0, {0, 0, 1, 2}), 0.0) << "below min_box_px";
}

TEST(DetectorTest, GapsSilenceListedEntitiesOverTheirFrames) {
  scenario::Scenario s = TwoPeople();
  s.detector.pd_max = 1.0;
  s.detector.area_half_px2 = 1e-6;
  scenario::EventSpec gap;
  gap.kind = scenario::EventKind::kDetectionGap;
  gap.first_frame = 5;
  gap.last_frame = 8;
  gap.entities = {"b"};
  s.events.push_back(gap);
  scenario::EventSpec all = gap;
  all.first_frame = all.last_frame = 12;
  all.entities.clear();
  s.events.push_back(all);
  const DetectorModel det(s);
  Rng rng(7);
  for (int f = 1; f <= 14; ++f) {
    const auto d = det.Detect(f, {Truth(1, 30, 80), Truth(2, 30, 80)}, 1280, 720, rng);
    const size_t want = f == 12 ? 0 : (f >= 5 && f <= 8) ? 1 : 2;
    EXPECT_EQ(d.size(), want) << "frame " << f;
  }
  EXPECT_TRUE(det.InGap(6, 2));
  EXPECT_FALSE(det.InGap(6, 1));
}

TEST(DetectorTest, ClutterRateSizesAndJitter) {
  scenario::Scenario s = TwoPeople();
  s.detector.clutter_per_frame = 2.5;
  s.detector.pd_max = 1.0;
  s.detector.area_half_px2 = 1e-6;
  const DetectorModel det(s);
  Rng rng(11);
  const int frames = 4000;
  size_t clutter = 0;
  double sum_h = 0, sum_dx2 = 0;
  int true_hits = 0;
  for (int f = 1; f <= frames; ++f) {
    const auto d = det.Detect(f, {Truth(1, 40, 100)}, 1280, 720, rng);
    ASSERT_GE(d.size(), 1u);
    const auto& t = d[0];
    ++true_hits;
    sum_dx2 += std::pow(t.box.cx_px() - 120.0, 2);
    for (size_t i = 1; i < d.size(); ++i) {
      ++clutter;
      sum_h += d[i].box.h_px;
      EXPECT_GE(d[i].box.x_px, 0);
      EXPECT_LE(d[i].box.x_px + d[i].box.w_px, 1280 + 1e-6);
      EXPECT_GT(d[i].score, 0);
      EXPECT_LE(d[i].score, 1);
    }
  }
  EXPECT_NEAR(double(clutter) / frames, 2.5, 0.08);
  // Mean height of a log-normal with sigma 0.4 around 24 px: 24 exp(0.08) = 26 px.
  EXPECT_NEAR(sum_h / double(clutter), 26.0, 1.0);
  // Centre jitter: 1-sigma = jitter_fraction * w = 0.05 * 40 = 2 px.
  EXPECT_NEAR(std::sqrt(sum_dx2 / true_hits), 2.0, 0.15);
}

TEST(DetectorTest, SameSeedSameDetectionsDifferentSeedDifferent) {
  const DetectorModel det(TwoPeople());
  auto run = [&](uint64_t seed) {
    Rng rng(seed);
    std::vector<Detection> all;
    for (int f = 1; f <= 50; ++f)
      for (const auto& d : det.Detect(f, {Truth(1, 10, 25), Truth(2, 12, 30)}, 1280, 720, rng))
        all.push_back(d);
    return all;
  };
  const auto a = run(3), b = run(3), c = run(4);
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].box.x_px, b[i].box.x_px);
    EXPECT_EQ(a[i].score, b[i].score);
  }
  bool differs = a.size() != c.size();
  for (size_t i = 0; !differs && i < a.size(); ++i) differs = a[i].box.x_px != c[i].box.x_px;
  EXPECT_TRUE(differs);
}

TEST(DetectorTest, SourcesNameTheEntityOfEachDetectionWithoutChangingAnyDraw) {
  scenario::Scenario s = TwoPeople();
  s.detector.clutter_per_frame = 1.5;
  s.detector.pd_max = 0.7;
  const DetectorModel det(s);
  Rng plain(5), linked(5);
  int true_seen = 0, clutter_seen = 0;
  for (int f = 1; f <= 200; ++f) {
    const std::vector<EntityTruth> truth = {Truth(1, 30, 80), Truth(2, 20, 60, 0.8)};
    const auto a = det.Detect(f, truth, 1280, 720, plain);
    std::vector<int> sources = {99};  // cleared first
    const auto b = det.Detect(f, truth, 1280, 720, linked, &sources);
    ASSERT_EQ(a.size(), b.size()) << "frame " << f;
    ASSERT_EQ(sources.size(), b.size()) << "frame " << f;
    int last_true = 0;
    bool in_clutter = false;
    for (size_t i = 0; i < b.size(); ++i) {
      EXPECT_EQ(a[i].box.x_px, b[i].box.x_px);
      EXPECT_EQ(a[i].score, b[i].score);
      if (sources[i] == 0) {
        in_clutter = true;
        ++clutter_seen;
        continue;
      }
      EXPECT_FALSE(in_clutter) << "true detections come before the clutter";
      EXPECT_GT(sources[i], last_true) << "true detections in id order, one per entity";
      last_true = sources[i];
      ++true_seen;
      // A true detection lies on its entity's visible box (jitter of a few pixels).
      const BoundingBox& v = truth[size_t(sources[i] - 1)].visible_box;
      EXPECT_NEAR(b[i].box.cx_px(), v.cx_px(), 0.3 * v.w_px);
      EXPECT_NEAR(b[i].box.h_px, v.h_px, 0.3 * v.h_px);
    }
  }
  EXPECT_GT(true_seen, 100);
  EXPECT_GT(clutter_seen, 100);
}

TEST(DetectorTest, ClassConfusionSwapsLabels) {
  scenario::Scenario s = TwoPeople();
  s.detector.class_confusion = 0.3;
  s.detector.pd_max = 1.0;
  s.detector.area_half_px2 = 1e-6;
  const DetectorModel det(s);
  Rng rng(5);
  int swapped = 0, n = 3000;
  for (int f = 1; f <= n; ++f) swapped += det.Detect(f, {Truth(1, 30, 80)}, 1280, 720, rng)[0].class_id == 3;
  EXPECT_NEAR(double(swapped) / n, 0.3, 0.03);
}

TEST(TruthTest, VisibilityAndBoxesFromRegions) {
  std::map<uint32_t, PixelRegion> visible = {{1, {50, {10, 10, 5, 10}}}, {3, {40, {0, 0, 8, 5}}}};
  std::map<uint32_t, PixelRegion> silhouettes = {{1, {100, {10, 10, 5, 20}}}, {3, {40, {0, 0, 8, 5}}}};
  const auto t = CombineTruth(visible, silhouettes, {{true, 1}, {true, 1}, {false, 3}});
  ASSERT_EQ(t.size(), 2u);
  EXPECT_EQ(t[0].id, 1);
  EXPECT_DOUBLE_EQ(t[0].visibility, 0.5);
  EXPECT_DOUBLE_EQ(t[0].full_box.h_px, 20);
  EXPECT_DOUBLE_EQ(t[0].visible_box.h_px, 10);
  const auto rows = GroundTruthRows(7, t);
  EXPECT_EQ(rows[1].id, 3);
  EXPECT_FALSE(rows[1].consider);
  EXPECT_EQ(rows[1].class_id, 3);
  EXPECT_EQ(rows[0].frame, 7);
  EXPECT_DOUBLE_EQ(rows[0].box.h_px, 20) << "gt carries the full box";
}

TEST(EffectsTest, IlluminationBlurAndNoise) {
  std::vector<scenario::EventSpec> ev(3);
  ev[0].kind = scenario::EventKind::kIllumination;
  ev[0].first_frame = 2;
  ev[0].last_frame = 3;
  ev[0].gain = 0.5;
  ev[0].tint = {1.0, 1.0, 2.0};
  ev[1].kind = scenario::EventKind::kMotionBlur;
  ev[1].first_frame = ev[1].last_frame = 4;
  ev[1].blur_px = 9;
  ev[1].blur_angle_deg = 0;
  ev[2].kind = scenario::EventKind::kSensorNoise;
  ev[2].first_frame = ev[2].last_frame = 5;
  ev[2].noise_sigma = 10;
  const ImageEffects fx(ev);
  EXPECT_FALSE(fx.Covers(1));
  EXPECT_TRUE(fx.Covers(4));
  Rng rng(1);
  cv::Mat img(40, 40, CV_8UC3, cv::Scalar(100, 100, 100));
  cv::Mat a = img.clone();
  fx.Apply(1, &a, rng);
  EXPECT_EQ(cv::norm(a, img, cv::NORM_INF), 0.0) << "no event on frame 1";
  fx.Apply(2, &a, rng);
  EXPECT_EQ(a.at<cv::Vec3b>(5, 5), cv::Vec3b(50, 50, 100));
  // A vertical white line smears horizontally, not vertically.
  cv::Mat line = cv::Mat::zeros(40, 40, CV_8UC3);
  line.col(20).setTo(cv::Scalar(255, 255, 255));
  fx.Apply(4, &line, rng);
  EXPECT_GT(line.at<cv::Vec3b>(10, 23)[0], 10);
  EXPECT_LT(line.at<cv::Vec3b>(10, 20)[0], 60);
  const cv::Mat k = MotionBlurKernel(9, 90);
  EXPECT_NEAR(cv::sum(k)[0], 1.0, 1e-5);
  EXPECT_GT(k.at<float>(1, k.cols / 2), 0.0f) << "90 degrees blurs vertically";
  // Noise: seeded, with the requested spread.
  cv::Mat n1 = img.clone(), n2 = img.clone();
  Rng r1(9), r2(9);
  fx.Apply(5, &n1, r1);
  fx.Apply(5, &n2, r2);
  EXPECT_EQ(cv::norm(n1, n2, cv::NORM_INF), 0.0);
  cv::Scalar mean, sd;
  cv::meanStdDev(n1.reshape(1), mean, sd);
  EXPECT_NEAR(sd[0], 10.0, 0.6);
  EXPECT_NEAR(mean[0], 100.0, 0.6);
}

TEST(EffectsTest, NormalQuantileKnownValues) {
  EXPECT_NEAR(NormalQuantile(0.5), 0.0, 1e-9);
  EXPECT_NEAR(NormalQuantile(0.975), 1.959963984540054, 1e-8);
  EXPECT_NEAR(NormalQuantile(0.01), -2.326347874040841, 1e-8);
  EXPECT_NEAR(NormalQuantile(1e-5), -4.264890793922825, 1e-7);
}

TEST(RandomTest, PoissonMeanAndVariance) {
  Rng rng(2);
  for (double lambda : {0.5, 4.0, 50.0}) {
    double s = 0, s2 = 0;
    const int n = 20000;
    for (int i = 0; i < n; ++i) {
      const int k = Poisson(rng, lambda);
      s += k;
      s2 += double(k) * k;
    }
    const double mean = s / n, var = s2 / n - mean * mean;
    EXPECT_NEAR(mean, lambda, 0.03 * lambda + 0.02);
    EXPECT_NEAR(var, lambda, 0.08 * lambda + 0.05);
  }
}

}  // namespace
}  // namespace skytrack::sim::pipeline
