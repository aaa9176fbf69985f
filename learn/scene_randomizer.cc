#include "learn/scene_randomizer.h"

#include <algorithm>
#include <cmath>
#include <optional>

#include "sim/flight/flight.h"

namespace skytrack::learn {
namespace {

using scenario::Colour;
using scenario::EntityKind;
using scenario::Vec2;
using sim::pipeline::Uniform01;

constexpr double kPi = 3.14159265358979323846;
constexpr double kGravity_mps2 = 9.80665;
constexpr double kMaxBank_deg = 35;  // the scenario default, which the scenes keep

double Deg(double rad) { return rad * 180 / kPi; }
double Rad(double deg) { return deg * kPi / 180; }

}  // namespace

double U(Rng& rng, double lo, double hi) { return lo + (hi - lo) * Uniform01(rng); }

int UniformIndex(Rng& rng, int n) {
  return std::min(n - 1, static_cast<int>(Uniform01(rng) * double(n)));
}

Colour RandomColour(Rng& rng) {
  // A value level first, so that dark and light garments are both common.
  const double v = U(rng, 0.03, 0.95);
  Colour c;
  for (double& x : c) x = std::clamp(v * U(rng, 0.25, 1.0) + U(rng, 0.0, 0.1), 0.0, 1.0);
  return c;
}

Colour Nudge(Rng& rng, const Colour& c) {
  Colour o;
  for (int i = 0; i < 3; ++i) o[size_t(i)] = std::clamp(c[size_t(i)] + U(rng, -0.04, 0.04), 0.0, 1.0);
  return o;
}

bool ParseLookStyle(const std::string& name, LookStyle* style) {
  if (name == "basic") *style = LookStyle::kBasic;
  else if (name == "rich") *style = LookStyle::kRich;
  else return false;
  return true;
}

const char* LookStyleName(LookStyle style) { return style == LookStyle::kRich ? "rich" : "basic"; }

namespace {
// HSV (each in [0, 1]) to RGB.
Colour HsvColour(double h, double s, double v) {
  const double h6 = 6 * (h - std::floor(h));
  const int sector = std::min(5, static_cast<int>(h6));
  const double f = h6 - sector, p = v * (1 - s), q = v * (1 - s * f), t = v * (1 - s * (1 - f));
  switch (sector) {
    case 0: return {v, t, p};
    case 1: return {q, v, p};
    case 2: return {p, v, t};
    case 3: return {p, q, v};
    case 4: return {t, p, v};
    default: return {v, p, q};
  }
}

Colour HairColour(Rng& rng) {
  static const Colour kHair[] = {{0.05, 0.04, 0.03}, {0.18, 0.11, 0.06}, {0.35, 0.22, 0.12},
                                 {0.75, 0.60, 0.35}, {0.50, 0.20, 0.08}, {0.60, 0.60, 0.60}};
  const Colour& base = kHair[UniformIndex(rng, 6)];
  const double k = U(rng, 0.85, 1.15);
  return {std::min(1.0, base[0] * k), std::min(1.0, base[1] * k), std::min(1.0, base[2] * k)};
}
}  // namespace

Colour ClothingColour(Rng& rng) {
  const bool neutral = Uniform01(rng) < 0.3;
  const double h = Uniform01(rng);
  const double s = neutral ? U(rng, 0.0, 0.1) : U(rng, 0.3, 0.95);
  const double v = neutral ? U(rng, 0.04, 0.95) : U(rng, 0.15, 0.95);
  return HsvColour(h, s, v);
}

void DrawPersonAppearance(Rng& rng, scenario::Appearance* look, LookStyle style) {
  // The draw order is the datasets' bytes: basic draws none of the rich parts in between.
  const bool rich = style == LookStyle::kRich;
  auto garment = [&] { return rich ? ClothingColour(rng) : RandomColour(rng); };
  look->shirt = garment();
  look->trousers = garment();
  const double tone = Uniform01(rng);  // skin: dark to light
  look->skin = {0.35 + 0.5 * tone, 0.22 + 0.42 * tone, 0.15 + 0.37 * tone};
  look->hat = Uniform01(rng) < (rich ? 0.25 : 0.3);
  look->hat_colour = garment();
  if (rich) {
    look->long_sleeves = Uniform01(rng) < 0.5;
    look->bag = Uniform01(rng) < 0.35;
    look->bag_colour = ClothingColour(rng);
    look->hair = Uniform01(rng) < 0.85;
    look->hair_colour = HairColour(rng);
    if (Uniform01(rng) < 0.6) {
      const double v = U(rng, 0.03, 0.2);
      look->shoes = {v, v, v};
    } else {
      look->shoes = ClothingColour(rng);
    }
  }
  look->height_m = U(rng, 1.5, 1.95);
  look->build = U(rng, 0.8, 1.25);
}

void DrawVehicleLook(Rng& rng, EntityLook* look, LookStyle style) {
  look->kind = EntityKind::kVehicle;
  look->mesh = Uniform01(rng) < 0.3 ? "truck.gltf" : "car.gltf";
  look->appearance.body = style == LookStyle::kRich ? ClothingColour(rng) : RandomColour(rng);
}

EntityLook DrawLook(Rng& rng, double vehicle_fraction, LookStyle style) {
  EntityLook p;
  const double u = Uniform01(rng);
  if (u < vehicle_fraction) {
    DrawVehicleLook(rng, &p, style);
  } else {
    p.kind = Uniform01(rng) < 0.5 ? EntityKind::kWalker : EntityKind::kRunner;
    DrawPersonAppearance(rng, &p.appearance, style);
  }
  return p;
}

EntityLook LookAlike(Rng& rng, const EntityLook& a, LookStyle style) {
  EntityLook b = a;
  scenario::Appearance& l = b.appearance;
  const scenario::Appearance& o = a.appearance;
  l.shirt = Nudge(rng, o.shirt);
  l.trousers = Nudge(rng, o.trousers);
  l.skin = Nudge(rng, o.skin);
  l.hat_colour = Nudge(rng, o.hat_colour);
  l.body = Nudge(rng, o.body);
  l.height_m = std::clamp(o.height_m + U(rng, -0.04, 0.04), 1.0, 2.3);
  l.build = std::clamp(o.build + U(rng, -0.04, 0.04), 0.6, 1.5);
  if (style == LookStyle::kRich) {
    l.bag_colour = Nudge(rng, o.bag_colour);
    l.hair_colour = Nudge(rng, o.hair_colour);
    l.shoes = Nudge(rng, o.shoes);
  }
  return b;
}

scenario::LightingSpec DrawLighting(Rng& rng) {
  scenario::LightingSpec l;
  l.sun_azimuth_deg = U(rng, 0, 360);
  l.sun_elevation_deg = U(rng, 20, 80);
  l.sun_intensity = U(rng, 0.6, 1.4);
  l.ambient = U(rng, 0.2, 0.6);
  return l;
}

ImageEffectsDraw DrawImageEffects(Rng& rng) {
  ImageEffectsDraw fx;
  if (Uniform01(rng) < 0.3) {
    fx.blur_px = U(rng, 1, 4);
    fx.blur_angle_deg = U(rng, 0, 180);
  }
  if (Uniform01(rng) < 0.5) fx.noise_sigma = U(rng, 1, 8);
  if (Uniform01(rng) < 0.5) {
    fx.gain = U(rng, 0.7, 1.3);
    for (double& t : fx.tint) t = U(rng, 0.9, 1.1);
  }
  return fx;
}

namespace {
scenario::EventSpec EffectEvent(scenario::EventKind kind, int first_frame, int last_frame) {
  scenario::EventSpec ev;
  ev.kind = kind;
  ev.first_frame = first_frame;
  ev.last_frame = last_frame;
  return ev;
}
}  // namespace

scenario::EventSpec MotionBlurEvent(const ImageEffectsDraw& fx, int first_frame, int last_frame) {
  auto ev = EffectEvent(scenario::EventKind::kMotionBlur, first_frame, last_frame);
  ev.blur_px = fx.blur_px;
  ev.blur_angle_deg = fx.blur_angle_deg;
  return ev;
}

scenario::EventSpec SensorNoiseEvent(const ImageEffectsDraw& fx, int first_frame, int last_frame) {
  auto ev = EffectEvent(scenario::EventKind::kSensorNoise, first_frame, last_frame);
  ev.noise_sigma = fx.noise_sigma;
  return ev;
}

scenario::EventSpec IlluminationEvent(const ImageEffectsDraw& fx, int first_frame, int last_frame) {
  auto ev = EffectEvent(scenario::EventKind::kIllumination, first_frame, last_frame);
  ev.gain = fx.gain;
  ev.tint = fx.tint;
  return ev;
}

void AppendEffectEvents(const ImageEffectsDraw& fx, int first_frame, int last_frame,
                        std::vector<scenario::EventSpec>* events) {
  if (fx.blur_px > 0) events->push_back(MotionBlurEvent(fx, first_frame, last_frame));
  if (fx.noise_sigma > 0) events->push_back(SensorNoiseEvent(fx, first_frame, last_frame));
  if (fx.gain != 1) events->push_back(IlluminationEvent(fx, first_frame, last_frame));
}

GroundDraw DrawGround(Rng& rng) {
  static const char* kTextures[] = {"grass", "dirt", "asphalt"};
  GroundDraw g;
  g.texture = kTextures[std::min(2, int(Uniform01(rng) * 3))];
  g.colour = {U(rng, 0.2, 0.5), U(rng, 0.25, 0.5), U(rng, 0.15, 0.35)};
  return g;
}

double HfovForPersonHeight_deg(double person_height_px, double range_m, int width_px) {
  const double f_px = person_height_px * range_m / kReferenceHeight_m;
  return std::clamp(2 * std::atan(0.5 * width_px / f_px) * 180 / kPi, 0.6, 119.0);
}

// --- Tracklet scenes ---------------------------------------------------------------------------

namespace {

// A path being drawn: its polyline (for occluder clearance) and whether it closes.
struct PathLine {
  std::vector<Vec2> points;
  bool closed = false;
};

Vec2 PointInDisc(Rng& rng, double radius_m) {
  const double r = radius_m * std::sqrt(Uniform01(rng)), a = U(rng, 0, 2 * kPi);
  return {r * std::cos(a), r * std::sin(a)};
}

double Norm(const Vec2& v) { return std::hypot(v[0], v[1]); }

double DistanceToSegment(const Vec2& p, const Vec2& a, const Vec2& b) {
  const double dx = b[0] - a[0], dy = b[1] - a[1];
  const double len2 = dx * dx + dy * dy;
  double t = len2 > 0 ? ((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / len2 : 0;
  t = std::clamp(t, 0.0, 1.0);
  return std::hypot(p[0] - a[0] - t * dx, p[1] - a[1] - t * dy);
}

double DistanceToPath(const Vec2& p, const PathLine& line) {
  double d = 1e300;
  const size_t n = line.points.size();
  if (n == 1) return Norm({p[0] - line.points[0][0], p[1] - line.points[0][1]});
  for (size_t i = 0; i + 1 < n; ++i) d = std::min(d, DistanceToSegment(p, line.points[i], line.points[i + 1]));
  if (line.closed && n > 2) d = std::min(d, DistanceToSegment(p, line.points[n - 1], line.points[0]));
  return d;
}

// Walker 0.8-1.8, runner 2.5-5, vehicle 2-6 m/s (one draw).
double DrawSpeed(Rng& rng, EntityKind kind) {
  switch (kind) {
    case EntityKind::kWalker: return U(rng, 0.8, 1.8);
    case EntityKind::kRunner: return U(rng, 2.5, 5.0);
    case EntityKind::kVehicle: return U(rng, 2.0, 6.0);
  }
  return 1.4;
}

// An untimed path of 2-5 waypoints inside the disc: each leg turns by up to ~125 deg from the
// last and is 0.4-1.2 radii long (a leg that would leave the disc heads back towards its inner
// half); waypoints pause 1-8 s with probability 0.25 (stops); 60 % loop.
void DrawWanderPath(Rng& rng, double radius_m, scenario::EntitySpec* e, PathLine* line) {
  const int k = 2 + UniformIndex(rng, 4);
  Vec2 p = PointInDisc(rng, radius_m);
  double heading = U(rng, 0, 2 * kPi);
  for (int i = 0; i < k; ++i) {
    if (i > 0) {
      heading += U(rng, -2.2, 2.2);
      const double len = U(rng, 0.4, 1.2) * radius_m;
      Vec2 q = {p[0] + len * std::cos(heading), p[1] + len * std::sin(heading)};
      if (Norm(q) > radius_m) {
        const Vec2 aim = PointInDisc(rng, 0.5 * radius_m);
        heading = std::atan2(aim[1] - p[1], aim[0] - p[0]);
        q = {p[0] + len * std::cos(heading), p[1] + len * std::sin(heading)};
        const double n = Norm(q);
        if (n > radius_m) q = {q[0] * radius_m / n, q[1] * radius_m / n};
      }
      p = q;
    }
    scenario::Waypoint w;
    w.position_m = p;
    if (Uniform01(rng) < 0.25) w.pause_s = U(rng, 1, 8);
    e->waypoints.push_back(w);
    line->points.push_back(p);
  }
  e->loop = Uniform01(rng) < 0.6;
  line->closed = e->loop;
}

// Two people timed to pass the same point at the same time (crossing at 40-140 deg, or 30 %
// nearly head-on), each walking 0.5-1 radii before and after it.
void DrawCrossing(Rng& rng, double radius_m, double duration_s, scenario::EntitySpec* a,
                  scenario::EntitySpec* b, PathLine* line_a, PathLine* line_b) {
  const Vec2 c = PointInDisc(rng, 0.5 * radius_m);
  const double t_c = U(rng, 0.25, 0.75) * duration_s;
  const double angle_a = U(rng, 0, 2 * kPi);
  const double angle_b = Uniform01(rng) < 0.3 ? angle_a + kPi + U(rng, -0.3, 0.3)
                                              : angle_a + U(rng, 0.7, 2.4);
  auto one = [&](scenario::EntitySpec* e, PathLine* line, double angle) {
    const double v = e->speed_mps;
    const double before = std::min(U(rng, 0.5, 1.0) * radius_m, v * t_c);
    const double after = U(rng, 0.5, 1.0) * radius_m;
    const Vec2 u = {std::cos(angle), std::sin(angle)};
    scenario::Waypoint w0, w1, w2;
    w0.position_m = {c[0] - before * u[0], c[1] - before * u[1]};
    w0.t_s = std::max(0.0, t_c - before / v);
    w1.position_m = c;
    w1.t_s = t_c;
    w2.position_m = {c[0] + after * u[0], c[1] + after * u[1]};
    w2.t_s = t_c + after / v;
    e->waypoints = {w0, w1, w2};
    e->loop = false;
    line->points = {w0.position_m, w1.position_m, w2.position_m};
  };
  one(a, line_a, angle_a);
  one(b, line_b, angle_b);
}

// Building, tree or wall beside a path (clear of every path by 1.5 m), up to 8 tries.
bool DrawOccluder(Rng& rng, const std::vector<PathLine>& paths,
                  const std::vector<std::pair<Vec2, double>>& placed, int index,
                  scenario::OccluderSpec* o, double* footprint_radius_m) {
  const double u = Uniform01(rng);
  o->id = "occ" + std::to_string(index);
  if (u < 0.35) {
    o->kind = scenario::OccluderKind::kBuilding;
    o->size_m = {U(rng, 6, 16), U(rng, 6, 12), U(rng, 4, 12)};
    const double g = U(rng, 0.45, 0.75);
    o->colour = {g, g * U(rng, 0.9, 1.0), g * U(rng, 0.8, 0.95)};
  } else if (u < 0.75) {
    o->kind = scenario::OccluderKind::kTree;
    const double crown = U(rng, 3, 7);
    o->size_m = {crown, crown, U(rng, 5, 11)};
    o->colour = {U(rng, 0.1, 0.25), U(rng, 0.3, 0.5), U(rng, 0.1, 0.2)};
  } else {
    o->kind = scenario::OccluderKind::kWall;
    o->size_m = {U(rng, 4, 14), U(rng, 0.25, 0.5), U(rng, 1.5, 3)};
    const double g = U(rng, 0.4, 0.7);
    o->colour = {g, g, g * U(rng, 0.9, 1.0)};
  }
  const double r = 0.5 * std::hypot(o->size_m[0], o->size_m[1]);
  *footprint_radius_m = r;
  for (int attempt = 0; attempt < 8; ++attempt) {
    const PathLine& line = paths[size_t(UniformIndex(rng, int(paths.size())))];
    const size_t n = line.points.size();
    const int segments = line.closed ? int(n) : int(n) - 1;
    const size_t i = segments < 1 ? 0 : size_t(UniformIndex(rng, segments));
    const Vec2 a = line.points[i], b = line.points[(i + 1) % n];
    const double t = Uniform01(rng);
    Vec2 at = {a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])};
    const double dir = std::atan2(b[1] - a[1], b[0] - a[0]);
    const double side = Uniform01(rng) < 0.5 ? 1 : -1;
    const double off = r + U(rng, 1.5, 4);
    at = {at[0] - side * off * std::sin(dir), at[1] + side * off * std::cos(dir)};
    const double yaw = Deg(dir) + U(rng, -20, 20);
    bool clear = true;
    for (const PathLine& p : paths) clear = clear && DistanceToPath(at, p) >= r + 1.5;
    for (const auto& [c, rc] : placed) clear = clear && Norm({at[0] - c[0], at[1] - c[1]}) >= r + rc + 1;
    if (!clear) continue;
    o->position_m = at;
    o->yaw_deg = std::remainder(yaw, 360.0);
    return true;
  }
  return false;
}

// The gimbal angles that aim at the stare point at t = 0 (the scripted gimbal's base on an
// orbit, where they stay constant): the flight rig's own initial pointing.
geometry::GimbalAngles BasePointing(const scenario::Scenario& s) {
  scenario::Scenario stare = s;
  stare.gimbal.mode = scenario::GimbalMode::kStare;
  stare.gimbal.script.clear();
  const sim::flight::FlightModel model(stare);
  return sim::flight::InitialFlightState(model, std::nullopt).gimbal.angles;
}

}  // namespace

TrackletScene DrawTrackletScene(Rng& rng, const TrackletSceneOptions& o) {
  TrackletScene out;
  scenario::Scenario& s = out.scenario;
  TrackletSceneDraw& d = out.draw;
  s.name = o.name;
  s.assets_dir = o.assets_dir;
  s.seed = rng();
  static const double kRates[] = {2, 5, 10};
  s.frame_rate_hz = kRates[UniformIndex(rng, 3)];
  d.frame_rate_hz = s.frame_rate_hz;
  s.frame_count = o.frames;
  s.image = {o.width_px, o.height_px};
  const double duration_s = o.frames / s.frame_rate_hz;
  s.origin = {U(rng, -55, 60), U(rng, -180, 180), U(rng, 0, 1500)};

  // 1. How many entities, then the camera: the area the paths use is sized to the view.
  const int n = 1 + std::min(19, static_cast<int>(20 * std::pow(Uniform01(rng), 1.5)));
  d.entities = n;
  d.elevation_deg = U(rng, 20, 65);
  double slant_m = U(rng, 150, 600);
  const double airspeed_mps = U(rng, 18, 28);
  double wind_mps = 0, wind_from_deg = 270;
  if (Uniform01(rng) < 0.5) {
    wind_mps = U(rng, 1, 6);
    wind_from_deg = U(rng, 0, 360);
  }
  const double e = Rad(d.elevation_deg);
  const double r_min_m = std::pow(airspeed_mps + wind_mps, 2) / (kGravity_mps2 * std::tan(Rad(kMaxBank_deg)));
  double ground_m = slant_m * std::cos(e);
  if (ground_m < 1.15 * r_min_m) {
    ground_m = 1.15 * r_min_m;
    slant_m = ground_m / std::cos(e);
  }
  d.slant_range_m = slant_m;
  // A standing person seen from elevation e spans about 1.75 (cos e + 0.3 sin e) m across the
  // line of sight (height foreshortened, plus the shoulders' depth): the zoom is drawn so that
  // this span is person_height_px. The view's half extents on the ground at the centre per
  // pixel of person height; the area's radius is 0.75 of the smaller, at least ~12 m^2 per
  // entity (a crowd draws smaller people).
  const double span = std::cos(e) + 0.3 * std::sin(e);
  const double extent_m_px = 0.5 * kReferenceHeight_m * span *
                             std::min(double(o.width_px), o.height_px / std::sin(e));
  const double crowd_m = std::max(5.0, std::sqrt(n * 12.0 / kPi));
  const double h_cap = std::clamp(0.75 * extent_m_px / crowd_m, 10.0, 60.0);
  d.person_height_px = std::exp(U(rng, std::log(10.0), std::log(h_cap)));
  const double radius_m = 0.75 * extent_m_px / d.person_height_px;
  d.area_radius_m = radius_m;
  const double hfov_deg = HfovForPersonHeight_deg(d.person_height_px / span, slant_m, o.width_px);

  // 2. Ground and light.
  const GroundDraw ground = DrawGround(rng);
  s.terrain.size_m = {2000, 2000};
  s.terrain.texture = ground.texture;
  s.terrain.colour = ground.colour;
  s.lighting = DrawLighting(rng);

  // 3. Entities: crossing pairs and groups first, singles fill up to n. Kinds: vehicles only
  // where the area has room for them.
  const double vehicle_fraction = radius_m >= 15 ? 0.25 : 0.08;
  const int pairs = n >= 2 && Uniform01(rng) < 0.4 ? 1 + (n >= 6 && Uniform01(rng) < 0.4) : 0;
  int left = n - 2 * pairs;
  std::vector<int> group_sizes;  // leader + followers
  while (left >= 2 && group_sizes.size() < 3 && Uniform01(rng) < 0.45) {
    const int size = 2 + UniformIndex(rng, std::min(3, left - 1));
    group_sizes.push_back(size);
    left -= size;
  }
  std::vector<scenario::EntitySpec> leaders, followers;
  std::vector<PathLine> paths;
  auto make = [&](const EntityLook& look) {
    scenario::EntitySpec e;
    e.kind = look.kind;
    e.mesh = look.mesh;
    e.appearance = look.appearance;
    e.speed_mps = DrawSpeed(rng, look.kind);
    return e;
  };
  auto lifetime = [&](scenario::EntitySpec* e) {
    if (Uniform01(rng) < 0.2) {
      e->start_s = U(rng, 0, 0.6 * duration_s);
      ++d.late_starts;
    }
    if (Uniform01(rng) < 0.15) {
      e->end_s = e->start_s + U(rng, 0.3, 0.9) * (duration_s - e->start_s);
      ++d.early_ends;
    }
  };
  // Singles and group leaders wander; their followers keep slots beside or behind them.
  const int wanderers = left + int(group_sizes.size());
  for (int i = 0; i < wanderers; ++i) {
    scenario::EntitySpec e = make(DrawLook(rng, vehicle_fraction));
    PathLine line;
    DrawWanderPath(rng, e.kind == EntityKind::kVehicle ? 1.3 * radius_m : radius_m, &e, &line);
    lifetime(&e);
    leaders.push_back(e);
    paths.push_back(line);
  }
  for (int p = 0; p < pairs; ++p) {
    EntityLook la, lb;
    la.kind = Uniform01(rng) < 0.7 ? EntityKind::kWalker : EntityKind::kRunner;
    DrawPersonAppearance(rng, &la.appearance);
    lb.kind = Uniform01(rng) < 0.7 ? EntityKind::kWalker : EntityKind::kRunner;
    DrawPersonAppearance(rng, &lb.appearance);
    scenario::EntitySpec a = make(la), b = make(lb);
    PathLine line_a, line_b;
    DrawCrossing(rng, radius_m, duration_s, &a, &b, &line_a, &line_b);
    leaders.push_back(a);
    leaders.push_back(b);
    paths.push_back(line_a);
    paths.push_back(line_b);
    ++d.crossing_pairs;
  }
  for (size_t i = 0; i < leaders.size(); ++i) leaders[i].id = "e" + std::to_string(i + 1);
  for (size_t g = 0; g < group_sizes.size(); ++g) {
    const scenario::EntitySpec& leader = leaders[g];
    ++d.groups;
    for (int j = 1; j < group_sizes[g]; ++j) {
      EntityLook look;
      if (leader.kind == EntityKind::kVehicle) {
        DrawVehicleLook(rng, &look);
      } else {
        look.kind = leader.kind;
        DrawPersonAppearance(rng, &look.appearance);
      }
      scenario::EntitySpec f = make(look);
      f.speed_mps = 0;  // by kind: what it closes on its slot with
      scenario::FollowSpec spec;
      spec.entity = leader.id;
      if (leader.kind == EntityKind::kVehicle) {
        spec.offset_m = {-U(rng, 7, 10) * j, 0};
      } else {
        const double side = j % 2 == 1 ? 1 : -1;
        spec.offset_m = {U(rng, -1.2, 0.8) - 0.4 * ((j - 1) / 2),
                         side * (0.8 + 0.6 * ((j - 1) / 2)) * U(rng, 0.9, 1.2)};
      }
      f.follow = spec;
      followers.push_back(f);
      ++d.followers;
    }
  }
  s.entities = leaders;
  for (auto& f : followers) {
    f.id = "e" + std::to_string(s.entities.size() + 1);
    s.entities.push_back(f);
  }
  for (const auto& e : s.entities) d.vehicles += e.kind == EntityKind::kVehicle;
  // A look-alike: one person dressed like another (30 % of scenes with two people).
  std::vector<size_t> people;
  for (size_t i = 0; i < s.entities.size(); ++i)
    if (s.entities[i].kind != EntityKind::kVehicle) people.push_back(i);
  if (people.size() >= 2 && Uniform01(rng) < 0.3) {
    Shuffle(rng, &people);
    EntityLook a;
    a.kind = s.entities[people[0]].kind;
    a.appearance = s.entities[people[0]].appearance;
    s.entities[people[1]].appearance = LookAlike(rng, a).appearance;
    ++d.lookalikes;
  }

  // 4. Occluders beside the paths.
  const int occluders = UniformIndex(rng, 5);
  std::vector<std::pair<Vec2, double>> placed;
  for (int i = 0; i < occluders; ++i) {
    scenario::OccluderSpec occ;
    double r = 0;
    if (!DrawOccluder(rng, paths, placed, i + 1, &occ, &r)) continue;
    placed.push_back({occ.position_m, r});
    s.occluders.push_back(occ);
  }
  d.occluders = int(s.occluders.size());

  // 5. The flight: orbit 50 %, racetrack 25 %, waypoints 25 %, around the area at the drawn
  // ground range and elevation.
  scenario::PlatformSpec& pf = s.platform;
  const double altitude_m = ground_m * std::tan(e);
  pf.airspeed_mps = airspeed_mps;
  pf.wind.speed_mps = wind_mps;
  pf.wind.from_deg = wind_from_deg;
  pf.altitude_m = altitude_m;
  pf.radius_m = ground_m;
  pf.centre_m = {0, 0};
  pf.direction = Uniform01(rng) < 0.5 ? scenario::TurnDirection::kClockwise
                                      : scenario::TurnDirection::kCounterClockwise;
  pf.initial_phase_deg = U(rng, 0, 360);
  const double uf = Uniform01(rng);
  if (uf < 0.5) {
    pf.pattern = scenario::FlightPattern::kOrbit;
  } else if (uf < 0.75) {
    pf.pattern = scenario::FlightPattern::kRacetrack;
    pf.racetrack_length_m = U(rng, 0.4, 1.5) * ground_m;
    pf.racetrack_heading_deg = U(rng, 0, 360);
  } else {
    pf.pattern = scenario::FlightPattern::kWaypoints;
    const int k = 3 + UniformIndex(rng, 3);
    const double phi0 = Rad(pf.initial_phase_deg);
    const double sense = pf.direction == scenario::TurnDirection::kClockwise ? -1 : 1;
    for (int i = 0; i < k; ++i) {
      const double phi = phi0 + sense * (2 * kPi * i / k + U(rng, -0.3, 0.3));
      const double r = ground_m * U(rng, 0.85, 1.2);
      pf.waypoints_m.push_back({r * std::cos(phi), r * std::sin(phi), altitude_m * U(rng, 0.9, 1.1)});
    }
  }
  d.flight = pf.pattern;

  // 6. Zoom: constant 40 %, smooth 35 %, stepped 25 %; 1-3 keyframes whose magnification keeps
  // people within ~6-100 px (and the widest / narrowest ratio within ~3).
  s.camera.hfov_deg = hfov_deg;
  const double uz = Uniform01(rng);
  if (uz >= 0.4) {
    d.zoom = uz < 0.75 ? "smooth" : "stepped";
    s.camera.interpolation = uz < 0.75 ? scenario::ZoomInterpolation::kSmooth
                                       : scenario::ZoomInterpolation::kStepped;
    const double lo = std::max(1 / std::sqrt(3.0), 6 / d.person_height_px);
    const double hi = std::min(std::sqrt(3.0), 100 / d.person_height_px);
    const int k = 1 + UniformIndex(rng, 3);
    double t = 0, widest = hfov_deg, narrowest = hfov_deg;
    for (int i = 0; i < k; ++i) {
      t += U(rng, 0.1, 0.9 / k) * duration_s;
      const double magnify = std::exp(U(rng, std::log(lo), std::log(hi)));
      const double h = std::clamp(Deg(2 * std::atan(std::tan(Rad(hfov_deg) / 2) / magnify)), 0.6, 119.0);
      s.camera.zoom.push_back({t, h});
      widest = std::max(widest, h);
      narrowest = std::min(narrowest, h);
    }
    d.zoom_ratio = widest / narrowest;
  }

  // 7. Gimbal: stare at the area (40 %), follow an entity there from the start (35 %), or, on
  // an orbit, scripted (25 %): the angles that look at the centre with 1-3 slews away and back.
  scenario::GimbalSpec& gb = s.gimbal;
  gb.slew_rate_dps = U(rng, 20, 90);
  if (Uniform01(rng) < 0.4) gb.jitter_deg = U(rng, 0.002, 0.01) * hfov_deg;
  const Vec2 stare = PointInDisc(rng, 0.25 * radius_m);
  gb.stare_point_m = {stare[0], stare[1], 0};
  const double ug = Uniform01(rng);
  std::vector<size_t> present;  // wanderers there from the first frame
  for (size_t i = 0; i < s.entities.size(); ++i)
    if (!s.entities[i].follow && s.entities[i].start_s == 0) present.push_back(i);
  if (ug < 0.4 || (ug < 0.75 && present.empty())) {
    gb.mode = scenario::GimbalMode::kStare;
  } else if (ug < 0.75 || pf.pattern != scenario::FlightPattern::kOrbit) {
    if (present.empty()) {
      gb.mode = scenario::GimbalMode::kStare;
    } else {
      gb.mode = scenario::GimbalMode::kFollow;
      gb.follow_entity = s.entities[present[size_t(UniformIndex(rng, int(present.size())))]].id;
      gb.follow_lag_s = U(rng, 0.2, 1.0);
    }
  } else {
    gb.mode = scenario::GimbalMode::kScripted;
    // No wind: the crab angle would swing the body-relative angles round the orbit.
    pf.wind.speed_mps = 0;
    const geometry::GimbalAngles base = BasePointing(s);
    const double vfov_deg = Deg(2 * std::atan(std::tan(Rad(hfov_deg) / 2) * o.height_px / o.width_px));
    auto key = [&](double t_s, double pan, double tilt) {
      scenario::GimbalKeyframe k;
      k.t_s = t_s;
      k.pan_deg = std::clamp(pan, gb.pan_min_deg, gb.pan_max_deg);
      k.tilt_deg = std::clamp(tilt, gb.tilt_min_deg, gb.tilt_max_deg);
      return k;
    };
    gb.script.push_back(key(0, base.azimuth_deg, base.elevation_deg));
    // 1-2 excursions: slew 0.5-2 s away by 0.2-0.6 of the field of view (part of the area stays
    // in view), hold 1-4 s, slew back; 10-30 % of the sequence at home before each.
    double t = U(rng, 0.1, 0.3) * duration_s;
    const int excursions = 1 + UniformIndex(rng, 2);
    for (int i = 0; i < excursions; ++i) {
      const double pan = base.azimuth_deg + (Uniform01(rng) < 0.5 ? -1 : 1) * U(rng, 0.2, 0.6) * hfov_deg;
      const double tilt = base.elevation_deg + (Uniform01(rng) < 0.5 ? -1 : 1) * U(rng, 0.1, 0.4) * vfov_deg;
      const double out_s = U(rng, 0.5, 2.0), hold_s = U(rng, 1, 4), back_s = U(rng, 0.5, 2.0);
      gb.script.push_back(key(t, base.azimuth_deg, base.elevation_deg));
      gb.script.push_back(key(t + out_s, pan, tilt));
      gb.script.push_back(key(t + out_s + hold_s, pan, tilt));
      gb.script.push_back(key(t + out_s + hold_s + back_s, base.azimuth_deg, base.elevation_deg));
      d.gimbal_slews += 2;
      t += out_s + hold_s + back_s + U(rng, 0.1, 0.3) * duration_s;
    }
  }
  d.gimbal = gb.mode;

  // 8. Detector: pd, clutter, jitter, scores and class confusion.
  scenario::DetectorSpec& det = s.detector;
  det.pd_max = U(rng, 0.75, 0.98);
  det.area_half_px2 = U(rng, 10, 60);
  det.min_visibility = U(rng, 0.1, 0.35);
  det.jitter_fraction = U(rng, 0.02, 0.08);
  det.clutter_per_frame = Uniform01(rng) < 0.3 ? 0 : std::exp(U(rng, std::log(0.1), std::log(3.0)));
  det.clutter_size_px = d.person_height_px * U(rng, 0.7, 1.3);
  det.score_mean = U(rng, 0.65, 0.9);
  det.score_sigma = U(rng, 0.05, 0.15);
  det.clutter_score_mean = U(rng, 0.3, 0.6);
  det.class_confusion = Uniform01(rng) < 0.3 ? U(rng, 0, 0.05) : 0;

  // 9. Events: 0-3 detection gaps of 1-20 frames (35 % every entity, else 1-3 of them); blur over
  // the sequence or a part, noise over the sequence, an illumination change to the end or over
  // a part.
  const int gaps = UniformIndex(rng, 4);
  for (int i = 0; i < gaps; ++i) {
    scenario::EventSpec ev;
    ev.kind = scenario::EventKind::kDetectionGap;
    const int len = 1 + UniformIndex(rng, std::min(20, o.frames));
    ev.first_frame = 1 + UniformIndex(rng, o.frames - len + 1);
    ev.last_frame = ev.first_frame + len - 1;
    if (Uniform01(rng) >= 0.35) {
      std::vector<size_t> ids(s.entities.size());
      for (size_t k = 0; k < ids.size(); ++k) ids[k] = k;
      Shuffle(rng, &ids);
      const int m = 1 + UniformIndex(rng, std::min<int>(3, int(ids.size())));
      std::sort(ids.begin(), ids.begin() + m);
      for (int k = 0; k < m; ++k) ev.entities.push_back(s.entities[ids[size_t(k)]].id);
    }
    s.events.push_back(ev);
    ++d.detection_gaps;
  }
  const ImageEffectsDraw fx = DrawImageEffects(rng);
  auto part = [&](double lo, double hi, int* first, int* last) {
    const int len = std::max(1, static_cast<int>(std::lround(U(rng, lo, hi) * o.frames)));
    *first = 1 + UniformIndex(rng, o.frames - len + 1);
    *last = *first + len - 1;
  };
  if (fx.blur_px > 0) {
    int first = 1, last = o.frames;
    if (Uniform01(rng) < 0.5) part(0.1, 0.4, &first, &last);
    s.events.push_back(MotionBlurEvent(fx, first, last));
    d.motion_blur = true;
  }
  if (fx.noise_sigma > 0) {
    s.events.push_back(SensorNoiseEvent(fx, 1, o.frames));
    d.sensor_noise = true;
  }
  if (fx.gain != 1) {
    int first = 1 + UniformIndex(rng, o.frames), last = o.frames;
    if (Uniform01(rng) < 0.5) part(0.1, 0.5, &first, &last);
    s.events.push_back(IlluminationEvent(fx, first, last));
    d.illumination_change = true;
  }

  // 10. Extra coverage (only drawn when asked for, so the draws above stay as they were).
  if (o.road_fraction > 0 && Uniform01(rng) < o.road_fraction) {
    // A straight road through the area at a random heading, clear of the occluders, 2-3.5 R to
    // either side of its point nearest the centre: its ends are out of view. 1-3 vehicles drive
    // it end to end and back (loop) at 15-30 m/s, each starting at a drawn point of its loop.
    const int vehicles = 1 + UniformIndex(rng, 3);
    const double half_m = U(rng, 2.0, 3.5) * radius_m;
    const double offset_m = U(rng, -0.5, 0.5) * radius_m;
    double heading = U(rng, 0, kPi);
    PathLine road_line;
    for (int attempt = 0; attempt < 8; ++attempt) {
      if (attempt > 0) heading = U(rng, 0, kPi);
      const Vec2 u = {std::cos(heading), std::sin(heading)}, nrm = {-u[1], u[0]};
      road_line.points = {{offset_m * nrm[0] - half_m * u[0], offset_m * nrm[1] - half_m * u[1]},
                          {offset_m * nrm[0] + half_m * u[0], offset_m * nrm[1] + half_m * u[1]}};
      bool clear = true;
      for (const auto& [c, rc] : placed) clear = clear && DistanceToPath(c, road_line) >= rc + 5;
      if (clear) break;
      road_line.points.clear();
    }
    if (!road_line.points.empty()) {
      scenario::RoadSpec road;
      road.id = "road1";
      road.points_m = road_line.points;
      road.width_m = U(rng, 7, 10);
      s.roads.push_back(road);
      const Vec2 a = road_line.points[0], b = road_line.points[1];
      const Vec2 u = {std::cos(heading), std::sin(heading)}, nrm = {-u[1], u[0]};
      for (int k = 0; k < vehicles; ++k) {
        EntityLook look;
        DrawVehicleLook(rng, &look);
        scenario::EntitySpec e;
        e.kind = look.kind;
        e.mesh = look.mesh;
        e.appearance = look.appearance;
        e.speed_mps = U(rng, 15, 30);
        // Its lane (either side of the centre line) and where on its loop it starts.
        const double lane = (k % 2 == 0 ? 1 : -1) * 0.25 * road.width_m;
        const bool reverse = Uniform01(rng) < 0.5;
        const double start = Uniform01(rng);
        Vec2 p0 = {a[0] + lane * nrm[0], a[1] + lane * nrm[1]};
        Vec2 p1 = {b[0] + lane * nrm[0], b[1] + lane * nrm[1]};
        if (reverse) std::swap(p0, p1);
        const Vec2 ps = {p0[0] + start * (p1[0] - p0[0]), p0[1] + start * (p1[1] - p0[1])};
        for (const Vec2& q : {ps, p1, p0}) {
          scenario::Waypoint w;
          w.position_m = q;
          e.waypoints.push_back(w);
        }
        e.loop = true;
        e.id = "e" + std::to_string(s.entities.size() + 1);
        s.entities.push_back(e);
        ++d.vehicles;
        ++d.road_vehicles;
      }
      d.entities = int(s.entities.size());
    }
  }
  if (o.hill_fraction > 0 && Uniform01(rng) < o.hill_fraction) {
    s.terrain.kind = scenario::TerrainKind::kHeightField;
    s.terrain.grid_spacing_m = 4;
    s.terrain.hill_amplitude_m = U(rng, 3, 15);
    s.terrain.hill_wavelength_m = U(rng, 80, 300);
    d.hill_amplitude_m = s.terrain.hill_amplitude_m;
  }
  if (o.small_fraction > 0 && Uniform01(rng) < o.small_fraction) {
    // A wide view: every field of view widened by the same factor on its tangent, so that a
    // person is target_px tall at the base zoom (the zoom schedule's ratios stay).
    const double target_px = std::exp(U(rng, std::log(5.0), std::log(12.0)));
    const double shrink = std::max(1.0, d.person_height_px / target_px);
    const auto widen = [&](double hfov) {
      return std::clamp(Deg(2 * std::atan(std::tan(Rad(hfov) / 2) * shrink)), 0.6, 119.0);
    };
    s.camera.hfov_deg = widen(s.camera.hfov_deg);
    for (scenario::ZoomKeyframe& z : s.camera.zoom) z.hfov_deg = widen(z.hfov_deg);
    d.person_height_px /= shrink;
    det.clutter_size_px /= shrink;
    det.area_half_px2 = U(rng, 20, 80);
    if (s.gimbal.jitter_deg > 0) s.gimbal.jitter_deg *= shrink;
    d.small_view = true;
  }
  return out;
}

}  // namespace skytrack::learn
