// Defaults by kind, enum names and equality of the scenario value types.
#include "scenario/scenario.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <tuple>

#include "scenario/schema.h"

namespace skytrack::scenario {

std::string DefaultMesh(EntityKind kind) {
  switch (kind) {
    case EntityKind::kWalker:
    case EntityKind::kRunner:
      return "person.gltf";
    case EntityKind::kVehicle:
      return "car.gltf";
  }
  return "person.gltf";
}

std::string DefaultMesh(OccluderKind kind) {
  switch (kind) {
    case OccluderKind::kBuilding:
      return "building.gltf";
    case OccluderKind::kTree:
      return "tree.gltf";
    case OccluderKind::kWall:
      return "wall.gltf";
  }
  return "building.gltf";
}

double DefaultSpeed(EntityKind kind) {
  switch (kind) {
    case EntityKind::kWalker:
      return 1.4;
    case EntityKind::kRunner:
      return 3.5;
    case EntityKind::kVehicle:
      return 8.0;
  }
  return 1.4;
}

namespace schema {

// The YAML spelling of every enum value, declaration order.
template <>
const std::vector<std::pair<TerrainKind, const char*>>& EnumTable() {
  static const std::vector<std::pair<TerrainKind, const char*>> t = {
      {TerrainKind::kFlat, "flat"}, {TerrainKind::kHeightField, "height_field"}};
  return t;
}
template <>
const std::vector<std::pair<OccluderKind, const char*>>& EnumTable() {
  static const std::vector<std::pair<OccluderKind, const char*>> t = {
      {OccluderKind::kBuilding, "building"},
      {OccluderKind::kTree, "tree"},
      {OccluderKind::kWall, "wall"}};
  return t;
}
template <>
const std::vector<std::pair<EntityKind, const char*>>& EnumTable() {
  static const std::vector<std::pair<EntityKind, const char*>> t = {
      {EntityKind::kWalker, "walker"},
      {EntityKind::kRunner, "runner"},
      {EntityKind::kVehicle, "vehicle"}};
  return t;
}
template <>
const std::vector<std::pair<FlightPattern, const char*>>& EnumTable() {
  static const std::vector<std::pair<FlightPattern, const char*>> t = {
      {FlightPattern::kOrbit, "orbit"},
      {FlightPattern::kRacetrack, "racetrack"},
      {FlightPattern::kWaypoints, "waypoints"}};
  return t;
}
template <>
const std::vector<std::pair<TurnDirection, const char*>>& EnumTable() {
  static const std::vector<std::pair<TurnDirection, const char*>> t = {
      {TurnDirection::kClockwise, "clockwise"},
      {TurnDirection::kCounterClockwise, "counter_clockwise"}};
  return t;
}
template <>
const std::vector<std::pair<GimbalMode, const char*>>& EnumTable() {
  static const std::vector<std::pair<GimbalMode, const char*>> t = {
      {GimbalMode::kStare, "stare"},
      {GimbalMode::kFollow, "follow"},
      {GimbalMode::kScripted, "scripted"},
      {GimbalMode::kTrack, "track"}};
  return t;
}
template <>
const std::vector<std::pair<DetectorKind, const char*>>& EnumTable() {
  static const std::vector<std::pair<DetectorKind, const char*>> t = {
      {DetectorKind::kEmulated, "emulated"}, {DetectorKind::kMotion, "motion"}, {DetectorKind::kHog, "hog"}};
  return t;
}
template <>
const std::vector<std::pair<ZoomInterpolation, const char*>>& EnumTable() {
  static const std::vector<std::pair<ZoomInterpolation, const char*>> t = {
      {ZoomInterpolation::kSmooth, "smooth"}, {ZoomInterpolation::kStepped, "stepped"}};
  return t;
}
template <>
const std::vector<std::pair<EventKind, const char*>>& EnumTable() {
  static const std::vector<std::pair<EventKind, const char*>> t = {
      {EventKind::kDetectionGap, "detection_gap"},
      {EventKind::kIllumination, "illumination"},
      {EventKind::kMotionBlur, "motion_blur"},
      {EventKind::kSensorNoise, "sensor_noise"}};
  return t;
}

std::string FormatDouble(double x) {
  if (x == 0) return std::signbit(x) ? "-0" : "0";
  if (std::isnan(x)) return ".nan";
  if (std::isinf(x)) return x > 0 ? ".inf" : "-.inf";
  char buf[64];
  // Plain decimals where they are readable: the fewest decimals that read back exactly.
  const double mag = std::fabs(x);
  if (mag >= 1e-4 && mag < 1e15) {
    for (int decimals = 0; decimals <= 17; ++decimals) {
      std::snprintf(buf, sizeof buf, "%.*f", decimals, x);
      if (std::strtod(buf, nullptr) == x) return buf;
    }
  }
  // Otherwise the shortest exponent form that reads back exactly (at most 17 digits).
  for (int precision = 1; precision <= 17; ++precision) {
    std::snprintf(buf, sizeof buf, "%.*e", precision - 1, x);
    if (std::strtod(buf, nullptr) == x) break;
  }
  return buf;
}

}  // namespace schema

namespace {

template <class E>
const char* NameOf(E v) {
  for (const auto& [value, name] : schema::EnumTable<E>())
    if (value == v) return name;
  return "?";
}

template <class E>
bool ValueOf(const std::string& s, E* out) {
  for (const auto& [value, name] : schema::EnumTable<E>()) {
    if (s == name) {
      *out = value;
      return true;
    }
  }
  return false;
}

}  // namespace

const char* ToString(TerrainKind v) { return NameOf(v); }
const char* ToString(OccluderKind v) { return NameOf(v); }
const char* ToString(EntityKind v) { return NameOf(v); }
const char* ToString(FlightPattern v) { return NameOf(v); }
const char* ToString(TurnDirection v) { return NameOf(v); }
const char* ToString(GimbalMode v) { return NameOf(v); }
const char* ToString(ZoomInterpolation v) { return NameOf(v); }
const char* ToString(DetectorKind v) { return NameOf(v); }
const char* ToString(EventKind v) { return NameOf(v); }
bool FromString(const std::string& s, TerrainKind* out) { return ValueOf(s, out); }
bool FromString(const std::string& s, OccluderKind* out) { return ValueOf(s, out); }
bool FromString(const std::string& s, EntityKind* out) { return ValueOf(s, out); }
bool FromString(const std::string& s, FlightPattern* out) { return ValueOf(s, out); }
bool FromString(const std::string& s, TurnDirection* out) { return ValueOf(s, out); }
bool FromString(const std::string& s, GimbalMode* out) { return ValueOf(s, out); }
bool FromString(const std::string& s, ZoomInterpolation* out) { return ValueOf(s, out); }
bool FromString(const std::string& s, DetectorKind* out) { return ValueOf(s, out); }
bool FromString(const std::string& s, EventKind* out) { return ValueOf(s, out); }

// Field-by-field equality, written out independently of schema.h so that the round-trip test
// catches a field the schema forgot.
bool operator==(const Origin& a, const Origin& b) {
  return std::tie(a.latitude_deg, a.longitude_deg, a.altitude_m) ==
         std::tie(b.latitude_deg, b.longitude_deg, b.altitude_m);
}
bool operator==(const ImageSize& a, const ImageSize& b) {
  return a.width_px == b.width_px && a.height_px == b.height_px;
}
bool operator==(const TerrainSpec& a, const TerrainSpec& b) {
  return std::tie(a.kind, a.size_m, a.grid_spacing_m, a.hill_amplitude_m, a.hill_wavelength_m,
                  a.colour, a.texture) ==
         std::tie(b.kind, b.size_m, b.grid_spacing_m, b.hill_amplitude_m, b.hill_wavelength_m,
                  b.colour, b.texture);
}
bool operator==(const RoadSpec& a, const RoadSpec& b) {
  return std::tie(a.id, a.points_m, a.width_m, a.colour) ==
         std::tie(b.id, b.points_m, b.width_m, b.colour);
}
bool operator==(const OccluderSpec& a, const OccluderSpec& b) {
  return std::tie(a.id, a.kind, a.position_m, a.yaw_deg, a.size_m, a.colour, a.mesh) ==
         std::tie(b.id, b.kind, b.position_m, b.yaw_deg, b.size_m, b.colour, b.mesh);
}
bool operator==(const Appearance& a, const Appearance& b) {
  return std::tie(a.shirt, a.trousers, a.skin, a.hat, a.hat_colour, a.long_sleeves, a.bag,
                  a.bag_colour, a.hair, a.hair_colour, a.shoes, a.height_m, a.build, a.body) ==
         std::tie(b.shirt, b.trousers, b.skin, b.hat, b.hat_colour, b.long_sleeves, b.bag,
                  b.bag_colour, b.hair, b.hair_colour, b.shoes, b.height_m, b.build, b.body);
}
bool operator==(const Waypoint& a, const Waypoint& b) {
  return std::tie(a.position_m, a.t_s, a.speed_mps, a.pause_s) ==
         std::tie(b.position_m, b.t_s, b.speed_mps, b.pause_s);
}
bool operator==(const FollowSpec& a, const FollowSpec& b) {
  return a.entity == b.entity && a.offset_m == b.offset_m;
}
bool operator==(const EntitySpec& a, const EntitySpec& b) {
  return std::tie(a.id, a.kind, a.mesh, a.appearance, a.target, a.speed_mps, a.start_s, a.end_s,
                  a.waypoints, a.follow, a.loop) ==
         std::tie(b.id, b.kind, b.mesh, b.appearance, b.target, b.speed_mps, b.start_s, b.end_s,
                  b.waypoints, b.follow, b.loop);
}
bool operator==(const WindSpec& a, const WindSpec& b) {
  return a.speed_mps == b.speed_mps && a.from_deg == b.from_deg;
}
bool operator==(const PlatformSpec& a, const PlatformSpec& b) {
  return std::tie(a.pattern, a.centre_m, a.radius_m, a.direction, a.racetrack_length_m,
                  a.racetrack_heading_deg, a.waypoints_m, a.altitude_m, a.airspeed_mps,
                  a.max_bank_deg, a.initial_phase_deg, a.wind) ==
         std::tie(b.pattern, b.centre_m, b.radius_m, b.direction, b.racetrack_length_m,
                  b.racetrack_heading_deg, b.waypoints_m, b.altitude_m, b.airspeed_mps,
                  b.max_bank_deg, b.initial_phase_deg, b.wind);
}
bool operator==(const GimbalKeyframe& a, const GimbalKeyframe& b) {
  return std::tie(a.t_s, a.pan_deg, a.tilt_deg, a.roll_deg, a.aim_m) ==
         std::tie(b.t_s, b.pan_deg, b.tilt_deg, b.roll_deg, b.aim_m);
}
bool operator==(const TrackControlSpec& a, const TrackControlSpec& b) {
  const auto tie = [](const TrackControlSpec& v) {
    return std::tie(v.lead_s, v.velocity_window_s, v.height_min_px, v.height_max_px,
                    v.hfov_min_deg, v.hfov_max_deg, v.zoom_rate_max_per_s, v.hold_s,
                    v.search_hfov_deg, v.search_min_height_px, v.search_max_s, v.designate_radius_m,
                    v.max_speed_person_m_s, v.max_speed_vehicle_m_s, v.max_radius_m,
                    v.aim_height_person_m, v.aim_height_vehicle_m);
  };
  return tie(a) == tie(b);
}
bool operator==(const GimbalSpec& a, const GimbalSpec& b) {
  return std::tie(a.mode, a.stare_point_m, a.follow_entity, a.follow_lag_s, a.script,
                  a.pan_min_deg, a.pan_max_deg, a.tilt_min_deg, a.tilt_max_deg, a.slew_rate_dps,
                  a.jitter_deg, a.designate, a.track) ==
         std::tie(b.mode, b.stare_point_m, b.follow_entity, b.follow_lag_s, b.script,
                  b.pan_min_deg, b.pan_max_deg, b.tilt_min_deg, b.tilt_max_deg, b.slew_rate_dps,
                  b.jitter_deg, b.designate, b.track);
}
bool operator==(const ZoomKeyframe& a, const ZoomKeyframe& b) {
  return a.t_s == b.t_s && a.hfov_deg == b.hfov_deg;
}
bool operator==(const CameraSpec& a, const CameraSpec& b) {
  return std::tie(a.hfov_deg, a.zoom, a.interpolation) ==
         std::tie(b.hfov_deg, b.zoom, b.interpolation);
}
bool operator==(const DetectorSpec& a, const DetectorSpec& b) {
  return std::tie(a.kind, a.pd_max, a.area_half_px2, a.min_visibility, a.jitter_fraction,
                  a.clutter_per_frame, a.clutter_size_px, a.score_mean, a.score_sigma,
                  a.clutter_score_mean, a.class_confusion, a.min_box_px) ==
         std::tie(b.kind, b.pd_max, b.area_half_px2, b.min_visibility, b.jitter_fraction,
                  b.clutter_per_frame, b.clutter_size_px, b.score_mean, b.score_sigma,
                  b.clutter_score_mean, b.class_confusion, b.min_box_px);
}
bool operator==(const EventSpec& a, const EventSpec& b) {
  return std::tie(a.kind, a.first_frame, a.last_frame, a.entities, a.gain, a.tint, a.blur_px,
                  a.blur_angle_deg, a.noise_sigma) ==
         std::tie(b.kind, b.first_frame, b.last_frame, b.entities, b.gain, b.tint, b.blur_px,
                  b.blur_angle_deg, b.noise_sigma);
}
bool operator==(const LightingSpec& a, const LightingSpec& b) {
  return std::tie(a.sun_azimuth_deg, a.sun_elevation_deg, a.sun_intensity, a.ambient, a.sky) ==
         std::tie(b.sun_azimuth_deg, b.sun_elevation_deg, b.sun_intensity, b.ambient, b.sky);
}
bool operator==(const Scenario& a, const Scenario& b) {
  return std::tie(a.name, a.assets_dir, a.origin, a.seed, a.frame_rate_hz, a.frame_count,
                  a.image, a.terrain, a.roads, a.occluders, a.entities, a.platform, a.gimbal,
                  a.camera, a.detector, a.lighting, a.events) ==
         std::tie(b.name, b.assets_dir, b.origin, b.seed, b.frame_rate_hz, b.frame_count,
                  b.image, b.terrain, b.roads, b.occluders, b.entities, b.platform, b.gimbal,
                  b.camera, b.detector, b.lighting, b.events);
}

}  // namespace skytrack::scenario
