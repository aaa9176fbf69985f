// The gate region (SignatureComparator::GateRegion) is only a speed-up: the MHT and the greedy
// associator give identical outputs with it and without it (a wrapper that hides the region), on
// a crossing scene and on a benchmark-like scene (many targets, clutter), with the pixel EKF and
// with its EKF + SSD fusion; only the counts of Compare calls differ.
#include <cmath>
#include <map>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include "tracker/fuser.h"
#include "tracker/greedy.h"
#include "tracker/mht/mht.h"
#include "tracker/pixel_ekf.h"
#include "tracker/ssd.h"

namespace skytrack::tracker::mht {
namespace {

// Forwards everything to `inner` except GateRegion (none), so associators compare every pair.
class HideRegion final : public SignatureComparator {
 public:
  explicit HideRegion(std::unique_ptr<SignatureComparator> inner) : inner_(std::move(inner)) {}
  std::string name() const override { return inner_->name(); }
  std::unique_ptr<SignatureState> Initiate(const Observation& o, const FrameContext& f) const override {
    return inner_->Initiate(o, f);
  }
  void Predict(SignatureState& s, const FrameContext& f) const override { inner_->Predict(s, f); }
  Score Compare(const SignatureState& s, const Observation& o, const FrameContext& f) const override {
    return inner_->Compare(s, o, f);
  }
  std::unique_ptr<SignatureState> Update(const SignatureState& s, const Observation& o,
                                         const FrameContext& f) const override {
    return inner_->Update(s, o, f);
  }
  void Miss(SignatureState& s, const FrameContext& f) const override { inner_->Miss(s, f); }
  bool PredictedBox(const SignatureState& s, BoundingBox* b) const override {
    return inner_->PredictedBox(s, b);
  }
  NumericalHealth health() const override { return inner_->health(); }
  std::map<std::string, double> Counters() const override { return inner_->Counters(); }

