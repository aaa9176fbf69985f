#pragma once
// The aircraft's sensor rig assembled from a scenario: platform + gimbal + zoom -> per-frame
// camera and metadata row. This is what the simulator pipeline calls; the parts are usable on
// their own (platform.h, gimbal.h, zoom.h, sensor.h).
//
// Per frame f (1-based, t = FrameTime_s(model, f)):
//   StepToFrame(model, follow_target(t), &state, f)   (f >= 2)   then   View(model, state, f, ...).
// The simulator (sim/pipeline) and the tests drive the rig through exactly these calls.
// The gimbal is stepped after the platform, with the platform's new pose, so a stare point stays
// on the optical axis whenever the slew rate is not saturated.
#include <optional>
#include <random>

#include <Eigen/Core>

#include "core/types.h"
#include "geometry/camera.h"
#include "geometry/geodesy.h"
#include "scenario/scenario.h"
#include "sim/flight/gimbal.h"
#include "sim/flight/platform.h"
#include "sim/flight/sensor.h"
#include "sim/flight/zoom.h"

namespace skytrack::sim::flight {

struct FlightModel {
  explicit FlightModel(const scenario::Scenario& scenario);  // throws std::invalid_argument

  PlatformModel platform;
  GimbalModel gimbal;
  ZoomSchedule zoom;
  geometry::LocalFrame local_frame;
  int width_px = 0, height_px = 0;
  Eigen::Vector3d lever_arm_B = Eigen::Vector3d::Zero();  // camera offset in the body frame
  double frame_period_s = 0;     // 1 / frame_rate_hz
  int follow_entity_index = -1;  // follow mode: 0-based index in Scenario::entities
  bool commanded = false;        // track mode: gimbal and zoom take a SensorCommand per frame
  scenario::TrackControlSpec track;  // track mode: the zoom servo's limits
};

struct FlightState {
  PlatformState platform;
  GimbalState gimbal;
  // Track mode: the zoom servo's field of view (View uses it instead of the schedule).
  double hfov_deg = 0;
};

// Track mode (closed loop, docs/closed_loop.md): what the controller asks of the sensor for the
// step to the next frame. Either part may be absent: the gimbal then holds its aim point, the
// zoom its field of view.
struct SensorCommand {
  std::optional<Eigen::Vector3d> aim_W;  // a point in W (ENU, m) the camera should look at
  std::optional<double> hfov_deg;        // the field of view wanted
};

// The zoom servo: log(hfov) moves towards log(wanted), clamped to the track block's
// [hfov_min_deg, hfov_max_deg], by at most log(zoom_rate_max_per_s) * dt.
double StepZoomServo(const scenario::TrackControlSpec& spec, double hfov_deg, double wanted_deg,
                     double dt_s);

// What one frame looks like from the aircraft.
struct FrameView {
  geometry::PinholeCamera camera;
  geometry::GimbalAngles pointing;  // servo angles + jitter
  FrameMetadata metadata;
};

// Gimbal inputs for a platform state (body rotation and camera position).
GimbalInputs MakeGimbalInputs(const FlightModel& model, const PlatformState& platform,
                              const std::optional<Eigen::Vector3d>& follow_target_W);

// t = 0. follow_target_W: the followed entity's position at t = 0 (follow mode), if it exists.
FlightState InitialFlightState(const FlightModel& model,
                               const std::optional<Eigen::Vector3d>& follow_target_W);

// Advances platform then gimbal by dt_s; follow_target_W is the entity's position at the end of
// the step (ignored unless the gimbal follows).
void Step(const FlightModel& model, const std::optional<Eigen::Vector3d>& follow_target_W,
          FlightState* state, double dt_s);

// Time of `frame` (1-based): (frame - 1) * frame_period_s.
double FrameTime_s(const FlightModel& model, int frame);

// Advances the state from frame - 1 to `frame` (>= 2): Step by one frame period, with the clock
// set to FrameTime_s(model, frame) exactly before the gimbal steps (a clock summed from sub-steps
// drifts by rounding, which would move zoom and scripted-gimbal times off the frame times).
// follow_target_W: the entity's position at that frame's time.
void StepToFrame(const FlightModel& model, const std::optional<Eigen::Vector3d>& follow_target_W,
                 FlightState* state, int frame);

// The same in track mode: the command's aim point is the gimbal's target (through the follow
// lag, slew and angle limits) and its field of view the zoom servo's (StepZoomServo).
void StepToFrame(const FlightModel& model, const SensorCommand& command, FlightState* state,
                 int frame);

// Camera and metadata row of `frame` (1-based) at the state's time. Draws the gimbal jitter from
// rng (3 draws per call when jitter_deg > 0). ground: frame-centre ray cast (FlatGround()).
FrameView View(const FlightModel& model, const FlightState& state, int frame,
               std::mt19937_64* rng, const GroundRayCaster& ground);

}  // namespace skytrack::sim::flight
