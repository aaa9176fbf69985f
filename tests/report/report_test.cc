// The pages from parts (RunReportHtml, SweepReportHtml), the overlay frames, and the folder check.
#include "report/report.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include <opencv2/imgcodecs.hpp>

#include "core/error.h"
#include "core/mot_io.h"
#include "report/html.h"

namespace skytrack::report {
namespace {
namespace fs = std::filesystem;
using nlohmann::json;

int Count(const std::string& s, const std::string& what) {
  int n = 0;
  for (size_t p = s.find(what); p != std::string::npos; p = s.find(what, p + 1)) ++n;
  return n;
}

json Configuration(double hota) {
  return {{"EAO_oUID", 0.5}, {"EAO_aUID", 0.4}, {"HOTA", hota}, {"IDF1", 0.6}, {"MOTA", 0.7},
          {"IDSW", 2}, {"EAO_curve_oUID", {1.0, 0.8, 0.6}}, {"EAO_curve_aUID", {0.9, 0.7, 0.5}},
          {"EAO_interval", {1, 3}},
          {"per_class", {{"classes", {{"pedestrian", {{"HOTA", hota}, {"IDSW", 1}}}}}}},
          {"scorecard",
           {{"by_kind", {{"detection_gap", {{"events", 1}, {"entities", 1}, {"kept", 1},
                                            {"switched", 0}, {"lost", 0}, {"kept_rate", 1.0}}}}},
            {"bins", {{{"kind", "detection_gap"}, {"param", "duration_frames"}, {"bin", "[8, 16)"},
                       {"kept_rate", 1.0}}}},
            {"events", {{{"kind", "detection_gap"}, {"first_frame", 20}, {"last_frame", 27},
                         {"entities", {1}}, {"params", json::object()},
                         {"outcomes", {{{"gt_id", 1}, {"outcome", "kept"},
                                        {"reacquire_delay_frames", 0}}}}}}}}}};
}

json Scores() {
  return {{"scenario", "s<1>"}, {"frames", 50}, {"width_px", 320}, {"height_px", 180},
          {"configurations", {{"greedy-ekf", Configuration(0.3)}, {"<b>evil</b>&", Configuration(0.4)}}}};
}

TEST(RunReportHtml, HoldsTheScoreTableChartsAndEscapedNames) {
  OverlayFrame f;
  f.frame = 1;
  f.jpeg = "JPEGBYTES";
  f.active_events = {"detection_gap 20-27 </script><b>"};
  const std::string html = RunReportHtml(Scores(), {}, {f}, "report <x>");
  EXPECT_EQ(html.rfind("<!DOCTYPE html>", 0), 0u);
  // Two configurations, each with a pedestrian row.
  const size_t table = html.find("id=\"score-table\"");
  ASSERT_NE(table, std::string::npos);
  EXPECT_EQ(Count(html.substr(table, html.find("</table>", table) - table), "<tr"), 5);
  EXPECT_NE(html.find("<td>0.400</td>"), std::string::npos);  // HOTA of the second
  // The name is escaped everywhere, never markup.
  EXPECT_EQ(html.find("<b>evil</b>"), std::string::npos);
  EXPECT_NE(html.find("&lt;b&gt;evil&lt;/b&gt;&amp;"), std::string::npos);
  EXPECT_NE(html.find("<title>report &lt;x&gt;</title>"), std::string::npos);
  // EAO curves: two series per configuration; scorecard bars.
  EXPECT_EQ(Count(html, "<polyline class=\"series\""), 4);
  EXPECT_GE(Count(html, "<rect class=\"bar\""), 4);
  EXPECT_NE(html.find("identity kept vs duration_frames (detection_gap)"), std::string::npos);
  EXPECT_NE(html.find("id=\"events-table\""), std::string::npos);
  EXPECT_NE(html.find("1: kept +0"), std::string::npos);
  // The player's frames as a data URI in JSON that cannot close its script element.
  EXPECT_NE(html.find("data:image/jpeg;base64," + Base64("JPEGBYTES")), std::string::npos);
  EXPECT_EQ(html.find("20-27 </script>"), std::string::npos);
  EXPECT_NE(html.find("<\\/script>"), std::string::npos);
  // Self-contained: nothing fetched.
  EXPECT_EQ(html.find("http://"), std::string::npos);
  EXPECT_EQ(html.find("https://"), std::string::npos);
  EXPECT_EQ(html.find(" src=\"http"), std::string::npos);
}

TEST(RunReportHtml, WithoutEventsOrFramesSaysSo) {
  json s = Scores();
  for (auto& [name, c] : s["configurations"].items()) c.erase("scorecard");
  const std::string html = RunReportHtml(s, {}, {}, "t");
  EXPECT_NE(html.find("No event in sequence/events.csv"), std::string::npos);
  EXPECT_NE(html.find("No overlay"), std::string::npos);
  EXPECT_EQ(html.find("id=\"frames-data\""), std::string::npos);
}

TEST(RunReportHtml, AClosedLoopRunHasTheLoopTableWithTheOracle) {
  json s = Scores();
  const json loop = {{"time_on_target", 0.965}, {"track_on_target", 0.8}, {"centring_error_px", 8.04},
                     {"centring_error_pct", 1.26}, {"lock_losses", 1}, {"relock_time_s", nullptr},
                     {"target_height_px", 46.1}};
  for (auto& [name, c] : s["configurations"].items()) c["closed_loop"] = loop;
  s["oracle"] = {{"closed_loop", loop}};
  s["oracle"]["closed_loop"]["relock_time_s"] = 2.25;
  const std::string html = RunReportHtml(s, {}, {}, "t");
  const size_t table = html.find("id=\"closed-loop-table\"");
  ASSERT_NE(table, std::string::npos);
  const std::string t = html.substr(table, html.find("</table>", table) - table);
  EXPECT_EQ(Count(t, "<tr"), 4);  // header, two configurations, the oracle
  EXPECT_NE(t.find("<td>0.965</td>"), std::string::npos);
  EXPECT_NE(t.find("<td>2.2</td>"), std::string::npos);  // the oracle's re-lock time
  EXPECT_NE(t.find("oracle"), std::string::npos);
  // An open-loop run has none.
  EXPECT_EQ(RunReportHtml(Scores(), {}, {}, "t").find("closed-loop-table"), std::string::npos);
}

TEST(SweepReportHtml, SummaryBinsAndBreakingPoints) {
  const json metric = {{"n", 2}, {"mean", 0.5}, {"std", 0.1}, {"min", 0.4}, {"max", 0.6}};
  const json metrics = {{"IDF1", metric}, {"HOTA", metric}, {"IDSW", metric},
                        {"scorecard.by_kind.detection_gap.kept_rate", metric}};
  const json summary = {
      {"family", "fam<ily>"}, {"mode", "samples"}, {"samples", 2}, {"ok", 2},
      {"configurations", {{"mht-ekf", {{"samples", 2}, {"metrics", metrics}}}}},
      {"bins", {{{"parameter", "gap_frames"},
                 {"bins", {{{"lo", 1}, {"hi", 8}, {"samples", 2},
                            {"configurations", {{"mht-ekf", {{"samples", 2}, {"metrics", metrics}}}}}},
                           {{"lo", 9}, {"hi", 16}, {"samples", 0}, {"configurations", nullptr}}}}}}},
      {"failed", {{{"index", 3}, {"parameters", {{"gap_frames", 12}}}, {"seed", 1}, {"error", "boom <x>"}}}},
      {"missing", json::array()}};
  const json probes = json::array({{{"value", 1}, {"mean", 0}}, {{"value", 8}, {"mean", 1}}});
  const json answer = {{"outcome", "boundary"}, {"passes", "below"}, {"last_pass", 7},
                       {"first_fail", 8}, {"probes", probes}};
  const json search = {{"parameter", "gap_frames"}, {"range", "[1, 60]"}, {"target", "IDSW<=0"},
                       {"seeds", {1, 2}}, {"configurations", {{"mht-ekf", answer}}}};
  const std::string html = SweepReportHtml(summary, &search, "sweep");
  EXPECT_NE(html.find("id=\"summary-table\""), std::string::npos);
  EXPECT_NE(html.find("<td>0.500 ± 0.100</td>"), std::string::npos);
  EXPECT_NE(html.find("IDF1 (mean) vs gap_frames"), std::string::npos);
  EXPECT_NE(html.find("identity kept (detection_gap) (mean) vs gap_frames"), std::string::npos);
  EXPECT_NE(html.find("id=\"search-table\""), std::string::npos);
  EXPECT_NE(html.find("<td>boundary</td><td>below</td><td>7</td><td>8</td>"), std::string::npos);
  EXPECT_NE(html.find("boom &lt;x&gt;"), std::string::npos);
  EXPECT_NE(html.find("fam&lt;ily&gt;"), std::string::npos);
  EXPECT_EQ(Count(html, "<polyline class=\"series\""), 1);
}

class OverlayTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("skytrack_report_" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    SequenceInfo info;
    info.name = "s";
    info.length_frames = 10;
    info.image_width_px = 200;
    info.image_height_px = 100;
    WriteSequenceInfo((dir_ / "seqinfo.ini").string(), info);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

TEST_F(OverlayTest, TilesTruthAndEachConfigurationOnGreyWithoutImages) {
  GroundTruthBox g;
  g.frame = 1;
  g.id = 1;
  g.box = {40, 40, 40, 40};
  TrackBox t;
  t.frame = 1;
  t.id = 5;
  t.box = {40, 40, 40, 40};
  EventRecord e;
  e.first_frame = 1;
  e.last_frame = 3;
  e.entities = {1};
  OverlayOptions o;
  o.max_frames = 4;  // 10 frames: every 3rd (1, 4, 7, 10)
  const auto frames = RenderOverlay(dir_.string(), {g}, {{"a", {t}}, {"b", {}}}, {e}, o);
  ASSERT_EQ(frames.size(), 4u);
  EXPECT_EQ(frames[1].frame, 4);
  ASSERT_EQ(frames[0].active_events.size(), 1u);
  EXPECT_EQ(frames[0].active_events[0], "detection_gap 1-3 entity 1");
  EXPECT_TRUE(frames[1].active_events.empty());
  const std::vector<uchar> bytes(frames[0].jpeg.begin(), frames[0].jpeg.end());
  const cv::Mat img = cv::imdecode(bytes, cv::IMREAD_COLOR);
  ASSERT_FALSE(img.empty());
  // 3 tiles of 200 x 100 in 2 columns with 2 px gaps.
  EXPECT_EQ(img.cols, 402);
  EXPECT_EQ(img.rows, 202);
  // The truth box's left edge is drawn in id 1's colour (thick: an event concerns it); the
  // background away from boxes is the grey.
  int b, gg, r;
  IdColourBgr(1, &b, &gg, &r);
  const cv::Vec3b edge = img.at<cv::Vec3b>(60, 40);
  EXPECT_NEAR(edge[0], b, 40);
  EXPECT_NEAR(edge[1], gg, 40);
  EXPECT_NEAR(edge[2], r, 40);
  const cv::Vec3b bg = img.at<cv::Vec3b>(60, 150);
  EXPECT_NEAR(bg[0], 96, 12);
  EXPECT_NEAR(bg[2], 96, 12);
  // The same input gives the same bytes.
  EXPECT_EQ(RenderOverlay(dir_.string(), {g}, {{"a", {t}}, {"b", {}}}, {e}, o)[0].jpeg, frames[0].jpeg);
}

TEST(IdColour, NeighbouringIdsDiffer) {
  int b1, g1, r1, b2, g2, r2;
  IdColourBgr(1, &b1, &g1, &r1);
  IdColourBgr(2, &b2, &g2, &r2);
  EXPECT_GT(std::abs(b1 - b2) + std::abs(g1 - g2) + std::abs(r1 - r2), 60);
}

TEST(DetectFolder, NamesWhatIsMissing) {
  const fs::path d = fs::temp_directory_path() / "skytrack_report_detect";
  fs::remove_all(d);
  fs::create_directories(d);
  try {
    DetectFolder(d.string());
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("neither a run folder (no run.json"), std::string::npos) << e.what();
  }
  std::ofstream(d / "plan.json") << "{}";
  EXPECT_THROW(
      {
        try {
          DetectFolder(d.string());
        } catch (const InputError& e) {
          EXPECT_NE(std::string(e.what()).find("sweep-merge"), std::string::npos) << e.what();
          throw;
        }
      },
      InputError);
  std::ofstream(d / "summary.json") << "{}";
  EXPECT_EQ(DetectFolder(d.string()), FolderKind::kSweep);
  std::ofstream(d / "run.json") << "{}";
  EXPECT_EQ(DetectFolder(d.string()), FolderKind::kRun);
  EXPECT_THROW(DetectFolder((d / "nope").string()), InputError);
  fs::remove_all(d);
}

}  // namespace
}  // namespace skytrack::report
