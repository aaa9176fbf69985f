#pragma once
// Scenario texts shared by the command tests of several components. Header-only.
#include <string>

namespace skytrack::testing {

// One walker followed by the gimbal from an orbit, light clutter, a detection gap at frames 5-6:
// the small base scenario of the sweep tests (tests/experiment, tests/cluster).
inline std::string GappedWalkerScenario(int frame_count) {
  return "origin: {latitude_deg: 51.5, longitude_deg: -1.25}\n"
         "frame_rate_hz: 5\n"
         "frame_count: " + std::to_string(frame_count) + "\n"
         "entities:\n"
         "  - id: walker\n"
         "    waypoints: [{position_m: [-5, 0]}, {position_m: [5, 0]}]\n"
         "platform: {pattern: orbit, radius_m: 300, altitude_m: 200, airspeed_mps: 22}\n"
         "gimbal: {mode: follow, follow_entity: walker}\n"
         "camera: {hfov_deg: 3}\n"
         "detector: {clutter_per_frame: 0.2, area_half_px2: 5}\n"
         "events:\n"
         "  - {kind: detection_gap, first_frame: 5, last_frame: 6, entities: [walker]}\n";
}

}  // namespace skytrack::testing
