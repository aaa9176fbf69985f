// Reading scenario families (strict, with file:line:col errors), applying parameter values to the
// base scenario, and expanding a family into samples (grid or seeded draws).
#include "experiment/family.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <set>
#include <stdexcept>

#include "core/mot_io.h"
#include "core/yaml.h"
#include "scenario/load.h"
#include "scenario/paths.h"
#include "sim/pipeline/random.h"
#include "tracker/configurations.h"

namespace skytrack::experiment {
namespace {

namespace fs = std::filesystem;
using yaml::Node;
using yaml::Shown;

constexpr double kPi = 3.14159265358979323846;
// A stepped range or a choice list longer than this is refused (a typo in step, most likely).
constexpr double kMaxValuesPerParameter = 1000000;

const std::vector<std::pair<Knob, const char*>>& KnobTable() {
  static const std::vector<std::pair<Knob, const char*>> kTable = {
      {Knob::kGapLengthFrames, "gap_length_frames"},
      {Knob::kCrossingAngleDeg, "crossing_angle_deg"},
      {Knob::kColourDistance, "colour_distance"},
      {Knob::kZoomRatio, "zoom_ratio"},
      {Knob::kFrameRateSameDuration, "frame_rate_same_duration_hz"},
  };
  return kTable;
}

std::string KnobList() {
  std::string out;
  for (const auto& [k, n] : KnobTable()) out += (out.empty() ? "" : ", ") + std::string(n);
  return out;
}

// The value of a stepped range or a drawn value, rid of the last bits of rounding error
// (0.1 * 3 reads 0.3), so that plans and tables show the numbers a user wrote.
double Snap(double x) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.12g", x);
  return std::strtod(buf, nullptr);
}

scenario::Scenario ApplyRaw(const Family& family, const std::vector<std::optional<double>>& values);

// Reads one family file; every error names file, line, column, key path, value and rule.
class FamilyReader final {
 public:
  explicit FamilyReader(std::string file) : file_(std::move(file)) {}

  [[noreturn]] void Fail(const Node& at, const std::string& path, const std::string& value,
                         const std::string& rule) const {
    throw InputError(SourceLocation{file_, at.mark.line, at.mark.column}, path, value, rule);
  }

  SourceLocation Where(const Node& n) const { return {file_, n.mark.line, n.mark.column}; }

  // Every key of `map` must be one of `known`.
  void CheckKeys(const Node& map, const std::string& path, const std::vector<std::string>& known) {
    if (!map.IsMapping()) Fail(map, path, Shown(map), "must be a map of keys");
    for (const yaml::Entry& e : map.entries) {
      if (std::find(known.begin(), known.end(), e.key.scalar) != known.end()) continue;
      std::string list;
      for (const auto& k : known) list += (list.empty() ? "" : ", ") + k;
      Fail(e.key, yaml::ChildPath(path, e.key.scalar), Shown(e.value),
           "unknown key (known keys here: " + list + ")");
    }
  }

  double Number(const Node& n, const std::string& path) const {
    bool ok = n.IsPlainScalar() && !n.scalar.empty();
    for (char c : n.scalar)
      ok = ok && (std::isdigit(static_cast<unsigned char>(c)) || c == '+' || c == '-' ||
                  c == '.' || c == 'e' || c == 'E');
    char* end = nullptr;
    const double v = ok ? std::strtod(n.scalar.c_str(), &end) : 0;
    if (!ok || end != n.scalar.c_str() + n.scalar.size() || !std::isfinite(v))
      Fail(n, path, Shown(n), "must be a number");
    return v;
  }

