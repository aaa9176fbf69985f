#pragma once
// Private to scenario/: the one description of the YAML schema. Each Serialize() lists a struct's
// keys in file order with the per-value rule (range or allowed names) and whether the key is
// required. The reader (parse.cc), the writer (emit.cc) and the range checker (validate.cc) are
// "archives" that walk these descriptions, so keys, order and ranges cannot drift apart
// (the pattern of Drake's DRAKE_NVP / yaml_read_archive). Defaults stay in scenario.h.
#include <limits>
#include <string>
#include <vector>

#include "scenario/scenario.h"

namespace skytrack::scenario::schema {

// A rule on one value (applied to each element of a fixed-size vector or colour).
struct Rule {
  enum class Kind { kNone, kRange, kOneOf, kId };
  Kind kind = Kind::kNone;
  double lo = 0, hi = 0;
  bool lo_open = false, hi_open = false;
  std::vector<std::string> names;  // kOneOf
};

inline constexpr double kInf = std::numeric_limits<double>::infinity();

inline Rule Any() { return Rule{}; }
inline Rule Range(double lo, bool lo_open, double hi, bool hi_open) {
  Rule r;
  r.kind = Rule::Kind::kRange;
  r.lo = lo;
  r.hi = hi;
  r.lo_open = lo_open;
  r.hi_open = hi_open;
  return r;
}
inline Rule Closed(double lo, double hi) { return Range(lo, false, hi, false); }      // [lo, hi]
inline Rule OpenClosed(double lo, double hi) { return Range(lo, true, hi, false); }  // (lo, hi]
inline Rule Open(double lo, double hi) { return Range(lo, true, hi, true); }         // (lo, hi)
inline Rule AtLeast(double lo) { return Range(lo, false, kInf, true); }              // [lo, inf)
inline Rule Angle() { return Closed(-360, 360); }
inline Rule Unit() { return Closed(0, 1); }
inline Rule OneOf(std::vector<std::string> names) {
  Rule r;
  r.kind = Rule::Kind::kOneOf;
  r.names = std::move(names);
  return r;
}
// Ids: non-empty, letters, digits, '_', '-', '.'.
inline Rule Id() {
  Rule r;
  r.kind = Rule::Kind::kId;
  return r;
}

enum class Need { kOptional, kRequired };
inline constexpr Need kRequired = Need::kRequired;

template <class A>
void Serialize(A& a, Origin& v) {
  a.Field("latitude_deg", v.latitude_deg, Closed(-90, 90), kRequired);
  a.Field("longitude_deg", v.longitude_deg, Closed(-180, 180), kRequired);
  a.Field("altitude_m", v.altitude_m, Closed(-500, 9000));
}

template <class A>
void Serialize(A& a, ImageSize& v) {
  a.Field("width_px", v.width_px, Closed(16, 8192));
  a.Field("height_px", v.height_px, Closed(16, 8192));
}

template <class A>
void Serialize(A& a, TerrainSpec& v) {
  a.Field("kind", v.kind);
  a.Field("size_m", v.size_m, OpenClosed(0, 20000));
  a.Field("grid_spacing_m", v.grid_spacing_m, OpenClosed(0, 100));
  a.Field("hill_amplitude_m", v.hill_amplitude_m, Closed(0, 500));
  a.Field("hill_wavelength_m", v.hill_wavelength_m, OpenClosed(0, 10000));
  a.Field("colour", v.colour, Unit());
  a.Field("texture", v.texture, OneOf({"none", "grass", "dirt", "asphalt"}));
}

template <class A>
void Serialize(A& a, RoadSpec& v) {
  a.Field("id", v.id, Id(), kRequired);
  a.Field("points_m", v.points_m, Closed(-1e6, 1e6), kRequired);
  a.Field("width_m", v.width_m, OpenClosed(0, 100));
  a.Field("colour", v.colour, Unit());
}

template <class A>
void Serialize(A& a, OccluderSpec& v) {
  a.Field("id", v.id, Id(), kRequired);
  a.Field("kind", v.kind);
  a.Field("position_m", v.position_m, Closed(-1e6, 1e6));
  a.Field("yaw_deg", v.yaw_deg, Angle());
  a.Field("size_m", v.size_m, OpenClosed(0, 500));
  a.Field("colour", v.colour, Unit());
  a.Field("mesh", v.mesh);
}

template <class A>
void Serialize(A& a, Appearance& v) {
  a.Field("shirt", v.shirt, Unit());
  a.Field("trousers", v.trousers, Unit());
  a.Field("skin", v.skin, Unit());
  a.Field("hat", v.hat);
  a.Field("hat_colour", v.hat_colour, Unit());
  a.Field("long_sleeves", v.long_sleeves);
  a.Field("bag", v.bag);
  a.Field("bag_colour", v.bag_colour, Unit());
  a.Field("hair", v.hair);
  a.Field("hair_colour", v.hair_colour, Unit());
  a.Field("shoes", v.shoes, Unit());
  a.Field("height_m", v.height_m, Closed(1.0, 2.3));
  a.Field("build", v.build, Closed(0.6, 1.5));
  a.Field("body", v.body, Unit());
}

template <class A>
void Serialize(A& a, Waypoint& v) {
  a.Field("position_m", v.position_m, Closed(-1e6, 1e6), kRequired);
  a.Field("t_s", v.t_s, AtLeast(0));
  a.Field("speed_mps", v.speed_mps, OpenClosed(0, 60));
  a.Field("pause_s", v.pause_s, Closed(0, 3600));
}

template <class A>
void Serialize(A& a, FollowSpec& v) {
  a.Field("entity", v.entity, Id(), kRequired);
  a.Field("offset_m", v.offset_m, Closed(-1000, 1000));
}

template <class A>
void Serialize(A& a, EntitySpec& v) {
  a.Field("id", v.id, Id(), kRequired);
  a.Field("kind", v.kind);
  a.Field("mesh", v.mesh);
  a.Field("appearance", v.appearance);
  a.Field("target", v.target);
  a.Field("speed_mps", v.speed_mps, Closed(0, 60));
  a.Field("start_s", v.start_s, AtLeast(0));
  a.Field("end_s", v.end_s, AtLeast(0));
  a.Field("waypoints", v.waypoints);
  a.Field("follow", v.follow);
  a.Field("loop", v.loop);
}

template <class A>
void Serialize(A& a, WindSpec& v) {
  a.Field("speed_mps", v.speed_mps, Closed(0, 40));
  a.Field("from_deg", v.from_deg, Angle());
}

template <class A>
void Serialize(A& a, PlatformSpec& v) {
  a.Field("pattern", v.pattern);
  a.Field("centre_m", v.centre_m, Closed(-1e6, 1e6));
  a.Field("radius_m", v.radius_m, OpenClosed(0, 20000));
  a.Field("direction", v.direction);
  a.Field("racetrack_length_m", v.racetrack_length_m, OpenClosed(0, 50000));
  a.Field("racetrack_heading_deg", v.racetrack_heading_deg, Angle());
  a.Field("waypoints_m", v.waypoints_m, Closed(-1e6, 1e6));
  a.Field("altitude_m", v.altitude_m, OpenClosed(10, 10000));
  a.Field("airspeed_mps", v.airspeed_mps, OpenClosed(5, 120));
  a.Field("max_bank_deg", v.max_bank_deg, OpenClosed(0, 70));
  a.Field("initial_phase_deg", v.initial_phase_deg, Angle());
  a.Field("wind", v.wind);
}

template <class A>
void Serialize(A& a, GimbalKeyframe& v) {
  a.Field("t_s", v.t_s, AtLeast(0), kRequired);
  a.Field("pan_deg", v.pan_deg, Closed(-180, 180));
  a.Field("tilt_deg", v.tilt_deg, Closed(-90, 30));
  a.Field("roll_deg", v.roll_deg, Closed(-180, 180));
  a.Field("aim_m", v.aim_m, Closed(-1e6, 1e6));
}

template <class A>
void Serialize(A& a, TrackControlSpec& v) {
  a.Field("lead_s", v.lead_s, Closed(0, 5));
  a.Field("velocity_window_s", v.velocity_window_s, OpenClosed(0, 10));
  a.Field("height_min_px", v.height_min_px, OpenClosed(2, 2000));
  a.Field("height_max_px", v.height_max_px, OpenClosed(2, 2000));
  a.Field("hfov_min_deg", v.hfov_min_deg, Open(0.5, 120));
  a.Field("hfov_max_deg", v.hfov_max_deg, Open(0.5, 120));
  a.Field("zoom_rate_max_per_s", v.zoom_rate_max_per_s, OpenClosed(1, 100));
  a.Field("hold_s", v.hold_s, Closed(0, 60));
  a.Field("search_hfov_deg", v.search_hfov_deg, Open(0.5, 120));
  a.Field("search_min_height_px", v.search_min_height_px, Closed(0, 2000));
  a.Field("search_max_s", v.search_max_s, OpenClosed(0, 3600));
  a.Field("designate_radius_m", v.designate_radius_m, OpenClosed(0, 1000));
  a.Field("max_speed_person_m_s", v.max_speed_person_m_s, Closed(0, 100));
  a.Field("max_speed_vehicle_m_s", v.max_speed_vehicle_m_s, Closed(0, 100));
  a.Field("max_radius_m", v.max_radius_m, Closed(0, 5000));
  a.Field("aim_height_person_m", v.aim_height_person_m, Closed(0, 10));
  a.Field("aim_height_vehicle_m", v.aim_height_vehicle_m, Closed(0, 10));
}

template <class A>
void Serialize(A& a, GimbalSpec& v) {
  a.Field("mode", v.mode);
  a.Field("stare_point_m", v.stare_point_m, Closed(-1e6, 1e6));
  a.Field("follow_entity", v.follow_entity);
  a.Field("follow_lag_s", v.follow_lag_s, Closed(0, 10));
  a.Field("script", v.script);
  a.Field("pan_min_deg", v.pan_min_deg, Closed(-180, 180));
  a.Field("pan_max_deg", v.pan_max_deg, Closed(-180, 180));
  a.Field("tilt_min_deg", v.tilt_min_deg, Closed(-90, 30));
  a.Field("tilt_max_deg", v.tilt_max_deg, Closed(-90, 30));
  a.Field("slew_rate_dps", v.slew_rate_dps, OpenClosed(0, 1000));
  a.Field("jitter_deg", v.jitter_deg, Closed(0, 5));
  a.Field("designate", v.designate);
  a.Field("track", v.track);
}

template <class A>
void Serialize(A& a, ZoomKeyframe& v) {
  a.Field("t_s", v.t_s, AtLeast(0), kRequired);
  a.Field("hfov_deg", v.hfov_deg, Open(0.5, 120), kRequired);
}

template <class A>
void Serialize(A& a, CameraSpec& v) {
  a.Field("hfov_deg", v.hfov_deg, Open(0.5, 120));
  a.Field("zoom", v.zoom);
  a.Field("interpolation", v.interpolation);
}

template <class A>
void Serialize(A& a, DetectorSpec& v) {
  a.Field("kind", v.kind);
  a.Field("pd_max", v.pd_max, Unit());
  a.Field("area_half_px2", v.area_half_px2, OpenClosed(0, 1e6));
  a.Field("min_visibility", v.min_visibility, Unit());
  a.Field("jitter_fraction", v.jitter_fraction, Unit());
  a.Field("clutter_per_frame", v.clutter_per_frame, Closed(0, 1000));
  a.Field("clutter_size_px", v.clutter_size_px, OpenClosed(0, 1000));
  a.Field("score_mean", v.score_mean, Unit());
  a.Field("score_sigma", v.score_sigma, Unit());
  a.Field("clutter_score_mean", v.clutter_score_mean, Unit());
  a.Field("class_confusion", v.class_confusion, Unit());
  a.Field("min_box_px", v.min_box_px, Closed(0, 1000));
}

template <class A>
void Serialize(A& a, EventSpec& v) {
  a.Field("kind", v.kind, Any(), kRequired);
  a.Field("first_frame", v.first_frame, Closed(1, 1000000), kRequired);
  a.Field("last_frame", v.last_frame, Closed(1, 1000000), kRequired);
  a.Field("entities", v.entities, Id());
  a.Field("gain", v.gain, OpenClosed(0, 10));
  a.Field("tint", v.tint, Closed(0, 10));
  a.Field("blur_px", v.blur_px, Closed(0, 100));
  a.Field("blur_angle_deg", v.blur_angle_deg, Angle());
  a.Field("noise_sigma", v.noise_sigma, Closed(0, 100));
}

template <class A>
void Serialize(A& a, LightingSpec& v) {
  a.Field("sun_azimuth_deg", v.sun_azimuth_deg, Angle());
  a.Field("sun_elevation_deg", v.sun_elevation_deg, OpenClosed(0, 90));
  a.Field("sun_intensity", v.sun_intensity, Closed(0, 5));
  a.Field("ambient", v.ambient, Closed(0, 2));
  a.Field("sky", v.sky, Unit());
}

// The top level. source_file is not a key (it is where the file was read from).
template <class A>
void Serialize(A& a, Scenario& v) {
  a.Field("name", v.name);
  a.Field("assets_dir", v.assets_dir);
  a.Field("origin", v.origin, Any(), kRequired);
  a.Field("seed", v.seed);
  a.Field("frame_rate_hz", v.frame_rate_hz, OpenClosed(0, 240));
  a.Field("frame_count", v.frame_count, Closed(1, 1000000));
  a.Field("image", v.image);
  a.Field("terrain", v.terrain);
  a.Field("roads", v.roads);
  a.Field("occluders", v.occluders);
  a.Field("entities", v.entities, Any(), kRequired);
  a.Field("platform", v.platform);
  a.Field("gimbal", v.gimbal);
  a.Field("camera", v.camera);
  a.Field("detector", v.detector);
  a.Field("lighting", v.lighting);
  a.Field("events", v.events);
}

// Names of an enum's values, in declaration order (the YAML spelling).
template <class E>
const std::vector<std::pair<E, const char*>>& EnumTable();

// "walker, runner, vehicle"
template <class E>
std::string EnumNameList() {
  std::string out;
  for (const auto& [value, name] : EnumTable<E>()) {
    (void)value;
    if (!out.empty()) out += ", ";
    out += name;
  }
  return out;
}

// Shortest decimal text that reads back as exactly `x` ("%.17g" trimmed).
std::string FormatDouble(double x);

// Marker: the key path of the top level is empty; children are "a.b", lists "a[3]".
inline std::string Child(const std::string& parent, const char* key) {
  return parent.empty() ? std::string(key) : parent + "." + key;
}
inline std::string Index(const std::string& parent, size_t i) {
  return parent + "[" + std::to_string(i) + "]";
}

}  // namespace skytrack::scenario::schema
