// Track-oriented MHT on hand-made detections, with the real pixel EKF comparator.
#include "tracker/mht/mht.h"

#include <cmath>
#include <cstdint>
#include <map>
#include <tuple>
#include <random>
#include <set>
#include <vector>

#include <gtest/gtest.h>

#include "tracker/greedy.h"
#include "tracker/pixel_ekf.h"

namespace skytrack::tracker::mht {
namespace {

constexpr double kFps = 30.0;
constexpr int kWidth = 640, kHeight = 480;
// Claims about random clutter hold over this many seeded scenes (seeds 1..N), not one.
constexpr uint64_t kClutterSeeds = 50;

// One hand-made detection with the ground-truth target it came from (0 = clutter).
struct Det {
  BoundingBox box;
  int truth = 0;
};
using Scene = std::vector<std::vector<Det>>;  // per frame (index 0 = frame 1)

FrameInput MakeFrame(int frame, const std::vector<Det>& dets) {
  FrameInput in;
  in.context.frame = frame;
  in.context.t_s = (frame - 1) / kFps;
  in.context.dt_s = 1 / kFps;
  in.context.image_width_px = kWidth;
  in.context.image_height_px = kHeight;
  for (const Det& d : dets) {
    Observation o;
    o.detection.frame = frame;
    o.detection.box = d.box;
    in.observations.push_back(o);
  }
  return in;
}

std::vector<TrackBox> RunScene(Associator& a, const Scene& scene) {
  for (size_t f = 0; f < scene.size(); ++f) a.ProcessFrame(MakeFrame(static_cast<int>(f) + 1, scene[f]));
  return a.Finish();
}

std::unique_ptr<Associator> MakeMht(MhtOptions options = {}) {
  return MakeMhtAssociator(options, std::make_unique<PixelEkfComparator>());
}

BoundingBox Box(double cx, double cy, double w = 20, double h = 40) {
  return {cx - w / 2, cy - h / 2, w, h};
}

// Which truth each output row is (outputs are detection boxes, matched exactly).
int TruthOf(const Scene& scene, const TrackBox& row) {
  for (const Det& d : scene[row.frame - 1]) {
    if (d.box.x_px == row.box.x_px && d.box.y_px == row.box.y_px && d.box.w_px == row.box.w_px &&
        d.box.h_px == row.box.h_px) {
      return d.truth;
    }
  }
  return -1;
}

// truth -> set of output ids covering it, and id -> set of truths it covers.
struct IdMap {
  std::map<int, std::set<int>> ids_of_truth, truths_of_id;
  std::map<int, int> rows_of_truth;
};
IdMap MapIds(const Scene& scene, const std::vector<TrackBox>& rows) {
  IdMap m;
  for (const TrackBox& r : rows) {
    const int t = TruthOf(scene, r);
    m.ids_of_truth[t].insert(r.id);
    m.truths_of_id[r.id].insert(t);
    ++m.rows_of_truth[t];
  }
  return m;
}

// Two targets on straight lines whose boxes overlap most around frame 31 (centres 16 px apart
// vertically, boxes 40 px tall); small deterministic noise.
Scene CrossingScene(int frames = 60) {
  std::mt19937_64 rng(3);
  std::normal_distribution<double> noise(0.0, 0.7);
  Scene scene(frames);
  for (int f = 1; f <= frames; ++f) {
    const double s = f - 31;
    // One draw per statement: the evaluation order of a call's arguments is unspecified (gcc
    // and clang differ), so draws as arguments would make a different scene per compiler.
    const double n1x = noise(rng), n1y = noise(rng), n2x = noise(rng), n2y = noise(rng);
    scene[f - 1].push_back({Box(320 + 6 * s + n1x, 240 + 2 * s + n1y), 1});
    scene[f - 1].push_back({Box(320 - 6 * s + n2x, 256 + 2.5 * s + n2y), 2});
  }
  return scene;
}

// A clutter box anywhere in the image: centre uniform, width and height uniform in [10, 60] px,
// drawn in the order x, y, w, h (one statement each, the same on every compiler).
BoundingBox ClutterBox(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> x(0, kWidth), y(0, kHeight), size(10, 60);
  const double cx = x(rng);
  const double cy = y(rng);
  const double w = size(rng);
  const double h = size(rng);
  return Box(cx, cy, w, h);
}

TEST(Mht, ClutterBoxesAreDrawnInAFixedOrder) {
  std::mt19937_64 a(11), b(11);
  const BoundingBox box = ClutterBox(a);
  std::uniform_real_distribution<double> x(0, kWidth), y(0, kHeight), size(10, 60);
  const double cx = x(b), cy = y(b), w = size(b), h = size(b);
  EXPECT_EQ(box.cx_px(), Box(cx, cy, w, h).cx_px());
  EXPECT_EQ(box.w_px, w);
  EXPECT_EQ(box.h_px, h);
}

TEST(Mht, OptionsAreValidatedWithFieldValueAndRule) {
  MhtOptions o;
  std::string error;
  EXPECT_TRUE(o.IsValid(&error)) << error;
  o.n_scan = -1;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_EQ(error, "n_scan: -1: must be in [0, 15]");
  o = {};
  o.detection_probability = 1.0;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_EQ(error, "detection_probability: 1: must be in (0, 1)");
  o = {};
  o.min_detection_probability = 0.95;  // above detection_probability
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_EQ(error, "min_detection_probability, detection_probability: 0.95, 0.9: "
                   "min_detection_probability must be <= detection_probability");
  o = {};
  o.solver_budget_ms = -1;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_EQ(error, "solver_budget_ms: -1: must be in [0, 1000000000]");
  EXPECT_THROW(MakeMhtAssociator(o, std::make_unique<PixelEkfComparator>()), std::invalid_argument);
  EXPECT_THROW(MakeMhtAssociator(MhtOptions{}, nullptr), std::invalid_argument);
}

TEST(Mht, SingleTargetIsOneTrackWithEveryDetectionInFrameOrder) {
  Scene scene(30);
  for (int f = 1; f <= 30; ++f) scene[f - 1].push_back({Box(100 + 3 * f, 200 + f), 1});
  auto mht = MakeMht();
  const auto rows = RunScene(*mht, scene);
  ASSERT_EQ(rows.size(), 30u);
  for (int f = 1; f <= 30; ++f) {
    EXPECT_EQ(rows[f - 1].frame, f);
    EXPECT_EQ(rows[f - 1].id, rows[0].id);
    EXPECT_EQ(TruthOf(scene, rows[f - 1]), 1);
  }
  const auto stats = mht->Stats();
  EXPECT_EQ(stats.at("trees_confirmed"), 1);
  EXPECT_EQ(stats.at("mwis_fallbacks"), 0);
  EXPECT_GT(stats.at("hypotheses_max"), 1);
}

TEST(Mht, TwoCrossingTargetsKeepTheirIds) {
  const Scene scene = CrossingScene();
  auto mht = MakeMht();
  const IdMap m = MapIds(scene, RunScene(*mht, scene));
  ASSERT_EQ(m.ids_of_truth.count(-1), 0u);
  ASSERT_EQ(m.ids_of_truth.at(1).size(), 1u);
  ASSERT_EQ(m.ids_of_truth.at(2).size(), 1u);
  EXPECT_NE(*m.ids_of_truth.at(1).begin(), *m.ids_of_truth.at(2).begin());
  EXPECT_EQ(m.rows_of_truth.at(1), 60);
  EXPECT_EQ(m.rows_of_truth.at(2), 60);
  EXPECT_GT(mht->Stats().at("mwis_exact"), 0);
}

TEST(Mht, TenFrameGapIsBridgedWithTheSameId) {
  // Target 1 is unseen on frames 21..30 and returns on its constant-velocity path; target 2
  // (elsewhere) is seen throughout.
  Scene scene(50);
  for (int f = 1; f <= 50; ++f) {
    if (f <= 20 || f > 30) scene[f - 1].push_back({Box(100 + 4 * f, 150 + 1.5 * f), 1});
    scene[f - 1].push_back({Box(500 - 2 * f, 400), 2});
  }
  auto mht = MakeMht();
  const IdMap m = MapIds(scene, RunScene(*mht, scene));
  ASSERT_EQ(m.ids_of_truth.at(1).size(), 1u);
  EXPECT_EQ(m.rows_of_truth.at(1), 40);
  EXPECT_EQ(m.ids_of_truth.at(2).size(), 1u);
  EXPECT_EQ(m.truths_of_id.size(), 2u);
}

TEST(Mht, GapLongerThanTheMissLimitStartsANewId) {
  // The same scene with max_consecutive_misses 5 < 10: the returning target gets a new id.
  Scene scene(50);
  for (int f = 1; f <= 50; ++f) {
    if (f <= 20 || f > 30) scene[f - 1].push_back({Box(100 + 4 * f, 150 + 1.5 * f), 1});
  }
  MhtOptions o;
  o.max_consecutive_misses = 5;
  auto mht = MakeMht(o);
  const IdMap m = MapIds(scene, RunScene(*mht, scene));
  EXPECT_EQ(m.ids_of_truth.at(1).size(), 2u);
}

// Pure clutter (100 frames of 10 uniform boxes, 10-60 px) over 50 seeded scenes: false tracks
// are rare and short, and tentative trees do not accumulate. Not zero, by the options: the pixel
// EKF's clutter density (pixel_ekf.h) is one false detection per frame with a size uniform over
// the whole image, while here there are 10 per frame with sizes in [10, 60] px, so each clutter
// detection scores about log 10 + log(640 * 480 / 50^2) ~ 7 more than the model expects, and a
// chance line-up of confirm_hits = 4 boxes can reach confirm_score = 25 (measured: 9 confirmed
// clutter trees over the 50 scenes, one at most per scene, 4 to 7 rows each). The bounds below
// leave margin over that rate; a regression in gating, scoring or confirmation breaks them.
// Rows are counted without the bridged missed frames (rows made from detections).
TEST(Mht, PureClutterFalseTracksAreRareAndShort) {
  MhtOptions detections_only;
  detections_only.output_missed_frames = false;
  int false_tracks = 0;
  for (uint64_t seed = 1; seed <= kClutterSeeds; ++seed) {
    SCOPED_TRACE(testing::Message() << "seed " << seed);
    std::mt19937_64 rng(seed);
    Scene scene(100);
    for (auto& frame : scene) {
      for (int k = 0; k < 10; ++k) frame.push_back({ClutterBox(rng), 0});
    }
    auto mht = MakeMht(detections_only);
    const auto rows = RunScene(*mht, scene);
    const auto stats = mht->Stats();
    const IdMap m = MapIds(scene, rows);
    EXPECT_LE(stats.at("trees_confirmed"), 2);
    EXPECT_EQ(static_cast<double>(m.truths_of_id.size()), stats.at("trees_confirmed"));
    for (const auto& [id, n] : m.rows_of_truth) EXPECT_LE(n, 12 * stats.at("trees_confirmed"));
    false_tracks += static_cast<int>(stats.at("trees_confirmed"));
    // Tentative clutter trees are deleted, not accumulated.
    EXPECT_LT(stats.at("hypotheses_max"), 200);
  }
  // At most 0.3 false tracks per 100 frames of this clutter on average (measured 0.18).
  EXPECT_LE(false_tracks, 15);
}

// A target crossing the image in 8 clutter boxes per frame, over 50 seeded scenes: always one
// track with (nearly) every detection; clutter reaches the output rarely (measured: 1 row in 1
// of the 50 scenes).
TEST(Mht, TargetInClutterIsOneTrackAndClutterRarelyReachesTheOutput) {
  int clutter_rows = 0;
  for (uint64_t seed = 1; seed <= kClutterSeeds; ++seed) {
    SCOPED_TRACE(testing::Message() << "seed " << seed);
    std::mt19937_64 rng(seed);
    Scene scene(60);
    for (int f = 1; f <= 60; ++f) {
      scene[f - 1].push_back({Box(80 + 7 * f, 100 + 4 * f), 1});
      for (int k = 0; k < 8; ++k) scene[f - 1].push_back({ClutterBox(rng), 0});
    }
    auto mht = MakeMht();
    const IdMap m = MapIds(scene, RunScene(*mht, scene));
    ASSERT_EQ(m.ids_of_truth.at(1).size(), 1u);
    EXPECT_GE(m.rows_of_truth.at(1), 58);
    const int rows = m.rows_of_truth.count(0) ? m.rows_of_truth.at(0) : 0;
    EXPECT_LE(rows, 6);
    clutter_rows += rows;
  }
  EXPECT_LE(clutter_rows, 10);
}

TEST(Mht, SameInputGivesIdenticalOutput) {
  const Scene scene = CrossingScene();
  auto a = MakeMht(), b = MakeMht();
  const auto ra = RunScene(*a, scene), rb = RunScene(*b, scene);
  ASSERT_EQ(ra.size(), rb.size());
  for (size_t i = 0; i < ra.size(); ++i) {
    EXPECT_EQ(ra[i].frame, rb[i].frame);
    EXPECT_EQ(ra[i].id, rb[i].id);
    EXPECT_EQ(ra[i].box.x_px, rb[i].box.x_px);
  }
}

TEST(Mht, SpentNodeBudgetFallsBackTheSameWayOnEveryRun) {
  // The work budget is counted in solver nodes, so a tripped budget gives identical tracks.
  const Scene scene = CrossingScene();
  MhtOptions o;
  o.solver_node_budget = 1;
  auto a = MakeMht(o), b = MakeMht(o);
  const auto ra = RunScene(*a, scene), rb = RunScene(*b, scene);
  EXPECT_GT(a->Stats().at("mwis_fallbacks"), 0);
  EXPECT_EQ(a->Stats().at("mwis_fallbacks"), b->Stats().at("mwis_fallbacks"));
  ASSERT_EQ(ra.size(), rb.size());
  for (size_t i = 0; i < ra.size(); ++i) {
    EXPECT_EQ(ra[i].frame, rb[i].frame);
    EXPECT_EQ(ra[i].id, rb[i].id);
    EXPECT_EQ(ra[i].box.x_px, rb[i].box.x_px);
  }
}

TEST(Mht, DefaultOptionsHaveNoWallClockLimitSoTheNodeBudgetAloneDecides) {
  // With a node budget that trips on the crossing, the default options (no wall clock) give the
  // tracks of a wall-clock limit too far away to trip: only the deterministic budget decides,
  // however slow the machine (a sanitizer build is several times slower).
  const Scene scene = CrossingScene();
  MhtOptions o;
  o.solver_node_budget = 3;
  EXPECT_EQ(o.solver_budget_ms, 0.0);
  MhtOptions far = o;
  far.solver_budget_ms = 1e9;
  auto a = MakeMht(o), b = MakeMht(far);
  const auto ra = RunScene(*a, scene), rb = RunScene(*b, scene);
  EXPECT_GT(a->Stats().at("mwis_fallbacks"), 0);
  EXPECT_EQ(a->Stats().at("mwis_fallbacks"), b->Stats().at("mwis_fallbacks"));
  ASSERT_EQ(ra.size(), rb.size());
  for (size_t i = 0; i < ra.size(); ++i) {
    EXPECT_EQ(ra[i].frame, rb[i].frame);
    EXPECT_EQ(ra[i].id, rb[i].id);
    EXPECT_EQ(ra[i].box.x_px, rb[i].box.x_px);
  }
}

TEST(Mht, SpentSolverBudgetFallsBackCountsAndStillOutputsConsistentTracks) {
  const Scene scene = CrossingScene();
  MhtOptions o;
  o.solver_budget_ms = 1e-9;
  auto mht = MakeMht(o);
  const auto rows = RunScene(*mht, scene);
  EXPECT_GT(mht->Stats().at("mwis_fallbacks"), 0);
  // No detection is output twice on a frame.
  std::set<std::pair<int, double>> seen;
  for (const TrackBox& r : rows) EXPECT_TRUE(seen.insert({r.frame, r.box.x_px}).second);
}

TEST(Mht, BridgedMissedFramesAreOutputUnlessTurnedOff) {
  Scene scene(40);
  for (int f = 1; f <= 40; ++f) {
    if (f < 15 || f > 18) scene[f - 1].push_back({Box(100 + 4 * f, 150), 1});
  }
  MhtOptions o;
  o.output_missed_frames = false;
  auto plain = MakeMht(o);
  EXPECT_EQ(RunScene(*plain, scene).size(), 36u);
  auto with_missed = MakeMht();
  const auto rows = RunScene(*with_missed, scene);
  ASSERT_EQ(rows.size(), 40u);
  // The box on a missed frame follows the constant-velocity path.
  EXPECT_NEAR(rows[16].box.cx_px(), 100 + 4 * 17, 3.0);
  EXPECT_EQ(rows[16].confidence, 0.0);
}

// The target turns while it is unseen (frames 13-17): 4 px/frame right before the gap, 3 px/frame
// right and 1.5 px/frame down from frame 13 on.
Scene TurnInGap() {
  Scene scene(30);
  for (int f = 1; f <= 30; ++f) {
    const double x = f <= 12 ? 100 + 4 * f : 148 + 3 * (f - 12);
    const double y = f <= 12 ? 150 : 150 + 1.5 * (f - 12);
    if (f <= 12 || f >= 18) scene[f - 1].push_back({Box(x, y), 1});
  }
  return scene;
}

TEST(Mht, BridgedMissesMeetTheDetectionAfterTheGap) {
  const Scene scene = TurnInGap();
  MhtOptions o;
  o.output_missed_frames = true;
  o.bridge_to_next_detection = false;
  auto open_loop = MakeMht(o);
  const auto pred = RunScene(*open_loop, scene);
  o.bridge_to_next_detection = true;
  auto bridged = MakeMht(o);
  const auto rows = RunScene(*bridged, scene);
  ASSERT_EQ(rows.size(), 30u);
  ASSERT_EQ(pred.size(), 30u);
  for (size_t i = 0; i < rows.size(); ++i) {
    EXPECT_EQ(rows[i].frame, static_cast<int>(i) + 1);
    EXPECT_EQ(rows[i].id, rows[0].id);
  }
  // Frame 17, the last missed one, truly at (163, 157.5): the open-loop prediction has run on
  // to the right at y = 150, about (168, 150); the bridge is 5/6 of the way from it towards
  // the detection at frame 18, (166, 159), which the prediction there, about (172, 150),
  // missed by (-6, 9): about (163, 157.5).
  const BoundingBox& p17 = pred[16].box;
  const BoundingBox& b17 = rows[16].box;
  EXPECT_GT(p17.cx_px(), 166.0);
  EXPECT_LT(std::abs(p17.cy_px() - 150.0), 2.0);
  EXPECT_NEAR(b17.cx_px(), 163.0, 1.5);
  EXPECT_NEAR(b17.cy_px(), 157.5, 1.5);
  // Detection rows are the detections themselves in both modes.
  EXPECT_DOUBLE_EQ(rows[17].box.x_px, pred[17].box.x_px);
}

TEST(Mht, MissesAfterATracksLastDetectionAreNeverOutput) {
  // The target is seen on frames 1-20 only; the sequence runs to frame 40.
  Scene scene(40);
  for (int f = 1; f <= 20; ++f) scene[f - 1].push_back({Box(100 + 4 * f, 150), 1});
  MhtOptions o;
  o.output_missed_frames = true;
  auto mht = MakeMht(o);
  const auto rows = RunScene(*mht, scene);
  ASSERT_EQ(rows.size(), 20u);
  EXPECT_EQ(rows.back().frame, 20);
}

TEST(Mht, NScanDepthZeroAndFiveBothTrackTheCrossing) {
  for (int n : {0, 1, 5}) {
    MhtOptions o;
    o.n_scan = n;
    const Scene scene = CrossingScene();
    auto mht = MakeMht(o);
    const IdMap m = MapIds(scene, RunScene(*mht, scene));
    EXPECT_EQ(m.ids_of_truth.at(1).size(), 1u) << "n_scan " << n;
    EXPECT_EQ(m.ids_of_truth.at(2).size(), 1u) << "n_scan " << n;
  }
}

}  // namespace
}  // namespace skytrack::tracker::mht

