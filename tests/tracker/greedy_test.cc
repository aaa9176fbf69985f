// Greedy associator on hand-made detections.
#include "tracker/greedy.h"

#include <map>
#include <set>

#include <gtest/gtest.h>

#include "tracker/pixel_ekf.h"

namespace skytrack::tracker {
namespace {

FrameInput Frame(int f, const std::vector<BoundingBox>& boxes, double fps = 30) {
  FrameInput in;
  in.context.frame = f;
  in.context.t_s = (f - 1) / fps;
  in.context.dt_s = 1 / fps;
  in.context.image_width_px = 640;
  in.context.image_height_px = 480;
  for (const BoundingBox& b : boxes) {
    Observation o;
    o.detection.frame = f;
    o.detection.box = b;
    o.detection.score = 0.8;
    in.observations.push_back(o);
  }
  return in;
}

std::unique_ptr<Associator> Greedy(GreedyOptions opt = {}) {
  return MakeGreedyAssociator(opt, std::make_unique<PixelEkfComparator>());
}

// id of the output row on `frame` nearest to x.
int IdAt(const std::vector<TrackBox>& rows, int frame, double x) {
  int id = -1;
  double best = 1e9;
  for (const TrackBox& r : rows)
    if (r.frame == frame && std::fabs(r.box.x_px - x) < best) {
      best = std::fabs(r.box.x_px - x);
      id = r.id;
    }
  return id;
}

TEST(Greedy, TwoSeparateTargetsKeepTheirIdsAndASingleClutterDetectionIsDropped) {
  auto g = Greedy();
  for (int f = 1; f <= 30; ++f) {
    std::vector<BoundingBox> boxes = {{100.0 + 2 * f, 100, 20, 40}, {400.0 - 2 * f, 300, 20, 40}};
    if (f == 12) boxes.push_back({600, 20, 10, 10});  // clutter, seen once
    g->ProcessFrame(Frame(f, boxes));
  }
  const auto rows = g->Finish();
  EXPECT_EQ(rows.size(), 60u);
  std::set<int> ids_a, ids_b;
  for (int f = 1; f <= 30; ++f) {
    ids_a.insert(IdAt(rows, f, 100.0 + 2 * f));
    ids_b.insert(IdAt(rows, f, 400.0 - 2 * f));
  }
  ASSERT_EQ(ids_a.size(), 1u);
  ASSERT_EQ(ids_b.size(), 1u);
  EXPECT_EQ(*ids_a.begin(), 1);  // ids in order of creation
  EXPECT_EQ(*ids_b.begin(), 2);
  const auto stats = g->Stats();
  EXPECT_EQ(stats.at("tracks_started"), 3);
  EXPECT_EQ(stats.at("tracks_output"), 2);
  EXPECT_EQ(stats.at("frames"), 30);
  // Rows sorted by frame then id; boxes are the detections'.
  for (size_t i = 1; i < rows.size(); ++i)
    EXPECT_TRUE(rows[i - 1].frame < rows[i].frame ||
                (rows[i - 1].frame == rows[i].frame && rows[i - 1].id < rows[i].id));
  EXPECT_DOUBLE_EQ(rows[0].box.x_px, 102);
  EXPECT_DOUBLE_EQ(rows[0].confidence, 0.8);
}

TEST(Greedy, AShortGapIsBridgedAndALongGapEndsTheTrack) {
  GreedyOptions opt;
  opt.max_misses = 5;
  auto g = Greedy(opt);
  int f = 1;
  auto at = [](int frame) { return BoundingBox{100.0 + 3 * frame, 200, 20, 40}; };
  for (; f <= 10; ++f) g->ProcessFrame(Frame(f, {at(f)}));
  for (; f <= 15; ++f) g->ProcessFrame(Frame(f, {}));  // 5 misses: survives
  for (; f <= 25; ++f) g->ProcessFrame(Frame(f, {at(f)}));
  for (; f <= 31; ++f) g->ProcessFrame(Frame(f, {}));  // 6 misses: ended
  for (; f <= 40; ++f) g->ProcessFrame(Frame(f, {at(f)}));
  const auto rows = g->Finish();
  EXPECT_EQ(IdAt(rows, 1, at(1).x_px), IdAt(rows, 25, at(25).x_px));
  EXPECT_NE(IdAt(rows, 25, at(25).x_px), IdAt(rows, 32, at(32).x_px));
  EXPECT_EQ(g->Stats().at("tracks_output"), 2);
  for (const TrackBox& r : rows) EXPECT_FALSE(r.frame > 10 && r.frame <= 15);
}

TEST(Greedy, PredictedBoxesFillBridgedGapsOnlyWhenAskedFor) {
  GreedyOptions opt;
  opt.output_predicted_on_miss = true;
  auto g = Greedy(opt);
  for (int f = 1; f <= 20; ++f) {
    if (f >= 8 && f <= 10) {
      g->ProcessFrame(Frame(f, {}));
    } else {
      g->ProcessFrame(Frame(f, {{100.0 + 3 * f, 200, 20, 40}}));
    }
  }
  const auto rows = g->Finish();
  ASSERT_EQ(rows.size(), 20u);
  for (const TrackBox& r : rows) {
    EXPECT_EQ(r.id, 1);
    if (r.frame >= 8 && r.frame <= 10) {
      EXPECT_NEAR(r.box.x_px, 100.0 + 3 * r.frame, 1.5);
      EXPECT_EQ(r.confidence, 0.0);
    }
  }
}

TEST(Greedy, TheBestScoringPairWinsAConflict) {
  auto g = Greedy();
  // Two close tracks; then a detection between both (in both gates, listed first) and one right
  // on track 1: track 1 takes its exact match, track 2 the one between.
  for (int f = 1; f <= 10; ++f)
    g->ProcessFrame(Frame(f, {{100, 100, 20, 40}, {112, 100, 20, 40}}));
  g->ProcessFrame(Frame(11, {{106, 100, 20, 40}, {100, 100, 20, 40}}));
  const auto rows = g->Finish();
  EXPECT_EQ(IdAt(rows, 11, 100), IdAt(rows, 10, 100));
  EXPECT_EQ(IdAt(rows, 11, 106), IdAt(rows, 10, 112));
  EXPECT_EQ(g->Stats().at("tracks_started"), 2);
}

TEST(Greedy, MinHitsDropsShortTracksAndOptionsAreChecked) {
  GreedyOptions opt;
  opt.min_hits = 5;
  auto g = Greedy(opt);
  for (int f = 1; f <= 4; ++f) g->ProcessFrame(Frame(f, {{100, 100, 20, 40}}));
  EXPECT_TRUE(g->Finish().empty());
  GreedyOptions bad;
  bad.max_misses = -1;
  EXPECT_THROW(Greedy(bad), std::invalid_argument);
  EXPECT_THROW(MakeGreedyAssociator(GreedyOptions{}, nullptr), std::invalid_argument);
}

}  // namespace
}  // namespace skytrack::tracker