 private:
  std::unique_ptr<SignatureComparator> inner_;
};

using Frames = std::vector<FrameInput>;

FrameContext Context(int f, int w, int h) {
  FrameContext c;
  c.frame = f;
  c.t_s = (f - 1) / 30.0;
  c.dt_s = 1 / 30.0;
  c.image_width_px = w;
  c.image_height_px = h;
  return c;
}

cv::Mat RandomChip(std::mt19937_64& rng) {
  cv::Mat m(8, 8, CV_32FC3);
  std::normal_distribution<float> n(0.f, 1.f);
  for (int y = 0; y < 8; ++y)
    for (int x = 0; x < 8; ++x) m.at<cv::Vec3f>(y, x) = {n(rng), n(rng), n(rng)};
  return m;
}

// Two targets crossing (boxes overlapping around frame 31), 640x480, with chips.
Frames CrossingScene() {
  std::mt19937_64 rng(3);
  std::normal_distribution<double> noise(0.0, 0.7);
  const cv::Mat look[2] = {RandomChip(rng), RandomChip(rng)};
  Frames frames;
  for (int f = 1; f <= 60; ++f) {
    FrameInput in;
    in.context = Context(f, 640, 480);
    const double s = f - 31;
    const double cx[2] = {320 + 6 * s + noise(rng), 320 - 6 * s + noise(rng)};
    const double cy[2] = {240 + 2 * s + noise(rng), 256 + 2.5 * s + noise(rng)};
    for (int i = 0; i < 2; ++i) {
      Observation o;
      o.detection.frame = f;
      o.detection.box = {cx[i] - 10, cy[i] - 20, 20, 40};
      o.chip = look[i];
      in.observations.push_back(o);
    }
    frames.push_back(std::move(in));
  }
  return frames;
}

// Like the benchmark: 1920x1080, constant-velocity targets bouncing off the borders, P_D 0.9,
// uniform clutter; each target has a chip, clutter a random one.
Frames BenchmarkLikeScene(int targets, int clutter, int n_frames) {
  std::mt19937_64 rng(1000 + 7 * targets + clutter);
  std::uniform_real_distribution<double> ux(100, 1820), uy(100, 980), uv(-4, 4), uw(20, 60), u01(0, 1);
  std::normal_distribution<double> noise(0, 1.0);
  struct Target { double cx, cy, vx, vy, w; cv::Mat look; };
  std::vector<Target> ts(targets);
  for (Target& t : ts) t = {ux(rng), uy(rng), uv(rng), uv(rng), uw(rng), RandomChip(rng)};
  Frames frames;
  for (int f = 1; f <= n_frames; ++f) {
    FrameInput in;
    in.context = Context(f, 1920, 1080);
    for (Target& t : ts) {
      t.cx += t.vx;
      t.cy += t.vy;
      if (t.cx < 50 || t.cx > 1870) t.vx = -t.vx;
      if (t.cy < 50 || t.cy > 1030) t.vy = -t.vy;
      if (u01(rng) >= 0.9) continue;
      Observation o;
      o.detection.frame = f;
      o.detection.box = {t.cx + noise(rng) - t.w / 2, t.cy + noise(rng) - 0.75 * t.w, t.w, 1.5 * t.w};
      o.chip = t.look;
      in.observations.push_back(o);
    }
    for (int k = 0; k < clutter; ++k) {
      Observation o;
      o.detection.frame = f;
      const double w = uw(rng);
      o.detection.box = {ux(rng) - w / 2, uy(rng) - w, w, 1.5 * w};
      o.chip = RandomChip(rng);
      in.observations.push_back(o);
    }
    frames.push_back(std::move(in));
  }
  return frames;
}

std::unique_ptr<SignatureComparator> Scorer(bool ssd, bool hide) {
  std::unique_ptr<SignatureComparator> s;
  if (ssd) {
    s = MakeKinematicVisualFuser(std::make_unique<PixelEkfComparator>(),
                                 std::make_unique<SsdComparator>());
  } else {
    s = std::make_unique<PixelEkfComparator>();
  }
  if (hide) s = std::make_unique<HideRegion>(std::move(s));
  return s;
}

struct Run {
  std::vector<TrackBox> rows;
  std::map<std::string, double> stats;
};

Run RunAll(std::unique_ptr<Associator> a, const Frames& frames) {
  Run r;
  for (const FrameInput& f : frames) a->ProcessFrame(f);
  r.rows = a->Finish();
  r.stats = a->Stats();
  return r;
}

// Identical rows (bit for bit) and statistics, apart from the Compare counts and the solver's
// wall-clock times; with the region some pairs are skipped, without it none.
void ExpectSame(const Run& with, const Run& without) {
  ASSERT_EQ(with.rows.size(), without.rows.size());
  for (size_t i = 0; i < with.rows.size(); ++i) {
    const TrackBox& a = with.rows[i];
    const TrackBox& b = without.rows[i];
    EXPECT_EQ(a.frame, b.frame) << i;
    EXPECT_EQ(a.id, b.id) << i;
    EXPECT_EQ(a.box.x_px, b.box.x_px) << i;
    EXPECT_EQ(a.box.y_px, b.box.y_px) << i;
    EXPECT_EQ(a.box.w_px, b.box.w_px) << i;
    EXPECT_EQ(a.box.h_px, b.box.h_px) << i;
    EXPECT_EQ(a.confidence, b.confidence) << i;
  }
  for (const auto& [k, v] : without.stats) {
    if (k == "compare_calls" || k == "compare_skipped" || k == "solver_time_total_ms" ||
        k == "solver_time_max_ms") {
      continue;
    }
    ASSERT_TRUE(with.stats.count(k)) << k;
    EXPECT_EQ(with.stats.at(k), v) << k;
  }
  EXPECT_EQ(without.stats.at("compare_skipped"), 0);
  EXPECT_GT(with.stats.at("compare_skipped"), 0);
  EXPECT_EQ(with.stats.at("compare_calls") + with.stats.at("compare_skipped"),
            without.stats.at("compare_calls"));
}

void CheckScene(const Frames& frames, size_t min_rows) {
  for (bool ssd : {false, true}) {
    SCOPED_TRACE(ssd ? "ekf-ssd" : "ekf");
    for (int n_scan : {0, 3}) {
      MhtOptions o;
      o.n_scan = n_scan;
      o.solver_budget_ms = 1e6;  // only the deterministic node budget may trip
      const Run with = RunAll(MakeMhtAssociator(o, Scorer(ssd, false)), frames);
      const Run without = RunAll(MakeMhtAssociator(o, Scorer(ssd, true)), frames);
      EXPECT_GE(with.rows.size(), min_rows);
      ExpectSame(with, without);
    }
    const Run with = RunAll(MakeGreedyAssociator(GreedyOptions{}, Scorer(ssd, false)), frames);
    const Run without = RunAll(MakeGreedyAssociator(GreedyOptions{}, Scorer(ssd, true)), frames);
    EXPECT_GE(with.rows.size(), min_rows);
    ExpectSame(with, without);
  }
}

TEST(GateRegion, CrossingSceneGivesIdenticalMhtAndGreedyOutputs) {
  CheckScene(CrossingScene(), 100);
}

TEST(GateRegion, BenchmarkLikeSceneGivesIdenticalMhtAndGreedyOutputs) {
  CheckScene(BenchmarkLikeScene(40, 20, 40), 1000);
}

}  // namespace
}  // namespace skytrack::tracker::mht
