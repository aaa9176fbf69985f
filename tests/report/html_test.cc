// The HTML pieces: escaping, base64, tables and the SVG charts.
#include "report/html.h"

#include <gtest/gtest.h>

namespace skytrack::report {
namespace {

int Count(const std::string& s, const std::string& what) {
  int n = 0;
  for (size_t p = s.find(what); p != std::string::npos; p = s.find(what, p + 1)) ++n;
  return n;
}

TEST(EscapeHtml, EscapesEveryMarkupCharacter) {
  EXPECT_EQ(EscapeHtml("a<b>&\"c'"), "a&lt;b&gt;&amp;&quot;c&#39;");
  EXPECT_EQ(EscapeHtml("plain-name_1"), "plain-name_1");
}

TEST(Base64, MatchesRfc4648TestVectors) {
  EXPECT_EQ(Base64(""), "");
  EXPECT_EQ(Base64("f"), "Zg==");
  EXPECT_EQ(Base64("fo"), "Zm8=");
  EXPECT_EQ(Base64("foo"), "Zm9v");
  EXPECT_EQ(Base64("foob"), "Zm9vYg==");
  EXPECT_EQ(Base64("fooba"), "Zm9vYmE=");
  EXPECT_EQ(Base64("foobar"), "Zm9vYmFy");
  EXPECT_EQ(Base64(std::string("\xff\x00\xfe", 3)), "/wD+");
  EXPECT_EQ(DataUri("image/jpeg", "foo"), "data:image/jpeg;base64,Zm9v");
}

TEST(RenderTable, WritesHeaderRowsAndEscapesCells) {
  Table t;
  t.id = "scores";
  t.header = {"configuration", "HOTA"};
  t.rows.push_back({{"<script>alert(1)</script>", "0.5"}, "configuration"});
  t.rows.push_back({{"pedestrian", "0.4"}, "sub"});
  const std::string html = RenderTable(t);
  EXPECT_NE(html.find("<table class=\"scores\" id=\"scores\">"), std::string::npos);
  EXPECT_EQ(Count(html, "<th>"), 2);
  EXPECT_EQ(Count(html, "<tr"), 3);
  EXPECT_NE(html.find("<tr class=\"sub\">"), std::string::npos);
  EXPECT_EQ(html.find("<script>"), std::string::npos);
  EXPECT_NE(html.find("&lt;script&gt;alert(1)&lt;/script&gt;"), std::string::npos);
}

TEST(RenderLineChart, OnePolylinePerSeriesInsideThePlot) {
  LineChart c;
  c.title = "EAO <curves>";
  c.series.push_back({"a&b", {1, 2, 3}, {0, 0.5, 1}, false, 0});
  c.series.push_back({"b", {1, 2}, {1, 1}, true, 1});
  const std::string svg = RenderLineChart(c, 400, 200);
  EXPECT_EQ(svg.rfind("<svg", 0), 0u);
  EXPECT_EQ(Count(svg, "<polyline class=\"series\""), 2);
  EXPECT_NE(svg.find("stroke-dasharray=\"6,4\""), std::string::npos);
  EXPECT_NE(svg.find("EAO &lt;curves&gt;"), std::string::npos);
  EXPECT_NE(svg.find("data-series=\"a&amp;b\""), std::string::npos);
  // y in [0, 1]: x = 1 at the left edge (56 px), y = 0 at the bottom (200 - 36 px), y = 1 at
  // the top (44 px); x = 3 at the right edge (400 - 16 px).
  EXPECT_NE(svg.find("points=\"56.0,164.0 220.0,104.0 384.0,44.0 \""), std::string::npos);
}

TEST(RenderLineChart, WithoutPointsSaysNoData) {
  LineChart c;
  c.title = "empty";
  const std::string svg = RenderLineChart(c);
  EXPECT_NE(svg.find("no data"), std::string::npos);
  EXPECT_EQ(svg.find("<polyline"), std::string::npos);
}

TEST(RenderBarChart, OneBarPerValueAndADashForAMissingOne) {
  BarChart c;
  c.title = "kept";
  c.series_names = {"greedy", "mht"};
  c.categories = {"detection_gap", "zoom"};
  c.values = {{1.0, 0.5}, {std::nullopt, 0.25}};
  c.y_min = 0;
  c.y_max = 1;
  const std::string svg = RenderBarChart(c, 400, 200);
  EXPECT_EQ(Count(svg, "<rect class=\"bar\""), 3);
  EXPECT_NE(svg.find(">-</text>"), std::string::npos);
  EXPECT_NE(svg.find("detection_gap"), std::string::npos);
  // The bar of value 1 spans the whole plot height: 44 .. 150 px.
  EXPECT_NE(svg.find("y=\"44.0\" width="), std::string::npos);
  EXPECT_NE(svg.find("height=\"106.0\""), std::string::npos);
}

TEST(FormatFixed, DashForMissingOrNonFinite) {
  EXPECT_EQ(FormatFixed(0.41234, 3), "0.412");
  EXPECT_EQ(FormatFixed(std::nullopt, 3), "-");
  EXPECT_EQ(FormatFixed(std::numeric_limits<double>::quiet_NaN(), 3), "-");
}

}  // namespace
}  // namespace skytrack::report
