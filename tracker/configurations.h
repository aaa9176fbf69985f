#pragma once
// Tracker configurations: named compositions of an associator and (fused) signature comparators
// (DESIGN.md "Tracker configurations"). The set is open (learned comparators come later), so it is
// a registry; the built-in names are
//   greedy-ekf       greedy associator, pixel EKF
//   mht-ekf          MHT, pixel EKF only (kinematic)
//   mht-ekf-ssd      MHT, fuser 0.5 pixel EKF (gates) + 0.5 SSD
//   mht-geoekf-ssd   MHT, fuser 0.5 geo EKF (gates) + 0.5 SSD; on a sequence without metadata.csv
//                    it falls back to the pixel EKF (mht-ekf-ssd), says so once on stderr and
//                    reports Stats()["geoekf_fallback_pixel"] = 1.
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/types.h"
#include "tracker/associator.h"

namespace skytrack::tracker {

// What a configuration may know about the sequence before the first frame.
struct TrackerContext {
  SequenceInfo info;
  bool has_metadata = false;
  // The first metadata row (anchors the geo EKF's local ENU frame); null without metadata.
  const FrameMetadata* first_metadata = nullptr;
};

using TrackerFactory = std::function<std::unique_ptr<Associator>(const TrackerContext&)>;

// Adds a configuration (throws std::invalid_argument when the name is taken or empty).
void RegisterConfiguration(const std::string& name, const std::string& description,
                           TrackerFactory factory);
// Registered names, in registration order (built-ins first).
std::vector<std::string> ListConfigurations();
// One-line description of a configuration ("" for an unknown name).
std::string DescribeConfiguration(const std::string& name);

// The tracker called `name`; an unknown name throws InputError listing the valid names.
std::unique_ptr<Associator> MakeTracker(const std::string& name, const SequenceInfo& info,
                                        bool has_metadata,
                                        const FrameMetadata* first_metadata = nullptr);

// One configuration run over one sequence directory.
struct TrackerRun {
  std::string configuration;
  std::vector<TrackBox> tracks;          // MOTChallenge rows, sorted by frame then id
  std::map<std::string, double> stats;   // the associator's counters, plus the reader's
                                         // frames_unreadable_image (sequence.h)
  int frames = 0;
  double read_s = 0;   // reading detections, images and cutting chips
  double track_s = 0;  // the associator alone (ProcessFrame + Finish)
  // Frames per second of the associator alone, and of the whole run including input.
  double tracking_fps() const { return track_s > 0 ? frames / track_s : 0; }
  double total_fps() const { return read_s + track_s > 0 ? frames / (read_s + track_s) : 0; }
};

// Reads `sequence_dir` (sequence.h) and runs configuration `name` on every frame. `progress`, when
// set, is called after each frame with (frame, num_frames). Bad input throws InputError.
TrackerRun RunTracker(const std::string& name, const std::string& sequence_dir,
                      const std::function<void(int, int)>& progress = nullptr);

}  // namespace skytrack::tracker
