// Checking a parsed scenario: every per-value range of schema.h, then the rules that tie values
// together (ordering of times, frame ranges, limits), references between entities, and assets.
// The first problem found is thrown as an InputError pointing at the value's place in the file.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <type_traits>
#include <vector>

#include "core/error.h"
#include "scenario/internal.h"
#include "scenario/load.h"
#include "scenario/schema.h"

namespace skytrack::scenario::internal {
namespace {

using schema::FormatDouble;
using schema::Need;
using schema::Rule;

constexpr double kGravity_mps2 = 9.80665;
constexpr double kPi = 3.14159265358979323846;
// A height field larger than this (2048 x 2048 samples) is refused: it would not fit a render.
constexpr double kMaxHeightSamples = 2048.0 * 2048.0;

using internal::IsOptional;
using internal::IsStdArray;
using internal::IsVector;

// Where a key path is in the file: its own mark, else that of the nearest enclosing key.
class Locator final {
 public:
  Locator(std::string file, const MarkMap& marks) : file_(std::move(file)), marks_(marks) {}

  SourceLocation At(std::string path) const {
    while (true) {
      auto it = marks_.find(path);
      if (it != marks_.end()) return SourceLocation{file_, it->second.first, it->second.second};
      if (path.empty()) return SourceLocation{file_, 0, 0};
      const size_t cut = path.find_last_of(".[");
      path = cut == std::string::npos ? std::string() : path.substr(0, cut);
    }
  }

  [[noreturn]] void Fail(const std::string& path, const std::string& value,
                         const std::string& rule) const {
    throw InputError(At(path), path, value, rule);
  }

 private:
  std::string file_;
  const MarkMap& marks_;
};

bool IsId(const std::string& s) {
  if (s.empty()) return false;
  for (char c : s)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.'))
      return false;
  return true;
}

// Walks schema::Serialize applying each key's Rule to its value (to every element of lists and
// fixed-size vectors).
class RangeChecker final {
 public:
  explicit RangeChecker(const Locator& where) : where_(where) {}

  template <class T>
  void Field(const char* key, T& value, const Rule& rule = schema::Any(),
             Need = Need::kOptional) {
    Check(schema::Child(path_, key), value, rule);
  }

  template <class T>
  void Check(const std::string& path, T& v, const Rule& rule) {
    if constexpr (std::is_enum_v<T> || std::is_same_v<T, bool> || std::is_same_v<T, uint64_t>) {
      // Closed sets and flags: the reader already checked them.
    } else if constexpr (IsOptional<T>::value) {
      if (v) Check(path, *v, rule);
    } else if constexpr (IsVector<T>::value || IsStdArray<T>::value) {
      for (size_t i = 0; i < v.size(); ++i) Check(schema::Index(path, i), v[i], rule);
    } else if constexpr (std::is_same_v<T, std::string>) {
      CheckString(path, v, rule);
    } else if constexpr (std::is_same_v<T, double>) {
      if (!std::isfinite(v)) where_.Fail(path, FormatDouble(v), "must be a finite number");
      if (rule.kind == Rule::Kind::kRange && !InRange(v, rule))
        where_.Fail(path, FormatDouble(v), RangeText(rule, false));
    } else if constexpr (std::is_same_v<T, int>) {
      if (rule.kind == Rule::Kind::kRange && !InRange(v, rule))
        where_.Fail(path, std::to_string(v), RangeText(rule, true));
    } else {
      const std::string saved = path_;
      path_ = path;
      schema::Serialize(*this, v);
      path_ = saved;
    }
  }

 private:
  void CheckString(const std::string& path, const std::string& v, const Rule& rule) {
    if (rule.kind == Rule::Kind::kId && !IsId(v))
      where_.Fail(path, "\"" + v + "\"",
                  "must be a non-empty id of letters, digits, '_', '-' or '.'");
    if (rule.kind == Rule::Kind::kOneOf) {
      std::string list;
      for (const auto& n : rule.names) {
        if (n == v) return;
        list += (list.empty() ? "" : ", ") + n;
      }
      where_.Fail(path, v, "must be one of: " + list);
    }
  }

