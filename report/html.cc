#include "report/html.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>

namespace skytrack::report {
namespace {

// A tick or axis number: up to 4 significant digits, no trailing zeros.
std::string Tick(double v) {
  if (std::fabs(v) < 1e-12) v = 0;
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4g", v);
  return buf;
}

// Coordinates in the SVG are written with 0.1 px precision (smaller files, stable text).
std::string Px(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f", v);
  return buf;
}

// Evenly spaced "nice" ticks (1, 2, 5 x 10^k steps) covering [lo, hi].
std::vector<double> NiceTicks(double lo, double hi, int target = 5) {
  if (!(hi > lo)) return {lo};
  const double raw = (hi - lo) / target;
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  double step = mag;
  for (double m : {1.0, 2.0, 5.0, 10.0})
    if (raw <= m * mag + 1e-12) { step = m * mag; break; }
  std::vector<double> t;
  for (double v = std::ceil(lo / step - 1e-9) * step; v <= hi + 1e-9 * step; v += step) t.push_back(v);
  return t;
}

struct Frame {  // the plot area inside the svg
  double left = 56, right, top = 44, bottom;
};

void OpenSvg(std::ostringstream& s, const char* css, const std::string& title, int w, int h) {
  s << "<svg class=\"chart " << css << "\" width=\"" << w
    << "\" height=\"" << h << "\" viewBox=\"0 0 " << w << ' ' << h << "\" role=\"img\">";
  s << "<title>" << EscapeHtml(title) << "</title>";
  s << "<text class=\"chart-title\" x=\"" << w / 2 << "\" y=\"16\" text-anchor=\"middle\">"
    << EscapeHtml(title) << "</text>";
}

// One row of legend items under the title.
void Legend(std::ostringstream& s, const std::vector<std::pair<std::string, std::string>>& items,
            double x0, const std::vector<bool>& dashed) {
  double x = x0;
  for (size_t i = 0; i < items.size(); ++i) {
    const bool d = i < dashed.size() && dashed[i];
    s << "<line x1=\"" << Px(x) << "\" y1=\"30\" x2=\"" << Px(x + 18) << "\" y2=\"30\" stroke=\""
      << items[i].second << "\" stroke-width=\"3\"" << (d ? " stroke-dasharray=\"5,3\"" : "")
      << "/>";
    s << "<text class=\"legend\" x=\"" << Px(x + 22) << "\" y=\"34\">" << EscapeHtml(items[i].first)
      << "</text>";
    x += 30 + 7.0 * static_cast<double>(items[i].first.size());
  }
}

void YAxis(std::ostringstream& s, const Frame& f, double lo, double hi, const std::string& label,
           double w) {
  for (double t : NiceTicks(lo, hi)) {
    const double y = f.bottom - (t - lo) / (hi - lo) * (f.bottom - f.top);
    s << "<line class=\"grid\" x1=\"" << Px(f.left) << "\" y1=\"" << Px(y) << "\" x2=\""
      << Px(f.right) << "\" y2=\"" << Px(y) << "\"/>";
    s << "<text class=\"tick\" x=\"" << Px(f.left - 4) << "\" y=\"" << Px(y + 4)
      << "\" text-anchor=\"end\">" << Tick(t) << "</text>";
  }
  s << "<line class=\"axis\" x1=\"" << Px(f.left) << "\" y1=\"" << Px(f.top) << "\" x2=\""
    << Px(f.left) << "\" y2=\"" << Px(f.bottom) << "\"/>";
  s << "<line class=\"axis\" x1=\"" << Px(f.left) << "\" y1=\"" << Px(f.bottom) << "\" x2=\""
    << Px(f.right) << "\" y2=\"" << Px(f.bottom) << "\"/>";
  s << "<text class=\"axis-label\" transform=\"translate(12," << Px((f.top + f.bottom) / 2)
    << ") rotate(-90)\" text-anchor=\"middle\">" << EscapeHtml(label) << "</text>";
  (void)w;
}

void NoData(std::ostringstream& s, int w, int h) {
  s << "<text class=\"no-data\" x=\"" << w / 2 << "\" y=\"" << h / 2
    << "\" text-anchor=\"middle\">no data</text>";
}

// y range: the given ends, else the data's, widened to [0, 1] when the data lies in it.
std::pair<double, double> YRange(double dmin, double dmax, std::optional<double> lo,
                                 std::optional<double> hi) {
  double a = lo ? *lo : (dmin >= 0 && dmax <= 1 ? 0.0 : std::min(0.0, dmin));
  double b = hi ? *hi : (dmin >= 0 && dmax <= 1 ? 1.0 : dmax);
  if (!(b > a)) b = a + 1;
  return {a, b};
}

}  // namespace

std::string EscapeHtml(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  for (char c : text) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&#39;"; break;
      default: out += c;
    }
  }
  return out;
}

