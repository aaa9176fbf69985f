// SSD comparator and similarity fuser.
#include <algorithm>
#include <cmath>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include "tracker/fuser.h"
#include "tracker/sequence.h"
#include "tracker/ssd.h"

namespace skytrack::tracker {
namespace {

cv::Mat RandomChip(uint64_t seed) {
  cv::Mat m(kChipSizePx, kChipSizePx, CV_32FC3);
  cv::RNG rng(seed);
  rng.fill(m, cv::RNG::NORMAL, 0.0, 1.0);
  return m;
}

Observation WithChip(const cv::Mat& chip) {
  Observation o;
  o.detection.box = {10, 10, 20, 40};
  o.chip = chip;
  return o;
}

TEST(Ssd, IdenticalChipsScoreHigherThanDifferentOnes) {
  SsdComparator ssd;
  const FrameContext ctx;
  const cv::Mat a = RandomChip(1), b = RandomChip(2);
  auto st = ssd.Initiate(WithChip(a), ctx);
  const Score same = ssd.Compare(*st, WithChip(a.clone()), ctx);
  const Score other = ssd.Compare(*st, WithChip(b), ctx);
  EXPECT_GT(same.llr(), other.llr());
  EXPECT_TRUE(same.in_gate && other.in_gate);
  // Documented mapping: llr = (null - SSD/N) / sigma2.
  const SsdOptions opt;
  EXPECT_NEAR(same.llr(), opt.null_ssd_per_value / opt.sigma2, 1e-9);
  const double n = kChipSizePx * kChipSizePx * 3.0;
  EXPECT_NEAR(other.llr(), (opt.null_ssd_per_value - ChipSsd(a, b) / n) / opt.sigma2, 1e-9);
  EXPECT_LT(other.llr(), -5);  // unrelated chips: SSD/N ~ 2
}

TEST(Ssd, ChipSsdIsTheSumOfSquaredDifferencesOnEveryChipLayout) {
  const cv::Mat a = RandomChip(3), b = RandomChip(4);
  const double reference = cv::norm(a, b, cv::NORM_L2SQR);  // double accumulation
  EXPECT_NEAR(ChipSsd(a, b), reference, 1e-6 * reference);  // the vectorised float kernel
  EXPECT_EQ(ChipSsd(a, a.clone()), 0.0);
  // A view into a larger image (not continuous) and 8-bit chips take cv::norm.
  cv::Mat big(3 * kChipSizePx, 3 * kChipSizePx, CV_32FC3, cv::Scalar(0, 0, 0));
  a.copyTo(big(cv::Rect(kChipSizePx, kChipSizePx, kChipSizePx, kChipSizePx)));
  const cv::Mat view = big(cv::Rect(kChipSizePx, kChipSizePx, kChipSizePx, kChipSizePx));
  ASSERT_FALSE(view.isContinuous());
  EXPECT_NEAR(ChipSsd(view, b), reference, 1e-6 * reference);
  cv::Mat a8, b8;
  a.convertTo(a8, CV_8UC3, 20, 128);
  b.convertTo(b8, CV_8UC3, 20, 128);
  EXPECT_EQ(ChipSsd(a8, b8), cv::norm(a8, b8, cv::NORM_L2SQR));
}

// The integer form (8-bit planes, their sums and dot products) is the SSD of the normalised
// float chips, constant channels included; the comparator scores a pair the same either way.
TEST(Ssd, ThePlanesGiveTheSsdOfTheNormalisedChips) {
  cv::RNG rng(7);
  cv::Mat a8(kChipSizePx, kChipSizePx, CV_8UC3), b8(kChipSizePx, kChipSizePx, CV_8UC3);
  rng.fill(a8, cv::RNG::UNIFORM, 0, 256);
  rng.fill(b8, cv::RNG::UNIFORM, 40, 120);
  cv::Mat c8 = a8.clone();
  c8.forEach<cv::Vec3b>([](cv::Vec3b& v, const int*) { v[1] = 77; });  // a constant channel
  const cv::Mat* chips[] = {&a8, &b8, &c8};
  for (const cv::Mat* x : chips) {
    for (const cv::Mat* y : chips) {
      const double reference = ChipSsd(NormalizeChip(*x), NormalizeChip(*y));
      const double planes = ChipPlanesSsd(*MakeChipPlanes(*x), *MakeChipPlanes(*y));
      EXPECT_NEAR(planes, reference, 1e-4 * std::max(1.0, reference));
    }
  }
  EXPECT_NEAR(ChipPlanesSsd(*MakeChipPlanes(a8), *MakeChipPlanes(a8)), 0.0, 1e-6);
  EXPECT_EQ(MakeChipPlanes(NormalizeChip(a8)), nullptr);  // float chips have no planes
  // The comparator: observations with 8-bit chips score as their float chips alone do.
  SsdComparator ssd;
  const FrameContext ctx;
  Observation oa = WithChip(NormalizeChip(a8)), ob = WithChip(NormalizeChip(b8));
  const Score floats = ssd.Compare(*ssd.Initiate(oa, ctx), ob, ctx);
  oa.chip_pixels = a8;
  ob.chip_pixels = b8;
  const Score ints = ssd.Compare(*ssd.Initiate(oa, ctx), ob, ctx);
  EXPECT_NEAR(ints.llr(), floats.llr(), 1e-6 * std::abs(floats.llr()));
  EXPECT_NE(ints.llr(), ssd.Compare(*ssd.Initiate(oa, ctx), oa, ctx).llr());
}

// Re-acquisition's appearance: the chip shrunk to 20 x 20 and normalised per channel, so a
// change of brightness and contrast per channel leaves it as it was; no chip, no feature.
TEST(Ssd, TheReacquisitionFeatureIsNormalisedPerChannel) {
  const SsdComparator ssd;
  const cv::Mat a = RandomChip(5);
  cv::Mat brighter;
  a.convertTo(brighter, CV_32FC3, 1.7, 0.4);
  FrameInput frame;
  frame.observations = {WithChip(a), WithChip(brighter), WithChip(RandomChip(6)), WithChip(cv::Mat())};
  std::vector<AppearanceFeature> f;
  ssd.Describe(frame, &f);
  ASSERT_EQ(f.size(), 4u);
  ASSERT_EQ(f[0].values.size(), size_t(kReacquireChipPx * kReacquireChipPx * 3));
  EXPECT_TRUE(f[3].values.empty());
  for (int c = 0; c < 3; ++c) {
    double sum = 0, sum2 = 0;
    for (size_t r = 0; r < f[0].values.size() / 3; ++r) {
      sum += f[0].values[r * 3 + size_t(c)];
      sum2 += double(f[0].values[r * 3 + size_t(c)]) * f[0].values[r * 3 + size_t(c)];
    }
    const double n = f[0].values.size() / 3.0;
    EXPECT_NEAR(sum / n, 0.0, 1e-5);
    EXPECT_NEAR(sum2 / n, 1.0, 1e-4);
  }
  double same = 0, other = 0;
  ASSERT_TRUE(ssd.Distance({f[0]}, {f[1]}, &same));
  ASSERT_TRUE(ssd.Distance({f[0]}, {f[2]}, &other));
  EXPECT_NEAR(same, 0.0, 1e-8);
  EXPECT_GT(other, 1.0);  // unrelated chips: SSD/N ~ 2
}

// The feature from the 8-bit chip (what the sequence reader gives beside the float chip) is the
// float chip's, and a chip without its 8-bit pixels still has one.
TEST(Ssd, TheReacquisitionFeatureFromThe8BitChipIsTheFloatChips) {
  const SsdComparator ssd;
  cv::Mat p8(kChipSizePx, kChipSizePx, CV_8UC3);
  cv::randu(p8, cv::Scalar::all(0), cv::Scalar::all(256));
  p8.col(3).setTo(cv::Scalar(250, 10, 128));
  Observation with8 = WithChip(NormalizeChip(p8));
  with8.chip_pixels = p8;
  FrameInput frame;
  frame.observations = {with8, WithChip(NormalizeChip(p8))};
  std::vector<AppearanceFeature> f;
  ssd.Describe(frame, &f);
  ASSERT_EQ(f.size(), 2u);
  ASSERT_EQ(f[0].values.size(), size_t(kReacquireChipPx * kReacquireChipPx * 3));
  ASSERT_EQ(f[1].values.size(), f[0].values.size());
  double largest = 0;
  for (size_t k = 0; k < f[0].values.size(); ++k) {
    EXPECT_NEAR(f[0].values[k], f[1].values[k], 1e-4) << k;
    largest = std::max(largest, double(std::fabs(f[0].values[k])));
  }
  EXPECT_GT(largest, 1.0);
}

TEST(Ssd, GalleryKeepsTheMostRecentChipsAndTheBestMatchCounts) {
  SsdOptions opt;
  opt.gallery_size = 2;
  SsdComparator ssd(opt);
  const FrameContext ctx;
  const cv::Mat a = RandomChip(1), b = RandomChip(2), c = RandomChip(3);
  auto st = ssd.Initiate(WithChip(a), ctx);
  st = ssd.Update(*st, WithChip(b), ctx);
  const double best = opt.null_ssd_per_value / opt.sigma2;
  EXPECT_NEAR(ssd.Compare(*st, WithChip(a), ctx).llr(), best, 1e-9);  // a still in the gallery
  st = ssd.Update(*st, WithChip(c), ctx);
  EXPECT_EQ(static_cast<const SsdState&>(*st).gallery.size(), 2u);
  EXPECT_LT(ssd.Compare(*st, WithChip(a), ctx).llr(), 0);  // a dropped
  EXPECT_NEAR(ssd.Compare(*st, WithChip(b), ctx).llr(), best, 1e-9);
}

TEST(Ssd, NoChipGivesANeutralScoreAndIsCounted) {
  SsdComparator ssd;
  const FrameContext ctx;
  auto st = ssd.Initiate(WithChip(RandomChip(1)), ctx);
  const Score s = ssd.Compare(*st, WithChip(cv::Mat()), ctx);
  EXPECT_EQ(s.llr(), 0);
  EXPECT_TRUE(s.in_gate);
  auto empty = ssd.Initiate(WithChip(cv::Mat()), ctx);
  EXPECT_EQ(ssd.Compare(*empty, WithChip(RandomChip(1)), ctx).llr(), 0);
  EXPECT_EQ(ssd.Counters().at("ssd_no_chip"), 2);
}

// A frame holding `chips` as its observations, numbered as SequenceReader numbers them.
FrameInput FrameOf(int frame, const std::vector<cv::Mat>& chips) {
  FrameInput in;
  in.context.frame = frame;
  for (const cv::Mat& c : chips) {
    Observation o = WithChip(c);
    o.index = static_cast<int>(in.observations.size());
    in.observations.push_back(o);
  }
  return in;
}

TEST(Ssd, APairIsComputedOncePerFrameThroughTheBeginFrameCache) {
  SsdComparator ssd;
  const FrameInput f1 = FrameOf(1, {RandomChip(1)});
  ssd.BeginFrame(f1);
  auto st = ssd.Initiate(f1.observations[0], f1.context);
  auto copy = st->Clone();  // shares the gallery chip, as MHT siblings do
  const FrameInput f2 = FrameOf(2, {RandomChip(2), RandomChip(3)});
  ssd.BeginFrame(f2);
  const double first = ssd.Compare(*st, f2.observations[0], f2.context).llr();
  EXPECT_EQ(ssd.Compare(*copy, f2.observations[0], f2.context).llr(), first);
  EXPECT_EQ(ssd.Counters().at("ssd_computed"), 1);
  ssd.Compare(*copy, f2.observations[1], f2.context);  // another detection: computed
  EXPECT_EQ(ssd.Counters().at("ssd_computed"), 2);
  // The next frame starts a new cache, even for the same pixels.
  const FrameInput f3 = FrameOf(3, {f2.observations[0].chip});
  ssd.BeginFrame(f3);
  EXPECT_EQ(ssd.Compare(*copy, f3.observations[0], f3.context).llr(), first);
  EXPECT_EQ(ssd.Counters().at("ssd_computed"), 3);
}

TEST(Ssd, WithoutBeginFrameOrIndexNothingIsCachedAndScoresAreTheSame) {
  SsdComparator cached, plain;
  const FrameInput f1 = FrameOf(1, {RandomChip(1)});
  cached.BeginFrame(f1);
  auto a = cached.Initiate(f1.observations[0], f1.context);
  auto b = plain.Initiate(f1.observations[0], f1.context);
  const FrameInput f2 = FrameOf(2, {RandomChip(2)});
  cached.BeginFrame(f2);
  const Score with = cached.Compare(*a, f2.observations[0], f2.context);
  cached.Compare(*a, f2.observations[0], f2.context);
  EXPECT_EQ(cached.Counters().at("ssd_computed"), 1);
  // `plain` never saw BeginFrame: every Compare computes, with the same score.
  const Score without = plain.Compare(*b, f2.observations[0], f2.context);
  plain.Compare(*b, f2.observations[0], f2.context);
  EXPECT_EQ(without.llr(), with.llr());
  EXPECT_EQ(plain.Counters().at("ssd_computed"), 2);
  // An observation that is not the begun frame's (another FrameInput, same index) is not
  // looked up in the cache.
  const FrameInput other = FrameOf(2, {RandomChip(4)});
  const Score o = cached.Compare(*a, other.observations[0], other.context);
  EXPECT_NE(o.llr(), with.llr());
  EXPECT_EQ(cached.Counters().at("ssd_computed"), 2);
}

// A comparator with a fixed score, counting its calls.
class FixedComparator final : public SignatureComparator {
 public:
  FixedComparator(std::string name, Score score, int* calls)
      : name_(std::move(name)), score_(score), calls_(calls) {}
  std::string name() const override { return name_; }
  std::unique_ptr<SignatureState> Initiate(const Observation&, const FrameContext&) const override {
    return std::make_unique<Empty>();
  }
  void Predict(SignatureState&, const FrameContext&) const override {}
  Score Compare(const SignatureState&, const Observation&, const FrameContext&) const override {
    ++*calls_;
    return score_;
  }
  std::unique_ptr<SignatureState> Update(const SignatureState&, const Observation&,
                                         const FrameContext&) const override {
    return std::make_unique<Empty>();
  }
  std::map<std::string, double> Counters() const override { return {{"fixed_calls", *calls_}}; }