  const Locator& where_;
  std::string path_;
};

std::string Num(double x) { return FormatDouble(x); }

std::string Point(const Vec2& p) { return "[" + Num(p[0]) + ", " + Num(p[1]) + "]"; }

// Ids: unique among their own kind (occluders also against entities); references must exist.
void CheckIds(const Scenario& s, const Locator& at) {
  std::map<std::string, std::string> seen;  // id -> key path of its first use
  for (size_t i = 0; i < s.roads.size(); ++i) {
    const std::string path = schema::Index("roads", i) + ".id";
    auto [it, fresh] = seen.emplace(s.roads[i].id, path);
    if (!fresh) at.Fail(path, s.roads[i].id, "duplicate road id (also " + it->second + ")");
  }
  seen.clear();
  for (size_t i = 0; i < s.entities.size(); ++i) {
    const std::string path = schema::Index("entities", i) + ".id";
    auto [it, fresh] = seen.emplace(s.entities[i].id, path);
    if (!fresh) at.Fail(path, s.entities[i].id, "duplicate entity id (also " + it->second + ")");
  }
  for (size_t i = 0; i < s.occluders.size(); ++i) {
    const std::string path = schema::Index("occluders", i) + ".id";
    auto [it, fresh] = seen.emplace(s.occluders[i].id, path);
    if (!fresh)
      at.Fail(path, s.occluders[i].id,
              "duplicate id (also " + it->second + "); occluder ids are unique among occluders "
              "and entities");
  }
}

int EntityIndex(const Scenario& s, const std::string& id) {
  for (size_t i = 0; i < s.entities.size(); ++i)
    if (s.entities[i].id == id) return static_cast<int>(i);
  return -1;
}

void CheckEntityRef(const Scenario& s, const Locator& at, const std::string& path,
                    const std::string& id) {
  if (EntityIndex(s, id) < 0) at.Fail(path, id, "no entity has this id");
}

void CheckTerrainAndRoads(const Scenario& s, const Locator& at) {
  const TerrainSpec& t = s.terrain;
  if (t.kind == TerrainKind::kHeightField) {
    const double samples = (std::floor(t.size_m[0] / t.grid_spacing_m) + 1) *
                           (std::floor(t.size_m[1] / t.grid_spacing_m) + 1);
    if (samples > kMaxHeightSamples)
      at.Fail("terrain.grid_spacing_m", Num(t.grid_spacing_m),
              "gives " + Num(samples) + " height samples over size_m " + Point(t.size_m) +
                  "; at most 4194304 (2048 x 2048)");
  }
  for (size_t i = 0; i < s.roads.size(); ++i) {
    const std::string path = schema::Index("roads", i) + ".points_m";
    const auto& pts = s.roads[i].points_m;
    if (pts.size() < 2) at.Fail(path, "", "a road needs at least 2 points");
    for (size_t k = 1; k < pts.size(); ++k)
      if (pts[k] == pts[k - 1])
        at.Fail(schema::Index(path, k), Point(pts[k]), "repeats the previous point");
  }
}

// Paths: waypoints, follow, or both (the waypoints first, then the leader); timed all-or-none
// with increasing times; loops of at least 2 waypoints and not with follow.
void CheckEntityPaths(const Scenario& s, const Locator& at) {
  for (size_t i = 0; i < s.entities.size(); ++i) {
    const EntitySpec& e = s.entities[i];
    const std::string base = schema::Index("entities", i);
    if (e.end_s && *e.end_s <= e.start_s)
      at.Fail(base + ".end_s", Num(*e.end_s), "must be greater than start_s (" + Num(e.start_s) + ")");
    if (e.follow) {
      if (e.loop)
        at.Fail(base + ".loop", "true",
                "an entity with follow cannot loop: it joins its leader after its last waypoint");
      if (e.follow->entity == e.id)
        at.Fail(base + ".follow.entity", e.follow->entity, "an entity cannot follow itself");
      CheckEntityRef(s, at, base + ".follow.entity", e.follow->entity);
      if (e.waypoints.empty()) continue;
    }
    if (e.waypoints.empty())
      at.Fail(base + ".waypoints", "", "at least 1 waypoint is required unless follow is set");
    const bool timed = e.waypoints[0].t_s.has_value();
    for (size_t k = 0; k < e.waypoints.size(); ++k) {
      const Waypoint& w = e.waypoints[k];
      const std::string wpath = schema::Index(base + ".waypoints", k);
      if (w.t_s.has_value() != timed)
        at.Fail(wpath + (timed ? "" : ".t_s"), timed ? "" : Num(*w.t_s),
                timed ? "t_s is missing: either every waypoint has t_s or none has"
                      : "either every waypoint has t_s or none has (waypoints[0] has none)");
      if (timed && w.speed_mps)
        at.Fail(wpath + ".speed_mps", Num(*w.speed_mps),
                "not allowed on a timed path (the times set the speeds)");
      if (!timed || k == 0) continue;
      const Waypoint& prev = e.waypoints[k - 1];
      const double leave_s = *prev.t_s + prev.pause_s;
      if (!(*w.t_s > leave_s))
        at.Fail(wpath + ".t_s", Num(*w.t_s),
                "must be greater than the previous waypoint's t_s + pause_s (" + Num(leave_s) +
                    ")");
      const double dist_m = std::hypot(w.position_m[0] - prev.position_m[0],
                                       w.position_m[1] - prev.position_m[1]);
      const double speed_mps = dist_m / (*w.t_s - leave_s);
      if (speed_mps > 60)
        at.Fail(wpath + ".t_s", Num(*w.t_s),
                "implies " + Num(std::round(speed_mps * 10) / 10) +
                    " m/s on the leg from the previous waypoint; at most 60");
    }
    if (e.loop && e.waypoints.size() < 2)
      at.Fail(base + ".loop", "true", "loop needs at least 2 waypoints");
  }
  // Follow chains must end at an entity with waypoints.
  for (size_t i = 0; i < s.entities.size(); ++i) {
    std::vector<size_t> chain = {i};
    size_t cur = i;
    while (s.entities[cur].follow) {
      const size_t next = static_cast<size_t>(EntityIndex(s, s.entities[cur].follow->entity));
      bool repeat = false;
      for (size_t c : chain) repeat = repeat || c == next;
      chain.push_back(next);
      if (repeat) {
        std::string text;
        for (size_t c : chain) text += (text.empty() ? "" : " -> ") + s.entities[c].id;
        at.Fail(schema::Index("entities", i) + ".follow.entity", s.entities[i].follow->entity,
                "forms a follow cycle: " + text);
      }
      cur = next;
    }
  }
}

void CheckPlatform(const Scenario& s, const Locator& at) {
  const PlatformSpec& p = s.platform;
  if (p.pattern == FlightPattern::kWaypoints && p.waypoints_m.size() < 2)
    at.Fail("platform.waypoints_m", "", "pattern waypoints needs at least 2 points");
  if (p.pattern == FlightPattern::kWaypoints) {
    for (size_t k = 0; k < p.waypoints_m.size(); ++k) {
      const std::string path = schema::Index("platform.waypoints_m", k);
      const double up_m = p.waypoints_m[k][2];
      // The up component is the altitude flown towards the waypoint: the altitude_m range.
      if (!(up_m > 10 && up_m <= 10000))
        at.Fail(path + "[2]", Num(up_m),
                "must be in (10.0, 10000.0] (the altitude flown towards this waypoint)");
      if (k > 0 && p.waypoints_m[k] == p.waypoints_m[k - 1])
        at.Fail(path, "", "repeats the previous point");
    }
  }
  // A coordinated turn at bank phi has radius v^2 / (g tan phi); downwind the ground speed is
  // airspeed + wind, so a ground-fixed circle needs at least (v + w)^2 / (g tan phi_max).
  if (p.pattern == FlightPattern::kOrbit || p.pattern == FlightPattern::kRacetrack) {
    const double v_mps = p.airspeed_mps + p.wind.speed_mps;
    const double r_min_m = v_mps * v_mps / (kGravity_mps2 * std::tan(p.max_bank_deg * kPi / 180));
    if (p.radius_m < r_min_m)
      at.Fail("platform.radius_m", Num(p.radius_m),
              "must be at least the minimum turn radius " + Num(std::ceil(r_min_m)) +
                  " m for airspeed_mps + wind speed_mps " + Num(v_mps) + " and max_bank_deg " +
                  Num(p.max_bank_deg));
  }
}

std::string List(const std::vector<double>& v) {
  std::string text;
  for (double x : v) text += (text.empty() ? "" : ", ") + Num(x);
  return "[" + text + "]";
}

// An aim keyframe: aim_m is [e, n] or [e, n, up], inside the terrain extent (centred on the
// origin), and the keyframe gives no pan_deg / tilt_deg (its angles come from the point).
void CheckAimPoint(const Scenario& s, const Locator& at, const std::string& path,
                   const GimbalKeyframe& f) {
  const std::vector<double>& p = *f.aim_m;
  if (p.size() != 2 && p.size() != 3)
    at.Fail(path + ".aim_m", List(p), "must be a list of 2 numbers [e, n] or 3 [e, n, up]");
  for (const char* key : {"pan_deg", "tilt_deg"}) {
    const std::optional<double>& angle = key[0] == 'p' ? f.pan_deg : f.tilt_deg;
    if (angle)
      at.Fail(path + "." + key, Num(*angle),
              "a keyframe gives either pan_deg/tilt_deg or aim_m, not both");
  }
  const double half_e = 0.5 * s.terrain.size_m[0], half_n = 0.5 * s.terrain.size_m[1];
  if (std::abs(p[0]) > half_e || std::abs(p[1]) > half_n)
    at.Fail(path + ".aim_m", List(p),
            "must be inside the terrain extent: east in [" + Num(-half_e) + ", " + Num(half_e) +
                "], north in [" + Num(-half_n) + ", " + Num(half_n) + "] (terrain.size_m " +
                Point(s.terrain.size_m) + ")");
}

void CheckGimbalAndCamera(const Scenario& s, const Locator& at) {
  const GimbalSpec& g = s.gimbal;
  if (!(g.pan_min_deg < g.pan_max_deg))
    at.Fail("gimbal.pan_max_deg", Num(g.pan_max_deg),
            "must be greater than pan_min_deg (" + Num(g.pan_min_deg) + ")");
  if (!(g.tilt_min_deg < g.tilt_max_deg))
    at.Fail("gimbal.tilt_max_deg", Num(g.tilt_max_deg),
            "must be greater than tilt_min_deg (" + Num(g.tilt_min_deg) + ")");
  if (g.mode == GimbalMode::kFollow && g.follow_entity.empty())
    at.Fail("gimbal.follow_entity", "", "is required in follow mode");
  if (!g.follow_entity.empty()) CheckEntityRef(s, at, "gimbal.follow_entity", g.follow_entity);
  if (g.mode == GimbalMode::kScripted && g.script.empty())
    at.Fail("gimbal.script", "", "scripted mode needs at least 1 keyframe");
  if (g.mode == GimbalMode::kTrack && g.designate.empty())
    at.Fail("gimbal.designate", "", "is required in track mode (the entity the operator designates)");
  if (!g.designate.empty()) CheckEntityRef(s, at, "gimbal.designate", g.designate);
  {
    const TrackControlSpec& c = g.track;
    if (!(c.height_min_px < c.height_max_px))
      at.Fail("gimbal.track.height_max_px", Num(c.height_max_px),
              "must be greater than height_min_px (" + Num(c.height_min_px) + ")");
    if (!(c.hfov_min_deg < c.hfov_max_deg))
      at.Fail("gimbal.track.hfov_max_deg", Num(c.hfov_max_deg),
              "must be greater than hfov_min_deg (" + Num(c.hfov_min_deg) + ")");
    if (c.search_hfov_deg < c.hfov_min_deg || c.search_hfov_deg > c.hfov_max_deg)
      at.Fail("gimbal.track.search_hfov_deg", Num(c.search_hfov_deg),
              "must be within [hfov_min_deg, hfov_max_deg] = [" + Num(c.hfov_min_deg) + ", " +
                  Num(c.hfov_max_deg) + "]");
    if (c.max_radius_m < c.designate_radius_m)
      at.Fail("gimbal.track.max_radius_m", Num(c.max_radius_m),
              "must be at least designate_radius_m (" + Num(c.designate_radius_m) + ")");
    if (g.mode == GimbalMode::kTrack &&
        (s.camera.hfov_deg < c.hfov_min_deg || s.camera.hfov_deg > c.hfov_max_deg))
      at.Fail("camera.hfov_deg", Num(s.camera.hfov_deg),
              "must be within gimbal.track's [hfov_min_deg, hfov_max_deg] = [" +
                  Num(c.hfov_min_deg) + ", " + Num(c.hfov_max_deg) + "] in track mode");
    if (g.mode == GimbalMode::kTrack && !s.camera.zoom.empty())
      at.Fail("camera.zoom", "", "must be empty in track mode (the controller zooms)");
  }
  for (size_t k = 0; k < g.script.size(); ++k) {
    const GimbalKeyframe& f = g.script[k];
    const std::string path = schema::Index("gimbal.script", k);
    if (k > 0 && !(f.t_s > g.script[k - 1].t_s))
      at.Fail(path + ".t_s", Num(f.t_s),
              "must be greater than the previous keyframe's t_s (" + Num(g.script[k - 1].t_s) +
                  ")");
    if (f.aim_m) {
      CheckAimPoint(s, at, path, f);
      continue;
    }
    const double pan_deg = f.pan_deg.value_or(kKeyframePanDeg);
    const double tilt_deg = f.tilt_deg.value_or(kKeyframeTiltDeg);
    if (pan_deg < g.pan_min_deg || pan_deg > g.pan_max_deg)
      at.Fail(path + ".pan_deg", Num(pan_deg),
              "must be within [pan_min_deg, pan_max_deg] = [" + Num(g.pan_min_deg) + ", " +
                  Num(g.pan_max_deg) + "]");
    if (tilt_deg < g.tilt_min_deg || tilt_deg > g.tilt_max_deg)
      at.Fail(path + ".tilt_deg", Num(tilt_deg),
              "must be within [tilt_min_deg, tilt_max_deg] = [" + Num(g.tilt_min_deg) + ", " +
                  Num(g.tilt_max_deg) + "]");
  }
  const auto& zoom = s.camera.zoom;
  for (size_t k = 1; k < zoom.size(); ++k)
    if (!(zoom[k].t_s > zoom[k - 1].t_s))
      at.Fail(schema::Index("camera.zoom", k) + ".t_s", Num(zoom[k].t_s),
              "must be greater than the previous keyframe's t_s (" + Num(zoom[k - 1].t_s) + ")");
}

void CheckEvents(const Scenario& s, const Locator& at) {
  for (size_t i = 0; i < s.events.size(); ++i) {
    const EventSpec& e = s.events[i];
    const std::string base = schema::Index("events", i);
    if (e.first_frame > s.frame_count)
      at.Fail(base + ".first_frame", std::to_string(e.first_frame),
              "must be in [1, frame_count] = [1, " + std::to_string(s.frame_count) + "]");
    if (e.last_frame > s.frame_count)
      at.Fail(base + ".last_frame", std::to_string(e.last_frame),
              "must be in [1, frame_count] = [1, " + std::to_string(s.frame_count) + "]");
    if (e.last_frame < e.first_frame)
      at.Fail(base + ".last_frame", std::to_string(e.last_frame),
              "must be >= first_frame (" + std::to_string(e.first_frame) + ")");
    if (e.kind != EventKind::kDetectionGap && !e.entities.empty())
      at.Fail(base + ".entities", "[...]",
              std::string("only detection_gap events name entities (this is ") +
                  ToString(e.kind) + ")");
    std::set<std::string> listed;
    for (size_t k = 0; k < e.entities.size(); ++k) {
      const std::string path = schema::Index(base + ".entities", k);
      CheckEntityRef(s, at, path, e.entities[k]);
      if (!listed.insert(e.entities[k]).second) at.Fail(path, e.entities[k], "listed twice");
    }
    if (e.kind == EventKind::kMotionBlur && !(e.blur_px > 0))
      at.Fail(base + ".blur_px", Num(e.blur_px), "a motion_blur event needs blur_px > 0");
    if (e.kind == EventKind::kSensorNoise && !(e.noise_sigma > 0))
      at.Fail(base + ".noise_sigma", Num(e.noise_sigma),
              "a sensor_noise event needs noise_sigma > 0");
  }
}

// Every mesh must be a file under assets_dir (the message names the file looked for).
void CheckAssets(const Scenario& s, const Locator& at) {
  namespace fs = std::filesystem;
  auto check = [&](const std::string& path, const std::string& mesh) {
    const std::string file = ResolveAssetPath(s, mesh);
    std::error_code ec;
    if (!fs::is_regular_file(file, ec))
      at.Fail(path, mesh, "asset file not found: " + file);
  };
  // An empty mesh (a scenario built in code, not yet resolved) means the kind's default.
  for (size_t i = 0; i < s.entities.size(); ++i) {
    const EntitySpec& e = s.entities[i];
    check(schema::Index("entities", i) + ".mesh", e.mesh.empty() ? DefaultMesh(e.kind) : e.mesh);
  }
  for (size_t i = 0; i < s.occluders.size(); ++i) {
    const OccluderSpec& o = s.occluders[i];
    check(schema::Index("occluders", i) + ".mesh", o.mesh.empty() ? DefaultMesh(o.kind) : o.mesh);
  }
}

}  // namespace

namespace {

// A bound as the rule text shows it: integers plainly, reals with a decimal point ("1.0").
std::string Bound(double x, bool integer) {
  if (std::isinf(x)) return x > 0 ? "inf" : "-inf";
  if (integer) return std::to_string(static_cast<long long>(x));
  std::string s = FormatDouble(x);
  if (s.find_first_of(".e") == std::string::npos) s += ".0";
  return s;
}

}  // namespace

std::string RangeText(const Rule& r, bool integer) {
  if (std::isinf(r.hi))
    return std::string("must be ") + (r.lo_open ? "> " : ">= ") + Bound(r.lo, integer);
  return std::string("must be in ") + (r.lo_open ? "(" : "[") + Bound(r.lo, integer) + ", " +
         Bound(r.hi, integer) + (r.hi_open ? ")" : "]");
}

bool InRange(double x, const Rule& r) {
  const bool lo_ok = r.lo_open ? x > r.lo : x >= r.lo;
  const bool hi_ok = std::isinf(r.hi) || (r.hi_open ? x < r.hi : x <= r.hi);
  return lo_ok && hi_ok;
}

void Validate(const Scenario& s, const std::string& file, const MarkMap& marks) {
  const Locator at(file, marks);
  Scenario copy = s;  // the archives take non-const references
  RangeChecker ranges(at);
  schema::Serialize(ranges, copy);
  if (s.entities.empty()) at.Fail("entities", "[]", "at least 1 entity is required");
  CheckIds(s, at);
  CheckTerrainAndRoads(s, at);
  CheckEntityPaths(s, at);
  CheckPlatform(s, at);
  CheckGimbalAndCamera(s, at);
  CheckEvents(s, at);
  CheckAssets(s, at);
}

}  // namespace skytrack::scenario::internal