  int Integer(const Node& n, const std::string& path, int lo, int hi) const {
    const double v = Number(n, path);
    if (v != std::floor(v) || v < lo || v > hi)
      Fail(n, path, Shown(n),
           "must be an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
    return static_cast<int>(v);
  }

  std::string Text(const Node& n, const std::string& path) const {
    if (!n.IsScalar() || n.scalar.empty()) Fail(n, path, Shown(n), "must be a non-empty string");
    return n.scalar;
  }

  Family Read(const Node& root, const std::string& base_dir) {
    Family f;
    f.source_file = file_;
    CheckKeys(root, "", {"family", "base", "run", "vary"});
    const Node* name = root.Find("family");
    f.name = name ? Text(*name, "family") : fs::path(file_).stem().string();
    const Node* base = root.Find("base");
    if (!base) Fail(root, "base", "", "missing required key (the scenario file this family varies)");
    const std::string base_text = Text(*base, "base");
    fs::path base_path(base_text);
    if (base_path.is_relative()) base_path = fs::path(base_dir.empty() ? "." : base_dir) / base_path;
    f.base_file = base_path.lexically_normal().string();
    std::error_code ec;
    if (!fs::is_regular_file(f.base_file, ec))
      Fail(*base, "base", base_text, "no scenario file at " + f.base_file);
    f.base = scenario::LoadScenario(f.base_file);  // its own errors name the base file
    if (const Node* run = root.Find("run")) ReadRun(*run, &f.run);
    const Node* vary = root.Find("vary");
    if (!vary) Fail(root, "vary", "", "missing required key (the list of varied parameters)");
    if (!vary->IsSequence() || vary->items.empty())
      Fail(*vary, "vary", Shown(*vary), "must be a list of at least 1 parameter");
    std::set<std::string> names;
    for (size_t i = 0; i < vary->items.size(); ++i) {
      const std::string path = yaml::IndexPath("vary", i);
      Parameter p = ReadParameter(vary->items[i], path, f.base);
      if (!names.insert(p.name).second)
        Fail(vary->items[i], path + ".name", p.name,
             "another parameter has this name; give each parameter its own name");
      f.parameters.push_back(std::move(p));
    }
    return f;
  }

 private:
  void ReadRun(const Node& n, RunDefaults* run) {
    CheckKeys(n, "run", {"width_px", "height_px", "frames", "trackers"});
    if (const Node* v = n.Find("width_px")) run->width_px = Integer(*v, "run.width_px", 16, 8192);
    if (const Node* v = n.Find("height_px")) run->height_px = Integer(*v, "run.height_px", 16, 8192);
    if (const Node* v = n.Find("frames")) run->frames = Integer(*v, "run.frames", 1, 1000000);
    if (const Node* v = n.Find("trackers")) {
      if (!v->IsSequence() || v->items.empty())
        Fail(*v, "run.trackers", Shown(*v), "must be a list of tracker configuration names");
      const std::vector<std::string> known = tracker::ListConfigurations();
      for (size_t i = 0; i < v->items.size(); ++i) {
        const std::string path = yaml::IndexPath("run.trackers", i);
        const std::string name = Text(v->items[i], path);
        if (std::find(known.begin(), known.end(), name) == known.end()) {
          std::string list;
          for (const auto& k : known) list += (list.empty() ? "" : ", ") + k;
          Fail(v->items[i], path, name, "unknown tracker configuration; valid names: " + list);
        }
        run->trackers.push_back(name);
      }
    }
  }

  Parameter ReadParameter(const Node& n, const std::string& path, const scenario::Scenario& base) {
    CheckKeys(n, path, {"name", "path", "knob", "range", "choices", "event", "entities", "part",
                        "keyframe", "pivot_m"});
    Parameter p;
    p.where = Where(n);
    const Node* raw = n.Find("path");
    const Node* knob = n.Find("knob");
    if ((raw != nullptr) == (knob != nullptr))
      Fail(n, path, "", "give exactly one of path (a key path of the scenario) and knob (one of: " +
                            KnobList() + ")");
    if (raw) {
      p.path = Text(*raw, path + ".path");
      std::string why;
      if (!scenario::FindNumericField(base, p.path, &why))
        Fail(*raw, path + ".path", p.path, "not a number of the base scenario: " + why);
      p.name = p.path;
    } else {
      const std::string k = Text(*knob, path + ".knob");
      const std::optional<Knob> kind = KnobFromName(k);
      if (!kind) Fail(*knob, path + ".knob", k, "unknown knob; knobs: " + KnobList());
      p.knob = *kind;
      p.name = k;
    }
    ReadKnobArguments(n, path, base, &p);
    if (const Node* name = n.Find("name")) p.name = Text(*name, path + ".name");
    ReadDomain(n, path, base, &p);
    return p;
  }

  // The arguments a knob takes, and none that it does not.
  void ReadKnobArguments(const Node& n, const std::string& path, const scenario::Scenario& base,
                         Parameter* p) {
    auto refuse = [&](const char* key, const char* which) {
      if (const Node* v = n.Find(key))
        Fail(*v, path + "." + key, Shown(*v),
             std::string("only for ") + which + (p->knob == Knob::kPath ? " (this is a path)" :
                                                 std::string(" (this is ") + KnobName(p->knob) + ")"));
    };
    auto need = [&](const char* key) -> const Node& {
      const Node* v = n.Find(key);
      if (!v) Fail(n, path + "." + key, "", std::string("missing required key of knob ") + KnobName(p->knob));
      return *v;
    };
    if (p->knob != Knob::kGapLengthFrames) refuse("event", "knob gap_length_frames");
    if (p->knob != Knob::kCrossingAngleDeg && p->knob != Knob::kColourDistance)
      refuse("entities", "knobs crossing_angle_deg and colour_distance");
    if (p->knob != Knob::kColourDistance) refuse("part", "knob colour_distance");
    if (p->knob != Knob::kZoomRatio) refuse("keyframe", "knob zoom_ratio");
    if (p->knob != Knob::kCrossingAngleDeg) refuse("pivot_m", "knob crossing_angle_deg");

    switch (p->knob) {
      case Knob::kPath:
      case Knob::kFrameRateSameDuration:
        break;
      case Knob::kGapLengthFrames: {
        const Node& v = need("event");
        const int count = static_cast<int>(base.events.size());
        if (count == 0) Fail(v, path + ".event", Shown(v), "the base scenario has no events");
        p->event = Integer(v, path + ".event", 0, count - 1);
        if (base.events[p->event].kind != scenario::EventKind::kDetectionGap)
          Fail(v, path + ".event", Shown(v),
               std::string("events[") + std::to_string(p->event) + "] is a " +
                   scenario::ToString(base.events[p->event].kind) + " event, not a detection_gap");
        break;
      }
      case Knob::kCrossingAngleDeg:
      case Knob::kColourDistance: {
        const Node& v = need("entities");
        const std::string ep = path + ".entities";
        if (!v.IsSequence() || v.items.size() != 2)
          Fail(v, ep, Shown(v), "must be a list of 2 entity ids [a, b] (b is the one changed)");
        for (size_t k = 0; k < 2; ++k) {
          const std::string id = Text(v.items[k], yaml::IndexPath(ep, k));
          const auto it = std::find_if(base.entities.begin(), base.entities.end(),
                                       [&](const scenario::EntitySpec& e) { return e.id == id; });
          if (it == base.entities.end())
            Fail(v.items[k], yaml::IndexPath(ep, k), id, "no entity of the base scenario has this id");
          if (p->knob == Knob::kCrossingAngleDeg && (it->follow || it->waypoints.size() < 2))
            Fail(v.items[k], yaml::IndexPath(ep, k), id,
                 "a crossing needs an entity with at least 2 waypoints of its own (no follow)");
          p->entities.push_back(id);
        }
        if (p->entities[0] == p->entities[1])
          Fail(v.items[1], yaml::IndexPath(ep, 1), p->entities[1], "must differ from entities[0]");
        if (p->knob == Knob::kColourDistance) {
          if (const Node* part = n.Find("part")) {
            p->part = Text(*part, path + ".part");
            const std::vector<std::string> parts = {"shirt", "trousers", "skin", "hat_colour", "body"};
            if (std::find(parts.begin(), parts.end(), p->part) == parts.end())
              Fail(*part, path + ".part", p->part,
                   "must be one of: shirt, trousers, skin, hat_colour, body");
          } else {
            const auto& a = *std::find_if(base.entities.begin(), base.entities.end(),
                                          [&](const scenario::EntitySpec& e) { return e.id == p->entities[0]; });
            p->part = a.kind == scenario::EntityKind::kVehicle ? "body" : "shirt";
          }
        }
        if (p->knob == Knob::kCrossingAngleDeg) {
          if (const Node* pivot = n.Find("pivot_m")) {
            if (!pivot->IsSequence() || pivot->items.size() != 2)
              Fail(*pivot, path + ".pivot_m", Shown(*pivot), "must be a list of 2 numbers [east_m, north_m]");
            p->pivot_m = scenario::Vec2{Number(pivot->items[0], path + ".pivot_m[0]"),
                                        Number(pivot->items[1], path + ".pivot_m[1]")};
          }
        }
        break;
      }
      case Knob::kZoomRatio: {
        const Node& v = need("keyframe");
        const int count = static_cast<int>(base.camera.zoom.size());
        if (count < 2)
          Fail(v, path + ".keyframe", Shown(v),
               "the base scenario needs at least 2 camera.zoom keyframes (it has " +
                   std::to_string(count) + ")");
        p->keyframe = Integer(v, path + ".keyframe", 1, count - 1);
        break;
      }
    }
  }

  // What a single value of this parameter must be by itself ("" when allowed).
  std::string ValueRule(const Parameter& p, const scenario::Scenario& base, double v) const {
    switch (p.knob) {
      case Knob::kPath: {
        std::string why;
        const auto field = scenario::FindNumericField(base, p.path, &why);
        return scenario::CheckNumericValue(*field, v);
      }
      case Knob::kGapLengthFrames:
        if (v != std::floor(v) || v < 1) return "a gap length must be an integer >= 1 (frames)";
        return "";
      case Knob::kCrossingAngleDeg:
        return v >= -180 && v <= 180 ? "" : "a crossing angle must be in [-180.0, 180.0] (degrees)";
      case Knob::kColourDistance:
        return v >= 0 && v <= std::sqrt(3.0) ? "" : "a colour distance must be in [0.0, 1.7320508075688772]";
      case Knob::kZoomRatio:
        return v > 0 && v <= 1000 ? "" : "a zoom ratio must be in (0.0, 1000.0]";
      case Knob::kFrameRateSameDuration:
        return v > 0 && v <= 240 ? "" : "a frame rate must be in (0.0, 240.0] (Hz)";
    }
    return "";
  }

  bool IntegerParameter(const Parameter& p, const scenario::Scenario& base) const {
    if (p.knob == Knob::kGapLengthFrames) return true;
    if (p.knob != Knob::kPath) return false;
    std::string why;
    return scenario::FindNumericField(base, p.path, &why)->kind != scenario::NumberKind::kReal;
  }

  // The value alone on the base scenario must give a valid scenario.
  void CheckValue(const Node& at, const std::string& path, const Parameter& p,
                  const scenario::Scenario& base, double v) const {
    const std::string own = ValueRule(p, base, v);
    if (!own.empty()) Fail(at, path, Shown(at), (p.knob == Knob::kPath ? p.path + " " : "") + own);
    Family one;
    one.source_file = file_;
    one.base = base;
    one.parameters = {p};
    try {
      scenario::ValidateScenario(ApplyRaw(one, {v}));
    } catch (const InputError& e) {
      Fail(at, path, Shown(at),
           "gives an invalid base scenario: " + (e.field().empty() ? "" : e.field() + ": ") +
               (e.value().empty() ? "" : e.value() + ": ") + e.rule());
    }
  }

  void ReadDomain(const Node& n, const std::string& path, const scenario::Scenario& base,
                  Parameter* p) {
    const Node* range = n.Find("range");
    const Node* choices = n.Find("choices");
    if ((range != nullptr) == (choices != nullptr))
      Fail(n, path, "", "give exactly one of range ({min, max, step?}) and choices ([v1, v2, ...])");
    Domain& d = p->domain;
    d.integer = IntegerParameter(*p, base);
    auto integer_check = [&](const Node& v, const std::string& vp, double x) {
      if (d.integer && x != std::floor(x))
        Fail(v, vp, Shown(v), "must be an integer (" + p->name + " takes integers)");
    };
    if (range) {
      const std::string rp = path + ".range";
      CheckKeys(*range, rp, {"min", "max", "step"});
      const Node* lo = range->Find("min");
      const Node* hi = range->Find("max");
      if (!lo) Fail(*range, rp + ".min", "", "missing required key");
      if (!hi) Fail(*range, rp + ".max", "", "missing required key");
      d.is_range = true;
      d.min = Number(*lo, rp + ".min");
      d.max = Number(*hi, rp + ".max");
      integer_check(*lo, rp + ".min", d.min);
      integer_check(*hi, rp + ".max", d.max);
      if (d.min > d.max)
        Fail(*hi, rp + ".max", Shown(*hi), "must be >= min (" + FormatValue(d.min) + ")");
      if (const Node* step = range->Find("step")) {
        d.step = Number(*step, rp + ".step");
        if (!(*d.step > 0)) Fail(*step, rp + ".step", Shown(*step), "must be > 0");
        integer_check(*step, rp + ".step", *d.step);
        if ((d.max - d.min) / *d.step + 1 > kMaxValuesPerParameter)
          Fail(*step, rp + ".step", Shown(*step),
               "gives more than 1000000 values over [min, max]; take a larger step");
      }
      CheckValue(*lo, rp + ".min", *p, base, d.min);
      CheckValue(*hi, rp + ".max", *p, base, d.max);
    } else {
      const std::string cp = path + ".choices";
      if (!choices->IsSequence() || choices->items.empty())
        Fail(*choices, cp, Shown(*choices), "must be a list of at least 1 number");
      if (static_cast<double>(choices->items.size()) > kMaxValuesPerParameter)
        Fail(*choices, cp, "[...]", "more than 1000000 choices");
      d.is_range = false;
      for (size_t i = 0; i < choices->items.size(); ++i) {
        const Node& c = choices->items[i];
        const std::string vp = yaml::IndexPath(cp, i);
        const double v = Number(c, vp);
        integer_check(c, vp, v);
        if (std::find(d.choices.begin(), d.choices.end(), v) != d.choices.end())
          Fail(c, vp, Shown(c), "listed twice");
        CheckValue(c, vp, *p, base, v);
        d.choices.push_back(v);
      }
    }
  }

  std::string file_;
};

// Where two lines p + s d and q + t e meet; false when (nearly) parallel.
bool Intersect(const scenario::Vec2& p, const scenario::Vec2& d, const scenario::Vec2& q,
               const scenario::Vec2& e, scenario::Vec2* out) {
  const double det = d[0] * e[1] - d[1] * e[0];
  const double scale = std::hypot(d[0], d[1]) * std::hypot(e[0], e[1]);
  if (!(std::fabs(det) > 1e-9 * scale)) return false;
  const double s = ((q[0] - p[0]) * e[1] - (q[1] - p[1]) * e[0]) / det;
  *out = {p[0] + s * d[0], p[1] + s * d[1]};
  return true;
}

scenario::EntitySpec& EntityById(scenario::Scenario* s, const std::string& id) {
  for (auto& e : s->entities)
    if (e.id == id) return e;
  throw std::logic_error("EntityById: " + id);  // checked when the family was read
}

scenario::Colour& PartColour(scenario::Appearance* a, const std::string& part) {
  if (part == "shirt") return a->shirt;
  if (part == "trousers") return a->trousers;
  if (part == "skin") return a->skin;
  if (part == "hat_colour") return a->hat_colour;
  return a->body;
}

// One parameter value on the scenario (in place). Knob arguments were checked when the family was
// read; geometry that cannot be worked out (parallel legs) throws InputError.
void ApplyOne(const Family& family, const Parameter& p, double v, scenario::Scenario* s) {
  switch (p.knob) {
    case Knob::kPath:
      scenario::SetNumericField(s, p.path, v);
      return;
    case Knob::kGapLengthFrames: {
      scenario::EventSpec& e = s->events.at(static_cast<size_t>(p.event));
      e.last_frame = e.first_frame + static_cast<int>(v) - 1;
      return;
    }
    case Knob::kCrossingAngleDeg: {
      const scenario::EntitySpec& a = EntityById(s, p.entities[0]);
      scenario::EntitySpec& b = EntityById(s, p.entities[1]);
      const auto leg = [](const scenario::EntitySpec& e) {
        return scenario::Vec2{e.waypoints[1].position_m[0] - e.waypoints[0].position_m[0],
                              e.waypoints[1].position_m[1] - e.waypoints[0].position_m[1]};
      };
      const scenario::Vec2 da = leg(a), db = leg(b);
      scenario::Vec2 pivot{0, 0};
      if (p.pivot_m) {
        pivot = *p.pivot_m;
      } else if (!Intersect(a.waypoints[0].position_m, da, b.waypoints[0].position_m, db, &pivot)) {
        throw InputError(p.where, p.name, "",
                         "the first legs of " + p.entities[0] + " and " + p.entities[1] +
                             " are parallel, so they have no crossing point; give pivot_m");
      }
      const double now_rad = std::atan2(db[1], db[0]) - std::atan2(da[1], da[0]);
      const double turn_rad = v * kPi / 180 - now_rad;
      const double c = std::cos(turn_rad), sn = std::sin(turn_rad);
      for (scenario::Waypoint& w : b.waypoints) {
        const double x = w.position_m[0] - pivot[0], y = w.position_m[1] - pivot[1];
        w.position_m = {Snap(pivot[0] + c * x - sn * y), Snap(pivot[1] + sn * x + c * y)};
      }
      return;
    }
    case Knob::kColourDistance: {
      const scenario::Colour ca = PartColour(&EntityById(s, p.entities[0]).appearance, p.part);
      scenario::Colour& cb = PartColour(&EntityById(s, p.entities[1]).appearance, p.part);
      scenario::Colour u = {cb[0] - ca[0], cb[1] - ca[1], cb[2] - ca[2]};
      double norm = std::sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2]);
      if (norm < 1e-12) {
        // Identical colours: move along the grey axis, away from the nearer of black and white.
        const double sign = (ca[0] + ca[1] + ca[2]) / 3 < 0.5 ? 1.0 : -1.0;
        u = {sign, sign, sign};
        norm = std::sqrt(3.0);
      }
      for (int k = 0; k < 3; ++k) cb[k] = Snap(ca[k] + v * u[k] / norm);
      return;
    }
    case Knob::kZoomRatio: {
      auto& zoom = s->camera.zoom;
      const size_t k = static_cast<size_t>(p.keyframe);
      zoom.at(k).hfov_deg = Snap(zoom.at(k - 1).hfov_deg / v);
      return;
    }
    case Knob::kFrameRateSameDuration: {
      const double ratio = v / s->frame_rate_hz;
      const int count = static_cast<int>(std::floor((s->frame_count - 1) * ratio + 1e-9)) + 1;
      auto frame = [&](int f) {
        const int g = static_cast<int>(std::lround((f - 1) * ratio)) + 1;
        return std::clamp(g, 1, count);
      };
      for (scenario::EventSpec& e : s->events) {
        e.first_frame = frame(e.first_frame);
        e.last_frame = std::max(e.first_frame, frame(e.last_frame));
      }
      s->frame_rate_hz = v;
      s->frame_count = count;
      return;
    }
  }
  (void)family;
}