 private:
  struct Empty final : SignatureState {
    std::unique_ptr<SignatureState> Clone() const override { return std::make_unique<Empty>(); }
  };
  std::string name_;
  Score score_;
  int* calls_;
};

TEST(Fuser, FusedScoreIsTheWeightedSumOfTheChildren) {
  int kc = 0, vc = 0;
  auto fuser = MakeKinematicVisualFuser(
      std::make_unique<FixedComparator>("kin", Score{-10, -30, true}, &kc),
      std::make_unique<FixedComparator>("vis", Score{-2, -6, true}, &vc), 0.7, 0.3);
  const FrameContext ctx;
  auto st = fuser->Initiate(Observation{}, ctx);
  const Score s = fuser->Compare(*st, Observation{}, ctx);
  EXPECT_DOUBLE_EQ(s.log_likelihood, 0.7 * -10 + 0.3 * -2);
  EXPECT_DOUBLE_EQ(s.log_likelihood_null, 0.7 * -30 + 0.3 * -6);
  EXPECT_DOUBLE_EQ(s.llr(), 0.7 * 20 + 0.3 * 4);
  EXPECT_TRUE(s.in_gate);
  EXPECT_EQ(fuser->name(), "kin-vis");
  EXPECT_EQ(fuser->Counters().at("fixed_calls"), 2);
  // Default weights are 50/50.
  auto half = MakeKinematicVisualFuser(
      std::make_unique<FixedComparator>("kin", Score{-10, -30, true}, &kc),
      std::make_unique<FixedComparator>("vis", Score{-2, -6, true}, &vc));
  EXPECT_DOUBLE_EQ(half->weight(0), 0.5);
  EXPECT_DOUBLE_EQ(half->weight(1), 0.5);
  EXPECT_DOUBLE_EQ(half->Compare(*half->Initiate(Observation{}, ctx), Observation{}, ctx).llr(),
                   0.5 * 20 + 0.5 * 4);
}

TEST(Fuser, GateIsTheKinematicChildsAndVisualIsSkippedOutsideIt) {
  int kc = 0, vc = 0;
  auto fuser = MakeKinematicVisualFuser(
      std::make_unique<FixedComparator>("kin", Score{-10, -30, false}, &kc),
      std::make_unique<FixedComparator>("vis", Score{-2, -6, false}, &vc));
  const FrameContext ctx;
  auto st = fuser->Initiate(Observation{}, ctx);
  EXPECT_FALSE(fuser->Compare(*st, Observation{}, ctx).in_gate);
  EXPECT_EQ(kc, 1);
  EXPECT_EQ(vc, 0);
  // A visual child's own gate does not count.
  int kc2 = 0, vc2 = 0;
  auto f2 = MakeKinematicVisualFuser(
      std::make_unique<FixedComparator>("kin", Score{-10, -30, true}, &kc2),
      std::make_unique<FixedComparator>("vis", Score{-2, -6, false}, &vc2));
  EXPECT_TRUE(f2->Compare(*f2->Initiate(Observation{}, ctx), Observation{}, ctx).in_gate);
}

TEST(Fuser, StateHoldsOneStatePerChildAndClonesDeeply) {
  int c = 0;
  auto fuser = MakeKinematicVisualFuser(
      std::make_unique<FixedComparator>("kin", Score{}, &c),
      std::make_unique<SsdComparator>());
  auto st = fuser->Initiate(WithChip(RandomChip(4)), FrameContext{});
  const auto& fs = static_cast<const FusedState&>(*st);
  ASSERT_EQ(fs.children.size(), 2u);
  auto cl = st->Clone();
  const auto& fc = static_cast<const FusedState&>(*cl);
  EXPECT_NE(fc.children[1].get(), fs.children[1].get());
  EXPECT_EQ(static_cast<const SsdState&>(*fc.children[1]).gallery.size(), 1u);
}

TEST(Fuser, RejectsBadChildren) {
  std::vector<SimilarityFuser::Child> none;
  EXPECT_THROW(SimilarityFuser{std::move(none)}, std::invalid_argument);
  int c = 0;
  std::vector<SimilarityFuser::Child> neg;
  neg.push_back({std::make_unique<FixedComparator>("k", Score{}, &c), -1, true});
  EXPECT_THROW(SimilarityFuser{std::move(neg)}, std::invalid_argument);
}

}  // namespace
}  // namespace skytrack::tracker