std::string Base64(std::string_view bytes) {
  static const char* kAlphabet =
      "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  size_t i = 0;
  for (; i + 2 < bytes.size(); i += 3) {
    const unsigned v = (static_cast<unsigned char>(bytes[i]) << 16) |
                       (static_cast<unsigned char>(bytes[i + 1]) << 8) |
                       static_cast<unsigned char>(bytes[i + 2]);
    out += kAlphabet[(v >> 18) & 63];
    out += kAlphabet[(v >> 12) & 63];
    out += kAlphabet[(v >> 6) & 63];
    out += kAlphabet[v & 63];
  }
  const size_t rest = bytes.size() - i;
  if (rest == 1) {
    const unsigned v = static_cast<unsigned char>(bytes[i]) << 16;
    out += kAlphabet[(v >> 18) & 63];
    out += kAlphabet[(v >> 12) & 63];
    out += "==";
  } else if (rest == 2) {
    const unsigned v = (static_cast<unsigned char>(bytes[i]) << 16) |
                       (static_cast<unsigned char>(bytes[i + 1]) << 8);
    out += kAlphabet[(v >> 18) & 63];
    out += kAlphabet[(v >> 12) & 63];
    out += kAlphabet[(v >> 6) & 63];
    out += '=';
  }
  return out;
}

std::string DataUri(std::string_view mime, std::string_view bytes) {
  return "data:" + std::string(mime) + ";base64," + Base64(bytes);
}

std::string SeriesColour(int index) {
  // Tableau 10: distinguishable, and readable on white.
  static const char* kPalette[] = {"#4e79a7", "#f28e2b", "#e15759", "#76b7b2", "#59a14f",
                                   "#edc948", "#b07aa1", "#ff9da7", "#9c755f", "#bab0ac"};
  const int n = 10;
  return kPalette[((index % n) + n) % n];
}

std::string FormatFixed(std::optional<double> value, int digits) {
  if (!value || !std::isfinite(*value)) return "-";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, *value);
  return buf;
}

std::string RenderTable(const Table& table) {
  std::ostringstream s;
  s << "<table class=\"scores\"";
  if (!table.id.empty()) s << " id=\"" << EscapeHtml(table.id) << "\"";
  s << "><thead><tr>";
  for (const std::string& h : table.header) s << "<th>" << EscapeHtml(h) << "</th>";
  s << "</tr></thead><tbody>";
  for (const TableRow& r : table.rows) {
    s << "<tr";
    if (!r.css_class.empty()) s << " class=\"" << EscapeHtml(r.css_class) << "\"";
    s << ">";
    for (const std::string& c : r.cells) s << "<td>" << EscapeHtml(c) << "</td>";
    s << "</tr>";
  }
  s << "</tbody></table>";
  return s.str();
}

std::string RenderLineChart(const LineChart& chart, int w, int h) {
  std::ostringstream s;
  OpenSvg(s, "line-chart", chart.title, w, h);
  double xmin = std::numeric_limits<double>::infinity(), xmax = -xmin, ymin = xmin, ymax = -xmin;
  for (const LineSeries& ser : chart.series)
    for (size_t i = 0; i < ser.x.size() && i < ser.y.size(); ++i) {
      if (!std::isfinite(ser.x[i]) || !std::isfinite(ser.y[i])) continue;
      xmin = std::min(xmin, ser.x[i]);
      xmax = std::max(xmax, ser.x[i]);
      ymin = std::min(ymin, ser.y[i]);
      ymax = std::max(ymax, ser.y[i]);
    }
  if (!(xmax >= xmin)) {
    NoData(s, w, h);
    s << "</svg>";
    return s.str();
  }
  if (!(xmax > xmin)) { xmin -= 0.5; xmax += 0.5; }
  const auto [lo, hi] = YRange(ymin, ymax, chart.y_min, chart.y_max);
  Frame f;
  f.right = w - 16;
  f.bottom = h - 36;
  std::vector<std::pair<std::string, std::string>> items;
  std::vector<bool> dashed;
  for (const LineSeries& ser : chart.series) {
    items.emplace_back(ser.name, SeriesColour(ser.colour_index));
    dashed.push_back(ser.dashed);
  }
  Legend(s, items, f.left, dashed);
  YAxis(s, f, lo, hi, chart.y_label, w);
  for (double t : NiceTicks(xmin, xmax)) {
    const double x = f.left + (t - xmin) / (xmax - xmin) * (f.right - f.left);
    s << "<text class=\"tick\" x=\"" << Px(x) << "\" y=\"" << Px(f.bottom + 14)
      << "\" text-anchor=\"middle\">" << Tick(t) << "</text>";
  }
  s << "<text class=\"axis-label\" x=\"" << Px((f.left + f.right) / 2) << "\" y=\"" << h - 6
    << "\" text-anchor=\"middle\">" << EscapeHtml(chart.x_label) << "</text>";
  for (const LineSeries& ser : chart.series) {
    s << "<polyline class=\"series\" data-series=\"" << EscapeHtml(ser.name)
      << "\" fill=\"none\" stroke=\"" << SeriesColour(ser.colour_index) << "\" stroke-width=\"2\""
      << (ser.dashed ? " stroke-dasharray=\"6,4\"" : "") << " points=\"";
    for (size_t i = 0; i < ser.x.size() && i < ser.y.size(); ++i) {
      if (!std::isfinite(ser.x[i]) || !std::isfinite(ser.y[i])) continue;
      const double x = f.left + (ser.x[i] - xmin) / (xmax - xmin) * (f.right - f.left);
      const double yc = std::clamp(ser.y[i], lo, hi);
      const double y = f.bottom - (yc - lo) / (hi - lo) * (f.bottom - f.top);
      s << Px(x) << ',' << Px(y) << ' ';
    }
    s << "\"/>";
  }
  s << "</svg>";
  return s.str();
}