// The base with the values set, not yet validated.
scenario::Scenario ApplyRaw(const Family& family, const std::vector<std::optional<double>>& values) {
  if (values.size() != family.parameters.size())
    throw std::invalid_argument("ApplyParameters: one value per parameter");
  scenario::Scenario s = family.base;
  for (size_t i = 0; i < values.size(); ++i)
    if (values[i]) ApplyOne(family, family.parameters[i], *values[i], &s);
  return s;
}

}  // namespace

const char* KnobName(Knob knob) {
  for (const auto& [k, n] : KnobTable())
    if (k == knob) return n;
  return "path";
}

std::optional<Knob> KnobFromName(const std::string& name) {
  for (const auto& [k, n] : KnobTable())
    if (name == n) return k;
  return std::nullopt;
}

bool Domain::Finite() const { return !is_range || step.has_value() || integer; }

size_t Domain::Count() const {
  if (!is_range) return choices.size();
  return static_cast<size_t>(std::floor((max - min) / step.value_or(1.0) + 1e-9)) + 1;
}

double Domain::At(size_t k) const {
  if (!is_range) return choices.at(k);
  return Snap(min + static_cast<double>(k) * step.value_or(1.0));
}

std::vector<double> Domain::Values() const {
  std::vector<double> out;
  const size_t n = Count();
  for (size_t k = 0; k < n; ++k) out.push_back(At(k));
  return out;
}

