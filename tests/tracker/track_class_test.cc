// The class written with each track: the majority class of the track's detections, on every row.
#include <gtest/gtest.h>

#include <vector>

#include "tracker/track_class.h"

namespace skytrack::tracker {
namespace {

TrackBox Row(int frame, int id, int class_id) {
  TrackBox t;
  t.frame = frame;
  t.id = id;
  t.class_id = class_id;
  return t;
}

TEST(TrackClass, EveryRowGetsTheMajorityClassOfTheTracksDetections) {
  // Track 1: detections of class 3, 3, 1 and a predicted row (-1): class 3 on all four.
  // Track 2: one detection of each class: the tie goes to the smaller class, 1.
  // Track 3: predicted rows only: no class.
  std::vector<TrackBox> rows = {Row(1, 1, 3), Row(1, 2, 3), Row(2, 1, 1), Row(2, 2, 1),
                                Row(3, 1, -1), Row(3, 3, -1), Row(4, 1, 3)};
  LabelTrackClasses(&rows);
  const std::vector<int> expected = {3, 1, 3, 1, 3, -1, 3};
  ASSERT_EQ(rows.size(), expected.size());
  for (size_t i = 0; i < rows.size(); ++i) {
    EXPECT_EQ(rows[i].class_id, expected[i]) << "row " << i;
    EXPECT_EQ(rows[i].frame, std::vector<int>({1, 1, 2, 2, 3, 3, 4})[i]) << "order kept";
  }
}

}  // namespace
}  // namespace skytrack::tracker
