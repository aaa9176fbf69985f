#include "report/report.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "core/error.h"
#include "core/file_io.h"
#include "core/mot_io.h"
#include "report/html.h"

namespace skytrack::report {
namespace fs = std::filesystem;
using nlohmann::json;
namespace {

// ---- reading ----

json ReadJson(const fs::path& path) {
  CheckReadableFile(path.string());
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  json j = json::parse(s.str(), nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded() || !j.is_object())
    throw InputError(path.string(), "cannot read: not a JSON object (is the file cut part-way?)");
  return j;
}

// The member `key` of `j` when both are the expected type, else an empty object / array: the
// page shows what a file has and "-" for the rest (null members included).
const json& Member(const json& j, const std::string& key, bool want_array) {
  static const json kObject = json::object(), kArray = json::array();
  const json& fallback = want_array ? kArray : kObject;
  if (!j.is_object()) return fallback;
  const auto it = j.find(key);
  if (it == j.end() || (want_array ? !it->is_array() : !it->is_object())) return fallback;
  return *it;
}
const json& Obj(const json& j, const std::string& key) { return Member(j, key, false); }
const json& Arr(const json& j, const std::string& key) { return Member(j, key, true); }

std::optional<double> Num(const json& j, const std::string& key) {
  if (!j.is_object()) return std::nullopt;
  const auto it = j.find(key);
  if (it == j.end() || !it->is_number()) return std::nullopt;
  return it->get<double>();
}

std::string Str(const json& j, const std::string& key, const std::string& fallback = "") {
  if (!j.is_object()) return fallback;
  const auto it = j.find(key);
  if (it == j.end()) return fallback;
  if (it->is_string()) return it->get<std::string>();
  if (it->is_number_integer()) return std::to_string(it->get<long long>());
  if (it->is_number()) return FormatNumber(it->get<double>());
  return fallback;
}

// A JSON value inside a <script> element: "</" cannot end the element early.
std::string ScriptJson(const json& j) {
  std::string s = j.dump();
  std::string out;
  out.reserve(s.size());
  for (size_t i = 0; i < s.size(); ++i) {
    if (s[i] == '<' && i + 1 < s.size() && s[i + 1] == '/') { out += "<\\/"; ++i; continue; }
    out += s[i];
  }
  return out;
}

// ---- the page frame ----

const char* kCss = R"(
body{font-family:system-ui,-apple-system,"Segoe UI",Roboto,sans-serif;margin:24px auto;max-width:1100px;color:#222;padding:0 16px}
h1{font-size:22px;margin-bottom:4px}h2{font-size:18px;border-bottom:1px solid #ddd;padding-bottom:4px;margin-top:32px}
h3{font-size:15px;margin:18px 0 6px}.meta{color:#555;font-size:13px}nav a{margin-right:14px;font-size:13px}
table.scores{border-collapse:collapse;font-size:13px;margin:8px 0}table.scores th,table.scores td{border:1px solid #ddd;padding:3px 8px;text-align:right}
table.scores th{background:#f4f4f4}table.scores td:first-child,table.scores th:first-child{text-align:left}
table.scores tr.sub td{color:#666;background:#fafafa}table.scores tr.sub td:first-child{padding-left:22px}
svg.chart{background:#fff;border:1px solid #e4e4e4;margin:6px 12px 6px 0;font-size:11px}
svg .chart-title{font-size:13px;font-weight:600}svg .grid{stroke:#eee}svg .axis{stroke:#888}svg .tick{fill:#555}
svg .axis-label{fill:#333}svg .legend{fill:#333}svg .no-data{fill:#999;font-size:14px}
.charts{display:flex;flex-wrap:wrap}#player img{width:100%;max-width:960px;border:1px solid #ccc;display:block;image-rendering:auto}
#player .controls{margin:6px 0;display:flex;gap:10px;align-items:center;font-size:13px}#frame-slider{flex:1}
#frame-events{font-size:13px;color:#a35a00;min-height:18px}.note{font-size:12px;color:#666}
)";

const char* kScript = R"(
(function(){
  var data=document.getElementById('frames-data');
  var frames=data?JSON.parse(data.textContent):[];
  var img=document.getElementById('frame-img'),slider=document.getElementById('frame-slider');
  var label=document.getElementById('frame-label'),ev=document.getElementById('frame-events');
  var play=document.getElementById('frame-play'),timer=null,cur=0;
  function show(i){
    if(!frames.length)return;cur=Math.max(0,Math.min(frames.length-1,i));var f=frames[cur];
    img.src=f.src;slider.value=cur;label.textContent='frame '+f.frame+' ('+(cur+1)+' of '+frames.length+')';
    ev.textContent=f.events.length?('events: '+f.events.join('; ')):'no event active';
  }
  if(frames.length){
    slider.max=frames.length-1;slider.oninput=function(){show(+slider.value);};
    play.onclick=function(){
      if(timer){clearInterval(timer);timer=null;play.textContent='play';return;}
      play.textContent='pause';timer=setInterval(function(){show(cur+1>=frames.length?0:cur+1);},200);
    };
    document.addEventListener('keydown',function(e){if(e.key==='ArrowRight')show(cur+1);if(e.key==='ArrowLeft')show(cur-1);});
    show(0);
  }
  var b=document.body;
  b.setAttribute('data-charts',String(document.querySelectorAll('svg.chart').length));
  b.setAttribute('data-table-rows',String(document.querySelectorAll('table.scores tbody tr').length));
  b.setAttribute('data-frames',String(frames.length));
  b.setAttribute('data-rendered','1');
})();
)";

std::string Page(const std::string& title, const std::string& meta, const std::string& nav,
                 const std::string& body) {
  std::ostringstream s;
  s << "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">"
    << "<meta name=\"generator\" content=\"skytrack report\"><title>" << EscapeHtml(title)
    << "</title><style>" << kCss << "</style></head>\n<body data-rendered=\"0\">\n<h1>"
    << EscapeHtml(title) << "</h1>\n<p class=\"meta\">" << meta << "</p>\n<nav>" << nav
    << "</nav>\n"
    << body << "\n<script>" << kScript << "</script>\n</body></html>\n";
  return s.str();
}

// The score columns of the run and sweep tables: (JSON key, header, digits).
struct Column {
  const char* key;
  const char* header;
  int digits;
};
const std::vector<Column>& ScoreColumns() {
  static const std::vector<Column> c = {{"EAO_oUID", "EAO oUID", 4}, {"EAO_aUID", "EAO aUID", 4},
                                        {"HOTA", "HOTA", 3},         {"IDF1", "IDF1", 3},
                                        {"MOTA", "MOTA", 3},         {"IDSW", "IDSW", 0},
                                        {"DetA", "DetA", 3},         {"AssA", "AssA", 3}};
  return c;
}

// ---- run page sections ----

std::string ScoreTable(const json& configurations) {
  Table t;
  t.id = "score-table";
  t.header = {"configuration"};
  for (const Column& c : ScoreColumns()) t.header.push_back(c.header);
  for (const auto& [name, m] : configurations.items()) {
    TableRow row{{name}, "configuration"};
    for (const Column& c : ScoreColumns()) row.cells.push_back(FormatFixed(Num(m, c.key), c.digits));
    t.rows.push_back(row);
    for (const auto& [cls, cm] : Obj(Obj(m, "per_class"), "classes").items()) {
        TableRow sub{{cls}, "sub"};
        for (const Column& c : ScoreColumns())
          sub.cells.push_back(FormatFixed(Num(cm, c.key), c.digits));
        t.rows.push_back(sub);
      }
  }
  return RenderTable(t);
}

// The closed loop's metrics (docs/closed_loop.md "Metrics"): a row per configuration and the
// oracle's; empty for an open-loop run.
std::string ClosedLoopSection(const json& scores) {
  const json configurations = Obj(scores, "configurations");
  Table t;
  t.id = "closed-loop-table";
  t.header = {"configuration", "time on target", "locked on target", "centring error px",
              "centring error %", "lock losses", "mean re-lock s", "target height px"};
  const auto add = [&](const std::string& name, const json& c, const std::string& css) {
    const json relock = c.contains("relock_time_s") ? c["relock_time_s"] : json();
    t.rows.push_back({{name, FormatFixed(Num(c, "time_on_target"), 3),
                       FormatFixed(Num(c, "track_on_target"), 3),
                       FormatFixed(Num(c, "centring_error_px"), 1),
                       FormatFixed(Num(c, "centring_error_pct"), 1), Str(c, "lock_losses"),
                       relock.is_number() ? FormatFixed(relock.get<double>(), 1) : "-",
                       FormatFixed(Num(c, "target_height_px"), 1)},
                      css});
  };
  for (const auto& [name, m] : configurations.items())
    if (m.contains("closed_loop")) add(name, m["closed_loop"], "configuration");
  if (t.rows.empty()) return "";
  if (scores.contains("oracle") && scores["oracle"].contains("closed_loop"))
    add("oracle (the same controller on the true box)", scores["oracle"]["closed_loop"], "sub");
  return "<section id=\"closed-loop\"><h2>Closed loop</h2><p class=\"note\">Each configuration "
         "steered its own camera from its own tracks (docs/closed_loop.md); the designated "
         "target, from its designation on.</p>" +
         RenderTable(t) + "</section>\n";
}

std::string EaoChart(const json& configurations) {
  LineChart chart;
  chart.title = "EAO curves: average overlap Phi(N) (oUID solid, aUID dashed)";
  chart.x_label = "sequence length N (frames)";
  chart.y_label = "Phi(N)";
  chart.y_min = 0;
  chart.y_max = 1;
  int i = 0;
  for (const auto& [name, m] : configurations.items()) {
    for (const char* kind : {"oUID", "aUID"}) {
      const std::string key = std::string("EAO_curve_") + kind;
      if (!m.contains(key) || !m[key].is_array()) continue;
      LineSeries s;
      s.name = name + " " + kind;
      s.dashed = std::string(kind) == "aUID";
      s.colour_index = i;
      for (size_t n = 0; n < m[key].size(); ++n)
        if (m[key][n].is_number()) {
          s.x.push_back(static_cast<double>(n + 1));
          s.y.push_back(m[key][n].get<double>());
        }
      chart.series.push_back(s);
    }
    ++i;
  }
  std::ostringstream s;
  s << RenderLineChart(chart, 900, 320);
  // The EAO interval of each configuration (shared when the gt is the same).
  s << "<p class=\"note\">EAO = mean of Phi(N) over the interval";
  for (const auto& [name, m] : configurations.items())
    if (m.contains("EAO_interval") && m["EAO_interval"].is_array() && m["EAO_interval"].size() == 2) {
      s << "; " << EscapeHtml(name) << ": [" << m["EAO_interval"][0].dump() << ", "
        << m["EAO_interval"][1].dump() << "]";
    }
  s << " (docs/metrics.md).</p>";
  return s.str();
}

std::string ScorecardSection(const json& configurations) {
  std::vector<std::string> names;
  for (const auto& [name, m] : configurations.items()) names.push_back(name);
  // Kinds and (kind, param) binnings in the order the scorecards list them.
  std::vector<std::string> kinds;
  std::vector<std::pair<std::string, std::string>> binnings;
  for (const auto& [name, m] : configurations.items()) {
    const json& sc = Obj(m, "scorecard");
    for (const auto& [k, v] : Obj(sc, "by_kind").items())
        if (std::find(kinds.begin(), kinds.end(), k) == kinds.end()) kinds.push_back(k);
    for (const json& b : Arr(sc, "bins")) {
        const std::pair<std::string, std::string> kp{Str(b, "kind"), Str(b, "param")};
        if (std::find(binnings.begin(), binnings.end(), kp) == binnings.end()) binnings.push_back(kp);
      }
  }
  std::ostringstream s;
  if (kinds.empty()) {
    s << "<p class=\"note\">No event in sequence/events.csv: nothing to score per event.</p>";
    return s.str();
  }
  Table t;
  t.id = "scorecard-table";
  t.header = {"event kind", "configuration", "events", "entities", "kept", "switched", "lost",
              "not judged", "kept rate", "mean reacquire delay (frames)", "id switches",
              "new false tracks"};
  BarChart kept;
  kept.title = "identity kept per event kind";
  kept.y_label = "kept / judged";
  kept.series_names = names;
  kept.y_min = 0;
  kept.y_max = 1;
  for (const std::string& k : kinds) {
    kept.categories.push_back(k);
    std::vector<std::optional<double>> row;
    for (const auto& [name, m] : configurations.items()) {
      const json c = m.contains("scorecard") && m["scorecard"].contains("by_kind") &&
                             m["scorecard"]["by_kind"].contains(k)
                         ? Obj(Obj(m, "scorecard"), "by_kind")[k]
                         : json::object();
      row.push_back(Num(c, "kept_rate"));
      const double nj = Num(c, "no_before").value_or(0) + Num(c, "no_after").value_or(0);
      t.rows.push_back({{k, name, Str(c, "events", "-"), Str(c, "entities", "-"), Str(c, "kept", "-"),
                         Str(c, "switched", "-"), Str(c, "lost", "-"), FormatFixed(nj, 0),
                         FormatFixed(Num(c, "kept_rate"), 2),
                         FormatFixed(Num(c, "mean_reacquire_delay_frames"), 1),
                         Str(c, "id_switches", "-"), Str(c, "new_false_tracks", "-")},
                        ""});
    }
    kept.values.push_back(row);
  }
  s << RenderTable(t) << "<div class=\"charts\">" << RenderBarChart(kept, 520, 280);
  // Identity kept vs each parameter bin.
  for (const auto& [kind, param] : binnings) {
    BarChart c;
    c.title = "identity kept vs " + param + " (" + kind + ")";
    c.y_label = "kept / judged";
    c.series_names = names;
    c.y_min = 0;
    c.y_max = 1;
    std::vector<std::string> labels;
    for (const auto& [name, m] : configurations.items())
      for (const json& b : Arr(Obj(m, "scorecard"), "bins"))
        if (Str(b, "kind") == kind && Str(b, "param") == param) {
          const std::string l = Str(b, "bin", Str(b, "value"));
          if (std::find(labels.begin(), labels.end(), l) == labels.end()) labels.push_back(l);
        }
    for (const std::string& l : labels) {
      c.categories.push_back(l);
      std::vector<std::optional<double>> row;
      for (const auto& [name, m] : configurations.items()) {
        std::optional<double> v;
        for (const json& b : Arr(Obj(m, "scorecard"), "bins"))
          if (Str(b, "kind") == kind && Str(b, "param") == param && Str(b, "bin", Str(b, "value")) == l)
            v = Num(b, "kept_rate");
        row.push_back(v);
      }
      c.values.push_back(row);
    }
    s << RenderBarChart(c, 520, 280);
  }
  s << "</div>";
  // Every event with each configuration's outcomes.
  Table ev;
  ev.id = "events-table";
  ev.header = {"#", "kind", "frames", "entities", "params"};
  for (const std::string& n : names) ev.header.push_back(n);
  const json* first = nullptr;
  for (const auto& [name, m] : configurations.items())
    if (m.contains("scorecard")) { first = &Obj(m, "scorecard"); break; }
  if (first && !Arr(*first, "events").empty()) {
    const json& events = Arr(*first, "events");
    for (size_t i = 0; i < events.size(); ++i) {
      const json& e = events[i];
      std::string ents, params;
      for (const json& id : Arr(e, "entities")) ents += (ents.empty() ? "" : ",") + id.dump();
      for (const auto& [k, v] : Obj(e, "params").items())
        params += (params.empty() ? "" : " ") + k + "=" + (v.is_string() ? v.get<std::string>() : v.dump());
      TableRow row{{std::to_string(i + 1), Str(e, "kind"),
                    Str(e, "first_frame") + "-" + Str(e, "last_frame"), ents.empty() ? "all" : ents,
                    params},
                   ""};
      for (const auto& [name, m] : configurations.items()) {
        std::string cell;
        const json& evs = Arr(Obj(m, "scorecard"), "events");
        if (i < evs.size())
          for (const json& o : Arr(evs[i], "outcomes")) {
            cell += (cell.empty() ? "" : "; ") + Str(o, "gt_id") + ": " + Str(o, "outcome");
            if (Num(o, "reacquire_delay_frames")) cell += " +" + Str(o, "reacquire_delay_frames");
          }
        row.cells.push_back(cell.empty() ? "-" : cell);
      }
      ev.rows.push_back(row);
    }
    s << "<h3>Events</h3><p class=\"note\">Per configuration: gt id: outcome +frames until "
         "tracked again (docs/metrics.md \"Per-event scorecard\").</p>"
      << RenderTable(ev);
  }
  return s.str();
}

std::string PlayerSection(const std::vector<OverlayFrame>& frames) {
  if (frames.empty()) return "<p class=\"note\">No overlay (--no-overlay).</p>";
  json data = json::array();
  for (const OverlayFrame& f : frames)
    data.push_back({{"frame", f.frame}, {"src", DataUri("image/jpeg", f.jpeg)},
                    {"events", f.active_events}});
  std::ostringstream s;
  s << "<div id=\"player\"><img id=\"frame-img\" alt=\"overlay frame\">"
    << "<div class=\"controls\"><button id=\"frame-play\" type=\"button\">play</button>"
    << "<input id=\"frame-slider\" type=\"range\" min=\"0\" max=\"0\" value=\"0\">"
    << "<span id=\"frame-label\"></span></div><div id=\"frame-events\"></div></div>"
    << "<p class=\"note\">" << frames.size()
    << " frames. Truth and each configuration in its own tile; a box's colour and label are its "
       "id (gt ids on the truth tile, track ids on the others); thick truth boxes are the "
       "entities of an active event. Arrow keys step.</p>"
    << "<script type=\"application/json\" id=\"frames-data\">" << ScriptJson(data) << "</script>";
  return s.str();
}

// ---- sweep page sections ----

std::string MeanSd(const json& metrics, const std::string& key, int digits) {
  if (!metrics.contains(key)) return "-";
  const json& m = metrics[key];
  return FormatFixed(Num(m, "mean"), digits) + " ± " + FormatFixed(Num(m, "std"), digits);
}

}  // namespace

FolderKind DetectFolder(const std::string& dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec))
    throw InputError(dir, "cannot read: not a folder (expected a run or sweep folder)");
  if (fs::exists(fs::path(dir) / "run.json", ec)) return FolderKind::kRun;
  if (fs::exists(fs::path(dir) / "summary.json", ec)) return FolderKind::kSweep;
  if (fs::exists(fs::path(dir) / "plan.json", ec))
    throw InputError(dir, "a sweep folder without summary.json (not merged yet: run skytrack "
                          "sweep-merge " + dir + ")");
  throw InputError(dir, "neither a run folder (no run.json: skytrack run writes it last, so the "
                        "run is missing or incomplete) nor a sweep folder (no summary.json)");
}

std::string RunReportHtml(const json& scores, const std::vector<EventRecord>& events,
                          const std::vector<OverlayFrame>& frames, const std::string& title) {
  const json configurations = Obj(scores, "configurations");
  std::ostringstream meta;
  meta << "scenario " << EscapeHtml(Str(scores, "scenario", "?")) << " &middot; "
       << EscapeHtml(Str(scores, "frames", "?")) << " frames at "
       << EscapeHtml(Str(scores, "width_px", "?")) << "x" << EscapeHtml(Str(scores, "height_px", "?"))
       << " px &middot; " << configurations.size() << " configuration"
       << (configurations.size() == 1 ? "" : "s") << " &middot; " << events.size() << " event"
       << (events.size() == 1 ? "" : "s");
  const std::string nav = "<a href=\"#scores\">scores</a><a href=\"#eao\">EAO curves</a>"
                          "<a href=\"#scorecard\">per-event scorecard</a><a href=\"#overlay\">overlay</a>";
  std::ostringstream b;
  b << "<section id=\"scores\"><h2>Scores</h2><p class=\"note\">Each configuration's "
       "class-agnostic scores, then a row per class (docs/metrics.md). Ratios in [0, 1].</p>"
    << ScoreTable(configurations) << "</section>\n";
  b << ClosedLoopSection(scores);
  b << "<section id=\"eao\"><h2>EAO curves</h2>" << EaoChart(configurations) << "</section>\n";
  b << "<section id=\"scorecard\"><h2>Per-event scorecard</h2>" << ScorecardSection(configurations)
    << "</section>\n";
  b << "<section id=\"overlay\"><h2>Overlay</h2>" << PlayerSection(frames) << "</section>\n";
  return Page(title, meta.str(), nav, b.str());
}

std::string SweepReportHtml(const json& summary, const json* search, const std::string& title) {
  const json configurations = Obj(summary, "configurations");
  std::vector<std::string> names;
  for (const auto& [name, c] : configurations.items()) names.push_back(name);
  std::ostringstream meta;
  meta << "family " << EscapeHtml(Str(summary, "family", "?")) << " &middot; mode "
       << EscapeHtml(Str(summary, "mode", "?")) << " &middot; " << EscapeHtml(Str(summary, "samples", "?"))
       << " samples, " << EscapeHtml(Str(summary, "ok", "?")) << " ok &middot; "
       << EscapeHtml(Str(summary, "width_px", "?")) << "x" << EscapeHtml(Str(summary, "height_px", "?"))
       << " px";
  std::string nav = "<a href=\"#summary\">summary</a><a href=\"#bins\">per parameter</a>";
  if (search) nav += "<a href=\"#search\">breaking points</a>";
  nav += "<a href=\"#failed\">failed samples</a>";
  std::ostringstream b;
  // Mean and spread per configuration.
  Table t;
  t.id = "summary-table";
  t.header = {"configuration", "samples"};
  for (const Column& c : ScoreColumns()) t.header.push_back(std::string(c.header) + " mean ± sd");
  for (const auto& [name, c] : configurations.items()) {
    const json metrics = Obj(c, "metrics");
    TableRow row{{name, Str(c, "samples", "-")}, "configuration"};
    for (const Column& col : ScoreColumns()) row.cells.push_back(MeanSd(metrics, col.key, col.digits == 0 ? 2 : col.digits));
    t.rows.push_back(row);
  }
  b << "<section id=\"summary\"><h2>Summary</h2><p class=\"note\">Mean ± sample standard "
       "deviation over the ok samples (docs/sweeps.md).</p>"
    << RenderTable(t) << "</section>\n";
  // Per parameter: a chart of the mean by bin for a few metrics, and the table of IDF1.
  b << "<section id=\"bins\"><h2>Per parameter bin</h2>";
  for (const json& p : Arr(summary, "bins")) {
    const std::string param = Str(p, "parameter");
    const json& bins = Arr(p, "bins");
    b << "<h3>" << EscapeHtml(param) << "</h3><div class=\"charts\">";
    std::vector<std::string> metrics = {"IDF1", "HOTA", "IDSW"};
    // Identity kept per event kind, when the samples have a scorecard.
    for (const auto& [name, c] : configurations.items()) {
      for (const auto& [key, v] : Obj(c, "metrics").items())
        if (key.rfind("scorecard.by_kind.", 0) == 0 && key.size() > 10 &&
            key.compare(key.size() - 10, 10, ".kept_rate") == 0 &&
            std::find(metrics.begin(), metrics.end(), key) == metrics.end())
          metrics.push_back(key);
      break;
    }
    for (const std::string& metric : metrics) {
      BarChart c;
      // scorecard.by_kind.KIND.kept_rate reads "identity kept (KIND)".
      const std::string shown =
          metric.rfind("scorecard.by_kind.", 0) == 0
              ? "identity kept (" + metric.substr(18, metric.size() - 18 - 10) + ")"
              : metric;
      c.title = shown + " (mean) vs " + param;
      c.y_label = shown;
      c.series_names = names;
      for (const json& bin : bins) {
        const std::string lo = Str(bin, "lo"), hi = Str(bin, "hi");
        c.categories.push_back(lo == hi ? lo : lo + "-" + hi);
        std::vector<std::optional<double>> row;
        for (const std::string& n : names) {
          const json cm = Obj(Obj(bin, "configurations"), n);
          const json mm = Obj(cm, "metrics");
          row.push_back(mm.contains(metric) ? Num(mm[metric], "mean") : std::nullopt);
        }
        c.values.push_back(row);
      }
      b << RenderBarChart(c, 520, 260);
    }
    b << "</div>";
    Table bt;
    bt.header = {"bin", "samples"};
    for (const std::string& n : names) bt.header.push_back(n + " IDF1 mean ± sd");
    for (const json& bin : bins) {
      const std::string lo = Str(bin, "lo"), hi = Str(bin, "hi");
      TableRow row{{lo == hi ? lo : lo + " - " + hi, Str(bin, "samples", "-")}, ""};
      for (const std::string& n : names) {
        const json cm = Obj(Obj(bin, "configurations"), n);
        row.cells.push_back(MeanSd(Obj(cm, "metrics"), "IDF1", 3));
      }
      bt.rows.push_back(row);
    }
    b << RenderTable(bt);
  }
  b << "</section>\n";
  if (search) {
    b << "<section id=\"search\"><h2>Breaking points</h2><p class=\"note\">"
      << EscapeHtml(Str(*search, "parameter")) << " over " << EscapeHtml(Str(*search, "range"))
      << ", target " << EscapeHtml(Str(*search, "target")) << " on the mean over seeds";
    for (const json& sd : Arr(*search, "seeds")) b << ' ' << EscapeHtml(sd.dump());
    b << ".</p>";
    Table st;
    st.id = "search-table";
    st.header = {"configuration", "outcome", "passes", "last pass", "first fail", "probes"};
    LineChart pc;
    pc.title = "probes: " + Str(*search, "target") + " metric (mean over seeds) vs " +
               Str(*search, "parameter");
    pc.x_label = Str(*search, "parameter");
    pc.y_label = "mean";
    int i = 0;
    for (const auto& [name, c] : Obj(*search, "configurations").items()) {
      const json probes = Arr(c, "probes");
      st.rows.push_back({{name, Str(c, "outcome"), Str(c, "passes", "-"), Str(c, "last_pass", "-"),
                          Str(c, "first_fail", "-"), std::to_string(probes.size())},
                         ""});
      LineSeries ser;
      ser.name = name;
      ser.colour_index = i++;
      std::vector<std::pair<double, double>> pts;
      for (const json& p : probes)
        if (Num(p, "value") && Num(p, "mean")) pts.emplace_back(*Num(p, "value"), *Num(p, "mean"));
      std::sort(pts.begin(), pts.end());
      for (const auto& [x, y] : pts) { ser.x.push_back(x); ser.y.push_back(y); }
      pc.series.push_back(ser);
    }
    b << RenderTable(st) << RenderLineChart(pc, 700, 280) << "</section>\n";
  }
  b << "<section id=\"failed\"><h2>Failed samples</h2>";
  const json failed = Arr(summary, "failed");
  const json missing = Arr(summary, "missing");
  if (failed.empty() && missing.empty()) {
    b << "<p class=\"note\">None: every sample has an ok result.</p>";
  } else {
    Table ft;
    ft.header = {"sample", "parameters", "seed", "error"};
    for (const json& f : failed)
      ft.rows.push_back({{Str(f, "index"), Obj(f, "parameters").dump(), Str(f, "seed"),
                          Str(f, "error")},
                         ""});
    for (const json& m : missing)
      ft.rows.push_back({{m.is_object() ? Str(m, "index") : m.dump(), "", "", "no result"}, ""});
    b << RenderTable(ft);
  }
  b << "</section>\n";
  return Page(title, meta.str(), nav, b.str());
}

std::string BuildRunReport(const std::string& run_dir, const ReportOptions& options) {
  const fs::path dir(run_dir);
  const json run = ReadJson(dir / "run.json");
  if (run.contains("kind") && run["kind"] == "seeds")
    throw InputError((dir / "run.json").string(),
                     "a run over several seeds (skytrack run --seeds): its scores.json is the "
                     "summary; report one seed's run, e.g. " + (dir / "seeds" / "SEED").string());
  const json scores = ReadJson(dir / "scores.json");
  if (!scores.contains("configurations") || !scores["configurations"].is_object())
    throw InputError((dir / "scores.json").string(), "configurations: missing: a run's scores.json "
                                                     "holds an object of configurations");
  // A closed-loop run has no common sequence: each configuration saw its own. The report shows
  // the first configuration's (its events, and its tracks alone on the overlay).
  const bool closed_loop = run.contains("closed_loop") && run["closed_loop"] == true;
  std::string first;
  for (const auto& [name, m] : scores["configurations"].items()) {
    if (first.empty()) first = name;
  }
  const fs::path seq = closed_loop ? dir / "closed_loop" / first / "sequence" : dir / "sequence";
  std::vector<EventRecord> events;
  if (fs::exists(seq / "events.csv")) events = ReadEvents((seq / "events.csv").string());
  std::vector<OverlayFrame> frames;
  if (options.overlay_enabled) {
    const std::string why = CheckOverlayOptions(options.overlay);
    if (!why.empty()) throw InputError("skytrack report", why);
    const std::vector<GroundTruthBox> truth = ReadGroundTruth((seq / "gt" / "gt.txt").string());
    std::vector<OverlayTracks> tracks;
    for (const auto& [name, m] : scores["configurations"].items())
      if (!closed_loop || name == first)
        tracks.push_back({name, ReadTracks((dir / "tracks" / (name + ".txt")).string())});
    frames = RenderOverlay(seq.string(), truth, tracks, events, options.overlay);
  }
  return RunReportHtml(scores, events, frames,
                       "skytrack report: " + Str(run, "scenario", Str(scores, "scenario", run_dir)));
}

std::string BuildSweepReport(const std::string& sweep_dir, const ReportOptions&) {
  const fs::path dir(sweep_dir);
  const json summary = ReadJson(dir / "summary.json");
  std::optional<json> search;
  if (fs::exists(dir / "search.json")) search = ReadJson(dir / "search.json");
  return SweepReportHtml(summary, search ? &*search : nullptr,
                         "skytrack sweep report: " + Str(summary, "family", sweep_dir));
}

}  // namespace skytrack::report