Family ParseFamily(const std::string& yaml_text, const std::string& source_name,
                   const std::string& base_dir) {
  yaml::ParseLimits limits;
  limits.file_kind = "family file";
  const std::optional<Node> root = yaml::Parse(yaml_text, source_name, limits);
  if (!root)
    throw InputError(SourceLocation{source_name, 1, 1}, "", "",
                     "the file is empty; a family needs at least base and vary");
  FamilyReader reader(source_name);
  return reader.Read(*root, base_dir);
}

Family LoadFamily(const std::string& path) {
  std::string text;
  if (!yaml::ReadFileBounded(path, yaml::ParseLimits{}.max_bytes, &text))
    throw InputError(path, "cannot open the family file");
  const fs::path parent = fs::path(path).parent_path();
  return ParseFamily(text, path, parent.empty() ? "." : parent.string());
}

int FindParameter(const Family& family, const std::string& name) {
  for (size_t i = 0; i < family.parameters.size(); ++i)
    if (family.parameters[i].name == name) return static_cast<int>(i);
  return -1;
}

scenario::Scenario ApplyParameters(const Family& family,
                                   const std::vector<std::optional<double>>& values) {
  scenario::Scenario s = ApplyRaw(family, values);
  std::string said;
  for (size_t i = 0; i < values.size(); ++i)
    if (values[i])
      said += (said.empty() ? "" : ", ") + family.parameters[i].name + "=" + FormatValue(*values[i]);
  try {
    scenario::ValidateScenario(s);
  } catch (const InputError& e) {
    throw InputError(SourceLocation{family.source_file, 0, 0}, "vary", said,
                     "makes the base scenario invalid: " +
                         (e.field().empty() ? "" : e.field() + ": ") +
                         (e.value().empty() ? "" : e.value() + ": ") + e.rule());
  }
  return s;
}