std::string RenderBarChart(const BarChart& chart, int w, int h) {
  std::ostringstream s;
  OpenSvg(s, "bar-chart", chart.title, w, h);
  double dmax = -std::numeric_limits<double>::infinity(), dmin = -dmax;
  for (const auto& row : chart.values)
    for (const auto& v : row)
      if (v && std::isfinite(*v)) { dmax = std::max(dmax, *v); dmin = std::min(dmin, *v); }
  const size_t nseries = chart.series_names.size();
  if (chart.categories.empty() || nseries == 0 || !(dmax >= dmin)) {
    NoData(s, w, h);
    s << "</svg>";
    return s.str();
  }
  const auto [lo, hi] = YRange(std::min(0.0, dmin), dmax, chart.y_min, chart.y_max);
  Frame f;
  f.right = w - 16;
  f.bottom = h - 50;
  std::vector<std::pair<std::string, std::string>> items;
  for (size_t i = 0; i < nseries; ++i)
    items.emplace_back(chart.series_names[i], SeriesColour(static_cast<int>(i)));
  Legend(s, items, f.left, {});
  YAxis(s, f, lo, hi, chart.y_label, w);
  const double group_w = (f.right - f.left) / static_cast<double>(chart.categories.size());
  const double bar_w = group_w * 0.8 / static_cast<double>(nseries);
  for (size_t c = 0; c < chart.categories.size(); ++c) {
    const double gx = f.left + group_w * static_cast<double>(c) + group_w * 0.1;
    for (size_t i = 0; i < nseries; ++i) {
      const double x = gx + bar_w * static_cast<double>(i);
      const std::optional<double> v =
          c < chart.values.size() && i < chart.values[c].size() ? chart.values[c][i] : std::nullopt;
      if (!v || !std::isfinite(*v)) {
        s << "<text class=\"tick\" x=\"" << Px(x + bar_w / 2) << "\" y=\"" << Px(f.bottom - 3)
          << "\" text-anchor=\"middle\">-</text>";
        continue;
      }
      const double vc = std::clamp(*v, lo, hi);
      const double y0 = f.bottom - (std::max(lo, 0.0) - lo) / (hi - lo) * (f.bottom - f.top);
      const double y1 = f.bottom - (vc - lo) / (hi - lo) * (f.bottom - f.top);
      s << "<rect class=\"bar\" x=\"" << Px(x) << "\" y=\"" << Px(std::min(y0, y1)) << "\" width=\""
        << Px(std::max(1.0, bar_w - 1)) << "\" height=\"" << Px(std::fabs(y0 - y1)) << "\" fill=\""
        << SeriesColour(static_cast<int>(i)) << "\"><title>" << EscapeHtml(chart.series_names[i])
        << " " << EscapeHtml(chart.categories[c]) << ": " << Tick(*v) << "</title></rect>";
    }
    s << "<text class=\"tick\" x=\"" << Px(gx + group_w * 0.4) << "\" y=\"" << Px(f.bottom + 14)
      << "\" text-anchor=\"middle\">" << EscapeHtml(chart.categories[c]) << "</text>";
  }
  s << "</svg>";
  return s.str();
}

}  // namespace skytrack::report
