#pragma once
// The closed loop's controller (docs/closed_loop.md): steers the gimbal and the zoom from what
// the aircraft knows at each frame and nothing else: the tracker's confirmed tracks of that
// frame (tracker::Associator::ConfirmedTracks) and the frame's MISB metadata row. It never sees
// the truth; the operator's designation is a detection box of a frame, as an operator would
// click it.
//
// Per frame, after the tracker has processed it (Step):
//   waiting    no designation yet: no command (the gimbal keeps its stare point).
//   locked     the designated track is among the confirmed tracks: its foot point (box bottom
//              centre through the metadata camera onto the horizontal plane at the frame
//              centre's height) is appended to the track's ground history; the velocity is the
//              least-squares slope over the last velocity_window_s; the aim point is
//                aim = foot + v (servo lag + latency + lead_s) + up aim_height(class),
//              the servo lag (sim/flight/gimbal.h) and the command latency (two frame periods,
//              sim/flight/commands.h) being what the camera trails a moving aim point by. Zoom: a target whose box height is outside
//              [height_min_px, height_max_px] gets the field of view that brings it to the
//              band's middle (tan(hfov'/2) = tan(hfov/2) h / h_mid), zooming in only while the
//              box centre is in the middle half of the image; inside the band, no zoom command.
//   holding    the track is gone (not in the confirmed list): for hold_s, the aim point is the
//              last foot point dead-reckoned with the last velocity; the zoom holds.
//   searching  after hold_s: the same dead reckoning (stopped after search_max_s), the field of
//              view widened (below; never narrowed by the search).
// Re-designation (while waiting for a designation's track, holding or searching), by rule: the
// lost track's own id if the tracker reports it again; else the nearest confirmed track of the
// same class, with a detection on this frame, that first appeared after the loss (a track seen
// beside the target before is another object), whose foot point is within designate_radius_m +
// max_speed(class) x time since the loss (at most max_radius_m) of the prediction; ties: the
// lower id. The search widens to search_hfov_deg, but no further than keeps the target's
// expected height (its last box height scaled by the zoom) at search_min_height_px. After an operator's
// designation the prediction is the designated box's foot point, standing.
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/types.h"
#include "geometry/geodesy.h"
#include "scenario/scenario.h"
#include "sim/flight/commands.h"

namespace skytrack::control {

enum class LoopState { kWaiting, kLocked, kHolding, kSearching };
const char* ToString(LoopState state);

struct ControllerSetup {
  scenario::TrackControlSpec spec;
  double servo_lag_s = 0.5;        // the gimbal's follow lag (gimbal.follow_lag_s)
  double frame_period_s = 0.2;
  int command_latency_frames = 2;  // the command after frame k drives the step to k + this
  int width_px = 0, height_px = 0;
  geometry::LocalFrame frame{0, 0, 0};  // the command's frame W (the scenario's origin)
};

class TrackController {
 public:
  explicit TrackController(ControllerSetup setup);

  // The operator designates `box` (of class `class_id`) on the frame about to be stepped.
  void Designate(const BoundingBox& box, int class_id);
  // After the tracker has processed frame `frame` at t_s: the command for the step to the next
  // frame. `md` may be null (no metadata: no ground point, so no aim: the command holds).
  sim::flight::CommandRow Step(int frame, double t_s, const FrameMetadata* md,
                               const std::vector<TrackBox>& confirmed);

  LoopState state() const { return state_; }
  int track_id() const { return track_id_; }
  // designations, locks, losses, redesignations, frames_without_ground (stable names).
  std::map<std::string, double> Counters() const;

 private:
  struct GroundPoint {
    double t_s;
    Eigen::Vector2d en;
  };
  std::optional<Eigen::Vector2d> Foot(const BoundingBox& box, const FrameMetadata& md,
                                      double* ground_up_m) const;
  Eigen::Vector2d Velocity() const;
  double AimHeight(int class_id) const;
  double MaxSpeed(int class_id) const;
  Eigen::Vector2d Predicted(double t_s) const;  // dead reckoning from the loss
  void BeginLoss();  // the designated track is lost: record the point, velocity and time
  bool TryRedesignate(double t_s, const FrameMetadata& md, const std::vector<TrackBox>& tracks);

  ControllerSetup setup_;
  LoopState state_ = LoopState::kWaiting;
  std::optional<BoundingBox> pending_box_;  // the operator's designation, not yet stepped
  int class_id_ = 0;
  int track_id_ = 0;       // the designated track (locked) or the lost one
  std::vector<GroundPoint> history_;
  double loss_t_s_ = 0;
  Eigen::Vector2d loss_en_ = Eigen::Vector2d::Zero(), loss_v_ = Eigen::Vector2d::Zero();
  double ground_up_m_ = 0;
  bool ground_known_ = false;
  double hfov_deg_ = 0;
  double last_hit_t_s_ = 0;  // the designated track's last plausible detection
  int ignored_id_ = 0;
  std::map<int, double> first_seen_s_;  // when each track id first appeared (confirmed)
  double last_height_px_ = 0, last_hfov_deg_ = 0;  // the target's box height at its last point      // a track dropped for coasting: not re-taken by id or gate    // the field of view of the last frame seen
  long designations_ = 0, locks_ = 0, losses_ = 0, redesignations_ = 0, no_ground_ = 0;
};

}  // namespace skytrack::control
