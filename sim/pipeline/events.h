#pragma once
// The event truth of a simulated sequence (SEQ/events.csv, docs/sequence.md "events.csv"): what
// happened and when, as rows {kind, first_frame, last_frame, entities, params}
// (core/types.h EventRecord), so a tracker's errors can be tied to their causes.
//
// Scripted events are copied from the scenario's `events:` (detection_gap, illumination,
// motion_blur, sensor_noise; entities by gt id, params their settings). The others are found
// frame by frame from the simulator's truth (SimFrame: gt boxes, every entity's state, the
// sensor without jitter), each a maximal run of consecutive frames in which its condition holds
// (thresholds in EventThresholds, the one place they live):
//   occlusion     an active entity whose unoccluded silhouette is in the image and whose
//                 visibility is below occlusion_visibility_below (0 when fully hidden); one
//                 row per blocker with a share >= occluder_min_share of its blocked sight lines
//                 (occlusion.h), params by=occluder;occluder=ID | by=entity;occluding_entity=GTID
//                 | by=terrain | by=unknown (no sight line blocked), min_visibility.
//   out_of_view   an active entity with no silhouette pixel in the image (before start_s and
//                 after end_s an entity does not exist and is not out of view).
//   overlap       two entities in gt whose gt boxes have IoU > overlap_iou_above; params
//                 max_iou.
//   zoom          the image scale changes faster than zoom_scale_rate_above_per_s:
//                 |ln(tan(hfov_k / 2) / tan(hfov_k-1 / 2))| / dt (frame k; so the zoom
//                 keyframes show where they move the zoom); params from_hfov_deg (frame
//                 first - 1), to_hfov_deg (last), max_rate_per_s.
//   gimbal_slew   the gimbal's servo rotation (pan, tilt, roll; no jitter) between frames k-1
//                 and k, as an angle / dt, above gimbal_slew_rate_above_dps (scripted keyframes,
//                 a follow target's jump, a stare point swinging past); params from_/to_pan_deg,
//                 from_/to_tilt_deg, max_rate_dps.
//   stop          an entity's ground speed |p_k - p_k-1| / dt below stop_speed_below_mps for at
//                 least stop_min_duration_s, right after a frame in which it moved (standing
//                 still from its start is not a stop); params resumes=1 when it moves again in
//                 the sequence, 0 when it does not.
//   platform_turn the aircraft's heading rate above platform_turn_rate_above_dps, one sense,
//                 for at least platform_turn_min_duration_s (an orbit is one long turn);
//                 params direction=clockwise|counter_clockwise (seen from above),
//                 heading_change_deg.
// Rates and speeds of frame k use frames k-1 and k, so none is defined in frame 1. Computed
// params are rounded to 1e-4. Rows are sorted by EventRecordLess (first_frame, kind, entities);
// the same frames give the same rows, byte for byte once written.
#include <array>
#include <map>
#include <string>
#include <vector>

#include "core/types.h"
#include "scenario/scenario.h"
#include "sim/pipeline/simulator.h"

namespace skytrack::sim::pipeline {

// Every threshold of the geometric events (docs/sequence.md "events.csv" says why each).
struct EventThresholds {
  double occlusion_visibility_below = 0.5;   // more than half of the silhouette hidden
  double occluder_min_share = 0.25;          // of the blocked sight lines, to be named
  double overlap_iou_above = 0.3;            // gt boxes' IoU
  double zoom_scale_rate_above_per_s = 0.1;  // image scale change, 1/s (10 % per second)
  double gimbal_slew_rate_above_dps = 20;    // servo rotation rate
  double stop_speed_below_mps = 0.2;         // ground speed
  double stop_min_duration_s = 1.0;
  double platform_turn_rate_above_dps = 2;   // heading rate
  double platform_turn_min_duration_s = 2.0;
};

class EventFinder final {
 public:
  // `scenario` is the resolved one (ApplyOverrides): frame rate, occluder ids, entity ids and
  // the scripted events.
  explicit EventFinder(const scenario::Scenario& scenario, const EventThresholds& thresholds = {});

  // The frames in order, 1, 2, ... (std::logic_error otherwise). Reads frame, gt, entities and
  // sensor; the images are not looked at.
  void Add(const SimFrame& frame);
  // Ends the open runs and returns every row (scripted and found), sorted.
  std::vector<EventRecord> Finish();

 private:
  // An open run of one condition: key {kind, a, b, c} (entity indices, blocker kind and index).
  using Key = std::array<int, 4>;
  struct Run {
    int first_frame = 0, last_frame = 0;
    double extreme = 0;          // min visibility, max IoU or max rate
    std::array<double, 3> from{};  // zoom, slew: the state in frame first_frame - 1
    std::array<double, 3> to{};    // and in last_frame
    double sum = 0;              // platform_turn: signed heading change, deg
    bool after_motion = false;   // stop: moved in frame first_frame - 1
  };
  Run& Touch(const Key& key, int frame, bool* fresh);
  void Close(const Key& key, const Run& run, bool moving_next);

  scenario::Scenario scenario_;
  EventThresholds thresholds_;
  double dt_s_;
  int next_frame_ = 1;
  std::map<Key, Run> open_;
  std::vector<EventRecord> rows_;
  SimFrame previous_;            // entities and sensor of the frame before
  std::vector<bool> moving_;     // by entity: moved in the latest frame
};

}  // namespace skytrack::sim::pipeline
