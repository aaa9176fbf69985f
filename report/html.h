#pragma once
// The pieces of a self-contained HTML page: escaping, base64 data URIs, tables and small SVG
// charts (line and grouped bar), written as text with no script and no external file. Pure
// string building: no OpenCV, no file I/O, so every piece is unit-testable.
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace skytrack::report {

// Text for an HTML element or a quoted attribute: & < > " ' escaped.
std::string EscapeHtml(std::string_view text);

// RFC 4648 base64 (with '=' padding) of raw bytes.
std::string Base64(std::string_view bytes);
// "data:MIME;base64,..." of raw bytes.
std::string DataUri(std::string_view mime, std::string_view bytes);

// The colour of the i-th series (configuration) of a chart: a fixed, distinguishable palette
// that repeats after 10. "#rrggbb".
std::string SeriesColour(int index);

// A table; cells are plain text (escaped when rendered). A row whose `css_class` is not empty
// gets it as its class attribute (e.g. "sub" for the per-class rows under a configuration).
struct TableRow {
  std::vector<std::string> cells;
  std::string css_class;
};
struct Table {
  std::string id;                   // the element id; "" none
  std::vector<std::string> header;
  std::vector<TableRow> rows;
};
std::string RenderTable(const Table& table);

// A line chart: one polyline per series over numeric x, y; axes with ticks, a legend.
struct LineSeries {
  std::string name;
  std::vector<double> x, y;         // same length
  bool dashed = false;
  int colour_index = 0;             // SeriesColour
};
struct LineChart {
  std::string title, x_label, y_label;
  std::vector<LineSeries> series;
  std::optional<double> y_min, y_max;  // default: the data's range (0..1 when it fits)
};
// An <svg> element of width x height px with class "chart line-chart"; each series is a
// <polyline class="series">. A chart without points says "no data" in its place.
std::string RenderLineChart(const LineChart& chart, int width_px = 640, int height_px = 300);

// A grouped bar chart: one group per category (x), one bar per series in each group; a missing
// value (nullopt) draws no bar and a "-" label.
struct BarChart {
  std::string title, y_label;
  std::vector<std::string> series_names;  // the legend, colour = SeriesColour(index)
  std::vector<std::string> categories;
  std::vector<std::vector<std::optional<double>>> values;  // [category][series]
  std::optional<double> y_min, y_max;     // default 0 .. the largest value (1 when <= 1)
};
// An <svg> element with class "chart bar-chart"; each bar a <rect class="bar">.
std::string RenderBarChart(const BarChart& chart, int width_px = 640, int height_px = 300);

// A number for a table cell: `digits` after the point; "-" for a missing or non-finite value.
std::string FormatFixed(std::optional<double> value, int digits);

}  // namespace skytrack::report