namespace skytrack::tracker::mht {
namespace {

// Occluded crossing: A moves right, B moves left, their lines `sep_px` apart at the crossing;
// for `hidden` frames around it only the front target B is detected.
Scene OccludedCrossing(double sep_px, double dy_a, double dy_b, int hidden, double speed, double wb) {
  Scene scene(60);
  for (int f = 1; f <= 60; ++f) {
    const double s = f - 30;
    const bool a_hidden = std::abs(s) <= hidden / 2.0;
    if (!a_hidden) scene[f - 1].push_back({Box(320 + speed * s, 240 + dy_a * s), 1});
    scene[f - 1].push_back({Box(320 - speed * s, 240 + sep_px + dy_b * s, wb, 2 * wb), 2});
  }
  return scene;
}

// Output id of `truth` on its first and last frame.
std::pair<int, int> EndIds(const Scene& scene, const std::vector<TrackBox>& rows, int truth) {
  int first = -1, last = -1, ff = 1 << 30, lf = -1;
  for (const TrackBox& r : rows) {
    if (TruthOf(scene, r) != truth) continue;
    if (r.frame < ff) { ff = r.frame; first = r.id; }
    if (r.frame > lf) { lf = r.frame; last = r.id; }
  }
  return {first, last};
}

// A moves right and is hidden on frames [gap_begin, gap_begin + 9]; C appears on frame
// c_begin where A would be and moves down (another direction); A returns on its path.
Scene StolenDuringGap(int c_begin, double c_vy, double c_vx) {
  Scene scene(60);
  const double c_x0 = 100 + 4 * c_begin;
  for (int f = 1; f <= 60; ++f) {
    if (f < 21 || f > 30) scene[f - 1].push_back({Box(100 + 4 * f, 240), 1});
    if (f >= c_begin) scene[f - 1].push_back({Box(c_x0 + c_vx * (f - c_begin), 240 + c_vy * (f - c_begin)), 3});
  }
  return scene;
}

TEST(Mht, CrossingWithTheRearTargetHiddenKeepsBothIds) {
  for (int hidden : {2, 4, 8}) {
    SCOPED_TRACE(testing::Message() << hidden << " hidden frames");
    const Scene scene = OccludedCrossing(10, 0, -1, hidden, 6, 24);
    auto mht = MakeMht();
    const auto rows = RunScene(*mht, scene);
    const auto a = EndIds(scene, rows, 1), b = EndIds(scene, rows, 2);
    EXPECT_EQ(a.first, a.second);
    EXPECT_EQ(b.first, b.second);
    EXPECT_NE(a.first, b.first);
  }
}

TEST(Mht, KeepsTheIdThatGreedyHandsToANewcomerDuringAGap) {
  // A (moving right) is unseen on frames 21..30; on frame c_begin, C appears where A would be and
  // walks away downwards. Greedy (even allowed to coast 15 frames) lets A's track take C, so C
  // carries A's id and the returning A gets another one: a swap. MHT keeps both hypotheses; the
  // following frames show C's motion does not fit A, so A's tree keeps its id across the gap
  // and C ends with its own id.
  for (const auto& [c_begin, vy, vx] : {std::tuple<int, double, double>{24, 2.0, 0.0},
                                        std::tuple<int, double, double>{25, 4.0, 2.0}}) {
    SCOPED_TRACE(testing::Message() << "C from frame " << c_begin << " velocity " << vx << "," << vy);
    const Scene scene = StolenDuringGap(c_begin, vy, vx);
    GreedyOptions go;
    go.max_misses = 15;
    auto greedy = MakeGreedyAssociator(go, std::make_unique<PixelEkfComparator>());
    auto mht = MakeMht();
    const auto rg = RunScene(*greedy, scene);
    const auto rm = RunScene(*mht, scene);
    const auto ga = EndIds(scene, rg, 1), gc = EndIds(scene, rg, 3);
    const auto ma = EndIds(scene, rm, 1), mc = EndIds(scene, rm, 3);
    // Greedy: C ends with A's first id, A ends with another.
    EXPECT_EQ(gc.second, ga.first);
    EXPECT_NE(ga.second, ga.first);
    // MHT: A ends with its first id, C with a different one.
    EXPECT_EQ(ma.second, ma.first);
    EXPECT_NE(mc.second, ma.first);
  }
}

}  // namespace
}  // namespace skytrack::tracker::mht

