#pragma once
// The closed loop (docs/closed_loop.md): a scenario in gimbal mode `track` simulated frame by
// frame with one tracker configuration steering its own camera. Per frame: the simulator steps
// with the command of the previous frame, the frame's JPEG is encoded (and decoded for the
// tracker exactly as a sequence reader would read the file), the tracker processes the frame,
// its confirmed tracks and the metadata row go to the controller (control/controller.h), whose
// command drives the next step. The operator designates the scenario's `designate` entity at
// its first detection (the detection's box: what an operator would click). Nothing of the
// command path reads the truth; the truth is read for the designation's pick and the metrics.
//
// The oracle: the same controller fed the designated entity's true box (when it shows) as the
// only track: the loop's upper bound with a perfect tracker, the difference to a configuration
// being the tracker's alone.
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/types.h"
#include "scenario/scenario.h"
#include "sim/flight/commands.h"
#include "tracker/configurations.h"

namespace skytrack::experiment {

inline constexpr const char* kOracle = "oracle";

// Beside the scores (scores.json "closed_loop", docs/closed_loop.md "Metrics"). Frames judged:
// from the designation frame on, while the designated entity exists.
struct ClosedLoopMetrics {
  int designated_frame = 0;       // 0: the entity was never detected (no designation)
  int frames_judged = 0;
  double time_on_target = 0;      // share of judged frames with the entity in the image (its
                                  // silhouette, hidden or not)
  double track_on_target = 0;     // share of judged frames the loop was locked on a track whose
                                  // box overlaps the entity's (IoU >= 0.3)
  double centring_error_px = 0;   // mean distance of the entity's box centre from the image
                                  // centre, over the frames it shows
  double centring_error_pct = 0;  // the same in per cent of the image width
  int lock_losses = 0;            // frames at which it left the image while the loop steered
  std::optional<double> relock_time_s;  // mean time from such a loss until it is back in the
                                        // image with the loop locked; none without a re-lock
  int relocks_missing = 0;        // losses never re-locked
  double target_height_px = 0;    // mean height of its box over the frames it shows
  std::map<std::string, double> controller;  // the controller's counters
};

nlohmann::json ClosedLoopToJson(const ClosedLoopMetrics& m);

// The operator's designation: the designated entity's first detection (DIR/designation.json:
// {"frame": F, "box": [x, y, w, h], "class_id": C}; frame 0: none).
struct Designation {
  int frame = 0;
  BoundingBox box;
  int class_id = 0;
};

struct ClosedLoopRun {
  std::string configuration;      // a configuration's name, or kOracle
  std::string sequence_dir;       // DIR/sequence: the sequence this configuration saw
  std::string commands_file;      // DIR/commands.csv
  Designation designation;        // also DIR/designation.json
  std::vector<TrackBox> tracks;   // the tracker's output (Finish; class-labelled); oracle: none
  std::map<std::string, double> stats;
  int frames = 0;
  double simulate_s = 0, encode_s = 0, track_s = 0, control_s = 0;
  ClosedLoopMetrics metrics;
};

// Runs `resolved` (gimbal mode track, already resolved by ApplyOverrides) closed loop with
// `configuration` (or kOracle) into DIR: DIR/sequence (the layout of docs/sequence.md),
// DIR/commands.csv. Same scenario, seed and configuration give byte-identical files.
// InputError for a scenario in another gimbal mode.
ClosedLoopRun RunClosedLoop(const scenario::Scenario& resolved, const std::string& configuration,
                            const tracker::TrackerSetup& setup, const std::string& dir,
                            const std::function<void(int, int)>& progress = nullptr);

// The command path alone, offline: the configuration run over a recorded sequence (its det.txt,
// metadata.csv and images; gt/ and events.csv are never opened), its confirmed tracks of each
// frame and the metadata row handed to the controller, with the operator's designation on its
// frame. `controller_scenario` gives only the controller's settings: gimbal (track block,
// follow_lag_s), frame rate, image size and origin. On the sequence a closed-loop run recorded,
// with that run's designation, it returns that run's commands.csv rows exactly (the controller
// sees nothing the aircraft does not).
std::vector<sim::flight::CommandRow> SteerFromSequence(const std::string& sequence_dir,
                                                       const std::string& configuration,
                                                       const tracker::TrackerSetup& setup,
                                                       const scenario::Scenario& controller_scenario,
                                                       const Designation& designation);
Designation ReadDesignation(const std::string& path);

}  // namespace skytrack::experiment
