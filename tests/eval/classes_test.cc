// Per-class scores on a constructed person-and-car case: each class's HOTA / MOTA as expected, the
// combined (class-agnostic) score unchanged, tracks without a class, combining sequences.
#include <gtest/gtest.h>

#include <vector>

#include "eval/classes.h"
#include "eval/evaluate.h"
#include "tests/eval/test_util.h"

namespace skytrack::eval {
namespace {

using testing::Evaluate;

// A person (gt 1, class 1) at x = 0 and a car (gt 2, class 3) at x = 100 in frames 1-4.
std::vector<GroundTruthBox> PersonAndCar() {
  std::vector<GroundTruthBox> gt;
  for (int f = 1; f <= 4; ++f) {
    GroundTruthBox p = testing::Gt(f, 1, 0), c = testing::Gt(f, 2, 100);
    p.class_id = 1;
    c.class_id = 3;
    gt.push_back(p);
    gt.push_back(c);
  }
  return gt;
}

// Track 5 exactly on the person, track 6 exactly on the car, with the given classes.
std::vector<TrackBox> Tracks(int person_track_class, int car_track_class) {
  std::vector<TrackBox> tr;
  for (int f = 1; f <= 4; ++f) {
    TrackBox p = testing::Tr(f, 5, 0, 1.0), c = testing::Tr(f, 6, 100, 1.0);
    p.class_id = person_track_class;
    c.class_id = car_track_class;
    tr.push_back(p);
    tr.push_back(c);
  }
  return tr;
}

PerClassMetrics Classes(const std::vector<GroundTruthBox>& gt, const std::vector<TrackBox>& tr) {
  SequenceInput in;
  in.name = "case";
  in.gt = gt;
  in.tracks = tr;
  return EvaluateClasses(in);
}

TEST(PerClass, EachClassIsScoredOnItsOwnRows) {
  const PerClassMetrics m = Classes(PersonAndCar(), Tracks(1, 3));
  ASSERT_TRUE(m.tracks_have_classes);
  ASSERT_EQ(m.classes.size(), 2u);
  EXPECT_EQ(m.classes[0].class_id, 1);
  EXPECT_EQ(m.classes[0].class_name, "pedestrian");
  EXPECT_EQ(m.classes[0].metrics.name, "case/pedestrian");
  EXPECT_EQ(m.classes[1].class_name, "car");
  for (const ClassMetrics& c : m.classes) {
    EXPECT_DOUBLE_EQ(c.metrics.hota.HOTA(), 1.0) << c.class_name;
    EXPECT_DOUBLE_EQ(c.metrics.clear.mota, 1.0) << c.class_name;
    EXPECT_EQ(c.metrics.num_gt_ids, 1) << c.class_name;
    EXPECT_EQ(c.metrics.num_tracker_ids, 1) << c.class_name;
    EXPECT_EQ(c.metrics.clear.tp, 4) << c.class_name;
  }
}

TEST(PerClass, AMislabelledTrackIsAFalsePositiveOfItsClassAndAMissOfTheOther) {
  // The car's track says "pedestrian": in the pedestrian class it is 4 FPs (the person's track
  // is perfect), in the car class the car is missed in all 4 frames.
  const PerClassMetrics m = Classes(PersonAndCar(), Tracks(1, 1));
  ASSERT_EQ(m.classes.size(), 2u);
  const SequenceMetrics& person = m.classes[0].metrics;
  const SequenceMetrics& car = m.classes[1].metrics;
  EXPECT_EQ(person.clear.tp, 4);
  EXPECT_EQ(person.clear.fp, 4);
  EXPECT_DOUBLE_EQ(person.clear.mota, 0.0);  // (4 - 4 - 0) / 4
  EXPECT_DOUBLE_EQ(person.hota.DetA(), 0.5);  // 4 / (4 + 0 + 4)
  EXPECT_EQ(car.clear.tp, 0);
  EXPECT_EQ(car.clear.fn, 4);
  EXPECT_DOUBLE_EQ(car.clear.mota, 0.0);
  EXPECT_DOUBLE_EQ(car.hota.HOTA(), 0.0);
  EXPECT_EQ(car.num_tracker_ids, 0);
}

TEST(PerClass, TheCombinedScoreIgnoresClasses) {
  // Class-agnostic: perfect whatever the classes say, and the same as with no class at all.
  const SequenceMetrics labelled = Evaluate(PersonAndCar(), Tracks(1, 1));
  const SequenceMetrics unlabelled = Evaluate(PersonAndCar(), Tracks(-1, -1));
  EXPECT_DOUBLE_EQ(labelled.hota.HOTA(), 1.0);
  EXPECT_DOUBLE_EQ(labelled.clear.mota, 1.0);
  EXPECT_EQ(MetricsToJson(labelled), MetricsToJson(unlabelled));
}

TEST(PerClass, TracksWithoutAClassGiveNoPerClassScores) {
  const PerClassMetrics none = Classes(PersonAndCar(), Tracks(-1, -1));
  EXPECT_FALSE(none.tracks_have_classes);
  EXPECT_TRUE(none.classes.empty());
  EXPECT_EQ(none.unclassified_tracker_rows, 8);
  // Partly classed: the unclassed rows are in no class.
  const PerClassMetrics part = Classes(PersonAndCar(), Tracks(1, -1));
  EXPECT_TRUE(part.tracks_have_classes);
  EXPECT_EQ(part.unclassified_tracker_rows, 4);
  ASSERT_EQ(part.classes.size(), 2u);
  EXPECT_EQ(part.classes[1].metrics.clear.fn, 4);
  // An empty tracker file is scored: every class all misses.
  const PerClassMetrics empty = Classes(PersonAndCar(), {});
  EXPECT_TRUE(empty.tracks_have_classes);
  ASSERT_EQ(empty.classes.size(), 2u);
  EXPECT_EQ(empty.classes[0].metrics.clear.fn, 4);
}

TEST(PerClass, ANonTargetOfAnyClassRemovesTheTrackBoxOnIt) {
  // A car marked consider = 0 under a pedestrian-class track box: not an FP of the pedestrian
  // class (as in the combined score).
  std::vector<GroundTruthBox> gt = PersonAndCar();
  for (auto& g : gt)
    if (g.id == 2) g.consider = false;
  const PerClassMetrics m = Classes(gt, Tracks(1, 1));
  ASSERT_EQ(m.classes.size(), 1u);  // the car class has no target and no track
  EXPECT_EQ(m.classes[0].metrics.clear.fp, 0);
  EXPECT_DOUBLE_EQ(m.classes[0].metrics.clear.mota, 1.0);
}

TEST(PerClass, CombiningPoolsEachClassOverTheSequences) {
  const PerClassMetrics a = Classes(PersonAndCar(), Tracks(1, 3));
  const PerClassMetrics b = Classes(PersonAndCar(), Tracks(1, 1));
  const PerClassMetrics both = CombineClasses({&a, &b});
  ASSERT_EQ(both.classes.size(), 2u);
  EXPECT_EQ(both.classes[0].metrics.name, "OVERALL/pedestrian");
  EXPECT_EQ(both.classes[0].metrics.clear.tp, 8);
  EXPECT_EQ(both.classes[0].metrics.clear.fp, 4);
  EXPECT_EQ(both.classes[1].metrics.clear.tp, 4);
  EXPECT_EQ(both.classes[1].metrics.clear.fn, 4);
  const PerClassMetrics none = Classes(PersonAndCar(), Tracks(-1, -1));
  EXPECT_TRUE(CombineClasses({&a, &none}).classes.empty());
  const nlohmann::json j = PerClassToJson(a);
  EXPECT_EQ(j["classes"]["car"]["class_id"], 3);
  EXPECT_EQ(j["classes"]["pedestrian"]["MOTA"], 1.0);
  EXPECT_EQ(j["tracks_have_classes"], true);
}

}  // namespace
}  // namespace skytrack::eval
