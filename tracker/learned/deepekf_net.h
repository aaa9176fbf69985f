#pragma once
// The DeepEKF network as a libtorch module. INTERNAL: includes <torch/torch.h>; only
// tracker/learned/deepekf_net.cc and learn/deepekf_train.cc include it. Everything else uses
// tracker/learned/deepekf_model.h.
//
//   context CNN    a 64x64 context crop (pixel / 255 - 0.45) / 0.25 -> 3 conv blocks (3x3,
//                  stride 2, batch norm, ReLU: 3->16->32->C) -> 8 x 8 = 64 tokens of C channels
//   encoder        LSTMCell over the tracklet's steps; input: the step features (deepekf_features.h)
//                  and tanh(Linear(embedding_dim -> embedding_proj)) of the chip's embedding.
//                  Padded steps (right of a shorter tracklet) leave the state unchanged.
//   decoder        LSTMCell started from the encoder's final state; per frame j of the horizon
//                  its input is the decoder features and the previous step's output (input
//                  feeding). After each step: scaled dot-product attention of the decoder state
//                  over the encoder's outputs (masked) and over the context tokens, and
//                  out = tanh(Linear([h, a_enc, a_ctx])).
//   heads          from the output at frame dt: latent mean and log variance (n each, log variance
//                  clamped to [-8, 6]) and the box head's mean and log variance (4 each, BoxTarget
//                  units). Both are corrections on the geo EKF prior of frame dt (decoder
//                  features 8-16, deepekf_features.h): the box mean is the prior's box plus the
//                  head's output, the log variance the prior's plus the head's (clamped to
//                  [-10, 6]), so that an untrained head starts from the geo EKF and training
//                  only adds what it misses. Without a prior: the static target's ego-motion
//                  (features 0-3) plus the head, or the head alone when that is unknown too.
//   candidate      one encoder step over the detection's step features from the tracklet's final
//                  state, then one decoder step (j = 0 features, zero input feeding) with
//                  attention over the tracklet's encoder outputs and the detection's own context
//                  tokens -> latent mean and log variance (the same heads).
#include <functional>
#include <string>
#include <vector>

#include <torch/torch.h>

#include "tracker/learned/deepekf_model.h"

namespace skytrack::tracker::learned {

class DeepEkfNetImpl : public torch::nn::Module {
 public:
  explicit DeepEkfNetImpl(const DeepEkfConfig& config);
  const DeepEkfConfig& config() const { return config_; }

  // [B, 3, 64, 64] (already scaled) -> [B, kContextTokens, C].
  torch::Tensor ContextTokens(const torch::Tensor& crops);

  struct Encoded {
    torch::Tensor outputs;  // [B, T, H]
    torch::Tensor mask;     // [B, T] float, 1 for a real step
    torch::Tensor h, c;     // [B, H]
    torch::Tensor keys;     // [B, T, A] attention keys of outputs (EncoderKeys); undefined: computed
  };
  // steps [B, T, kStepFeatures], embeddings [B, T, E], mask [B, T] (1 real, 0 padding, real
  // steps first).
  Encoded Encode(const torch::Tensor& steps, const torch::Tensor& embeddings,
                 const torch::Tensor& mask);
  // The encoder over rows of different lengths without padding (inference): rows sorted by
  // length, longest first, their steps [N, kStepFeatures] and embeddings [N, E] packed time-major
  // (every row's first step, then the second step of every row that has one, ...), active[t]
  // rows at step t (non-increasing, active[0] = B). Returns outputs packed the same way [N, H]
  // and every row's final h, c [B, H] (mask and keys undefined): Encode's on the padded batch
  // within float rounding, without the padded rows' arithmetic.
  Encoded EncodePacked(const torch::Tensor& steps, const torch::Tensor& embeddings,
                       const std::vector<int64_t>& active);

  struct Latent {
    torch::Tensor mean, log_var;          // [B, n]
    torch::Tensor box_mean, box_log_var;  // [B, 4]
  };
  // Decoder over horizon [B, D, kDecoderFeatures]; lengths [B] int64 in [1, D]: the output at
  // frame lengths[b] is the projection. encoded.* and context [B, 64, C] row b belong to row b;
  // context_keys (ContextKeys of context) or undefined: computed. Each row runs its own
  // lengths[b] decoder steps (rows sorted by length, the batch shrinking as rows finish).
  Latent Decode(const Encoded& encoded, const torch::Tensor& context, const torch::Tensor& horizon,
                const torch::Tensor& lengths, const torch::Tensor& context_keys = torch::Tensor());
  // Candidates: encoded rows already gathered per candidate; step [B, kStepFeatures],
  // embedding [B, E], context [B, 64, C], decoder [B, kDecoderFeatures]; context_keys
  // (ContextKeys of context) or undefined: computed.
  Latent EncodeCandidate(const Encoded& encoded, const torch::Tensor& step,
                         const torch::Tensor& embedding, const torch::Tensor& context,
                         const torch::Tensor& decoder,
                         const torch::Tensor& context_keys = torch::Tensor());
  // The attention keys, for inference to compute once per tracklet or detection and gather per
  // pair: of encoder outputs [B, T, H] -> [B, T, A] and of context tokens [B, 64, C] -> [B, 64, A].
  torch::Tensor EncoderKeys(const torch::Tensor& outputs);
  torch::Tensor ContextKeys(const torch::Tensor& context);

