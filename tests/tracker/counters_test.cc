// The counters' one merge rule (tracker/counters.h) and the names both associators report for
// the shared gate-and-score step and the comparator's health.
#include "tracker/counters.h"

#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "tracker/greedy.h"
#include "tracker/mht/mht.h"
#include "tracker/pixel_ekf.h"

namespace skytrack::tracker {
namespace {

using Counters = std::map<std::string, double>;

// The pixel EKF, reporting a fixed health and fixed extra counters.
class ReportingEkf final : public SignatureComparator {
 public:
  ReportingEkf(NumericalHealth health, std::map<std::string, double> counters)
      : health_(health), counters_(std::move(counters)) {}
  std::string name() const override { return ekf_.name(); }
  std::unique_ptr<SignatureState> Initiate(const Observation& o,
                                           const FrameContext& f) const override {
    return ekf_.Initiate(o, f);
  }
  void Predict(SignatureState& s, const FrameContext& f) const override { ekf_.Predict(s, f); }
  Score Compare(const SignatureState& s, const Observation& o,
                const FrameContext& f) const override {
    return ekf_.Compare(s, o, f);
  }
  std::unique_ptr<SignatureState> Update(const SignatureState& p, const Observation& o,
                                         const FrameContext& f) const override {
    return ekf_.Update(p, o, f);
  }
  NumericalHealth health() const override { return health_; }
  std::map<std::string, double> Counters() const override { return counters_; }

 private:
  PixelEkfComparator ekf_;
  NumericalHealth health_;
  std::map<std::string, double> counters_;
};

FrameInput Frame(int f, const std::vector<double>& xs) {
  FrameInput in;
  in.context.frame = f;
  in.context.t_s = (f - 1) / 30.0;
  in.context.dt_s = 1 / 30.0;
  in.context.image_width_px = 640;
  in.context.image_height_px = 480;
  for (double x : xs) {
    Observation o;
    o.detection.frame = f;
    o.detection.box = {x, 100, 20, 40};
    o.detection.score = 0.8;
    in.observations.push_back(o);
  }
  return in;
}

std::map<std::string, double> RunAndStats(Associator* a) {
  for (int f = 1; f <= 10; ++f) a->ProcessFrame(Frame(f, {100.0 + 2 * f, 400.0 - 2 * f}));
  a->Finish();
  return a->Stats();
}

TEST(MergeCounters, AddsDisjointNamesAndThrowsOnANameReportedTwice) {
  std::map<std::string, double> into = {{"frames", 3}};
  MergeCounters({{"ssd_no_chip", 1}}, &into);
  EXPECT_EQ(into, (std::map<std::string, double>{{"frames", 3}, {"ssd_no_chip", 1}}));
  try {
    MergeCounters({{"a", 1}, {"frames", 7}}, &into);
    FAIL() << "no throw";
  } catch (const std::logic_error& e) {
    EXPECT_STREQ(e.what(), "counter reported twice: frames");
  }
  EXPECT_EQ(into.at("frames"), 3) << "never overwritten";
}

TEST(ScoringCounters, NamesTheStepsCountersAndTheComparatorsHealthInFull) {
  const ReportingEkf c({4, 5}, {{"ssd_no_chip", 6}});
  HypothesiserCounters step;
  step.compare_calls = 1;
  step.compare_skipped = 2;
  step.non_finite_scores = 3;
  EXPECT_EQ(ScoringCounters(step, c),
            (std::map<std::string, double>{{"compare_calls", 1},
                                           {"compare_skipped", 2},
                                           {"non_finite_scores", 3},
                                           {"non_positive_definite", 4},
                                           {"non_finite", 5},
                                           {"ssd_no_chip", 6}}));
}

TEST(ScoringCounters, GreedyAndMhtReportTheSameNamesForTheSharedStepAndTheHealth) {
  const NumericalHealth health{4, 5};
  auto greedy = MakeGreedyAssociator({}, std::make_unique<ReportingEkf>(health, Counters{}));
  auto mht = mht::MakeMhtAssociator({}, std::make_unique<ReportingEkf>(health, Counters{}));
  const auto g = RunAndStats(greedy.get());
  const auto m = RunAndStats(mht.get());
  for (const char* key : {"compare_calls", "compare_skipped", "non_finite_scores",
                          "non_positive_definite", "non_finite"}) {
    EXPECT_EQ(g.count(key), 1u) << "greedy: " << key;
    EXPECT_EQ(m.count(key), 1u) << "mht: " << key;
  }
  EXPECT_EQ(g.at("non_positive_definite"), 4);
  EXPECT_EQ(m.at("non_positive_definite"), 4);
  EXPECT_EQ(g.at("non_finite"), 5);
  EXPECT_EQ(m.at("non_finite"), 5);
  EXPECT_GT(g.at("compare_calls"), 0);
  EXPECT_GT(m.at("compare_calls"), 0);
  for (const char* old : {"ekf_non_pd", "ekf_non_finite", "solver_ms_total", "solver_ms_max"}) {
    EXPECT_EQ(g.count(old) + m.count(old), 0u) << old;
  }
  EXPECT_EQ(m.count("solver_time_total_ms"), 1u);
  EXPECT_EQ(m.count("solver_time_max_ms"), 1u);
}

TEST(ScoringCounters, AComparatorCounterNamedLikeAnAssociatorCounterIsALogicError) {
  for (bool use_mht : {false, true}) {
    auto c = std::make_unique<ReportingEkf>(NumericalHealth{}, Counters{{"frames", 1}});
    std::unique_ptr<Associator> a = use_mht ? mht::MakeMhtAssociator({}, std::move(c))
                                            : MakeGreedyAssociator({}, std::move(c));
    try {
      RunAndStats(a.get());
      FAIL() << "no throw, mht " << use_mht;
    } catch (const std::logic_error& e) {
      EXPECT_STREQ(e.what(), "counter reported twice: frames") << use_mht;
    }
  }
}

}  // namespace
}  // namespace skytrack::tracker
