#pragma once
// One tracker configuration run over one sequence directory: the sequence read frame by frame
// (sequence.h), each frame handed to the associator the configuration builds
// (configurations.h), the time of each step, and the tracks and counters at the end.
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "core/types.h"
#include "tracker/configurations.h"

namespace skytrack::tracker {

// One configuration run over one sequence directory.
struct TrackerRun {
  std::string configuration;
  std::vector<TrackBox> tracks;          // MOTChallenge rows, sorted by frame then id; each
                                         // track's class on every row (track_class.h)
  std::map<std::string, double> stats;   // the associator's counters, plus the reader's
                                         // frames_unreadable_image (sequence.h)
  int frames = 0;
  double read_s = 0;   // reading detections, images and cutting chips
  double track_s = 0;  // the associator alone (ProcessFrame + Finish)
  // Frames per second of the associator alone, and of the whole run including input.
  double tracking_fps() const { return track_s > 0 ? frames / track_s : 0; }
  double total_fps() const { return read_s + track_s > 0 ? frames / (read_s + track_s) : 0; }
};

// Reads `sequence_dir` (sequence.h) and runs configuration `name` (with `setup`) on every frame.
// `progress`, when set, is called after each frame with (frame, num_frames). Bad input throws
// InputError; the name and the settings are checked before the sequence is read.
TrackerRun RunTracker(const std::string& name, const std::string& sequence_dir,
                      const std::function<void(int, int)>& progress = nullptr,
                      const TrackerSetup& setup = {});

}  // namespace skytrack::tracker
