#pragma once
// The scenario: everything a simulated run is made of, as typed values.
//
// This header is the contract between the scenario parser (scenario/, YAML) and the simulator
// (sim/). Default member initialisers ARE the defaults (the one place they live); the parser
// fills a value only where the YAML gives one, then checks ranges (ValidateScenario).
// Units and frames are in the names: *_m metres, *_s seconds, *_deg degrees, *_mps metres per
// second, *_dps degrees per second, *_px pixels. Positions are in the local East-North-Up (ENU)
// world frame W whose origin is `origin` (WGS-84); p_W = {east_m, north_m} or {e, n, u}.
// Colours are linear RGB in [0,1].
#include <array>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <variant>
#include <vector>

namespace skytrack::scenario {

using Vec2 = std::array<double, 2>;   // {east_m, north_m}
using Vec3 = std::array<double, 3>;   // {east_m, north_m, up_m}
using Colour = std::array<double, 3>; // linear RGB, each in [0,1]

struct Origin {
  double latitude_deg = 0;    // required, [-90, 90]
  double longitude_deg = 0;   // required, [-180, 180]
  double altitude_m = 0;      // WGS-84 ellipsoid height of the ENU origin, [-500, 9000]
};

struct ImageSize {
  int width_px = 1280;   // [16, 8192]
  int height_px = 720;   // [16, 8192]
};

enum class TerrainKind { kFlat, kHeightField };

// Smooth rolling hills: sum of two sinusoids; heights are relative to the origin (up_m = 0).
struct TerrainSpec {
  TerrainKind kind = TerrainKind::kFlat;
  Vec2 size_m = {400, 400};          // extent, centred on the origin; each (0, 20000]
  double grid_spacing_m = 4;         // height-field sample spacing, (0, 100]
  double hill_amplitude_m = 3;       // height field only, [0, 500]
  double hill_wavelength_m = 120;    // height field only, (0, 10000]
  Colour colour = {0.30, 0.45, 0.20};  // base ground colour (grass)
  std::string texture = "grass";     // procedural texture: "none", "grass", "dirt", "asphalt"
};

// A flat strip drawn on the terrain (road, track). Not a collision object.
struct RoadSpec {
  std::string id;                    // required, unique among roads
  std::vector<Vec2> points_m;        // centre line, at least 2 points
  double width_m = 6;                // (0, 100]
  Colour colour = {0.25, 0.25, 0.27};
};

enum class OccluderKind { kBuilding, kTree, kWall };

struct OccluderSpec {
  std::string id;                    // required, unique among occluders and entities
  OccluderKind kind = OccluderKind::kBuilding;
  Vec2 position_m = {0, 0};          // centre of the footprint on the ground
  double yaw_deg = 0;                // rotation of the footprint, counter-clockwise from east
  Vec3 size_m = {10, 10, 8};         // length (along yaw), width, height; each (0, 500]
                                     // trees: size_m[0] = crown diameter, [2] = total height
  Colour colour = {0.6, 0.55, 0.5};
  std::string mesh;                  // optional asset override (relative to assets_dir)
};

enum class EntityKind { kWalker, kRunner, kVehicle };

// How the entity looks. People use shirt/trousers/skin/hat/sleeves/bag/hair/shoes/height/build;
// vehicles use body.
struct Appearance {
  Colour shirt = {0.2, 0.3, 0.7};
  Colour trousers = {0.15, 0.15, 0.2};
  Colour skin = {0.80, 0.62, 0.50};
  bool hat = false;
  Colour hat_colour = {0.8, 0.1, 0.1};
  bool long_sleeves = false;         // forearms in the shirt's colour (else bare skin)
  bool bag = false;                  // a backpack
  Colour bag_colour = {0.25, 0.20, 0.15};
  bool hair = false;                 // a cap of hair over the top and back of the head
  Colour hair_colour = {0.15, 0.10, 0.06};
  Colour shoes = {0.08, 0.08, 0.08};
  double height_m = 1.75;            // people: [1.0, 2.3]; vehicles: ignored (mesh scale)
  double build = 1.0;                // girth scale, [0.6, 1.5]
  Colour body = {0.7, 0.1, 0.1};     // vehicle paint
};

// A point on an entity's path. Either t_s is given for every waypoint (timed path) or none has
// it and each leg uses speed_mps (or the entity's default speed). pause_s: wait here first.
struct Waypoint {
  Vec2 position_m = {0, 0};
  std::optional<double> t_s;         // arrival time, strictly increasing along the path
  std::optional<double> speed_mps;   // speed on the leg that leaves this waypoint, (0, 60]
  double pause_s = 0;                // [0, 3600]
};

// Keep a fixed offset from another entity (groups, convoys). Used instead of waypoints.
struct FollowSpec {
  std::string entity;                // id of the leader, must exist and not follow back
  Vec2 offset_m = {1.5, 0};          // in the leader's heading frame: {ahead_m, left_m}
};

struct EntitySpec {
  std::string id;                    // required, unique
  EntityKind kind = EntityKind::kWalker;
  std::string mesh;                  // asset file relative to assets_dir; default by kind:
                                     // walker/runner "person.gltf", vehicle "car.gltf"
  Appearance appearance;
  bool target = true;                // false: drawn, in gt with consider=0, never detected
  double speed_mps = 0;              // 0 = by kind: walker 1.4, runner 3.5, vehicle 8
  double start_s = 0;                // appears at this time, [0, inf)
  std::optional<double> end_s;       // disappears after this time (> start_s)
  std::vector<Waypoint> waypoints;   // at least 1 unless `follow` is set
  std::optional<FollowSpec> follow;
  bool loop = false;                 // restart the waypoint list after the last one
};

enum class FlightPattern { kOrbit, kRacetrack, kWaypoints };
enum class TurnDirection { kClockwise, kCounterClockwise };

struct WindSpec {
  double speed_mps = 0;              // [0, 40]
  double from_deg = 270;             // direction the wind blows FROM, clockwise from north
};

struct PlatformSpec {
  FlightPattern pattern = FlightPattern::kOrbit;
  Vec2 centre_m = {0, 0};            // orbit centre / racetrack centre
  double radius_m = 300;             // orbit radius / racetrack turn radius, (0, 20000]
  TurnDirection direction = TurnDirection::kCounterClockwise;
  double racetrack_length_m = 600;   // straight-leg length, (0, 50000]
  double racetrack_heading_deg = 0;  // direction of the legs, clockwise from north
  std::vector<Vec3> waypoints_m;     // pattern waypoints: {e, n, up}; at least 2
  double altitude_m = 250;           // height above the ENU origin, (10, 10000]
  double airspeed_mps = 25;          // (5, 120]
  double max_bank_deg = 35;          // (0, 70]
  double initial_phase_deg = 0;      // where on the pattern the flight starts (orbit angle,
                                     // counter-clockwise from east)
  WindSpec wind;
};

enum class GimbalMode { kStare, kFollow, kScripted, kTrack };

// A keyframe is one of two forms: an angle keyframe (pan_deg / tilt_deg, angles relative to the
// aircraft body) or an aim keyframe (aim_m: a point in W the camera points at, whatever the
// aircraft's heading and bank), never both. Resolve fills an angle keyframe's missing pan_deg /
// tilt_deg with kKeyframePanDeg / kKeyframeTiltDeg; an aim keyframe has neither.
inline constexpr double kKeyframePanDeg = 0;     // default pan of an angle keyframe
inline constexpr double kKeyframeTiltDeg = -45;  // default tilt of an angle keyframe

struct GimbalKeyframe {
  double t_s = 0;
  std::optional<double> pan_deg;     // relative azimuth, clockwise from the nose, deg
  std::optional<double> tilt_deg;    // relative elevation, up positive, [-90, 30]
  double roll_deg = 0;               // about the line of sight (either form)
  std::optional<std::vector<double>> aim_m;  // [e, n] (up: the terrain's height there) or
                                             // [e, n, up]; inside the terrain extent
};

// Closed loop (gimbal mode `track`, docs/closed_loop.md): the controller that steers the gimbal
// and the zoom from the tracker's confirmed tracks and the frame's metadata alone
// (control/controller.h). Every field has a unit; validate.cc checks the cross-field rules.
struct TrackControlSpec {
  double lead_s = 0;                 // extra lead on the track's velocity, beyond the servo lag
                                     // (follow_lag_s) and the command latency (2 frames), [0, 5]
  double velocity_window_s = 1.0;    // least-squares window of the track's ground velocity, (0, 10]
  double height_min_px = 40;         // the target's image height band the zoom holds, (2, 2000]
  double height_max_px = 80;         //   min < max
  double hfov_min_deg = 2;           // the zoom's range, (0.5, 120), min < max; camera.hfov_deg
  double hfov_max_deg = 45;          //   inside it
  double zoom_rate_max_per_s = 1.5;  // the field of view changes by at most this factor a
                                     // second (zoom servo), (1, 100]
  double hold_s = 2.0;               // after a loss: aim at the dead-reckoned prediction this
                                     // long before searching, [0, 60]
  double search_hfov_deg = 40;       // the field of view the search widens to at most, [hfov_min,
                                     // hfov_max]
  double search_min_height_px = 12;  // ... and no wider than keeps the target (its last height
                                     // scaled by the zoom) this tall, [0, 2000]
  double search_max_s = 30;          // dead reckoning stops after this long (the aim then stays
                                     // at the last prediction), (0, 3600]
  double designate_radius_m = 8;     // re-designation gate around the prediction at the loss,
                                     // (0, 1000]
  double max_speed_person_m_s = 3;   // the gate grows by the class's top speed x time lost,
  double max_speed_vehicle_m_s = 30; //   [0, 100]
  double max_radius_m = 60;          // the gate's largest radius, [designate_radius_m, 5000]
  double aim_height_person_m = 0.9;  // the aim point: the track's foot point on the ground plus
  double aim_height_vehicle_m = 0.75;//   this much up, [0, 10]
};

struct GimbalSpec {
  GimbalMode mode = GimbalMode::kStare;
  Vec3 stare_point_m = {0, 0, 0};    // stare target (ENU)
  std::string follow_entity;         // follow mode: entity id, must exist
  double follow_lag_s = 0.5;         // first-order lag of the follow aim point, [0, 10]
  std::vector<GimbalKeyframe> script;  // scripted mode: at least 1, t_s increasing
  double pan_min_deg = -180, pan_max_deg = 180;   // [-180, 180], min < max
  double tilt_min_deg = -90, tilt_max_deg = 10;   // [-90, 30], min < max
  double slew_rate_dps = 60;         // per axis, (0, 1000]
  double jitter_deg = 0;             // 1-sigma angular jitter per axis per frame, [0, 5]
  // Track mode: the entity whose first detection the operator designates (must exist), and
  // the controller. The gimbal starts aimed at stare_point_m and follows the commanded aim
  // point through the follow mode's lag and slew limits.
  std::string designate;
  TrackControlSpec track;
};

enum class ZoomInterpolation { kSmooth, kStepped };

struct ZoomKeyframe {
  double t_s = 0;
  double hfov_deg = 30;              // (0.5, 120)
};

struct CameraSpec {
  double hfov_deg = 30;              // initial horizontal field of view, (0.5, 120)
  std::vector<ZoomKeyframe> zoom;    // optional schedule, t_s increasing
  ZoomInterpolation interpolation = ZoomInterpolation::kSmooth;  // smooth = cosine ease
};

// What makes det.txt: the emulated detector (from the truth's pixel footprint, the fields
// below) or a detector that reads the rendered pixels (detect/detect.h, docs/detectors.md; the
// fields below then do not apply).
enum class DetectorKind { kEmulated, kMotion, kHog };

struct DetectorSpec {
  DetectorKind kind = DetectorKind::kEmulated;
  double pd_max = 0.95;              // detection probability of a large, fully visible target, [0,1]
  double area_half_px2 = 60;         // visible area at which pd reaches pd_max/2, (0, 1e6]
  double min_visibility = 0.2;       // below this visibility no detection, [0,1]
  double jitter_fraction = 0.05;     // box jitter 1-sigma as a fraction of box size, [0, 1]
  double clutter_per_frame = 0.5;    // mean number of false alarms per frame (Poisson), [0, 1000]
  double clutter_size_px = 24;       // typical false-alarm box height, (0, 1000]
  double score_mean = 0.8;           // confidence of true detections, [0,1]
  double score_sigma = 0.1;          // [0, 1]
  double clutter_score_mean = 0.4;   // [0,1]
  double class_confusion = 0.0;      // probability of a wrong class label, [0,1]
  double min_box_px = 2;             // boxes smaller than this are never detected, [0, 1000]
};

enum class EventKind { kDetectionGap, kIllumination, kMotionBlur, kSensorNoise };

// A scripted effect over frames [first_frame, last_frame] (inclusive, 1-based).
struct EventSpec {
  EventKind kind = EventKind::kDetectionGap;
  int first_frame = 1;
  int last_frame = 1;
  std::vector<std::string> entities;  // detection_gap: ids affected; empty = all
  double gain = 1.0;                  // illumination: brightness multiplier, (0, 10]
  Colour tint = {1, 1, 1};            // illumination: per-channel multiplier
  double blur_px = 0;                 // motion_blur: blur length in pixels, [0, 100]
  double blur_angle_deg = 0;          // motion_blur: direction in the image
  double noise_sigma = 0;             // sensor_noise: 1-sigma on 0..255 intensities, [0, 100]
};

struct LightingSpec {
  double sun_azimuth_deg = 135;      // clockwise from north
  double sun_elevation_deg = 50;     // (0, 90]
  double sun_intensity = 1.0;        // [0, 5]
  double ambient = 0.35;             // [0, 2]
  Colour sky = {0.55, 0.70, 0.90};
};

struct Scenario {
  std::string name;                  // default: file name without extension
  std::string source_file;           // where it was read from (not a YAML key)
  std::string assets_dir = "../scenes";  // relative to the scenario file's folder
  Origin origin;                     // required
  uint64_t seed = 1;
  double frame_rate_hz = 10;         // (0, 240]
  int frame_count = 100;             // [1, 1000000]
  ImageSize image;
  TerrainSpec terrain;
  std::vector<RoadSpec> roads;
  std::vector<OccluderSpec> occluders;
  std::vector<EntitySpec> entities;  // at least 1
  PlatformSpec platform;
  GimbalSpec gimbal;
  CameraSpec camera;
  DetectorSpec detector;
  LightingSpec lighting;
  std::vector<EventSpec> events;
};

// Default mesh file for an entity kind (relative to assets_dir).
std::string DefaultMesh(EntityKind kind);
// Default mesh file for an occluder kind: building.gltf, tree.gltf, wall.gltf.
std::string DefaultMesh(OccluderKind kind);
// Default speed for an entity kind, m/s.
double DefaultSpeed(EntityKind kind);

// Enum <-> YAML name (lowercase snake_case, e.g. "height_field", "counter_clockwise").
// FromString returns false (and leaves *out alone) for an unknown name.
const char* ToString(TerrainKind v);
const char* ToString(OccluderKind v);
const char* ToString(EntityKind v);
const char* ToString(FlightPattern v);
const char* ToString(TurnDirection v);
const char* ToString(GimbalMode v);
const char* ToString(ZoomInterpolation v);
const char* ToString(DetectorKind v);
const char* ToString(EventKind v);
bool FromString(const std::string& name, TerrainKind* out);
bool FromString(const std::string& name, OccluderKind* out);
bool FromString(const std::string& name, EntityKind* out);
bool FromString(const std::string& name, FlightPattern* out);
bool FromString(const std::string& name, TurnDirection* out);
bool FromString(const std::string& name, GimbalMode* out);
bool FromString(const std::string& name, ZoomInterpolation* out);
bool FromString(const std::string& name, DetectorKind* out);
bool FromString(const std::string& name, EventKind* out);

// Exact, field-by-field equality of everything a YAML file can say. Scenario::source_file (where
// it was read from) is not part of the comparison.
bool operator==(const Origin& a, const Origin& b);
bool operator==(const ImageSize& a, const ImageSize& b);
bool operator==(const TerrainSpec& a, const TerrainSpec& b);
bool operator==(const RoadSpec& a, const RoadSpec& b);
bool operator==(const OccluderSpec& a, const OccluderSpec& b);
bool operator==(const Appearance& a, const Appearance& b);
bool operator==(const Waypoint& a, const Waypoint& b);
bool operator==(const FollowSpec& a, const FollowSpec& b);
bool operator==(const EntitySpec& a, const EntitySpec& b);
bool operator==(const WindSpec& a, const WindSpec& b);
bool operator==(const PlatformSpec& a, const PlatformSpec& b);
bool operator==(const GimbalKeyframe& a, const GimbalKeyframe& b);
bool operator==(const TrackControlSpec& a, const TrackControlSpec& b);
bool operator==(const GimbalSpec& a, const GimbalSpec& b);
bool operator==(const ZoomKeyframe& a, const ZoomKeyframe& b);
bool operator==(const CameraSpec& a, const CameraSpec& b);
bool operator==(const DetectorSpec& a, const DetectorSpec& b);
bool operator==(const EventSpec& a, const EventSpec& b);
bool operator==(const LightingSpec& a, const LightingSpec& b);
bool operator==(const Scenario& a, const Scenario& b);
inline bool operator!=(const Scenario& a, const Scenario& b) { return !(a == b); }

}  // namespace skytrack::scenario