  // Inference on rows that share what they attend to (a detection's context tokens read by
  // every pair and leaf that holds it, a tracklet's encoder outputs by every pair of its leaf):
  // one copy of each source and an index per row, instead of a gathered copy per row (megabytes
  // a frame under crowds, docs/experiments.md). Inference only: no autograd through the sources.
  // The same function as Decode / EncodeCandidate on gathered rows, within float rounding
  // (tested).
  struct SharedSource {
    torch::Tensor values;        // [U, L, V], contiguous
    torch::Tensor keys;          // [U, L, A], contiguous
    torch::Tensor mask;          // [U, L] float, contiguous, 1 keep; or undefined: every one kept
    std::vector<int64_t> index;  // per row, in [0, U)
  };
  // h, c [B, H]: the rows' decoder states to start from (the encoder's final states at a
  // horizon's first frame); out [B, H] the output fed to the first step (zeros at the first
  // frame); horizon [B, D, kDecoderFeatures] the frames still to decode, lengths[b] in [1, D] of
  // them, the rows sorted by decreasing length. With h_end / c_end: each row's states after its
  // last step (its output is l.out_end when requested too).
  Latent DecodeShared(const torch::Tensor& h, const torch::Tensor& c, const torch::Tensor& out,
                      const SharedSource& encoder, const SharedSource& context,
                      const torch::Tensor& horizon, const std::vector<int64_t>& lengths,
                      torch::Tensor* h_end = nullptr, torch::Tensor* c_end = nullptr,
                      torch::Tensor* out_end = nullptr);
  // h, c [B, H]: each candidate's tracklet's final encoder state; step, embedding, decoder as
  // EncodeCandidate.
  Latent EncodeCandidateShared(const torch::Tensor& h, const torch::Tensor& c,
                               const SharedSource& encoder, const torch::Tensor& step,
                               const torch::Tensor& embedding, const SharedSource& context,
                               const torch::Tensor& decoder);

 private:
  torch::Tensor EncoderInput(const torch::Tensor& steps, const torch::Tensor& embeddings);
  // One decoder step: returns the new output; updates h, c.
  torch::Tensor DecoderStep(const torch::Tensor& input, torch::Tensor& h, torch::Tensor& c,
                            const Encoded& encoded, const torch::Tensor& encoder_keys,
                            const torch::Tensor& context, const torch::Tensor& context_keys);
  // The same with the attention over the encoder outputs and over the context given as
  // functions of the query [n, A] -> [n, V].
  using AttendFn = std::function<torch::Tensor(const torch::Tensor& query)>;
  torch::Tensor DecoderStepWith(const torch::Tensor& input, torch::Tensor& h, torch::Tensor& c,
                                const AttendFn& attend_encoder, const AttendFn& attend_context);
  // The decoder over rows sorted by decreasing length: at step j the first active[j] rows decode
  // frame j of horizon from (h, c, out); attend_* get the query and that row count. Returns each
  // row's last output in sorted order (undefined when no row decodes a step) and, when asked,
  // its last h and c.
  using AttendRowsFn = std::function<torch::Tensor(const torch::Tensor& query, int64_t rows)>;
  torch::Tensor DecodeSorted(torch::Tensor h, torch::Tensor c, torch::Tensor out,
                             const torch::Tensor& horizon, const std::vector<int64_t>& active,
                             const AttendRowsFn& attend_encoder, const AttendRowsFn& attend_context,
                             torch::Tensor* h_end, torch::Tensor* c_end);
  // The projection's heads from each row's final decoder output and final horizon features
  // last [B, kDecoderFeatures]: the box as a residual on the geo EKF prior (Decode).
  Latent ProjectionHeads(const torch::Tensor& out, const torch::Tensor& last);
  // The heads of decoder outputs; box_log_var_prior [B, 4] (or undefined: none) is added to the
  // box head's log variance before its clamp.
  Latent Heads(const torch::Tensor& out, const torch::Tensor& box_log_var_prior = torch::Tensor());

  DeepEkfConfig config_;
  torch::nn::Sequential context_cnn_{nullptr};
  torch::nn::Linear embedding_proj_{nullptr};
  torch::nn::LSTMCell encoder_{nullptr}, decoder_{nullptr};
  torch::nn::Linear query_enc_{nullptr}, key_enc_{nullptr}, query_ctx_{nullptr},
      key_ctx_{nullptr}, combine_{nullptr};
  torch::nn::Linear latent_mean_{nullptr}, latent_log_var_{nullptr}, box_mean_{nullptr},
      box_log_var_{nullptr};
};
TORCH_MODULE(DeepEkfNet);

// MODEL.pt: parameters, buffers and the config in a torch::serialize archive (format
// "skytrack-deepekf-3"), written to PATH.tmp and renamed. Load throws InputError naming the file.
void SaveDeepEkfNet(DeepEkfNet& net, const std::string& path);
DeepEkfNet LoadDeepEkfNet(const std::string& path);

// [B, 3, 64, 64] float from context crops (CV_8UC3 kContextSizePx square, checked), scaled
// (pixel / 255 - 0.45) / 0.25. `memory` ChannelsLast gives the same values in [B][y][x][c]
// memory (the crops' own order): inference (DeepEkfModel::ContextFeatures) feeds the context
// CNN that way, where libtorch's oneDNN convolution of 3 input channels is faster; training
// keeps the contiguous layout, so its numerics stay (docs/experiments.md, "The context CNN in
// chunks").
torch::Tensor ContextsToTensor(const std::vector<cv::Mat>& crops,
                               torch::MemoryFormat memory = torch::MemoryFormat::Contiguous);

// Gaussian log-likelihood of the residual of two latent Gaussians, per row: [B].
torch::Tensor LatentLogLikelihood(const DeepEkfNetImpl::Latent& a, const DeepEkfNetImpl::Latent& b);

}  // namespace skytrack::tracker::learned
