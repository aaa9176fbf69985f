#include "sim/flight/flight.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "sim/world/terrain.h"

namespace skytrack::sim::flight {
namespace {

int FollowIndex(const scenario::Scenario& s) {
  if (s.gimbal.mode != scenario::GimbalMode::kFollow) return -1;
  for (size_t i = 0; i < s.entities.size(); ++i)
    if (s.entities[i].id == s.gimbal.follow_entity) return static_cast<int>(i);
  throw std::invalid_argument("gimbal: follow_entity '" + s.gimbal.follow_entity +
                              "' is not an entity of the scenario");
}

// Aim keyframes given as [e, n] point at the drawn ground: the terrain grid the world and the
// renderer are built from (sim/world/terrain.h), sampled only when such a keyframe exists.
GimbalModel MakeGimbal(const scenario::Scenario& s) {
  bool needs_ground = false;
  for (const scenario::GimbalKeyframe& f : s.gimbal.script)
    needs_ground = needs_ground || (f.aim_m && f.aim_m->size() == 2);
  if (!needs_ground) return GimbalModel::FromSpec(s.gimbal);
  const world::TerrainGrid grid = world::MakeTerrainGrid(s.terrain);
  return GimbalModel::FromSpec(
      s.gimbal, [&grid](double east_m, double north_m) { return grid.Height_m(east_m, north_m); });
}

}  // namespace

FlightModel::FlightModel(const scenario::Scenario& s)
    : platform(PlatformModel::FromSpec(s.platform)),
      gimbal(MakeGimbal(s)),
      zoom(s.camera),
      local_frame(s.origin.latitude_deg, s.origin.longitude_deg, s.origin.altitude_m),
      width_px(s.image.width_px),
      height_px(s.image.height_px),
      frame_period_s(1.0 / s.frame_rate_hz),
      follow_entity_index(FollowIndex(s)),
      commanded(s.gimbal.mode == scenario::GimbalMode::kTrack),
      track(s.gimbal.track) {}

GimbalInputs MakeGimbalInputs(const FlightModel& model, const PlatformState& platform,
                              const std::optional<Eigen::Vector3d>& follow_target_W) {
  GimbalInputs in;
  in.t_s = platform.t_s;
  in.R_WB = geometry::BodyRotation_WB(AttitudeOf(platform));
  in.p_WC = platform.p_W + in.R_WB * model.lever_arm_B;
  in.follow_target_W = follow_target_W;
  return in;
}

FlightState InitialFlightState(const FlightModel& model,
                               const std::optional<Eigen::Vector3d>& follow_target_W) {
  FlightState s;
  s.platform = InitialPlatformState(model.platform);
  s.gimbal = InitialGimbalState(model.gimbal,
                                MakeGimbalInputs(model, s.platform, follow_target_W));
  s.hfov_deg = model.zoom.HfovDeg(0.0);
  return s;
}

double StepZoomServo(const scenario::TrackControlSpec& spec, double hfov_deg, double wanted_deg,
                     double dt_s) {
  const double lo = std::log(spec.hfov_min_deg), hi = std::log(spec.hfov_max_deg);
  const double now = std::clamp(std::log(hfov_deg), lo, hi);
  const double want = std::clamp(std::log(wanted_deg), lo, hi);
  const double max_step = std::log(spec.zoom_rate_max_per_s) * std::max(0.0, dt_s);
  return std::exp(now + std::clamp(want - now, -max_step, max_step));
}

void StepToFrame(const FlightModel& model, const SensorCommand& command, FlightState* state,
                 int frame) {
  if (!model.commanded)
    throw std::invalid_argument("flight StepToFrame: a sensor command needs gimbal mode track");
  StepToFrame(model, command.aim_W, state, frame);
  if (command.hfov_deg && std::isfinite(*command.hfov_deg) && *command.hfov_deg > 0)
    state->hfov_deg = StepZoomServo(model.track, state->hfov_deg, *command.hfov_deg,
                                    model.frame_period_s);
}

void Step(const FlightModel& model, const std::optional<Eigen::Vector3d>& follow_target_W,
          FlightState* state, double dt_s) {
  Step(model.platform, &state->platform, dt_s);
  Step(model.gimbal, MakeGimbalInputs(model, state->platform, follow_target_W), &state->gimbal,
       dt_s);
}

double FrameTime_s(const FlightModel& model, int frame) {
  return (frame - 1) * model.frame_period_s;
}

void StepToFrame(const FlightModel& model, const std::optional<Eigen::Vector3d>& follow_target_W,
                 FlightState* state, int frame) {
  if (frame < 2) throw std::invalid_argument("flight StepToFrame: frame must be >= 2");
  Step(model.platform, &state->platform, model.frame_period_s);
  state->platform.t_s = FrameTime_s(model, frame);
  Step(model.gimbal, MakeGimbalInputs(model, state->platform, follow_target_W), &state->gimbal,
       model.frame_period_s);
}

FrameView View(const FlightModel& model, const FlightState& state, int frame,
               std::mt19937_64* rng, const GroundRayCaster& ground) {
  const geometry::GimbalAngles pointing = PointingWithJitter(model.gimbal, state.gimbal, rng);
  geometry::PinholeCamera camera =
      AssembleCamera(state.platform, pointing,
                     model.commanded ? state.hfov_deg : model.zoom.HfovDeg(state.platform.t_s),
                     model.width_px, model.height_px, model.lever_arm_B);
  FrameMetadata md = MakeFrameMetadata(frame, state.platform.t_s, state.platform, pointing,
                                       camera, model.local_frame, ground);
  return FrameView{std::move(camera), pointing, md};
}

}  // namespace skytrack::sim::flight
