#pragma once
// The re-identification networks as libtorch modules. INTERNAL: includes <torch/torch.h>; only
// tracker/learned/reid_net.cc and learn/train.cc include it (a torch TU is slow and memory-hungry
// to compile: docs/experiments.md, "Compile cost"). Everything else uses
// tracker/learned/embedder.h.
//
// Input: [B, 3, 100, 100] chips (CutChipPixels, 8-bit BGR) scaled by fixed constants,
// (pixel / 255 - 0.45) / 0.25, so absolute colour survives (or, with input_norm
// "chip-brightness", each chip first divided by its own mean brightness), then area-averaged to
// input_px square (ReidNetConfig). Backbone (both): 4 conv blocks (3x3 conv, batch norm, ReLU): 3->32 stride 2,
// max-pool, 32->64, max-pool, 64->128, 128->128 (with the default base_channels 32; then
// extra_blocks more 128->128), giving a 128 x S x S feature map (S = 12 for input 100, 8 for 64;
// FeatureMapSide).
//   plain:     backbone -> max-pool to S/2 -> flatten -> MLP 128 (S/2)^2 -> 256 (batch norm, ReLU)
//              -> embedding_dim. (The batch norm keeps the ReLU layer alive: without it every
//              embedding came out alike, docs/experiments.md.)
//   attention: backbone -> neck (1x1 conv projection to 64 channels + positional embedding)
//              -> decoder (one layer of global multi-head self-attention over the spatial
//              tokens (S^2), a learned per-location gate that suppresses irrelevant locations, feed-
//              forward) -> head (`heads` attention heads, each a learned query that pools its own
//              spatial areas by softmax attention into embedding_dim / heads values; the head
//              embeddings are concatenated). No global average pooling.
// Training adds a BNNeck and a linear identity classifier on the embedding (num_classes outputs).
#include <string>

#include <vector>

#include <opencv2/core.hpp>
#include <torch/torch.h>

namespace skytrack::tracker::learned {

struct ReidNetConfig {
  std::string arch = "plain";   // "plain" or "attention"
  int64_t embedding_dim = 128;
  int64_t num_classes = 0;      // training identities (0: no classifier)
  int64_t heads = 4;            // attention only; divides embedding_dim
  // The side the chip is area-averaged to before the backbone (in [kMinInputPx, kChipSizePx]):
  // 100 keeps the chip as cut; a smaller side costs fewer operations (the backbone's work grows
  // with the input's area; BM_EmbedPerChip in bench/README.md times it), and 64 loses nothing on
  // people at most 64 px tall, which is what the simulated scenes show (docs/experiments.md, the
  // 64x64 step of the re-identification training). Models saved without it read 100.
  int64_t input_px = 100;
  // "fixed": the scaled chip as it is. "chip-brightness": each chip divided by its own mean
  // brightness (over pixels and channels) first, so a global change of light (sun, exposure gain)
  // leaves the input unchanged while its colours (chromaticity, contrast to the ground) stay.
  // "frame-grey-world": the network reads the chip as "fixed" does, but the chip was balanced by
  // its frame's mean colour first (tracker::BalanceChipToFrame, done by ChipEmbedder and by
  // training, outside the module), so a change of the frame's light or tint leaves it unchanged.
  // Models saved without it read "fixed".
  std::string input_norm = "fixed";
  // The backbone's width and depth: blocks of base, 2 base, 4 base and 4 base channels, then
  // extra_blocks more of 4 base at the last resolution. Models saved without them read 32 and 0.
  int64_t base_channels = 32;
  int64_t extra_blocks = 0;
};
inline constexpr int64_t kMinBaseChannels = 8, kMaxBaseChannels = 128, kMaxExtraBlocks = 4;
// The input normalisations ReidNetConfig::input_norm accepts.
bool IsReidInputNorm(const std::string& name);
// chip-brightness and chip-colour: the module divides by the chip's own mean.
bool NormalisesByChipMean(const std::string& input_norm);
inline constexpr int64_t kMinInputPx = 32;
// The backbone's feature map side for an input of `input_px` (12 for 100, 8 for 64).
int64_t FeatureMapSide(int64_t input_px);

class ReidNetImpl : public torch::nn::Module {
 public:
  explicit ReidNetImpl(const ReidNetConfig& config);
  // [B, embedding_dim]. In eval mode through the fast inference path (channels-last memory,
  // AreaAverageChannelsLast, the batch norms folded once FoldBatchNorm ran), otherwise
  // EmbedAsTrained; the two agree within float rounding.
  torch::Tensor Embed(torch::Tensor x);
  // Embed of ChipsToTensor(chips) (eval mode), its input made straight from the 8-bit chips:
  // each area-average window and the chip's mean from integer sums, then scaled (the same
  // arithmetic up to float rounding, without the 100 x 100 float chips).
  torch::Tensor EmbedChips(const std::vector<cv::Mat>& chips);
  // The arithmetic of training, in any mode: NCHW memory, adaptive_avg_pool2d.
  torch::Tensor EmbedAsTrained(torch::Tensor x);
  torch::Tensor Classify(const torch::Tensor& embedding);  // [B, num_classes]
  const ReidNetConfig& config() const { return config_; }
  // Inference only (eval mode, weights frozen from here on: ChipEmbedder::Load calls it): each
  // batch norm after a convolution (backbone and neck) folded into that convolution's weights
  // and bias, and the ReLU done in place, so Embed and EmbedChips make one pass over each feature
  // map where they made three (the same arithmetic within float rounding; BM_EmbedPerChip,
  // bench/README.md). Training mode, or a call to train() after it, drops the folded copy.
  void FoldBatchNorm();
  // One step of the folded network: a convolution with bias then ReLU, or a 2x2 max-pool.
  struct FoldedStep {
    torch::Tensor weight, bias;  // undefined: max-pool
    int64_t stride = 1, padding = 0;
  };
  void train(bool on = true) override;

