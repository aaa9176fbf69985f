// The shared gate-and-score step (tracker/hypothesiser.h): the order of the comparator calls
// (BeginFrame first, one PredictBatch, one CompareBatch), gate regions, the counters, dropped
// non-finite and out-of-gate scores, and the fuser's batches equal to its pairwise Compare.
#include "tracker/hypothesiser.h"

#include <cmath>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include "tracker/fuser.h"
#include "tracker/pixel_ekf.h"
#include "tracker/ssd.h"

namespace skytrack::tracker {
namespace {

// A state that is a position on the x axis.
struct XState final : SignatureState {
  double x = 0;
  int predicted = 0;
  std::unique_ptr<SignatureState> Clone() const override { return std::make_unique<XState>(*this); }
};

// Records its calls. Score: llr = -|x - detection x|; in gate when within 10 px; NaN llr for a
// detection at x = 999; gate region [x - 10, x + 10] when `regions`.
class Recorder final : public SignatureComparator {
 public:
  explicit Recorder(bool regions) : regions_(regions) {}
  std::string name() const override { return "recorder"; }
  std::unique_ptr<SignatureState> Initiate(const Observation& o, const FrameContext&) const override {
    auto s = std::make_unique<XState>();
    s->x = o.detection.box.cx_px();
    return s;
  }
  void Predict(SignatureState& s, const FrameContext&) const override {
    ++static_cast<XState&>(s).predicted;
    log += "P";
  }
  void BeginFrame(const FrameInput& f) override {
    log += "B" + std::to_string(f.observations.size());
  }
  void PredictBatch(const std::vector<SignatureState*>& states, const FrameContext& f) const override {
    log += "[";
    SignatureComparator::PredictBatch(states, f);
    log += "]";
  }
  void CompareBatch(const std::vector<const SignatureState*>& states,
                    const std::vector<Observation>& obs, const std::vector<ComparePair>& pairs,
                    const FrameContext& f, std::vector<Score>* scores) const override {
    log += "C" + std::to_string(pairs.size());
    batch = pairs;
    cap_dof2 = f.gate_cap_chi2_dof2;
    cap_dof4 = f.gate_cap_chi2_dof4;
    SignatureComparator::CompareBatch(states, obs, pairs, f, scores);
  }
  Score Compare(const SignatureState& s, const Observation& o, const FrameContext&) const override {
    const double d = std::abs(static_cast<const XState&>(s).x - o.detection.box.cx_px());
    Score sc{-d, 0, d <= 10};
    if (o.detection.box.cx_px() == 999) sc = {std::numeric_limits<double>::quiet_NaN(), 0, true};
    return sc;
  }
  std::unique_ptr<SignatureState> Update(const SignatureState& p, const Observation&,
                                         const FrameContext&) const override {
    return p.Clone();
  }
  bool GateRegion(const SignatureState& s, const FrameContext&, BoundingBox* r) const override {
    if (!regions_) return false;
    const double x = static_cast<const XState&>(s).x;
    *r = {x - 10, -1e9, 20, 2e9};
    return true;
  }
  bool regions_;
  mutable std::string log;
  mutable std::vector<ComparePair> batch;
  mutable double cap_dof2 = 0, cap_dof4 = 0;  // the gate caps of the last CompareBatch's context
};

FrameInput Frame(const std::vector<double>& xs) {
  FrameInput in;
  in.context.frame = 1;
  for (double x : xs) {
    Observation o;
    o.detection.box = {x - 5, 0, 10, 10};
    o.index = static_cast<int>(in.observations.size());
    in.observations.push_back(o);
  }
  return in;
}

TEST(Hypothesiser, BeginFrameThenOnePredictBatchThenOneCompareBatchOfTheRegionsPairs) {
  for (bool regions : {false, true}) {
    Recorder rec(regions);
    Hypothesiser h(&rec);
    XState a, b;
    a.x = 100;
    b.x = 200;
    std::vector<GatedPair> pairs;
    h.Hypothesise(Frame({95, 150, 205, 208, 999}), {&a, &b}, &pairs);
    EXPECT_EQ(rec.log, regions ? "B5[PP]C3" : "B5[PP]C10") << regions;
    EXPECT_EQ(a.predicted, 1);
    EXPECT_EQ(b.predicted, 1);
    // Gated, finite: (a, 95), (b, 205), (b, 208); grouped by state, detections ascending.
    ASSERT_EQ(pairs.size(), 3u) << regions;
    EXPECT_EQ(pairs[0].state, 0);
    EXPECT_EQ(pairs[0].observation, 0);
    EXPECT_EQ(pairs[0].score.llr(), -5);
    EXPECT_EQ(pairs[1].state, 1);
    EXPECT_EQ(pairs[1].observation, 2);
    EXPECT_EQ(pairs[2].observation, 3);
    EXPECT_EQ(h.counters().compare_calls, regions ? 3 : 10);
    EXPECT_EQ(h.counters().compare_skipped, regions ? 7 : 0);
    // The NaN detection (x = 999) is only scored without regions; in the gate, it is dropped.
    EXPECT_EQ(h.counters().non_finite_scores, regions ? 0 : 2);
  }
}

TEST(Hypothesiser, WithoutStatesBeginFrameStillSeesTheFrame) {
  Recorder rec(true);
  Hypothesiser h(&rec);
  std::vector<GatedPair> pairs{{0, 0, {}}};
  h.Hypothesise(Frame({1, 2, 3}), {}, &pairs);
  EXPECT_EQ(rec.log, "B3[]");
  EXPECT_TRUE(pairs.empty());
}

// A gate probability cap reaches the comparators as the chi-square quantiles of its degrees of
// freedom (2: -2 ln(1 - p); 4: 1 - exp(-q/2)(1 + q/2) = p), never widens a cap the frame already
// has, and 1 leaves the context as it was.
TEST(Hypothesiser, AGateProbabilityCapReachesTheComparatorsAsChiSquareQuantiles) {
  Recorder rec(true);
  Hypothesiser h(&rec);
  XState a;
  a.x = 100;
  std::vector<GatedPair> pairs;
  FrameInput f = Frame({95, 150});
  h.Hypothesise(f, {&a}, &pairs);
  EXPECT_EQ(rec.cap_dof2, std::numeric_limits<double>::infinity());
  EXPECT_EQ(rec.cap_dof4, std::numeric_limits<double>::infinity());
  h.Hypothesise(f, {&a}, &pairs, 0.9);
  EXPECT_NEAR(rec.cap_dof2, 4.605170, 1e-6);
  EXPECT_NEAR(rec.cap_dof4, 7.779440, 1e-6);
  f.context.gate_cap_chi2_dof4 = 5.0;  // tighter already: kept
  h.Hypothesise(f, {&a}, &pairs, 0.9);
  EXPECT_NEAR(rec.cap_dof2, 4.605170, 1e-6);
  EXPECT_EQ(rec.cap_dof4, 5.0);
  for (double bad : {0.0, -0.1, 1.5, std::numeric_limits<double>::quiet_NaN()})
    EXPECT_THROW(h.Hypothesise(f, {&a}, &pairs, bad), std::invalid_argument) << bad;
}

TEST(Hypothesiser, ANullComparatorIsRefused) {
  EXPECT_THROW(Hypothesiser(nullptr), std::invalid_argument);
}

cv::Mat Chip(uint64_t seed) {
  cv::Mat m(kChipSizePx, kChipSizePx, CV_32FC3);
  cv::RNG rng(seed);
  rng.fill(m, cv::RNG::NORMAL, 0.0, 1.0);
  return m;
}

// The fuser's CompareBatch gives bit-identical scores to its pairwise Compare, and scores the
// visual child only on pairs in the kinematic gate.
TEST(Hypothesiser, FuserBatchEqualsPairwiseCompare) {
  auto fuser = MakeKinematicVisualFuser(std::make_unique<PixelEkfComparator>(),
                                        std::make_unique<SsdComparator>(), 0.6, 0.4);
  FrameInput f1;
  f1.context = {1, 0, 0, 640, 480, nullptr};
  FrameInput f2 = f1;
  f2.context = {2, 0.1, 0.1, 640, 480, nullptr};
  for (int i = 0; i < 4; ++i) {
    Observation o;
    o.detection.box = {100.0 + 120 * i, 100, 20, 40};
    o.chip = Chip(i);
    o.index = i;
    f1.observations.push_back(o);
    o.detection.box.x_px += 3;
    o.chip = Chip(10 + i);
    f2.observations.push_back(o);
  }
  fuser->BeginFrame(f1);
  std::vector<std::unique_ptr<SignatureState>> states;
  for (const Observation& o : f1.observations) states.push_back(fuser->Initiate(o, f1.context));
  std::vector<SignatureState*> raw;
  std::vector<const SignatureState*> craw;
  for (auto& s : states) {
    raw.push_back(s.get());
    craw.push_back(s.get());
  }
  fuser->BeginFrame(f2);
  fuser->PredictBatch(raw, f2.context);
  std::vector<ComparePair> all;
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) all.push_back({i, j});
  const double ssd_before = fuser->Counters().at("ssd_computed");
  std::vector<Score> batch;
  fuser->CompareBatch(craw, f2.observations, all, f2.context, &batch);
  ASSERT_EQ(batch.size(), all.size());
  int in_gate = 0;
  for (size_t k = 0; k < all.size(); ++k) {
    const Score s = fuser->Compare(*states[all[k].state], f2.observations[all[k].observation],
                                   f2.context);
    EXPECT_EQ(batch[k].in_gate, s.in_gate) << k;
    EXPECT_EQ(batch[k].log_likelihood, s.log_likelihood) << k;
    EXPECT_EQ(batch[k].log_likelihood_null, s.log_likelihood_null) << k;
    in_gate += s.in_gate;
  }
  EXPECT_EQ(in_gate, 4);  // each track gates its own detection only
  // One SSD per gated pair (the batch), none more for the pairwise repeat (the frame's cache).
  EXPECT_EQ(fuser->Counters().at("ssd_computed") - ssd_before, 4);
}

// Under a gate probability cap the pixel EKF gates fewer of a young track's detections, keeps
// those nearest its prediction (a subset of the uncapped gate), and the fuser computes the chip
// SSD only for the pairs left in the tighter gate.
TEST(Hypothesiser, UnderAGateCapThePixelEkfGatesASubsetAndTheFuserComparesFewerChips) {
  auto fuser = MakeKinematicVisualFuser(std::make_unique<PixelEkfComparator>(),
                                        std::make_unique<SsdComparator>(), 0.5, 0.5);
  FrameInput f1;
  f1.context.frame = 1;
  f1.context.image_width_px = 1280;
  f1.context.image_height_px = 720;
  Observation first;
  first.detection.box = {300, 300, 20, 40};
  first.chip = Chip(1);
  first.index = 0;
  f1.observations.push_back(first);
  fuser->BeginFrame(f1);
  const std::unique_ptr<SignatureState> track = fuser->Initiate(first, f1.context);
  std::vector<int> gated[2];
  double ssd[2];
  for (int capped = 0; capped < 2; ++capped) {
    FrameInput f2 = f1;
    f2.context.frame = 2 + capped;  // a new frame each time: the SSD cache starts empty
    f2.context.t_s = f2.context.dt_s = 0.5;
    f2.observations.clear();
    for (int i = 0; i < 21; ++i) {  // 0, 20, ..., 400 px right of the track's box
      Observation o = first;
      o.detection.box.x_px += 20.0 * i;
      o.chip = Chip(100 + i);
      o.index = i;
      f2.observations.push_back(o);
    }
    Hypothesiser h(fuser.get());
    std::unique_ptr<SignatureState> s = track->Clone();
    std::vector<GatedPair> pairs;
    const double before = fuser->Counters().at("ssd_computed");
    h.Hypothesise(f2, {s.get()}, &pairs, capped ? 0.5 : 1.0);
    ssd[capped] = fuser->Counters().at("ssd_computed") - before;
    for (const GatedPair& p : pairs) gated[capped].push_back(p.observation);
  }
  ASSERT_FALSE(gated[1].empty());
  EXPECT_LT(gated[1].size(), gated[0].size());
  EXPECT_LT(gated[0].size(), 21u);  // the uncapped gate ends too
  for (size_t k = 0; k < gated[1].size(); ++k) EXPECT_EQ(gated[1][k], gated[0][k]) << k;
  EXPECT_EQ(ssd[0], double(gated[0].size()));
  EXPECT_EQ(ssd[1], double(gated[1].size()));
}

}  // namespace
}  // namespace skytrack::tracker