namespace skytrack::tracker::mht {
namespace {

// Rows of `truth` that carry an id other than the one the truth has on most of its rows.
int RowsOffMajorityId(const Scene& scene, const std::vector<TrackBox>& rows, int truth) {
  std::map<int, int> count;
  for (const TrackBox& r : rows) {
    if (TruthOf(scene, r) == truth) ++count[r.id];
  }
  int total = 0, best = 0;
  for (const auto& [id, n] : count) {
    total += n;
    best = std::max(best, n);
  }
  return total - best;
}

// A tight group of walkers (pedestrians at different depths: centres 6-14 px apart, heights 130
// to 200 px, so each walker's detection lies inside its neighbours' gates) moving left together;
// from frame 11 on, about 15% of the detections are dropped (seeded).
Scene WalkingGroup(int frames) {
  const double cx0[] = {420, 432, 441, 455}, cy0[] = {172, 180, 170, 185};
  const double w[] = {39, 59, 45, 60}, h[] = {131, 180, 150, 195};
  std::mt19937_64 rng(17);
  std::uniform_real_distribution<double> u(0, 1);
  Scene scene(frames);
  for (int f = 1; f <= frames; ++f) {
    for (int k = 0; k < 4; ++k) {
      if (f > 10 && u(rng) < 0.15) continue;
      scene[f - 1].push_back({Box(cx0[k] - 1.5 * f, cy0[k] + 0.05 * f, w[k], h[k]), k + 1});
    }
  }
  return scene;
}

// Each of the group's four walkers is one output id, on every row, with at least `min_rows`
// rows, and no id covers two walkers.
void ExpectEveryWalkerKeepsOneId(const Scene& scene, const std::vector<TrackBox>& rows, int min_rows) {
  const IdMap m = MapIds(scene, rows);
  for (int k = 1; k <= 4; ++k) {
    SCOPED_TRACE(testing::Message() << "walker " << k);
    EXPECT_EQ(RowsOffMajorityId(scene, rows, k), 0);
    ASSERT_EQ(m.ids_of_truth.count(k), 1u);
    EXPECT_EQ(m.ids_of_truth.at(k).size(), 1u);
    EXPECT_GE(m.rows_of_truth.at(k), min_rows);
  }
  EXPECT_EQ(m.truths_of_id.size(), 4u);
}

TEST(Mht, WalkingGroupWithDroppedDetectionsKeepsEveryId) {
  // Regression: a tree keeps only max_leaves_per_tree leaves, and in a group nearly all of them
  // take some neighbour's detection (a few log-likelihood points below the own one, ~10 above a
  // miss). When a walker's detection was dropped, its tree's miss branch did not make the cut,
  // so the global hypothesis could only be completed by the tree taking a neighbour's detection
  // and the neighbour's tree missing: a one-frame id swap. The children of the leaf in the last
  // global hypothesis are now always kept.
  const Scene scene = WalkingGroup(120);
  auto mht = MakeMht();
  ExpectEveryWalkerKeepsOneId(scene, RunScene(*mht, scene), 90);
}

// Score-ratio pruning (MhtOptions::prune_llr): in the walking group with dropped detections,
// where each tree's branches to its neighbours' detections score a few points below its own,
// pruning far below the best child keeps fewer leaves (105 against 121 a frame at 10) and still
// every id; a tight ratio (1) keeps far fewer (38) and, here, every id too.
TEST(Mht, ScoreRatioPruningKeepsFewerLeavesAndEveryId) {
  const Scene scene = WalkingGroup(120);
  MhtOptions off;
  off.prune_llr = 0;
  auto full = MakeMht(off);
  RunScene(*full, scene);
  MhtOptions o;
  o.prune_above_leaves = 0;  // every frame (the default prunes only crowds, above 500 leaves)
  o.prune_llr = 10;
  auto pruned = MakeMht(o);
  const auto rows = RunScene(*pruned, scene);
  EXPECT_LT(pruned->Stats().at("hypotheses_mean"), full->Stats().at("hypotheses_mean"));
  ExpectEveryWalkerKeepsOneId(scene, rows, 90);
  o.prune_llr = 1;
  auto tight = MakeMht(o);
  ExpectEveryWalkerKeepsOneId(scene, RunScene(*tight, scene), 90);
  EXPECT_LT(tight->Stats().at("hypotheses_mean"), pruned->Stats().at("hypotheses_mean"));
}

// The same output rows (frame, id, box position), row by row.
void ExpectSameRows(const std::vector<TrackBox>& rows, const std::vector<TrackBox>& reference) {
  ASSERT_EQ(rows.size(), reference.size());
  for (size_t i = 0; i < rows.size(); ++i) {
    EXPECT_EQ(rows[i].frame, reference[i].frame) << i;
    EXPECT_EQ(rows[i].id, reference[i].id) << i;
    EXPECT_EQ(rows[i].box.x_px, reference[i].box.x_px) << i;
  }
}

// prune_above_leaves: a scene whose leaves stay below the threshold is tracked exactly as
// without pruning (no frame pruned); above it, every frame after a large one is pruned.
TEST(Mht, PruningAboveALeafCountLeavesSmallScenesExactlyAsTheyWere) {
  const Scene scene = WalkingGroup(60);
  MhtOptions off;
  off.prune_llr = 0;
  auto full = MakeMht(off);
  const auto full_rows = RunScene(*full, scene);
  MhtOptions o;
  o.prune_llr = 1;
  o.prune_above_leaves = 100000;
  auto high = MakeMht(o);
  const auto rows = RunScene(*high, scene);
  EXPECT_EQ(high->Stats().at("pruned_frames"), 0);
  ExpectSameRows(rows, full_rows);
  o.prune_above_leaves = 0;
  auto always = MakeMht(o);
  RunScene(*always, scene);
  EXPECT_EQ(always->Stats().at("pruned_frames"), 59);  // all but the first (no leaves before it)
  EXPECT_LT(always->Stats().at("hypotheses_mean"), full->Stats().at("hypotheses_mean"));
}

// prune_release_fraction: pruning that brought the leaves below prune_above_leaves stays on
// while they exceed that fraction of it, instead of letting every other frame branch unpruned.
TEST(Mht, PruningOnceOnStaysOnAboveItsReleaseFraction) {
  const Scene scene = WalkingGroup(60);
  MhtOptions o;
  o.prune_llr = 1;
  o.prune_above_leaves = 60;
  o.prune_release_fraction = 1;
  auto swinging = MakeMht(o);
  RunScene(*swinging, scene);
  o.prune_release_fraction = 0.5;
  auto held = MakeMht(o);
  ExpectEveryWalkerKeepsOneId(scene, RunScene(*held, scene), 45);
  EXPECT_GT(held->Stats().at("pruned_frames"), swinging->Stats().at("pruned_frames"));
  EXPECT_LT(held->Stats().at("hypotheses_mean"), swinging->Stats().at("hypotheses_mean"));
  // Measured: 54 against 29 pruned frames of 60, 41 against 71 leaves a frame.
}

// crowd_gate_probability: on the frames pruning applies (after one above prune_above_leaves)
// the comparator gates tighter, so the walking group's trees score fewer pairs and keep fewer
// leaves, and every walker still keeps its id; below the threshold the option changes nothing.
TEST(Mht, TheCrowdGateTightensTheGatesOnlyOnPrunedFrames) {
  const Scene scene = WalkingGroup(60);
  MhtOptions o;
  o.prune_above_leaves = 0;
  auto own = MakeMht(o);
  RunScene(*own, scene);
  o.crowd_gate_probability = 0.5;
  auto crowd = MakeMht(o);
  ExpectEveryWalkerKeepsOneId(scene, RunScene(*crowd, scene), 45);
  EXPECT_LT(crowd->Stats().at("compare_calls"), own->Stats().at("compare_calls"));
  EXPECT_LT(crowd->Stats().at("hypotheses_mean"), own->Stats().at("hypotheses_mean"));
  MhtOptions plain;
  auto base = MakeMht(plain);
  const auto base_rows = RunScene(*base, scene);
  plain.crowd_gate_probability = 0.5;  // never above 500 leaves here: no pruned frame
  auto unloaded = MakeMht(plain);
  const auto rows = RunScene(*unloaded, scene);
  EXPECT_EQ(unloaded->Stats().at("pruned_frames"), 0);
  EXPECT_EQ(unloaded->Stats().at("compare_calls"), base->Stats().at("compare_calls"));
  ExpectSameRows(rows, base_rows);
}

TEST(Mht, TrackOutOfMissesEndsInsteadOfTakingAnotherTargetsDetection) {
  // Regression: A (moving right) is last seen on frame 20; B walks down through A's predicted
  // position, reaching it on frame 36, the first frame A's tree has no miss branch left
  // (max_consecutive_misses 15). The tree ending used to drop its whole score from the global
  // hypothesis, so the solver handed it B's detection (B's tree missing one frame) to keep it
  // alive: B's row of frame 36 carried A's id. An ended track now keeps its score.
  Scene scene(60);
  for (int f = 1; f <= 60; ++f) {
    if (f <= 20) scene[f - 1].push_back({Box(100 + 4 * f, 240), 1});
    scene[f - 1].push_back({Box(100 + 4 * 36, 240 + 3 * (f - 36)), 2});
  }
  MhtOptions o;
  o.max_consecutive_misses = 15;
  auto mht = MakeMht(o);
  const auto rows = RunScene(*mht, scene);
  const IdMap m = MapIds(scene, rows);
  ASSERT_EQ(m.ids_of_truth.at(1).size(), 1u);
  ASSERT_EQ(m.ids_of_truth.at(2).size(), 1u);
  EXPECT_NE(*m.ids_of_truth.at(1).begin(), *m.ids_of_truth.at(2).begin());
  EXPECT_EQ(m.rows_of_truth.at(1), 20);
  EXPECT_EQ(m.rows_of_truth.at(2), 60);
}

// Runs `scene` (truth 1 the target, 0 clutter) through `mht`: the target keeps one id over
// `target_rows` rows; how many rows of that id are clutter.
int ClutterRowsOfTarget(Associator& mht, const Scene& scene, int target_rows) {
  const auto rows = RunScene(mht, scene);
  const IdMap m = MapIds(scene, rows);
  EXPECT_EQ(m.ids_of_truth.at(1).size(), 1u);
  EXPECT_EQ(m.rows_of_truth.at(1), target_rows);
  int n = 0;
  for (const TrackBox& r : rows)
    if (r.id == *m.ids_of_truth.at(1).begin() && TruthOf(scene, r) == 0) ++n;
  return n;
}

// A target runs right out of the image (its centre crosses the right edge on frame 35; detected
// until frame 32); from frame 36 a clutter box flickers inside the image near where it left,
// 40 px below its path. A track whose predicted box has left the image has a small P_D
// (field_of_view_pd): it neither pays for its misses nor takes clutter that only beats a miss at
// full P_D. (The pixel EKF's process noise is raised so that the clutter falls in the gate
// with an llr in that window: above log(1 - P_D) - log P_D = -2.2 at P_D 0.9 and below
// log(1 - 0.01) - log 0.01 = +4.6 at the floor.)
TEST(Mht, ATrackThatLeftTheImageTakesNoClutterAtTheEdge) {
  Scene scene(50);
  for (int f = 1; f <= 50; ++f) {
    if (f <= 32) scene[f - 1].push_back({Box(500 + 4 * f, 240), 1});
    else if (f >= 36 && f % 2 == 0) scene[f - 1].push_back({Box(630, 280), 0});
  }
  auto clutter_rows_of_target = [&](bool field_of_view) {
    MhtOptions o;
    o.field_of_view_pd = field_of_view;
    PixelEkfOptions ekf;
    ekf.accel_pos_std_px_s2 = 1000;
    auto mht = MakeMhtAssociator(o, std::make_unique<PixelEkfComparator>(ekf));
    return ClutterRowsOfTarget(*mht, scene, 32);
  };
  EXPECT_EQ(clutter_rows_of_target(true), 0);
  EXPECT_GT(clutter_rows_of_target(false), 5);
}

// A small target (6 x 8 px) is detected until frame 30 and then lost; from frame 32 a clutter box
// of its size flickers 6 px below where it would be. At P_D 0.9 a miss costs log(1 - 0.9) = -2.3,
// so the lost target's track takes the clutter (its llr there beats a miss); with the size term
// (detection_half_area_px2 = 150 px^2: P_D 0.9 * 48 / 198 = 0.22) a miss costs -0.25 and the
// track coasts instead of taking clutter.
TEST(Mht, ASmallTargetsMissesCostLessWithTheSizeTerm) {
  Scene scene(50);
  for (int f = 1; f <= 50; ++f) {
    if (f <= 30) scene[f - 1].push_back({Box(100 + 2.0 * f, 200, 6, 8), 1});
    else if (f >= 32 && f % 2 == 0) scene[f - 1].push_back({Box(100 + 2.0 * f, 206, 6, 8), 0});
  }
  auto clutter_rows_of_target = [&](double half_area) {
    MhtOptions o;
    o.detection_half_area_px2 = half_area;
    auto mht = MakeMht(o);
    return ClutterRowsOfTarget(*mht, scene, 30);
  };
  EXPECT_EQ(clutter_rows_of_target(150), 0);
  EXPECT_GT(clutter_rows_of_target(0), 5);
  MhtOptions bad;
  bad.detection_half_area_px2 = -1;
  std::string error;
  EXPECT_FALSE(bad.IsValid(&error));
  EXPECT_NE(error.find("detection_half_area_px2"), std::string::npos) << error;
}

// The P_D learnt per hypothesis (detection_rate_prior_frames) follows what the detector delivers,
// on top of the size term (detection_half_area_px2 = 150). A target is found on the first 30
// frames (in every one, or in every other), then lost; from frame 32 a clutter box of its size
// flickers `dy` px below where it would be.
// - 6 x 8 px, found in every frame: the size term alone gives P_D 0.22 and the track coasts past
//   the clutter; its hypotheses learn 0.9 (the cap), so the clutter is taken as the target, as
//   with P_D 0.9 everywhere (the test above).
// - 30 x 60 px, found in every other frame: the size term alone gives P_D 0.83 and the track takes
//   the clutter; its hypotheses learn about 0.5 and the track coasts instead.
TEST(Mht, TheLearntDetectionRateFollowsWhatTheDetectorDelivers) {
  auto clutter_rows_of_target = [](double w, double h, int every, double dy, double prior_frames) {
    Scene scene(50);
    for (int f = 1; f <= 50; ++f) {
      if (f <= 30 && f % every == 0) scene[f - 1].push_back({Box(100 + 2.0 * f, 200, w, h), 1});
      else if (f >= 32 && f % 2 == 0) scene[f - 1].push_back({Box(100 + 2.0 * f, 200 + dy, w, h), 0});
    }
    MhtOptions o;
    o.detection_half_area_px2 = 150;
    o.detection_rate_prior_frames = prior_frames;
    auto mht = MakeMht(o);
    return ClutterRowsOfTarget(*mht, scene, 30 / every);
  };
  EXPECT_EQ(clutter_rows_of_target(6, 8, 1, 6, 0), 0);
  EXPECT_GT(clutter_rows_of_target(6, 8, 1, 6, 5), 5);
  EXPECT_GT(clutter_rows_of_target(30, 60, 2, 20, 0), 5);
  EXPECT_EQ(clutter_rows_of_target(30, 60, 2, 20, 5), 0);
  MhtOptions bad;
  bad.detection_rate_prior_frames = -1;
  std::string error;
  EXPECT_FALSE(bad.IsValid(&error));
  EXPECT_NE(error.find("detection_rate_prior_frames"), std::string::npos) << error;
}

}  // namespace
}  // namespace skytrack::tracker::mht