namespace skytrack::tracker {
namespace {

// What the closed loop's controller reads each frame (Associator::ConfirmedTracks): a track
// appears once it has min_hits detections, with its detection's box; on a missed frame its
// predicted box with confidence 0; the query changes nothing of the output.
TEST(Greedy, ConfirmedTracksAreKnownOnEachFrameAndTheQueryChangesNothing) {
  auto queried = Greedy(), plain = Greedy();
  for (int f = 1; f <= 12; ++f) {
    std::vector<BoundingBox> boxes;
    if (f != 8) boxes.push_back({100.0 + 2 * f, 100, 20, 40});
    queried->ProcessFrame(Frame(f, boxes));
    plain->ProcessFrame(Frame(f, boxes));
    const std::vector<TrackBox> now = queried->ConfirmedTracks();
    if (f < 3) {
      EXPECT_TRUE(now.empty()) << f;
      continue;
    }
    ASSERT_EQ(now.size(), 1u) << f;
    EXPECT_EQ(now[0].frame, f);
    EXPECT_EQ(now[0].id, 1);
    if (f == 8) {
      EXPECT_EQ(now[0].confidence, 0.0);
      EXPECT_NEAR(now[0].box.x_px, 116, 1.0);  // predicted
    } else {
      EXPECT_DOUBLE_EQ(now[0].box.x_px, 100.0 + 2 * f);
      EXPECT_DOUBLE_EQ(now[0].confidence, 0.8);
    }
  }
  const auto a = queried->Finish(), b = plain->Finish();
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) EXPECT_EQ(a[i].box.x_px, b[i].box.x_px);
}

}  // namespace
}  // namespace skytrack::tracker
