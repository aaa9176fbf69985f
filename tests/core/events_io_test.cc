// events.csv: the exact text, the row order, a round trip, and the reader's strict rules.
#include <gtest/gtest.h>

#include <algorithm>
#include <sstream>
#include <stdexcept>

#include "core/error.h"
#include "core/mot_io.h"
#include "core/types.h"
#include "tests/common/error_of.h"

namespace skytrack {
namespace {

std::string ErrorOf(const std::string& text) {
  std::istringstream in(text);
  return skytrack::testing::ErrorOf([&] { ParseEvents(in, "events.csv"); });
}

std::vector<EventRecord> Rows() {
  EventRecord occ{EventKind::kOcclusion, 12, 18, {1}, {{"by", "occluder"}, {"occluder", "wall"},
                                                        {"min_visibility", "0"}}};
  EventRecord gap{EventKind::kDetectionGap, 3, 5, {}, {}};
  EventRecord overlap{EventKind::kOverlap, 12, 14, {1, 2}, {{"max_iou", "0.61"}}};
  EventRecord zoom{EventKind::kZoom, 3, 7, {}, {{"from_hfov_deg", "10"}, {"to_hfov_deg", "5"}}};
  return {occ, gap, overlap, zoom};
}

TEST(EventsIo, WritesTheHeaderAndOneRowPerEventWithIdsAndParamsJoinedBySemicolons) {
  std::vector<EventRecord> rows = Rows();
  std::sort(rows.begin(), rows.end(), EventRecordLess);
  std::ostringstream out;
  WriteEvents(out, rows);
  EXPECT_EQ(out.str(),
            "kind,first_frame,last_frame,entities,params\n"
            "detection_gap,3,5,,\n"
            "zoom,3,7,,from_hfov_deg=10;to_hfov_deg=5\n"
            "occlusion,12,18,1,by=occluder;occluder=wall;min_visibility=0\n"
            "overlap,12,14,1;2,max_iou=0.61\n");
  std::istringstream in(out.str());
  const auto back = ParseEvents(in, "events.csv");
  ASSERT_EQ(back.size(), rows.size());
  for (size_t i = 0; i < rows.size(); ++i) {
    EXPECT_EQ(back[i].kind, rows[i].kind);
    EXPECT_EQ(back[i].first_frame, rows[i].first_frame);
    EXPECT_EQ(back[i].last_frame, rows[i].last_frame);
    EXPECT_EQ(back[i].entities, rows[i].entities);
    EXPECT_EQ(back[i].params, rows[i].params);
  }
}

TEST(EventsIo, EveryKindNameRoundTrips) {
  for (int k = 0; k <= int(EventKind::kPlatformTurn); ++k) {
    EventKind back = EventKind::kDetectionGap;
    ASSERT_TRUE(FromString(ToString(EventKind(k)), &back)) << ToString(EventKind(k));
    EXPECT_EQ(int(back), k);
  }
  EventKind unchanged = EventKind::kStop;
  EXPECT_FALSE(FromString("blink", &unchanged));
  EXPECT_EQ(unchanged, EventKind::kStop);
}

TEST(EventsIo, RowsSortByFirstFrameThenKindNameThenEntities) {
  EventRecord a{EventKind::kOutOfView, 4, 9, {2}, {}};
  EventRecord b{EventKind::kOutOfView, 4, 6, {1}, {}};
  EventRecord c{EventKind::kOcclusion, 4, 5, {3}, {}};
  EventRecord d{EventKind::kZoom, 2, 3, {}, {}};
  std::vector<EventRecord> rows = {a, b, c, d};
  std::sort(rows.begin(), rows.end(), EventRecordLess);
  EXPECT_EQ(rows[0].kind, EventKind::kZoom);
  EXPECT_EQ(rows[1].kind, EventKind::kOcclusion);
  EXPECT_EQ(rows[2].entities, std::vector<int>{1});
  EXPECT_EQ(rows[3].entities, std::vector<int>{2});
}

TEST(EventsIo, AnEmptyListIsTheHeaderAlone) {
  std::ostringstream out;
  WriteEvents(out, {});
  EXPECT_EQ(out.str(), "kind,first_frame,last_frame,entities,params\n");
  std::istringstream in(out.str());
  EXPECT_TRUE(ParseEvents(in, "events.csv").empty());
}

TEST(EventsIo, TheReaderNamesFileLineFieldValueAndRule) {
  const std::string h = "kind,first_frame,last_frame,entities,params\n";
  EXPECT_EQ(ErrorOf(""), "events.csv:1: error: header: file is empty; expected a header row");
  EXPECT_EQ(ErrorOf("kind,first,last\n"),
            "events.csv:1: error: header: kind,first,last: expected columns " + EventsHeader());
  EXPECT_EQ(ErrorOf(h + "stop,1,2,1\n"),
            "events.csv:2: error: columns: 4: expected 5 comma-separated columns");
  EXPECT_NE(ErrorOf(h + "blink,1,2,1,\n").find("events.csv:2: error: kind: blink: must be one of"),
            std::string::npos);
  EXPECT_EQ(ErrorOf(h + "stop,0,2,1,\n"), "events.csv:2: error: first_frame: 0: must be >= 1");
  EXPECT_EQ(ErrorOf(h + "stop,5,2,1,\n"),
            "events.csv:2: error: last_frame: 2: must be >= first_frame (5)");
  EXPECT_EQ(ErrorOf(h + "overlap,1,2,2;1,\n"),
            "events.csv:2: error: entities: 2;1: ids must be increasing, each once");
  EXPECT_EQ(ErrorOf(h + "stop,1,2,0,\n"), "events.csv:2: error: entities: 0: gt ids are >= 1");
  EXPECT_NE(ErrorOf(h + "stop,1,2,1,resumes\n").find("events.csv:2: error: params: resumes: must be key=value"),
            std::string::npos);
  EXPECT_EQ(ErrorOf(h + "stop,1,2,1,resumes=1;resumes=0\n"),
            "events.csv:2: error: params: resumes=0: key given twice");
  EXPECT_NE(ErrorOf(h + "stop,1,2,1,resumes=1").find("events.csv:2: error: line: last line has no newline"),
            std::string::npos);
}

TEST(EventsIo, TheWriterRefusesRowsTheFileCannotHold) {
  std::ostringstream out;
  EXPECT_THROW(WriteEvents(out, {{EventKind::kStop, 3, 2, {1}, {}}}), std::invalid_argument);
  EXPECT_THROW(WriteEvents(out, {{EventKind::kStop, 1, 2, {2, 1}, {}}}), std::invalid_argument);
  EXPECT_THROW(WriteEvents(out, {{EventKind::kStop, 1, 2, {1}, {{"a", "x;y"}}}}),
               std::invalid_argument);
}

}  // namespace
}  // namespace skytrack
