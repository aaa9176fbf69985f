// The report of a tiny run (scenarios/edge/detection_gap.yaml at 320x180, two configurations)
// opened in headless Chromium: after its script ran, the DOM holds the table rows, the SVG plots
// and the player's first frame, and a screenshot is not blank. Skipped when chromium is not on
// PATH (tools/install-deps installs it).
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "tests/common/command.h"

namespace skytrack::report {
namespace {
namespace fs = std::filesystem;
using skytrack::testing::RunSkytrack;
using skytrack::testing::Slurp;

int Count(const std::string& s, const std::string& what) {
  int n = 0;
  for (size_t p = s.find(what); p != std::string::npos; p = s.find(what, p + 1)) ++n;
  return n;
}

TEST(ReportInBrowser, RendersTableChartsAndPlayer) {
  if (std::system("command -v chromium >/dev/null 2>&1") != 0)
    GTEST_SKIP() << "chromium is not on PATH: the browser check needs Debian's chromium "
                    "(tools/install-deps installs it)";
  const fs::path dir = fs::temp_directory_path() / "skytrack_report_browser";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string scenario = std::string(SKYTRACK_SCENARIOS_DIR) + "/edge/detection_gap.yaml";
  auto r = RunSkytrack("run '" + scenario + "' --width 320 --height 180 --trackers greedy-ekf,mht-ekf"
                       " --quiet --out '" + (dir / "run").string() + "'", dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const fs::path html = dir / "report.html";
  r = RunSkytrack("report '" + (dir / "run").string() + "' --out '" + html.string() + "'", dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("wrote " + html.string()), std::string::npos) << r.out;
  ASSERT_TRUE(fs::exists(html));
  EXPECT_LT(fs::file_size(html), 20u * 1024 * 1024);

  // The DOM after the page's script ran.
  const std::string chromium = "timeout 60 chromium --headless --no-sandbox --disable-gpu "
                               "--no-first-run --user-data-dir='" + (dir / "profile").string() + "' ";
  const fs::path dom = dir / "dom.html";
  ASSERT_EQ(std::system((chromium + "--dump-dom 'file://" + html.string() + "' >'" + dom.string() +
                         "' 2>/dev/null").c_str()),
            0);
  const std::string d = Slurp(dom);
  EXPECT_NE(d.find("data-rendered=\"1\""), std::string::npos) << "the page's script did not finish";
  // Two configurations with a pedestrian row each, 6 score-table rows in all (4 + 2 scorecard rows
  // + 1 event row = 7 rows in table.scores).
  std::smatch m;
  ASSERT_TRUE(std::regex_search(d, m, std::regex("data-table-rows=\"(\\d+)\"")));
  EXPECT_EQ(std::stoi(m[1]), 7);
  EXPECT_NE(d.find("<td>greedy-ekf</td>"), std::string::npos);
  EXPECT_NE(d.find("<td>pedestrian</td>"), std::string::npos);
  // EAO chart (4 polylines) and two scorecard bar charts.
  ASSERT_TRUE(std::regex_search(d, m, std::regex("data-charts=\"(\\d+)\"")));
  EXPECT_EQ(std::stoi(m[1]), 3);
  EXPECT_EQ(Count(d, "<polyline class=\"series\""), 4);
  EXPECT_GE(Count(d, "<rect class=\"bar\""), 4);
  // The player: 50 frames, the first one shown by the script.
  ASSERT_TRUE(std::regex_search(d, m, std::regex("data-frames=\"(\\d+)\"")));
  EXPECT_EQ(std::stoi(m[1]), 50);
  EXPECT_TRUE(std::regex_search(d, std::regex("<img id=\"frame-img\"[^>]*src=\"data:image/jpeg;base64,")))
      << "the player's image was not set";
  EXPECT_NE(d.find("frame 1 (1 of 50)"), std::string::npos);

  // A screenshot that is not blank.
  const fs::path png = dir / "shot.png";
  ASSERT_EQ(std::system((chromium + "--hide-scrollbars --window-size=1280,2000 --screenshot='" +
                         png.string() + "' 'file://" + html.string() + "' >/dev/null 2>&1").c_str()),
            0);
  const cv::Mat shot = cv::imread(png.string(), cv::IMREAD_GRAYSCALE);
  ASSERT_FALSE(shot.empty()) << png;
  EXPECT_EQ(shot.cols, 1280);
  cv::Scalar mean, sd;
  cv::meanStdDev(shot, mean, sd);
  EXPECT_GT(sd[0], 10.0) << "the screenshot is (nearly) blank";
  fs::remove_all(dir);
}

}  // namespace
}  // namespace skytrack::report

namespace skytrack::report {
namespace {

TEST(ReportCommand, BadFolderOrFileIsExit2NamingIt) {
  const fs::path dir = fs::temp_directory_path() / "skytrack_report_command";
  fs::remove_all(dir);
  fs::create_directories(dir / "run");
  auto r = RunSkytrack("report '" + (dir / "run").string() + "'", dir);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("neither a run folder (no run.json"), std::string::npos) << r.err;
  std::ofstream(dir / "run" / "run.json") << "{\"complete\": true}\n";
  std::ofstream(dir / "run" / "scores.json") << "{\"configurations\": ";
  r = RunSkytrack("report '" + (dir / "run").string() + "'", dir);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("scores.json: error: cannot read: not a JSON object"), std::string::npos) << r.err;
  r = RunSkytrack("report '" + (dir / "run").string() + "' --max-frames 0", dir);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--max-frames: 0: must be an integer in [1, 100000]"), std::string::npos) << r.err;
  fs::remove_all(dir);
}

}  // namespace
}  // namespace skytrack::report
