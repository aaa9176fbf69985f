#pragma once
// Inference of a learned re-identification model (a Siamese embedding network trained by
// `skytrack train reid`), torch-free: libtorch stays inside tracker/learned/reid_net.cc.
//
// A chip (tracker::CutChipPixels, Observation::chip_pixels: kChipSizePx square, CV_8UC3, BGR,
// not normalised) becomes a
// point in latent space; the same entity lands close in Euclidean distance (paper section
// "Long-Term Tracking (Re-identification) with Siamese Networks").
#include <memory>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace skytrack::tracker::learned {

// n x dim embeddings, row-major.
struct Embeddings {
  int rows = 0, dim = 0;
  std::vector<float> data;
  const float* row(int i) const { return data.data() + static_cast<size_t>(i) * size_t(dim); }
};

// glibc's default allocator hands libtorch's large buffers back to the OS after every batch and
// faults them in again on the next, which slows training and per-frame inference. This keeps
// them: M_MMAP_THRESHOLD 32 MiB (glibc's maximum), M_TRIM_THRESHOLD 1 GiB, once per process.
// Every model loader and trainer calls it. bench/README.md times inference with it; its effect
// when it came in: docs/experiments.md ("Speed of the learned parts").
void KeepAllocatorBuffers();

// Euclidean (not squared) distance between two rows of length dim.
float EuclideanDistance(const float* a, const float* b, int dim);

class ChipEmbedder final {
 public:
  // Loads MODEL.pt; `threads` >= 1 is the libtorch intra-op thread count (process wide).
  // Throws InputError naming the file when it is missing or not a skytrack model.
  static std::unique_ptr<ChipEmbedder> Load(const std::string& model_path, int threads = 1);
  // The one embedder of this process for MODEL.pt (the same file, size and time) and `threads`:
  // comparators that read the same model share it, so a frame's chips, which every one of them
  // embeds in its per-frame hook, go through the network once (Embed's reuse below).
  static std::shared_ptr<const ChipEmbedder> Shared(const std::string& model_path, int threads = 1);
  ~ChipEmbedder();
  ChipEmbedder(const ChipEmbedder&) = delete;
  ChipEmbedder& operator=(const ChipEmbedder&) = delete;

  const std::string& arch() const;   // "plain" or "attention"
  int dim() const;                   // embedding length
  int parameters() const;            // number of weights
  int input_px() const;              // the side the chip is area-averaged to inside the network
  // The model's input normalisation (ReidNetConfig::input_norm). "frame-grey-world": each chip
  // is balanced by its frame's mean colour first (tracker::BalanceChipToFrame), so Embed needs
  // the frames' means; other models ignore them.
  const std::string& input_norm() const;
  bool needs_frame_colour() const;

  // One row per chip, in order (the network runs on chunks of 16 chips, its batch norms folded
  // into its convolutions: ReidNetImpl::FoldBatchNorm). Every chip must be
  // what CutChipPixels returns (std::invalid_argument otherwise). Deterministic: the same chips give the same rows.
  // A batch whose chips are byte for byte those of the previous call returns that call's rows
  // without running the network again (counted by reused_batches()). Thread-safe.
  // frame_means_bgr: each chip's Observation::frame_mean_bgr (tracker::FrameMeanBgr of its
  // frame), one per chip, or empty: then every chip is its own reference (BalanceChipToFrame's
  // fallback). Read only by a "frame-grey-world" model; std::invalid_argument for a count that
  // is neither.
  Embeddings Embed(const std::vector<cv::Mat>& chips,
                   const std::vector<cv::Scalar>& frame_means_bgr = {}) const;
  long reused_batches() const;
  // The same rows through the arithmetic of training (NCHW memory, torch's adaptive average
  // pooling) instead of the fast inference path; equal to Embed's within float rounding. For
  // checking the fast path; never reused, never counted.
  Embeddings EmbedAsTrained(const std::vector<cv::Mat>& chips,
                            const std::vector<cv::Scalar>& frame_means_bgr = {}) const;

 private:
  struct Impl;
  explicit ChipEmbedder(std::unique_ptr<Impl> impl);
  Embeddings Run(const std::vector<cv::Mat>& chips, const std::vector<cv::Scalar>& frame_means_bgr,
                 bool as_trained) const;
  std::unique_ptr<Impl> impl_;
};

}  // namespace skytrack::tracker::learned
