// HOTA, CLEAR and identity metrics on small hand-computed cases; TrackEval's subtle rules.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "core/error.h"
#include "eval/evaluate.h"
#include "tests/eval/test_util.h"

namespace skytrack::eval {
namespace {

using testing::Evaluate;
using testing::Gt;
using testing::Tr;

// One gt over 4 frames, boxes exact, tracker id 1 in frames 1-2 and id 2 in frames 3-4.
SequenceMetrics IdSwitchCase() {
  return Evaluate({Gt(1, 1, 0), Gt(2, 1, 0), Gt(3, 1, 0), Gt(4, 1, 0)},
                  {Tr(1, 1, 0, 1.0), Tr(2, 1, 0, 1.0), Tr(3, 2, 0, 1.0), Tr(4, 2, 0, 1.0)});
}

TEST(Hota, PerfectTrackingScoresOne) {
  const auto m = Evaluate({Gt(1, 1, 0), Gt(2, 1, 0), Gt(1, 2, 100), Gt(2, 2, 100)},
                          {Tr(1, 5, 0, 1.0), Tr(2, 5, 0, 1.0), Tr(1, 6, 100, 1.0), Tr(2, 6, 100, 1.0)});
  EXPECT_DOUBLE_EQ(m.hota.HOTA(), 1.0);
  EXPECT_DOUBLE_EQ(m.hota.DetA(), 1.0);
  EXPECT_DOUBLE_EQ(m.hota.AssA(), 1.0);
  EXPECT_DOUBLE_EQ(m.hota.LocA(), 1.0);
}

TEST(Hota, IdSwitchHalvesAssociationAccuracy) {
  // Each id pair has 2 matches out of |g| + |t| - 2 = 4 + 2 - 2: A = 1/2 per TP; AssRe 1/2,
  // AssPr 1; detection is perfect, so HOTA = sqrt(1 * 1/2).
  const auto m = IdSwitchCase();
  EXPECT_DOUBLE_EQ(m.hota.DetA(), 1.0);
  EXPECT_DOUBLE_EQ(m.hota.AssA(), 0.5);
  EXPECT_DOUBLE_EQ(m.hota.AssRe(), 0.5);
  EXPECT_DOUBLE_EQ(m.hota.AssPr(), 1.0);
  EXPECT_NEAR(m.hota.HOTA(), std::sqrt(0.5), 1e-15);
}

TEST(Hota, ThresholdsPerAlphaAndLocAIsOneWithoutMatches) {
  // A single match of IoU 0.6: TP for alpha <= 0.6 (12 alphas: 0.05..0.60), FN + FP above.
  const auto m = Evaluate({Gt(1, 1, 0)}, {Tr(1, 1, 0, 0.6)});
  for (int a = 0; a < kNumAlphas; ++a) {
    const bool matched = a < 12;
    EXPECT_EQ(m.hota.tp[a], matched ? 1 : 0) << "alpha index " << a;
    EXPECT_EQ(m.hota.fn[a], matched ? 0 : 1);
    EXPECT_DOUBLE_EQ(m.hota.loc_a[a], matched ? 0.6 : 1.0);
  }
  EXPECT_NEAR(m.hota.DetA(), 12.0 / 19.0, 1e-15);
}

TEST(Hota, AlphasAreTrackEvalsArange) {
  const auto a = HotaAlphas();
  EXPECT_EQ(a[0], 0.05);
  EXPECT_EQ(a[2], 0.05 + 2 * 0.05);  // 0.15000000000000002, not 0.15
  EXPECT_NEAR(a[18], 0.95, 1e-15);
}

TEST(Clear, IdSwitchCountsOnceAndLowersMota) {
  const auto m = IdSwitchCase();
  EXPECT_EQ(m.clear.tp, 4);
  EXPECT_EQ(m.clear.idsw, 1);
  EXPECT_EQ(m.clear.frag, 0);
  EXPECT_DOUBLE_EQ(m.clear.mota, 0.75);
  EXPECT_DOUBLE_EQ(m.clear.moda, 1.0);
  EXPECT_EQ(m.clear.mt, 1);
}

TEST(Clear, PreviousMatchIsKeptOverAHigherIou) {
  // Frame 2: tracker 1 (IoU 0.6) continues the match, tracker 2 (IoU 0.9) is a false positive.
  const auto m = Evaluate({Gt(1, 1, 0), Gt(2, 1, 0)},
                          {Tr(1, 1, 0, 1.0), Tr(2, 1, 0, 0.6), Tr(2, 2, 0, 0.9)});
  EXPECT_EQ(m.clear.idsw, 0);
  EXPECT_EQ(m.clear.fp, 1);
  EXPECT_DOUBLE_EQ(m.clear.motp, (1.0 + 0.6) / 2);
}

TEST(Clear, FrameWithoutTrackerBoxesLeavesTheMatchStateAlone) {
  // Frame 2 has no tracker rows at all: in frame 3 tracker 1 still counts as the previous match
  // (so it wins over tracker 2 with a higher IoU) and no fragmentation is counted.
  const auto m = Evaluate({Gt(1, 1, 0), Gt(2, 1, 0), Gt(3, 1, 0)},
                          {Tr(1, 1, 0, 1.0), Tr(3, 1, 0, 0.6), Tr(3, 2, 0, 0.9)});
  EXPECT_EQ(m.clear.idsw, 0);
  EXPECT_EQ(m.clear.frag, 0);
  EXPECT_EQ(m.clear.fn, 1);
}

TEST(Clear, UnmatchedTrackerBoxBreaksTheRun) {
  // Frame 2 has a tracker box that misses the gt (IoU 0.4): the run restarts in frame 3 (Frag 1),
  // and the higher-IoU tracker 2 now wins, which is an IDSW.
  const auto m = Evaluate({Gt(1, 1, 0), Gt(2, 1, 0), Gt(3, 1, 0)},
                          {Tr(1, 1, 0, 1.0), Tr(2, 1, 0, 0.4), Tr(3, 1, 0, 0.6), Tr(3, 2, 0, 0.9)});
  EXPECT_EQ(m.clear.frag, 1);
  EXPECT_EQ(m.clear.idsw, 1);
}

TEST(Clear, MostlyTrackedIsStrictlyAboveEightyPercent) {
  // Four gts over 5 frames, tracked in 5, 4, 1 and 0 frames: ratios 1, 0.8, 0.2, 0.
  std::vector<GroundTruthBox> gt;
  std::vector<TrackBox> tr;
  const int tracked[] = {5, 4, 1, 0};
  for (int g = 0; g < 4; ++g)
    for (int f = 1; f <= 5; ++f) {
      gt.push_back(Gt(f, g + 1, 100.0 * g));
      if (f <= tracked[g]) tr.push_back(Tr(f, g + 1, 100.0 * g, 1.0));
    }
  const auto m = Evaluate(gt, tr);
  EXPECT_EQ(m.clear.mt, 1);
  EXPECT_EQ(m.clear.pt, 2);
  EXPECT_EQ(m.clear.ml, 1);
}

TEST(Identity, GlobalAssignmentOfIds) {
  // gt 1 is followed by tracker 1 (2 frames) then tracker 2 (2 frames): IDTP 2, IDFN 2, IDFP 2.
  const auto m = IdSwitchCase();
  EXPECT_EQ(m.identity.idtp, 2);
  EXPECT_EQ(m.identity.idfn, 2);
  EXPECT_EQ(m.identity.idfp, 2);
  EXPECT_DOUBLE_EQ(m.identity.idf1, 0.5);
}

TEST(Identity, PrefersTheAssignmentWithMostSharedFrames) {
  // Tracker 7 covers gt 1 for 3 frames and gt 2 for 1 frame; tracker 8 covers gt 2 for 2 frames.
  // Best: 7 -> 1 (3) and 8 -> 2 (2): IDTP 5 of 8 gt rows and 6 tracker rows.
  std::vector<GroundTruthBox> gt;
  for (int f = 1; f <= 4; ++f) {
    gt.push_back(Gt(f, 1, 0));
    gt.push_back(Gt(f, 2, 100));
  }
  const auto m = Evaluate(gt, {Tr(1, 7, 0, 1.0), Tr(2, 7, 0, 1.0), Tr(3, 7, 0, 1.0), Tr(4, 7, 100, 1.0),
                               Tr(1, 8, 100, 1.0), Tr(2, 8, 100, 1.0)});
  EXPECT_EQ(m.identity.idtp, 5);
  EXPECT_EQ(m.identity.idfn, 3);
  EXPECT_EQ(m.identity.idfp, 1);
}

TEST(EmptyTracker, AllMisses) {
  const auto m = Evaluate({Gt(1, 1, 0), Gt(2, 1, 0), Gt(2, 2, 100)}, {});
  EXPECT_EQ(m.clear.fn, 3);
  EXPECT_EQ(m.clear.tp, 0);
  EXPECT_EQ(m.clear.ml, 2);
  EXPECT_EQ(m.hota.HOTA(), 0.0);
  EXPECT_EQ(m.hota.LocA(), 1.0);
  EXPECT_EQ(m.identity.idfn, 3);
  EXPECT_EQ(m.identity.idf1, 0.0);
  EXPECT_EQ(m.eao.eao_ouid, 0.0);
  EXPECT_EQ(m.eao.curve_auid, (std::vector<double>{0.0, 0.0}));
}

TEST(NonTargets, RowsAndTheTrackerBoxesOnThemAreDropped) {
  // gt 2 is not a target (consider 0). Tracker 9 sits on it (IoU 0.9): dropped, not an FP.
  // Tracker 10 touches it with IoU 0.3 only: kept, an FP.
  const auto m = Evaluate({Gt(1, 1, 0), Gt(1, 2, 100, false)},
                          {Tr(1, 5, 0, 1.0), Tr(1, 9, 100, 0.9), Tr(1, 10, 100, 0.3)});
  EXPECT_EQ(m.num_gt_dets, 1);
  EXPECT_EQ(m.clear.tp, 1);
  EXPECT_EQ(m.clear.fp, 1);
  EXPECT_EQ(m.clear.fn, 0);
}

TEST(InputRules, SparseFrameNumbersCostNothing) {
  // Two frames far apart: only frames with rows are stored; the match state carries across.
  const auto m = Evaluate({Gt(1, 1, 0), Gt(2000000000, 1, 0)},
                          {Tr(1, 4, 0, 1.0), Tr(2000000000, 4, 0, 1.0)});
  EXPECT_EQ(m.num_frames, 2000000000);
  EXPECT_EQ(m.clear.tp, 2);
  EXPECT_EQ(m.clear.frag, 0);
  EXPECT_DOUBLE_EQ(m.hota.HOTA(), 1.0);
}

TEST(InputRules, RepeatedIdWithinAFrameIsAnInputError) {
  try {
    Evaluate({Gt(1, 1, 0)}, {Tr(1, 3, 0, 1.0), Tr(1, 3, 50, 1.0)});
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "tracks.txt: error: frame 1: id 3 appears more than once in the frame "
                           "(ids must be unique per frame)");
  }
}

TEST(InputRules, RowsBuiltInCodeAreCheckedLikeFileRows) {
  TrackBox bad = Tr(3, 8, 0, 1.0);
  bad.box.w_px = std::nan("");
  try {
    Evaluate({Gt(1, 1, 0)}, {bad});
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "tracks.txt: error: frame 3: id 8: box coordinates must be finite");
  }
  GroundTruthBox neg = Gt(2, 5, 0);
  neg.box.h_px = -1;
  EXPECT_THROW(Evaluate({neg}, {}), InputError);
}

