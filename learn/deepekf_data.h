#pragma once
// What DeepEKF trains and is evaluated on, built from the tracklet dataset (learn/tracklets.h)
// with the comparator's own feature code (tracker/learned/deepekf_features.h), torch-free.
//
// Prepare: per sequence, the camera view of every frame (DeepEkfViewBuilder over metadata.csv)
// and, per detection, its step (MakeStep) with the chip's embedding by the Siamese backbone
// (ChipEmbedder, in batches). Context crops are read per frame when a sample needs them.
// BuildSample: a drawn TrackletSample becomes the model's inputs:
//   tracklet   the entity's detected frames in [first_input_frame, last_input_frame] (the last
//              max_steps of them), each its detection's step; the anchor is the last
//   horizon    decoder features of frames last_input_frame + 1 .. target_frame
//   candidates every detection of the target frame (the entity's own, other entities', clutter),
//              at most max_candidates: the true one and the others nearest to the anchor;
//              their step features against the anchor and j = 0 decoder features
//   targets    the index of the true candidate, and the truth box of the target frame against
//              the anchor (BoxTarget), for the box head
#include <array>
#include <memory>
#include <vector>

#include <opencv2/core.hpp>

#include "learn/tracklets.h"
#include "tracker/learned/deepekf_features.h"
#include "tracker/learned/embedder.h"

namespace skytrack::learn {

struct PreparedSequence {
  const TrackletSequence* sequence = nullptr;
  std::vector<tracker::learned::DeepEkfFrameView> views;  // [frame - 1]
  // [frame - 1][detection]: the detection's step with its embedding (no context).
  std::vector<std::vector<std::shared_ptr<const tracker::learned::DeepEkfStep>>> steps;
};

// progress(done, total) per sequence. The embedder is run in batches of 64 chips.
std::vector<PreparedSequence> PrepareSequences(
    const std::vector<TrackletSequence>& sequences, const tracker::learned::ChipEmbedder& embedder,
    const std::function<void(int, int)>& progress = {});

struct DeepEkfSample {
  const tracker::learned::DeepEkfStep* anchor = nullptr;
  std::vector<tracker::learned::StepFeatureVector> steps;
  std::vector<std::shared_ptr<const std::vector<float>>> embeddings;
  cv::Mat anchor_context;                                   // 64x64 CV_8UC3 (may be empty)
  std::vector<tracker::learned::DecoderFeatureVector> horizon;
  // The target frame's prior box beyond the feature clamp (PriorBox::excess; zeros almost always).
  std::array<float, 4> prior_excess{};
  std::vector<tracker::learned::StepFeatureVector> candidate_steps;
  std::vector<std::shared_ptr<const std::vector<float>>> candidate_embeddings;
  std::vector<cv::Mat> candidate_contexts;
  std::vector<BoundingBox> candidate_boxes;
  tracker::learned::DecoderFeatureVector candidate_decoder{};
  int true_candidate = 0;
  std::array<float, 4> box_target{};
  BoundingBox truth;                                        // target frame's truth box
};

// Throws std::invalid_argument when the sample does not fit the sequences (no detection of the
// entity on the last input or the target frame).
DeepEkfSample BuildSample(const std::vector<PreparedSequence>& prepared, const TrackletSample& sample,
                          int max_steps, int max_candidates,
                          tracker::learned::FeatureTrouble* trouble);

}  // namespace skytrack::learn
