#pragma once
// What the tracker sees in one frame: detections, their image chips, the frame's metadata.
#include <limits>
#include <memory>
#include <optional>
#include <vector>

#include <opencv2/core.hpp>

#include "core/types.h"

namespace skytrack::tracker {

// Side length of the square chip cut around each detection (the paper resizes to 100x100).
inline constexpr int kChipSizePx = 100;
// Side length of the square context crop around each detection (what DeepEKF's context
// attention reads, tracker/sequence.h CutContextPixels).
inline constexpr int kContextSizePx = 64;

// One detection as the comparators see it.
struct Observation {
  Detection detection;
  // kChipSizePx x kChipSizePx, CV_32FC3, each channel normalised to zero mean and unit variance
  // over the chip. Empty when the sequence has no images.
  cv::Mat chip;
  // The same chip before normalisation: kChipSizePx square, CV_8UC3, BGR (CutChipPixels), what
  // the learned re-identification models read (absolute colour kept). Empty when `chip` is.
  cv::Mat chip_pixels;
  // The frame's mean colour (tracker::FrameMeanBgr: B, G, R over the whole image), the reference
  // of the learned models' colour constancy (BalanceChipToFrame); (0, 0, 0) when `chip` is empty
  // or unknown (hand-made observations: the chip's own mean is used instead).
  cv::Scalar frame_mean_bgr{0, 0, 0};
  // The scene around the detection: kContextSizePx square, CV_8UC3, BGR (CutContextPixels).
  // Empty when `chip` is.
  cv::Mat context_pixels;
  // The detection's local background (BackgroundBoxBeside, tracker/sequence.h) cut like
  // chip_pixels: a chip of the ground beside the detection. Empty when `chip` is or when no such
  // box fits.
  cv::Mat background_pixels;
  // Position of this observation in its FrameInput::observations (0-based), so comparators can
  // look up what they computed for it in SignatureComparator::BeginFrame (e.g. a CNN embedding
  // cached per detection). Set by SequenceReader; -1 when unknown (hand-made frames), in which
  // case comparators compute without their per-frame caches (same scores).
  int index = -1;
};

// Everything known about the current frame.
struct FrameContext {
  int frame = 0;          // 1-based
  double t_s = 0;         // (frame - 1) / frame rate
  double dt_s = 0;        // time since the previous frame processed
  int image_width_px = 0, image_height_px = 0;
  const FrameMetadata* metadata = nullptr;  // null when the sequence has no metadata.csv
  // Caps on the gating comparators' Mahalanobis gates for this frame, per degrees of freedom of
  // their gated measurement (2: DeepEKF's box centre; 4: the EKFs' boxes): a comparator gates at
  // min(its own gate, the cap). An associator under load sets them (the MHT's
  // crowd_gate_probability, through Hypothesiser::Hypothesise); +inf: none.
  double gate_cap_chi2_dof2 = std::numeric_limits<double>::infinity();
  double gate_cap_chi2_dof4 = std::numeric_limits<double>::infinity();
};

// A frame ready for the associator.
struct FrameInput {
  FrameContext context;
  std::vector<Observation> observations;
};

}  // namespace skytrack::tracker
