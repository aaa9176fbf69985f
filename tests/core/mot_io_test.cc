#include "core/mot_io.h"

#include <sstream>

#include <gtest/gtest.h>

#include "core/error.h"

namespace skytrack {
namespace {

std::string ErrorOf(const std::string& text, int kind) {
  std::istringstream in(text);
  try {
    if (kind == 0) ParseGroundTruth(in, "gt.txt");
    if (kind == 1) ParseDetections(in, "det.txt");
    if (kind == 2) ParseTracks(in, "tracks.txt");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(MotIo, GroundTruthRoundTripsExactly) {
  std::vector<GroundTruthBox> rows = {{1, 3, {10.5, 20.25, 30, 40.125}, true, 1, 0.8765432109876},
                                      {2, 4, {0, 0, 1e-3, 7}, false, 3, 1}};
  std::ostringstream out;
  WriteGroundTruth(out, rows);
  std::istringstream in(out.str());
  auto back = ParseGroundTruth(in, "mem");
  ASSERT_EQ(back.size(), 2u);
  EXPECT_EQ(back[0].frame, 1);
  EXPECT_EQ(back[0].id, 3);
  EXPECT_EQ(back[0].box.y_px, 20.25);
  EXPECT_EQ(back[0].visibility, 0.8765432109876);
  EXPECT_FALSE(back[1].consider);
  EXPECT_EQ(back[1].class_id, 3);
  std::ostringstream again;
  WriteGroundTruth(again, back);
  EXPECT_EQ(out.str(), again.str());
}

TEST(MotIo, DetectionsAndTracksRoundTrip) {
  std::vector<Detection> dets = {{5, {1, 2, 3, 4}, 0.625, 1}};
  std::ostringstream o1;
  WriteDetections(o1, dets);
  EXPECT_EQ(o1.str(), "5,-1,1,2,3,4,0.625,1,-1,-1\n");
  std::istringstream i1(o1.str());
  EXPECT_EQ(ParseDetections(i1, "m")[0].score, 0.625);
  std::vector<TrackBox> tracks = {{7, 12, {1.5, 2, 3, 4}, 1}};
  std::ostringstream o2;
  WriteTracks(o2, tracks);
  EXPECT_EQ(o2.str(), "7,12,1.5,2,3,4,1,-1,-1,-1\n");
}

TEST(MotIo, ReadsMot15TenColumnGroundTruth) {
  std::istringstream in("1,1,399,182,121,229,1,-1,-1,-1\n\n2,1,400,182,121,229,1,-1,-1,-1\n");
  EXPECT_EQ(ParseGroundTruth(in, "gt").size(), 2u);
}

TEST(MotIo, WrongColumnCountNamesFileAndLine) {
  EXPECT_EQ(ErrorOf("1,1,2,3,4,5,1,1,1\n1,2,3\n", 0),
            "gt.txt:2: error: columns: 3: expected 9 to 10 comma-separated columns");
}

TEST(MotIo, NonNumericFieldIsAnError) {
  EXPECT_EQ(ErrorOf("1,-1,abc,3,4,5,0.9\n", 1), "det.txt:1: error: x: abc: must be a number");
}

TEST(MotIo, NegativeWidthOrHeightIsAnError) {
  EXPECT_EQ(ErrorOf("1,1,2,3,-4,5\n", 2), "tracks.txt:1: error: w: -4: width must be >= 0");
  EXPECT_EQ(ErrorOf("1,1,2,3,4,-5\n", 2), "tracks.txt:1: error: h: -5: height must be >= 0");
}

TEST(MotIo, FrameBelowOneIsAnError) {
  EXPECT_EQ(ErrorOf("0,1,2,3,4,5\n", 2), "tracks.txt:1: error: frame: 0: must be >= 1");
}

TEST(MotIo, NanIsAnError) {
  EXPECT_EQ(ErrorOf("1,1,nan,3,4,5\n", 2), "tracks.txt:1: error: x: nan: must be finite");
}

}  // namespace
}  // namespace skytrack