TEST(Combine, CountsAreSummedAndEaoPoolsTracks) {
  const auto a = IdSwitchCase();
  const auto b = Evaluate({Gt(1, 1, 0), Gt(2, 1, 0)}, {Tr(1, 1, 0, 1.0), Tr(2, 1, 0, 1.0)});
  const auto all = CombineSequences({a, b});
  EXPECT_EQ(all.clear.tp, 6);
  EXPECT_EQ(all.clear.idsw, 1);
  EXPECT_DOUBLE_EQ(all.clear.mota, 5.0 / 6.0);
  EXPECT_EQ(all.identity.idtp, 4);
  // HOTA: 6 TPs, AssA weighted by TP: (4 * 0.5 + 2 * 1) / 6.
  EXPECT_DOUBLE_EQ(all.hota.AssA(), 4.0 / 6.0);
  EXPECT_EQ(all.eao_credits.size(), 2u);
  EXPECT_EQ(all.eao.n_hi, 3);  // lengths {4, 2}: [2, 3], see eao_test.cc
}

TEST(Json, HoldsEveryMetricUnderItsPublicName) {
  const auto j = MetricsToJson(IdSwitchCase());
  for (const char* k : {"HOTA", "DetA", "AssA", "LocA", "DetRe", "DetPr", "AssRe", "AssPr", "MOTA", "MOTP",
                        "MODA", "TP", "FN", "FP", "IDSW", "Frag", "MT", "PT", "ML", "IDF1", "IDP", "IDR",
                        "IDTP", "IDFN", "IDFP", "EAO_oUID", "EAO_aUID", "EAO_interval", "EAO_curve_oUID",
                        "EAO_curve_aUID"})
    EXPECT_TRUE(j.contains(k)) << k;
  EXPECT_EQ(j["IDSW"].get<int>(), 1);
  EXPECT_EQ(j["EAO_interval"], nlohmann::json::array({1, 4}));
  EXPECT_EQ(j["EAO_curve_oUID"].size(), 4u);
  EXPECT_EQ(j["HOTA_per_alpha"].size(), 19u);
}

}  // namespace
}  // namespace skytrack::eval