std::vector<std::vector<double>> ExpandGrid(const Family& family, size_t max_samples) {
  std::vector<std::vector<double>> sets;
  double total = 1;
  for (const Parameter& p : family.parameters) {
    if (!p.domain.Finite())
      throw InputError(p.where, p.name, "",
                       "--grid needs a finite set of values for every parameter: give this "
                       "continuous range a step, or use --samples N");
    sets.push_back(p.domain.Values());
    total *= static_cast<double>(sets.back().size());
  }
  if (total > static_cast<double>(max_samples))
    throw InputError(family.source_file, "--grid would run " + FormatValue(total) +
                                             " samples, more than " + std::to_string(max_samples) +
                                             "; take larger steps or use --samples N");
  std::vector<std::vector<double>> grid;
  std::vector<size_t> at(sets.size(), 0);
  for (size_t n = 0; n < static_cast<size_t>(total); ++n) {
    std::vector<double> sample;
    for (size_t i = 0; i < sets.size(); ++i) sample.push_back(sets[i][at[i]]);
    grid.push_back(std::move(sample));
    for (size_t i = sets.size(); i-- > 0;) {
      if (++at[i] < sets[i].size()) break;
      at[i] = 0;
    }
  }
  return grid;
}

std::vector<std::vector<double>> DrawSamples(const Family& family, size_t count, uint64_t seed) {
  sim::pipeline::Rng rng(seed);
  std::vector<std::vector<double>> out;
  for (size_t n = 0; n < count; ++n) {
    std::vector<double> sample;
    for (const Parameter& p : family.parameters) {
      const double u = sim::pipeline::Uniform01(rng);
      const Domain& d = p.domain;
      if (d.Finite()) {
        const size_t n_values = d.Count();
        const size_t k = std::min(n_values - 1, static_cast<size_t>(u * static_cast<double>(n_values)));
        sample.push_back(d.At(k));
      } else {
        sample.push_back(Snap(d.min + u * (d.max - d.min)));
      }
    }
    out.push_back(std::move(sample));
  }
  return out;
}

std::string FormatValue(double value) { return FormatNumber(value); }

}  // namespace skytrack::experiment