 private:
  torch::Tensor ChipMean(const torch::Tensor& x) const;  // [B, 1 or 3, 1, 1]
  torch::Tensor NormaliseByChipMean(const torch::Tensor& x, const torch::Tensor& mean) const;
  // Neck, decoder, head or MLP; the neck folded when `folded` (and FoldBatchNorm ran).
  torch::Tensor Head(torch::Tensor backbone_features, bool folded);
  torch::Tensor Backbone(const torch::Tensor& x);        // folded where FoldBatchNorm ran
  std::vector<FoldedStep> folded_, folded_neck_;
  ReidNetConfig config_;
  torch::nn::Sequential backbone_{nullptr};
  // plain
  torch::nn::Sequential mlp_{nullptr};
  // attention
  torch::nn::Sequential neck_{nullptr};
  torch::Tensor position_, head_queries_;
  torch::nn::Linear qkv_{nullptr}, attn_out_{nullptr}, gate_{nullptr}, ffn1_{nullptr},
      ffn2_{nullptr}, head_proj_{nullptr};
  torch::nn::LayerNorm norm1_{nullptr}, norm2_{nullptr};
  torch::nn::BatchNorm1d bnneck_{nullptr};
  torch::nn::Linear classifier_{nullptr};
};
TORCH_MODULE(ReidNet);

// MODEL.pt: the module's parameters and buffers plus the config, in a torch::serialize archive.
// Written to PATH.tmp and renamed. Load throws InputError naming the file.
void SaveReidNet(ReidNet& net, const std::string& path);
ReidNet LoadReidNet(const std::string& path);

// x [B, C, H, W] float area-averaged to [B, C, out_px, out_px] in channels-last memory: the
// windows and arithmetic of torch::adaptive_avg_pool2d (equal within float rounding), faster than
// it on the CPU and already in the memory format the backbone runs in (BM_EmbedPerChip measures
// the inference path, bench/README.md). No gradient (the inference path).
torch::Tensor AreaAverageChannelsLast(const torch::Tensor& x, int64_t out_px);

// [B, 3, H, W] float tensor from CutChipPixels chips (CV_8UC3, checked).
torch::Tensor ChipsToTensor(const std::vector<cv::Mat>& chips);

}  // namespace skytrack::tracker::learned
