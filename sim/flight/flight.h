#pragma once
// The aircraft's sensor rig assembled from a scenario: platform + gimbal + zoom -> per-frame
// camera and metadata row. This is what the simulator pipeline calls; the parts are usable on
// their own (platform.h, gimbal.h, zoom.h, sensor.h).
//
// Per frame (time t):  Step(model, follow_target(t), &state, dt)  then  View(model, state, ...).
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

namespace skytrack::flight {

struct FlightModel {
  explicit FlightModel(const scenario::Scenario& scenario);  // throws std::invalid_argument

  PlatformModel platform;
  GimbalModel gimbal;
  ZoomSchedule zoom;
  geometry::LocalFrame local_frame;
  int width_px = 0, height_px = 0;
  Eigen::Vector3d lever_arm_B = Eigen::Vector3d::Zero();  // camera offset in the body frame
  int follow_entity_index = -1;  // follow mode: 0-based index in Scenario::entities
};

struct FlightState {
  PlatformState platform;
  GimbalState gimbal;
};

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

// Camera and metadata row of `frame` (1-based) at the state's time. Draws the gimbal jitter from
// rng (3 draws per call when jitter_deg > 0). ground: frame-centre ray cast (FlatGround()).
FrameView View(const FlightModel& model, const FlightState& state, int frame,
               std::mt19937_64* rng, const GroundRayCaster& ground);

}  // namespace skytrack::flight
