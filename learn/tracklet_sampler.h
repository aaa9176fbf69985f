#pragma once
// The sub-sequence sampler of the tracklet dataset (docs/tracklets.md, "Sampling"): what DeepEKF
// trains and is evaluated on, drawn from sequences read by tracklets_io.h. No torch here.
#include <cstdint>
#include <string>
#include <vector>

#include "learn/tracklets_io.h"

namespace skytrack::learn {

// A sub-sequence drawn for training or evaluation (the paper's dataloader): the entity's last
// input_length frames before `last_input_frame` (inclusive), and the frame `horizon_frames` later
// on which it must be associated. Frames of the input window where the entity was not detected
// are gaps the model sees as such.
struct TrackletSample {
  int sequence = 0;             // index into the vector of sequences given to the sampler
  int entity = 0;               // gt id
  int first_input_frame = 0;
  int last_input_frame = 0;     // the entity is detected on this frame
  int target_frame = 0;         // last_input_frame + horizon; the entity is detected on it
  int horizon_frames() const { return target_frame - last_input_frame; }
  int input_length() const { return last_input_frame - first_input_frame + 1; }
};

struct SamplerOptions {
  int min_input = 2, max_input = 16;       // input length in frames, [1, 64], min <= max
  int min_horizon = 1, max_horizon = 15;   // frames ahead, [1, 64], min <= max
  int min_detections_in_input = 2;         // detected frames in the window, [1, max_input]

  // Checks every field; on failure writes "FIELD: VALUE: RULE" to *error.
  bool IsValid(std::string* error) const;
};

// The candidates are every (sequence, entity, last input frame L) such that the entity is
// detected on L, on at least one frame L + h with h in [min_horizon, max_horizon] and
// L + h <= num_frames, and some input length in [min_input, max_input] gives a window
// [L - len + 1, L] that starts no earlier than the entity's first detected frame and holds at
// least min_detections_in_input detected frames. Each of the `count` samples (drawn with
// replacement, so repeats happen) picks a candidate uniformly, then a valid horizon uniformly,
// then a valid input length uniformly: three draws of sim/pipeline/random.h's Uniform01 from
// std::mt19937_64(seed), so the same inputs give the same samples. No candidate: an empty vector
// (not an error). InputError for invalid options (SamplerOptions::IsValid) or a negative count.
std::vector<TrackletSample> DrawSamples(const std::vector<TrackletSequence>& sequences,
                                        const SamplerOptions& options, int count, uint64_t seed);

}  // namespace skytrack::learn
