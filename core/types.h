#pragma once
// Plain value types shared by the simulator, the tracker and the evaluation.
// Boxes are in pixels, top-left corner x,y plus width and height (MOTChallenge convention).
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace skytrack {

struct BoundingBox {
  double x_px = 0, y_px = 0, w_px = 0, h_px = 0;

  double cx_px() const { return x_px + 0.5 * w_px; }
  double cy_px() const { return y_px + 0.5 * h_px; }
  double area_px2() const { return w_px * h_px; }
};

// Intersection over union of two boxes; 0 when either is empty.
double IoU(const BoundingBox& a, const BoundingBox& b);

// MOT17 class numbering used in gt/det files.
enum class ObjectClass : int { kPedestrian = 1, kPersonOnVehicle = 2, kCar = 3 };

// One detector output in one frame (det/det.txt row).
struct Detection {
  int frame = 0;          // 1-based
  BoundingBox box;
  double score = 1.0;     // detector confidence
  int class_id = 1;       // MOT17 numbering
};

// One ground-truth row (gt/gt.txt): frame,id,x,y,w,h,consider,class,visibility.
struct GroundTruthBox {
  int frame = 0;
  int id = 0;
  BoundingBox box;
  bool consider = true;   // false: ignore region / not a target of interest
  int class_id = 1;
  double visibility = 1.0;
};

// One tracker output row: frame,id,x,y,w,h,conf,class,-1,-1.
struct TrackBox {
  int frame = 0;
  int id = 0;
  BoundingBox box;
  double confidence = 1.0;
  int class_id = -1;      // MOT17 numbering (column 8, as TrackEval reads it); -1: no class
};

// Per-frame platform and sensor metadata, named after MISB ST 0601 (tag numbers in
// docs/sequence.md).
// Angles in degrees, MISB conventions:
//   platform_heading_deg: true-north referenced, clockwise, [0,360)
//   platform_pitch_deg:   nose up positive;  platform_roll_deg: right wing down positive
//   sensor_relative_azimuth_deg: clockwise from the platform's nose, [0,360)
//   sensor_relative_elevation_deg: up positive (a camera looking down is negative)
//   sensor_relative_roll_deg: clockwise about the line of sight, seen from behind the camera
// Altitudes are metres above the WGS-84 ellipsoid in this project (the scenario origin's altitude
// defines the local ENU frame's zero).
struct FrameMetadata {
  int frame = 0;
  int64_t precision_time_stamp_us = 0;
  double platform_heading_deg = 0, platform_pitch_deg = 0, platform_roll_deg = 0;
  double sensor_latitude_deg = 0, sensor_longitude_deg = 0, sensor_true_altitude_m = 0;
  double sensor_hfov_deg = 0, sensor_vfov_deg = 0;
  double sensor_relative_azimuth_deg = 0, sensor_relative_elevation_deg = 0,
         sensor_relative_roll_deg = 0;
  // NaN (written "nan" in metadata.csv) in a frame whose optical axis misses the ground.
  double slant_range_m = 0;
  double frame_center_latitude_deg = 0, frame_center_longitude_deg = 0,
         frame_center_elevation_m = 0;
};

// seqinfo.ini of a sequence directory.
struct SequenceInfo {
  std::string name;
  double frame_rate_hz = 30;
  int length_frames = 0;
  int image_width_px = 0, image_height_px = 0;
  std::string image_dir = "img1";
  std::string image_ext = ".jpg";
};

// What kind of thing happens in an event (SEQ/events.csv, docs/sequence.md "events.csv"). The
// first four are scripted in the scenario (its `events:`), the rest are found from the truth.
enum class EventKind {
  kDetectionGap, kIllumination, kMotionBlur, kSensorNoise,
  kZoom, kGimbalSlew, kOcclusion, kOutOfView, kOverlap, kStop, kPlatformTurn,
};
// The file's names: "detection_gap", ..., "platform_turn". FromString returns false (and leaves
// *out alone) for an unknown name.
const char* ToString(EventKind kind);
bool FromString(const std::string& name, EventKind* out);

// One event instance (a row of events.csv): frames first_frame..last_frame inclusive.
struct EventRecord {
  EventKind kind = EventKind::kDetectionGap;
  int first_frame = 1;
  int last_frame = 1;
  std::vector<int> entities;  // gt ids, ascending, each once; empty: all entities
  std::vector<std::pair<std::string, std::string>> params;  // key=value, in the writer's order
};
// The file's row order: first_frame, then kind name, entities (as numbers), last_frame, params.
bool EventRecordLess(const EventRecord& a, const EventRecord& b);

}  // namespace skytrack
