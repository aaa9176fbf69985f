// The per-event scorecard on constructed gt and track files: identity kept, switched (two
// entities swapping tracks across an overlap), lost, the look-back / look-ahead edges, false
// tracks, events without entities, the aggregation per kind and per bin, pooling.
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <vector>

#include "eval/clear.h"
#include "eval/evaluate.h"
#include "eval/scorecard.h"
#include "eval/sequence.h"
#include "tests/eval/test_util.h"

namespace skytrack::eval {
namespace {

using testing::Gt;
using testing::Tr;

EventRecord Event(EventKind kind, int first, int last, std::vector<int> entities,
                  std::vector<std::pair<std::string, std::string>> params = {}) {
  EventRecord e;
  e.kind = kind;
  e.first_frame = first;
  e.last_frame = last;
  e.entities = std::move(entities);
  e.params = std::move(params);
  return e;
}

// gt id `id` at x0 in frames first..last.
void AddGt(std::vector<GroundTruthBox>* gt, int id, double x0, int first, int last) {
  for (int f = first; f <= last; ++f) gt->push_back(Gt(f, id, x0));
}

// Track `id` exactly on the box at x0 in frames first..last.
void AddTr(std::vector<TrackBox>* tr, int id, double x0, int first, int last) {
  for (int f = first; f <= last; ++f) tr->push_back(Tr(f, id, x0, 1.0));
}

Scorecard Score(const std::vector<GroundTruthBox>& gt, const std::vector<TrackBox>& tr,
                const std::vector<EventRecord>& events, ScorecardOptions options = {}) {
  SequenceInput in;
  in.name = "case";
  in.gt = gt;
  in.tracks = tr;
  return ComputeScorecard(in, events, options);
}

// One entity in frames 1-10, no detections (hence no track rows) in the gap 4-6.
std::vector<GroundTruthBox> OneEntity() {
  std::vector<GroundTruthBox> gt;
  AddGt(&gt, 1, 0, 1, 10);
  return gt;
}

TEST(Scorecard, SameTrackBeforeAndAfterAGapIsKept) {
  std::vector<TrackBox> tr;
  AddTr(&tr, 7, 0, 1, 3);
  AddTr(&tr, 7, 0, 7, 10);
  const Scorecard card = Score(OneEntity(), tr, {Event(EventKind::kDetectionGap, 4, 6, {1})});
  ASSERT_EQ(card.events.size(), 1u);
  const EventScore& e = card.events[0];
  EXPECT_EQ(e.window_first_frame, 4);
  EXPECT_EQ(e.window_last_frame, 16);  // last_frame + look-ahead 10
  ASSERT_EQ(e.entities.size(), 1u);
  const EntityOutcome& o = e.entities[0];
  EXPECT_EQ(o.gt_id, 1);
  EXPECT_EQ(o.outcome, IdentityOutcome::kKept);
  EXPECT_EQ(o.before_frame, 3);
  EXPECT_EQ(o.before_track, 7);
  EXPECT_EQ(o.after_frame, 7);
  EXPECT_EQ(o.after_track, 7);
  EXPECT_EQ(o.reacquire_delay_frames, 0);  // tracked in the first frame after the event
  EXPECT_EQ(o.event_frames_present, 3);
  EXPECT_EQ(o.event_frames_tracked, 0);
  EXPECT_EQ(o.id_switches, 0);
  EXPECT_EQ(e.new_tracks, 0);
  EXPECT_EQ(e.new_false_tracks, 0);
}

TEST(Scorecard, ANewTrackAfterTheGapIsASwitchAndCountsItsIdSwitch) {
  std::vector<TrackBox> tr;
  AddTr(&tr, 7, 0, 1, 3);
  AddTr(&tr, 8, 0, 8, 10);
  const Scorecard card = Score(OneEntity(), tr, {Event(EventKind::kDetectionGap, 4, 6, {1})});
  const EventScore& e = card.events[0];
  const EntityOutcome& o = e.entities[0];
  EXPECT_EQ(o.outcome, IdentityOutcome::kSwitched);
  EXPECT_EQ(o.before_track, 7);
  EXPECT_EQ(o.after_frame, 8);
  EXPECT_EQ(o.after_track, 8);
  EXPECT_EQ(o.reacquire_delay_frames, 1);
  EXPECT_EQ(o.id_switches, 1);
  EXPECT_EQ(e.id_switches, 1);
  EXPECT_EQ(e.new_tracks, 1);        // track 8 starts in the window
  EXPECT_EQ(e.new_false_tracks, 0);  // and follows the entity
}

TEST(Scorecard, NoMatchWithinTheLookAheadIsLostAndAFalseTrackIsCounted) {
  std::vector<TrackBox> tr;
  AddTr(&tr, 7, 0, 1, 3);
  AddTr(&tr, 9, 500, 5, 6);  // on nothing: a false track born in the window
  AddTr(&tr, 7, 0, 10, 10);  // back, but after a look-ahead of 3
  ScorecardOptions opt;
  opt.look_ahead_frames = 3;
  const Scorecard card = Score(OneEntity(), tr, {Event(EventKind::kDetectionGap, 4, 6, {1})}, opt);
  const EventScore& e = card.events[0];
  EXPECT_EQ(e.window_last_frame, 9);
  EXPECT_EQ(e.entities[0].outcome, IdentityOutcome::kLost);
  EXPECT_EQ(e.entities[0].after_frame, 0);
  EXPECT_EQ(e.entities[0].reacquire_delay_frames, -1);
  EXPECT_EQ(e.new_tracks, 1);
  EXPECT_EQ(e.new_false_tracks, 1);
  // With a look-ahead of 4 the same track is found again, three frames late: kept.
  opt.look_ahead_frames = 4;
  const EntityOutcome o =
      Score(OneEntity(), tr, {Event(EventKind::kDetectionGap, 4, 6, {1})}, opt).events[0].entities[0];
  EXPECT_EQ(o.outcome, IdentityOutcome::kKept);
  EXPECT_EQ(o.after_frame, 10);
  EXPECT_EQ(o.reacquire_delay_frames, 3);
}

TEST(Scorecard, TwoEntitiesSwappingTracksAcrossAnOverlapAreBothSwitched) {
  std::vector<GroundTruthBox> gt;
  AddGt(&gt, 1, 0, 1, 10);
  AddGt(&gt, 2, 100, 1, 10);
  std::vector<TrackBox> tr;
  AddTr(&tr, 7, 0, 1, 4);
  AddTr(&tr, 8, 100, 1, 4);
  AddTr(&tr, 7, 100, 7, 10);  // 7 continues on entity 2
  AddTr(&tr, 8, 0, 7, 10);    // 8 on entity 1
  const Scorecard card =
      Score(gt, tr, {Event(EventKind::kOverlap, 5, 6, {1, 2}, {{"max_iou", "0.65"}})});
  const EventScore& e = card.events[0];
  ASSERT_EQ(e.entities.size(), 2u);
  EXPECT_EQ(e.entities[0].gt_id, 1);
  EXPECT_EQ(e.entities[0].outcome, IdentityOutcome::kSwitched);
  EXPECT_EQ(e.entities[0].before_track, 7);
  EXPECT_EQ(e.entities[0].after_track, 8);
  EXPECT_EQ(e.entities[1].gt_id, 2);
  EXPECT_EQ(e.entities[1].outcome, IdentityOutcome::kSwitched);
  EXPECT_EQ(e.entities[1].before_track, 8);
  EXPECT_EQ(e.entities[1].after_track, 7);
  EXPECT_EQ(e.id_switches, 2);
  EXPECT_EQ(e.new_tracks, 0);
  ASSERT_EQ(card.by_kind.size(), 1u);
  const OutcomeCounts& c = card.by_kind[0].second;
  EXPECT_EQ(c.events, 1);
  EXPECT_EQ(c.entities, 2);
  EXPECT_EQ(c.switched, 2);
  EXPECT_EQ(c.kept, 0);
  EXPECT_EQ(c.KeptRate(), 0.0);
  EXPECT_EQ(c.id_switches, 2);
}

TEST(Scorecard, ASwitchInTheRunUpIsNotTheEventsButIsCountedBeforeIt) {
  // Track 8 takes over at frame 5, one frame before the overlap's first frame: the outcome
  // compares the last match before the event (frame 5, track 8) with the first after: kept.
  std::vector<TrackBox> tr;
  AddTr(&tr, 7, 0, 1, 4);
  AddTr(&tr, 8, 0, 5, 10);
  const EntityOutcome o =
      Score(OneEntity(), tr, {Event(EventKind::kOverlap, 6, 7, {1})}).events[0].entities[0];
  EXPECT_EQ(o.outcome, IdentityOutcome::kKept);
  EXPECT_EQ(o.before_track, 8);
  EXPECT_EQ(o.id_switches, 0);
  EXPECT_EQ(o.id_switches_before, 1);
}

TEST(Scorecard, TheLookBackBoundsBeforeAndAnEntityThatLeavesIsNotJudged) {
  std::vector<GroundTruthBox> gt;
  AddGt(&gt, 1, 0, 1, 10);
  AddGt(&gt, 2, 100, 1, 6);  // leaves after the event
  std::vector<TrackBox> tr;
  AddTr(&tr, 7, 0, 1, 1);  // entity 1 matched only in frame 1
  AddTr(&tr, 7, 0, 7, 10);
  AddTr(&tr, 8, 100, 1, 4);
  ScorecardOptions opt;
  opt.look_back_frames = 2;  // before = frames 3-4
  const Scorecard card = Score(gt, tr, {Event(EventKind::kOcclusion, 5, 6, {1, 2})}, opt);
  const auto& o = card.events[0].entities;
  ASSERT_EQ(o.size(), 2u);
  EXPECT_EQ(o[0].outcome, IdentityOutcome::kNoBefore);
  EXPECT_EQ(o[0].before_frame, 0);
  EXPECT_EQ(o[0].after_frame, 7);  // still measured: tracked again right after
  EXPECT_EQ(o[0].reacquire_delay_frames, 0);
  EXPECT_EQ(o[1].outcome, IdentityOutcome::kNoAfter);
  EXPECT_EQ(o[1].before_frame, 4);
  EXPECT_EQ(o[1].before_track, 8);
  const OutcomeCounts& c = card.by_kind[0].second;
  EXPECT_EQ(c.Judged(), 0);
  EXPECT_TRUE(std::isnan(c.KeptRate()));
  EXPECT_EQ(c.no_before, 1);
  EXPECT_EQ(c.no_after, 1);
  EXPECT_EQ(c.reacquired, 1);
  EXPECT_EQ(c.MeanReacquireDelay(), 0.0);
}

TEST(Scorecard, AnEventWithoutEntitiesConcernsEveryTargetInItsWindow) {
  std::vector<GroundTruthBox> gt;
  AddGt(&gt, 1, 0, 1, 10);
  AddGt(&gt, 2, 100, 3, 8);
  AddGt(&gt, 3, 200, 40, 50);       // far outside the window
  gt.push_back(Gt(5, 4, 300, false));  // a non-target is never concerned
  std::vector<TrackBox> tr;
  AddTr(&tr, 7, 0, 1, 10);
  AddTr(&tr, 8, 100, 3, 8);
  const Scorecard card = Score(
      gt, tr, {Event(EventKind::kZoom, 5, 6, {}, {{"from_hfov_deg", "20"}, {"to_hfov_deg", "10"}})});
  const auto& o = card.events[0].entities;
  ASSERT_EQ(o.size(), 2u);
  EXPECT_EQ(o[0].gt_id, 1);
  EXPECT_EQ(o[0].outcome, IdentityOutcome::kKept);
  EXPECT_EQ(o[0].event_frames_tracked, 2);
  EXPECT_EQ(o[1].gt_id, 2);
  EXPECT_EQ(o[1].outcome, IdentityOutcome::kKept);
  // Listed ids that are not targets of the sequence are left out.
  const Scorecard listed = Score(gt, tr, {Event(EventKind::kDetectionGap, 5, 6, {4, 99})});
  EXPECT_TRUE(listed.events[0].entities.empty());
}

TEST(Scorecard, BinsByDurationAndByParameter) {
  std::vector<TrackBox> tr;
  AddTr(&tr, 7, 0, 1, 3);
  AddTr(&tr, 7, 0, 7, 10);
  const std::vector<EventRecord> events = {
      Event(EventKind::kDetectionGap, 4, 6, {1}),
      Event(EventKind::kZoom, 2, 3, {}, {{"from_hfov_deg", "20"}, {"to_hfov_deg", "10"}}),
      Event(EventKind::kZoom, 8, 9, {}, {{"from_hfov_deg", "10"}, {"to_hfov_deg", "30"}}),
  };
  const Scorecard card = Score(OneEntity(), tr, events);
  ASSERT_EQ(card.by_kind.size(), 2u);
  EXPECT_EQ(card.by_kind[0].first, EventKind::kDetectionGap);
  EXPECT_EQ(card.by_kind[1].first, EventKind::kZoom);
  EXPECT_EQ(card.by_kind[1].second.events, 2);
  const auto find = [&](EventKind k, const std::string& param, const std::string& label) -> const ScorecardBin* {
    for (const ScorecardBin& b : card.bins)
      if (b.kind == k && b.param == param && b.label == label) return &b;
    return nullptr;
  };
  const ScorecardBin* gap = find(EventKind::kDetectionGap, "duration_frames", "[2, 4)");
  ASSERT_NE(gap, nullptr);  // 3 frames
  EXPECT_EQ(gap->lo, 2);
  EXPECT_EQ(gap->hi, 4);
  EXPECT_EQ(gap->counts.kept, 1);
  EXPECT_EQ(gap->counts.KeptRate(), 1.0);
  // tan(10 deg) / tan(5 deg) = 2.015: zooming in about 2x; tan(15) / tan(5) = 3.06: out about 3x.
  const ScorecardBin* in2 = find(EventKind::kZoom, "zoom_factor", "[1.75, 2.5)");
  const ScorecardBin* out3 = find(EventKind::kZoom, "zoom_factor", "[2.5, 3.5)");
  ASSERT_NE(in2, nullptr);
  ASSERT_NE(out3, nullptr);
  EXPECT_EQ(in2->counts.events, 1);
  EXPECT_EQ(out3->counts.events, 1);
  const ScorecardBin* dir_in = find(EventKind::kZoom, "zoom_direction", "in");
  const ScorecardBin* dir_out = find(EventKind::kZoom, "zoom_direction", "out");
  ASSERT_NE(dir_in, nullptr);
  ASSERT_NE(dir_out, nullptr);
  EXPECT_TRUE(dir_in->categorical);
  // The zoom at frames 2-3 has no before (look-back frame 1 is matched: kept); 8-9 also kept.
  EXPECT_EQ(dir_in->counts.kept, 1);
  // Empty bins are left out.
  EXPECT_EQ(find(EventKind::kDetectionGap, "duration_frames", "< 2"), nullptr);
}

TEST(Scorecard, OpenEndedBinsAndUnreadableParametersAreLeftOut) {
  const Scorecard card = Score(OneEntity(), {},
                               {Event(EventKind::kOutOfView, 1, 100, {1}),
                                Event(EventKind::kOverlap, 2, 2, {1}, {{"max_iou", "high"}})});
  bool long_bin = false;
  for (const ScorecardBin& b : card.bins) {
    if (b.kind == EventKind::kOutOfView && b.label == ">= 64") {
      long_bin = true;
      EXPECT_EQ(b.lo, 64);
      EXPECT_TRUE(std::isinf(b.hi));
    }
    EXPECT_FALSE(b.kind == EventKind::kOverlap && b.param == "max_iou") << b.label;
  }
  EXPECT_TRUE(long_bin);
}

TEST(Scorecard, TheMatchingIsTheClearMatching) {
  // Two entities crossing with a second track id near each: every match the scorecard reads is
  // one of CLEAR's TPs and none is missing.
  std::vector<GroundTruthBox> gt;
  std::vector<TrackBox> tr;
  for (int f = 1; f <= 12; ++f) {
    gt.push_back(Gt(f, 1, 10.0 * f));
    gt.push_back(Gt(f, 2, 120.0 - 10.0 * f));
    tr.push_back(Tr(f, 1, 10.0 * f, f % 3 == 0 ? 0.4 : 0.9));
    tr.push_back(Tr(f, 2, 120.0 - 10.0 * f, 0.8));
    if (f % 4 == 0) tr.push_back(Tr(f, 3, 10.0 * f, 1.0));
  }
  const SequenceData seq = PrepareSequence("x", gt, tr, "gt", "tracks");
  ClearMatching matching;
  const ClearResult c = ComputeClear(seq, &matching);
  EXPECT_EQ(c.tp, ComputeClear(seq).tp);
  long matched = 0;
  for (const auto& frame : matching.tracker_of_gt)
    for (int t : frame) matched += t >= 0;
  EXPECT_EQ(matched, c.tp);
  long switches = 0;
  for (const EventScore& e : ComputeScorecard(seq, {Event(EventKind::kOverlap, 1, 1, {1, 2})},
                                              {0, 20}).events)
    switches += e.id_switches;
  EXPECT_EQ(switches, c.idsw);
}

TEST(Scorecard, PoolingConcatenatesEventsAndNeedsTheSameWindows) {
  std::vector<TrackBox> kept, switched;
  AddTr(&kept, 7, 0, 1, 3);
  AddTr(&kept, 7, 0, 7, 10);
  AddTr(&switched, 7, 0, 1, 3);
  AddTr(&switched, 8, 0, 7, 10);
  const std::vector<EventRecord> gap = {Event(EventKind::kDetectionGap, 4, 6, {1})};
  const Scorecard a = Score(OneEntity(), kept, gap), b = Score(OneEntity(), switched, gap);
  const Scorecard both = CombineScorecards({&a, &b});
  ASSERT_EQ(both.events.size(), 2u);
  ASSERT_EQ(both.by_kind.size(), 1u);
  EXPECT_EQ(both.by_kind[0].second.kept, 1);
  EXPECT_EQ(both.by_kind[0].second.switched, 1);
  EXPECT_EQ(both.by_kind[0].second.KeptRate(), 0.5);
  ScorecardOptions other;
  other.look_ahead_frames = 3;
  const Scorecard c = Score(OneEntity(), kept, gap, other);
  EXPECT_THROW(CombineScorecards({&a, &c}), std::invalid_argument);
}

TEST(Scorecard, OptionsOutOfRangeAreRefused) {
  ScorecardOptions o;
  o.look_back_frames = -1;
  std::string error;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_EQ(error, "look_back_frames: -1: must be in [0, 100000]");
  EXPECT_THROW(Score(OneEntity(), {}, {}, o), std::invalid_argument);
}

TEST(Scorecard, JsonHoldsEveryEventAndNullsWhatIsUndefined) {
  std::vector<TrackBox> tr;
  AddTr(&tr, 7, 0, 1, 3);
  const nlohmann::json j = ScorecardToJson(Score(OneEntity(), tr, {Event(EventKind::kDetectionGap, 4, 6, {1})}));
  EXPECT_EQ(j["look_back_frames"], 10);
  ASSERT_EQ(j["events"].size(), 1u);
  const auto& o = j["events"][0]["outcomes"][0];
  EXPECT_EQ(o["outcome"], "lost");
  EXPECT_EQ(o["before_frame"], 3);
  EXPECT_EQ(o["before_track"], 7);
  EXPECT_TRUE(o["after_frame"].is_null());
  EXPECT_TRUE(o["reacquire_delay_frames"].is_null());
  const auto& k = j["by_kind"]["detection_gap"];
  EXPECT_EQ(k["lost"], 1);
  EXPECT_EQ(k["kept_rate"], 0.0);
  EXPECT_TRUE(k["mean_reacquire_delay_frames"].is_null());
  EXPECT_EQ(j["bins"][0]["bin"], "[2, 4)");
}

}  // namespace
}  // namespace skytrack::eval