namespace skytrack::tracker::mht {
namespace {

// What the closed loop's controller reads each frame (Associator::ConfirmedTracks): nothing
// before confirmation; then the track's detection in the current best hypothesis, or on a miss
// its prediction with confidence 0; the query changes nothing of the output.
TEST(Mht, ConfirmedTracksAreWhatIsKnownAtEachFrameAndTheQueryChangesNothing) {
  auto queried = MakeMht(), plain = MakeMht();
  bool confirmed = false;
  for (int f = 1; f <= 20; ++f) {
    std::vector<Det> dets;
    if (f != 12) dets.push_back({Box(100.0 + 3 * f, 200), 1});
    queried->ProcessFrame(MakeFrame(f, dets));
    plain->ProcessFrame(MakeFrame(f, dets));
    const std::vector<TrackBox> now = queried->ConfirmedTracks();
    if (f == 1) {
      EXPECT_TRUE(now.empty());
    }
    if (now.empty()) {
      EXPECT_FALSE(confirmed) << "a confirmed track vanished at frame " << f;
      continue;
    }
    confirmed = true;
    ASSERT_EQ(now.size(), 1u) << f;
    EXPECT_EQ(now[0].frame, f);
    if (f == 12) {
      EXPECT_EQ(now[0].confidence, 0.0);
      EXPECT_NEAR(now[0].box.cx_px(), 136, 2.0);  // the prediction
    } else {
      EXPECT_NEAR(now[0].box.cx_px(), 100.0 + 3 * f, 1e-9);
    }
  }
  EXPECT_TRUE(confirmed);
  const auto a = queried->Finish(), b = plain->Finish();
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) EXPECT_EQ(a[i].box.x_px, b[i].box.x_px);
  EXPECT_TRUE(queried->ConfirmedTracks().empty());  // after Finish
}

}  // namespace
}  // namespace skytrack::tracker::mht
