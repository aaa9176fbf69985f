// The DeepEKF torch translation unit: the network, its file format and the torch-free front of
// tracker/learned/deepekf_model.h.
#include "tracker/learned/deepekf_net.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <filesystem>
#include <map>
#include <numeric>
#include <stdexcept>
#include <vector>

#include "core/error.h"
#include "tracker/learned/embedder.h"
#include "tracker/observation.h"

namespace skytrack::tracker::learned {
namespace {

namespace nn = torch::nn;
constexpr const char* kFormat = "skytrack-deepekf-3";
constexpr float kInputMean = 0.45f, kInputSd = 0.25f;
constexpr double kLog2Pi = 1.8378770664093453;
constexpr size_t kContextChunk = 8;  // context crops a forward pass of inference maps at most

void AddConvBlock(nn::Sequential& seq, int64_t in, int64_t out) {
  seq->push_back(nn::Conv2d(nn::Conv2dOptions(in, out, 3).stride(2).padding(1).bias(false)));
  seq->push_back(nn::BatchNorm2d(out));
  seq->push_back(nn::ReLU());
}

// Scaled dot-product attention of q [B, A] over keys [B, L, A] with values [B, L, V]; mask
// [B, L] (1 keep) or undefined.
torch::Tensor Attend(const torch::Tensor& q, const torch::Tensor& keys, const torch::Tensor& values,
                     const torch::Tensor& mask) {
  torch::Tensor scores = torch::bmm(keys, q.unsqueeze(2)).squeeze(2) / std::sqrt(double(q.size(1)));
  if (mask.defined()) scores = scores.masked_fill(mask <= 0.5, -1e9);
  const torch::Tensor w = torch::softmax(scores, 1);
  return torch::bmm(w.unsqueeze(1), values).squeeze(1);
}

// a . b over n floats, in eight independent sums (so that the compiler vectorises it).
inline float Dot(const float* a, const float* b, int64_t n) {
  float acc[8] = {0, 0, 0, 0, 0, 0, 0, 0};
  int64_t i = 0;
  for (; i + 8 <= n; i += 8)
    for (int k = 0; k < 8; ++k) acc[k] += a[i + k] * b[i + k];
  float sum = ((acc[0] + acc[1]) + (acc[2] + acc[3])) + ((acc[4] + acc[5]) + (acc[6] + acc[7]));
  for (; i < n; ++i) sum += a[i] * b[i];
  return sum;
}

// Attend for rows that read shared sources by index: row r of q [n, A] attends over source
// index[r]'s keys and values, as Attend does over its own gathered copy.
torch::Tensor AttendShared(const torch::Tensor& q_in, const DeepEkfNetImpl::SharedSource& s) {
  if (torch::GradMode::is_enabled())
    throw std::logic_error("DeepEKF: shared attention sources are for inference only");
  const torch::Tensor q = q_in.contiguous();
  const int64_t n = q.size(0), A = q.size(1), U = s.keys.size(0), L = s.keys.size(1),
                V = s.values.size(2);
  if (!s.keys.is_contiguous() || !s.values.is_contiguous() || s.keys.size(2) != A ||
      s.values.size(0) != U || s.values.size(1) != L || int64_t(s.index.size()) < n ||
      (s.mask.defined() && (!s.mask.is_contiguous() || s.mask.size(0) != U || s.mask.size(1) != L)))
    throw std::invalid_argument("DeepEKF: shared attention sources of unexpected shape");
  torch::Tensor out = torch::zeros({n, V});
  const float *pq = q.data_ptr<float>(), *pk = s.keys.data_ptr<float>(),
              *pv = s.values.data_ptr<float>(),
              *pm = s.mask.defined() ? s.mask.data_ptr<float>() : nullptr;
  float* po = out.data_ptr<float>();
  const float root = float(std::sqrt(double(A)));
  std::vector<float> w(static_cast<size_t>(L));
  for (int64_t r = 0; r < n; ++r) {
    const int64_t u = s.index[size_t(r)];
    if (u < 0 || u >= U) throw std::invalid_argument("DeepEKF: a shared source index is out of range");
    const float* k = pk + u * L * A;
    float top = -std::numeric_limits<float>::infinity();
    for (int64_t l = 0; l < L; ++l) {
      float x = Dot(pq + r * A, k + l * A, A) / root;
      if (pm && pm[u * L + l] <= 0.5f) x = -1e9f;
      w[size_t(l)] = x;
      top = std::max(top, x);
    }
    float sum = 0;
    for (int64_t l = 0; l < L; ++l) sum += (w[size_t(l)] = std::exp(w[size_t(l)] - top));
    const float inv = 1.0f / sum;
    float* o = po + r * V;
    const float* v = pv + u * L * V;
    for (int64_t l = 0; l < L; ++l) {
      const float wl = w[size_t(l)] * inv;
      if (wl == 0.0f) continue;
      for (int64_t d = 0; d < V; ++d) o[d] += wl * v[l * V + d];
    }
  }
  return out;
}

}  // namespace

DeepEkfNetImpl::DeepEkfNetImpl(const DeepEkfConfig& c) : config_(c) {
  if (c.hidden < 1 || c.latent < 1 || c.embedding_dim < 1 || c.embedding_proj < 1 ||
      c.context_channels < 1 || c.max_steps < 1 || c.max_horizon < 1)
    throw std::invalid_argument("DeepEkfNet: every size must be positive");
  const int64_t H = c.hidden, A = c.hidden, C = c.context_channels;
  nn::Sequential cnn;
  AddConvBlock(cnn, 3, 16);
  AddConvBlock(cnn, 16, 32);
  AddConvBlock(cnn, 32, C);
  context_cnn_ = register_module("context_cnn", cnn);
  embedding_proj_ = register_module("embedding_proj", nn::Linear(c.embedding_dim, c.embedding_proj));
  encoder_ = register_module("encoder", nn::LSTMCell(kStepFeatures + c.embedding_proj, H));
  decoder_ = register_module("decoder", nn::LSTMCell(kDecoderFeatures + H, H));
  query_enc_ = register_module("query_enc", nn::Linear(H, A));
  key_enc_ = register_module("key_enc", nn::Linear(H, A));
  query_ctx_ = register_module("query_ctx", nn::Linear(H, A));
  key_ctx_ = register_module("key_ctx", nn::Linear(C, A));
  combine_ = register_module("combine", nn::Linear(H + H + C, H));
  latent_mean_ = register_module("latent_mean", nn::Linear(H, c.latent));
  latent_log_var_ = register_module("latent_log_var", nn::Linear(H, c.latent));
  box_mean_ = register_module("box_mean", nn::Linear(H, 4));
  box_log_var_ = register_module("box_log_var", nn::Linear(H, 4));
}

torch::Tensor DeepEkfNetImpl::ContextTokens(const torch::Tensor& crops) {
  const torch::Tensor map = context_cnn_->forward(crops);  // [B, C, 8, 8]
  return map.flatten(2).transpose(1, 2).contiguous();     // [B, 64, C]
}

torch::Tensor DeepEkfNetImpl::EncoderInput(const torch::Tensor& steps,
                                           const torch::Tensor& embeddings) {
  return torch::cat({steps, torch::tanh(embedding_proj_->forward(embeddings))}, -1);
}

DeepEkfNetImpl::Encoded DeepEkfNetImpl::Encode(const torch::Tensor& steps,
                                               const torch::Tensor& embeddings,
                                               const torch::Tensor& mask) {
  const int64_t B = steps.size(0), T = steps.size(1), H = config_.hidden;
  const torch::Tensor x = EncoderInput(steps, embeddings);
  torch::Tensor h = torch::zeros({B, H}), c = torch::zeros({B, H});
  std::vector<torch::Tensor> outs;
  outs.reserve(size_t(T));
  for (int64_t t = 0; t < T; ++t) {
    auto [h1, c1] = encoder_->forward(x.select(1, t), std::make_tuple(h, c));
    const torch::Tensor m = mask.select(1, t).unsqueeze(1);
    h = m * h1 + (1 - m) * h;
    c = m * c1 + (1 - m) * c;
    outs.push_back(h1 * m);
  }
  return {torch::stack(outs, 1), mask, h, c, torch::Tensor()};
}

DeepEkfNetImpl::Encoded DeepEkfNetImpl::EncodePacked(const torch::Tensor& steps,
                                                     const torch::Tensor& embeddings,
                                                     const std::vector<int64_t>& active) {
  if (active.empty()) throw std::invalid_argument("DeepEkfNet::EncodePacked: no steps");
  const int64_t N = steps.size(0), B = active[0], H = config_.hidden;
  const torch::Tensor x = EncoderInput(steps, embeddings);  // [N, kStepFeatures + proj]
  torch::Tensor h = torch::zeros({B, H}), c = torch::zeros({B, H}), outs = torch::empty({N, H});
  int64_t at = 0;
  for (const int64_t a : active) {
    if (a < 1 || a > B || at + a > N) throw std::invalid_argument("DeepEkfNet::EncodePacked: bad active counts");
    torch::Tensor hp = h.narrow(0, 0, a), cp = c.narrow(0, 0, a);
    auto [h1, c1] = encoder_->forward(x.narrow(0, at, a), std::make_tuple(hp, cp));
    hp.copy_(h1);
    cp.copy_(c1);
    outs.narrow(0, at, a).copy_(h1);
    at += a;
  }
  if (at != N) throw std::invalid_argument("DeepEkfNet::EncodePacked: active counts do not cover the steps");
  return {outs, torch::Tensor(), h, c, torch::Tensor()};
}

torch::Tensor DeepEkfNetImpl::EncoderKeys(const torch::Tensor& outputs) {
  return key_enc_->forward(outputs);
}

torch::Tensor DeepEkfNetImpl::ContextKeys(const torch::Tensor& context) {
  return key_ctx_->forward(context);
}

torch::Tensor DeepEkfNetImpl::DecoderStep(const torch::Tensor& input, torch::Tensor& h,
                                          torch::Tensor& c, const Encoded& e,
                                          const torch::Tensor& encoder_keys,
                                          const torch::Tensor& context,
                                          const torch::Tensor& context_keys) {
  return DecoderStepWith(
      input, h, c, [&](const torch::Tensor& q) { return Attend(q, encoder_keys, e.outputs, e.mask); },
      [&](const torch::Tensor& q) { return Attend(q, context_keys, context, torch::Tensor()); });
}

torch::Tensor DeepEkfNetImpl::DecoderStepWith(const torch::Tensor& input, torch::Tensor& h,
                                              torch::Tensor& c, const AttendFn& attend_encoder,
                                              const AttendFn& attend_context) {
  auto [h1, c1] = decoder_->forward(input, std::make_tuple(h, c));
  h = h1;
  c = c1;
  const torch::Tensor a_enc = attend_encoder(query_enc_->forward(h));
  const torch::Tensor a_ctx = attend_context(query_ctx_->forward(h));
  return torch::tanh(combine_->forward(torch::cat({h, a_enc, a_ctx}, 1)));
}

DeepEkfNetImpl::Latent DeepEkfNetImpl::Heads(const torch::Tensor& out,
                                             const torch::Tensor& box_log_var_prior) {
  torch::Tensor box_log_var = box_log_var_->forward(out);
  if (box_log_var_prior.defined()) box_log_var = box_log_var + box_log_var_prior;
  return {latent_mean_->forward(out), torch::clamp(latent_log_var_->forward(out), -8.0, 6.0),
          box_mean_->forward(out), torch::clamp(box_log_var, -10.0, 6.0)};
}

DeepEkfNetImpl::Latent DeepEkfNetImpl::Decode(const Encoded& e, const torch::Tensor& context,
                                              const torch::Tensor& horizon,
                                              const torch::Tensor& lengths,
                                              const torch::Tensor& context_keys) {
  const int64_t B = horizon.size(0), D = horizon.size(1), H = config_.hidden;
  // Rows by decreasing length (stable), so that the rows still decoding at step j are a prefix:
  // each row runs its own lengths[b] steps, not the batch's longest (one track coasting 30 frames
  // no longer makes every other row of the frame decode 30 steps). Rows are independent, so
  // this is the same function as decoding every row D steps and picking step lengths[b].
  const torch::Tensor len_cpu = lengths.to(torch::kCPU).to(torch::kInt64).contiguous();
  std::vector<int64_t> order(static_cast<size_t>(B));
  std::iota(order.begin(), order.end(), int64_t{0});
  const int64_t* len = len_cpu.data_ptr<int64_t>();
  std::stable_sort(order.begin(), order.end(), [&](int64_t a, int64_t b) { return len[a] > len[b]; });
  std::vector<int64_t> inverse(static_cast<size_t>(B));
  for (int64_t r = 0; r < B; ++r) inverse[size_t(order[size_t(r)])] = r;
  const torch::Tensor perm = torch::tensor(order, torch::kInt64);
  const torch::Tensor enc_keys_all = e.keys.defined() ? e.keys : EncoderKeys(e.outputs);
  const Encoded es{e.outputs.index_select(0, perm), e.mask.index_select(0, perm),
                   e.h.index_select(0, perm), e.c.index_select(0, perm),
                   enc_keys_all.index_select(0, perm)};
  const torch::Tensor ctx_s = context.index_select(0, perm);
  const torch::Tensor ctx_keys_s =
      context_keys.defined() ? context_keys.index_select(0, perm) : ContextKeys(ctx_s);
  const torch::Tensor horizon_s = horizon.index_select(0, perm);
  // active[j]: rows with length > j (a prefix of the sorted rows).
  std::vector<int64_t> active(static_cast<size_t>(D) + 1, 0);
  for (int64_t r = 0; r < B; ++r) {
    const int64_t l = std::min<int64_t>(std::max<int64_t>(len[order[size_t(r)]], 0), D);
    for (int64_t j = 0; j < l; ++j) ++active[size_t(j)];
  }
  torch::Tensor result_s = DecodeSorted(
      es.h, es.c, torch::zeros({B, H}), horizon_s, active,
      [&](const torch::Tensor& q, int64_t n) {
        return Attend(q, es.keys.narrow(0, 0, n), es.outputs.narrow(0, 0, n), es.mask.narrow(0, 0, n));
      },
      [&](const torch::Tensor& q, int64_t n) {
        return Attend(q, ctx_keys_s.narrow(0, 0, n), ctx_s.narrow(0, 0, n), torch::Tensor());
      },
      nullptr, nullptr);
  if (!result_s.defined()) result_s = torch::zeros({B, H});
  if (result_s.size(0) < B)  // rows of length 0 (not a valid input): zeros, as before
    result_s = torch::cat({result_s, torch::zeros({B - result_s.size(0), H})}, 0);
  const torch::Tensor result = result_s.index_select(0, torch::tensor(inverse, torch::kInt64));
  const torch::Tensor last = horizon.gather(
      1, (lengths - 1).view({B, 1, 1}).expand({B, 1, kDecoderFeatures})).squeeze(1);  // [B, Fd]
  return ProjectionHeads(result, last);
}

torch::Tensor DeepEkfNetImpl::DecodeSorted(torch::Tensor h, torch::Tensor c, torch::Tensor out,
                                           const torch::Tensor& horizon,
                                           const std::vector<int64_t>& active,
                                           const AttendRowsFn& attend_encoder,
                                           const AttendRowsFn& attend_context,
                                           torch::Tensor* h_end, torch::Tensor* c_end) {
  const int64_t D = horizon.size(1);
  // Rows ending at step j: [active[j+1], active[j]).
  std::vector<torch::Tensor> finished, finished_h, finished_c;
  for (int64_t j = 0; j < D && active[size_t(j)] > 0; ++j) {
    const int64_t n = active[size_t(j)];
    h = h.narrow(0, 0, n);
    c = c.narrow(0, 0, n);
    out = DecoderStepWith(
        torch::cat({horizon.select(1, j).narrow(0, 0, n), out.narrow(0, 0, n)}, 1), h, c,
        [&](const torch::Tensor& q) { return attend_encoder(q, n); },
        [&](const torch::Tensor& q) { return attend_context(q, n); });
    const int64_t next = active[size_t(j) + 1];
    if (n > next) {
      finished.push_back(out.narrow(0, next, n - next));
      if (h_end) finished_h.push_back(h.narrow(0, next, n - next));
      if (c_end) finished_c.push_back(c.narrow(0, next, n - next));
    }
  }
  if (finished.empty()) return torch::Tensor();
  // Sorted order is longest first: the rows that finished last come first.
  std::reverse(finished.begin(), finished.end());
  std::reverse(finished_h.begin(), finished_h.end());
  std::reverse(finished_c.begin(), finished_c.end());
  if (h_end) *h_end = torch::cat(finished_h, 0);
  if (c_end) *c_end = torch::cat(finished_c, 0);
  return torch::cat(finished, 0);
}

DeepEkfNetImpl::Latent DeepEkfNetImpl::ProjectionHeads(const torch::Tensor& result,
                                                       const torch::Tensor& last) {
  // The box head predicts a residual on the geo EKF prior of frame dt (decoder features 8-11,
  // known: 12) and a correction of its log variance (2 x the log standard deviations 13-16);
  // without a prior, on the static target's point (0-3: the camera's motion alone), or on zero
  // when that is unknown too.
  const torch::Tensor known = last.select(1, 12).unsqueeze(1);
  const torch::Tensor ego = last.narrow(1, 0, 4);
  const torch::Tensor ego_known = ego.select(1, 3).unsqueeze(1);
  const torch::Tensor du = ego.select(1, 0), dv = ego.select(1, 1), ls = ego.select(1, 2);
  const torch::Tensor static_point =
      torch::stack({du, dv + 0.5 - 0.5 * torch::exp(ls), ls, ls}, 1) * ego_known;
  const torch::Tensor prior = known * last.narrow(1, 8, 4) + (1 - known) * static_point;
  Latent l = Heads(result, known * 2.0 * last.narrow(1, 13, 4));
  l.box_mean = l.box_mean + prior;
  return l;
}

DeepEkfNetImpl::Latent DeepEkfNetImpl::EncodeCandidate(const Encoded& e, const torch::Tensor& step,
                                                       const torch::Tensor& embedding,
                                                       const torch::Tensor& context,
                                                       const torch::Tensor& decoder,
                                                       const torch::Tensor& context_keys) {
  const int64_t B = step.size(0), H = config_.hidden;
  auto [h1, c1] = encoder_->forward(EncoderInput(step, embedding), std::make_tuple(e.h, e.c));
  torch::Tensor h = h1, c = c1;
  const torch::Tensor out = DecoderStep(
      torch::cat({decoder, torch::zeros({B, H})}, 1), h, c, e,
      e.keys.defined() ? e.keys : EncoderKeys(e.outputs), context,
      context_keys.defined() ? context_keys : ContextKeys(context));
  return Heads(out);
}

DeepEkfNetImpl::Latent DeepEkfNetImpl::DecodeShared(const torch::Tensor& h0, const torch::Tensor& c0,
                                                    const torch::Tensor& out0,
                                                    const SharedSource& encoder,
                                                    const SharedSource& context,
                                                    const torch::Tensor& horizon,
                                                    const std::vector<int64_t>& lengths,
                                                    torch::Tensor* h_end, torch::Tensor* c_end,
                                                    torch::Tensor* out_end) {
  const int64_t B = horizon.size(0), D = horizon.size(1);
  if (int64_t(lengths.size()) != B || int64_t(encoder.index.size()) != B ||
      int64_t(context.index.size()) != B)
    throw std::invalid_argument("DeepEKF: DecodeShared needs a length and an index per row");
  std::vector<int64_t> active(static_cast<size_t>(D) + 1, 0);  // rows with length > j
  for (int64_t b = 0; b < B; ++b) {
    const int64_t l = lengths[size_t(b)];
    if (l < 1 || l > D || (b > 0 && l > lengths[size_t(b) - 1]))
      throw std::invalid_argument("DeepEKF: DecodeShared needs lengths in [1, D], decreasing");
    for (int64_t j = 0; j < l; ++j) ++active[size_t(j)];
  }
  const torch::Tensor result = DecodeSorted(
      h0, c0, out0, horizon, active,
      [&](const torch::Tensor& q, int64_t) { return AttendShared(q, encoder); },
      [&](const torch::Tensor& q, int64_t) { return AttendShared(q, context); }, h_end, c_end);
  if (out_end) *out_end = result;
  std::vector<int64_t> last_step(lengths);
  for (int64_t& l : last_step) --l;
  const torch::Tensor last =
      horizon
          .gather(1, torch::tensor(last_step, torch::kInt64).view({B, 1, 1}).expand({B, 1, kDecoderFeatures}))
          .squeeze(1);
  return ProjectionHeads(result, last);
}

DeepEkfNetImpl::Latent DeepEkfNetImpl::EncodeCandidateShared(
    const torch::Tensor& h0, const torch::Tensor& c0, const SharedSource& encoder,
    const torch::Tensor& step, const torch::Tensor& embedding, const SharedSource& context,
    const torch::Tensor& decoder) {
  const int64_t B = step.size(0), H = config_.hidden;
  auto [h1, c1] = encoder_->forward(EncoderInput(step, embedding), std::make_tuple(h0, c0));
  torch::Tensor h = h1, c = c1;
  const torch::Tensor out = DecoderStepWith(
      torch::cat({decoder, torch::zeros({B, H})}, 1), h, c,
      [&](const torch::Tensor& q) { return AttendShared(q, encoder); },
      [&](const torch::Tensor& q) { return AttendShared(q, context); });
  return Heads(out);
}

torch::Tensor LatentLogLikelihood(const DeepEkfNetImpl::Latent& a, const DeepEkfNetImpl::Latent& b) {
  const torch::Tensor var = torch::exp(a.log_var) + torch::exp(b.log_var);
  const torch::Tensor r = a.mean - b.mean;
  return -0.5 * (r * r / var + torch::log(var) + kLog2Pi).sum(1);
}

void SaveDeepEkfNet(DeepEkfNet& net, const std::string& path) {
  torch::serialize::OutputArchive archive;
  const DeepEkfConfig& c = net->config();
  archive.write("skytrack_format", torch::IValue(std::string(kFormat)));
  archive.write("skytrack_hidden", torch::IValue(int64_t{c.hidden}));
  archive.write("skytrack_latent", torch::IValue(int64_t{c.latent}));
  archive.write("skytrack_embedding_dim", torch::IValue(int64_t{c.embedding_dim}));
  archive.write("skytrack_embedding_proj", torch::IValue(int64_t{c.embedding_proj}));
  archive.write("skytrack_context_channels", torch::IValue(int64_t{c.context_channels}));
  archive.write("skytrack_max_steps", torch::IValue(int64_t{c.max_steps}));
  archive.write("skytrack_max_horizon", torch::IValue(int64_t{c.max_horizon}));
  net->save(archive);
  const std::string tmp = path + ".tmp";
  archive.save_to(tmp);
  std::filesystem::rename(tmp, path);
}

DeepEkfNet LoadDeepEkfNet(const std::string& path) {
  if (!std::filesystem::is_regular_file(path))
    throw InputError(path, "model file not found (expected a MODEL.pt written by skytrack train deepekf)");
  try {
    torch::serialize::InputArchive archive;
    archive.load_from(path);
    torch::IValue v;
    if (!archive.try_read("skytrack_format", v) || !v.isString())
      throw InputError(path, "not a skytrack DeepEKF model (no skytrack_format '" +
                                 std::string(kFormat) + "')");
    if (v.toStringRef() == "skytrack-deepekf-2")
      throw InputError(path, "skytrack_format: skytrack-deepekf-2: a DeepEKF model from before "
                             "the geo EKF prior (its decoder reads 12 features, this one " +
                                 std::to_string(kDecoderFeatures) +
                                 "); retrain it with skytrack train deepekf");
    if (v.toStringRef() != kFormat)
      throw InputError(path, "skytrack_format: " + v.toStringRef() + ": must be '" +
                                 std::string(kFormat) + "'");
    DeepEkfConfig c;
    auto read_int = [&](const char* key, int* out) {
      archive.read(key, v);
      *out = static_cast<int>(v.toInt());
    };
    read_int("skytrack_hidden", &c.hidden);
    read_int("skytrack_latent", &c.latent);
    read_int("skytrack_embedding_dim", &c.embedding_dim);
    read_int("skytrack_embedding_proj", &c.embedding_proj);
    read_int("skytrack_context_channels", &c.context_channels);
    read_int("skytrack_max_steps", &c.max_steps);
    read_int("skytrack_max_horizon", &c.max_horizon);
    DeepEkfNet net(c);
    net->load(archive);
    return net;
  } catch (const InputError&) {
    throw;
  } catch (const std::exception& e) {
    std::string what = e.what();
    what = what.substr(0, what.find('\n'));
    throw InputError(path, "cannot read the model: " + what);
  }
}

torch::Tensor ContextsToTensor(const std::vector<cv::Mat>& crops, torch::MemoryFormat memory) {
  const int64_t n = static_cast<int64_t>(crops.size()), s = kContextSizePx;
  const bool channels_last = memory == torch::MemoryFormat::ChannelsLast;
  if (!channels_last && memory != torch::MemoryFormat::Contiguous)
    throw std::invalid_argument("ContextsToTensor: memory must be Contiguous or ChannelsLast");
  torch::Tensor out = torch::empty({n, 3, s, s}, torch::TensorOptions(torch::kFloat32).memory_format(memory));
  float* dst = out.data_ptr<float>();
  constexpr float kScale = 1.0f / (255.0f * kInputSd), kShift = -kInputMean / kInputSd;
  for (int64_t i = 0; i < n; ++i) {
    const cv::Mat& m = crops[size_t(i)];
    if (m.empty()) {  // no crop: the mean grey (zeros after scaling)
      std::memset(dst + i * 3 * s * s, 0, sizeof(float) * size_t(3 * s * s));
      continue;
    }
    if (m.type() != CV_8UC3 || m.rows != s || m.cols != s)
      throw std::invalid_argument("DeepEKF: a context crop is not CV_8UC3 kContextSizePx square");
    for (int y = 0; y < s; ++y) {
      const uchar* row = m.ptr<uchar>(y);
      if (channels_last) {
        float* o = dst + (i * s + y) * s * 3;
        for (int k = 0; k < 3 * s; ++k) o[k] = float(row[k]) * kScale + kShift;
        continue;
      }
      for (int x = 0; x < s; ++x)
        for (int ch = 0; ch < 3; ++ch)
          dst[((i * 3 + ch) * s + y) * s + x] = float(row[x * 3 + ch]) * kScale + kShift;
    }
  }
  return out;
}

// ---------------------------------------------------------------------------------------------
// The torch-free front.

double LatentLogLikelihood(const LatentGaussian& a, const LatentGaussian& b) {
  double ll = 0;
  const size_t n = std::min(a.mean.size(), b.mean.size());
  for (size_t i = 0; i < n; ++i) {
    const double var = std::exp(double(a.log_var[i])) + std::exp(double(b.log_var[i]));
    const double r = double(a.mean[i]) - double(b.mean[i]);
    ll += -0.5 * (r * r / var + std::log(var) + kLog2Pi);
  }
  return ll;
}

double BoxCentreLogLikelihood(const LatentGaussian& projection,
                              const std::array<float, 4>& box_target) {
  constexpr double kNone = std::numeric_limits<double>::infinity();
  return BoxCentreLogLikelihood(projection, box_target, {kNone, kNone});
}

double BoxCentreLogLikelihood(const LatentGaussian& projection,
                              const std::array<float, 4>& box_target,
                              const std::array<double, 2>& max_log_var) {
  double ll = 0;
  for (size_t i = 0; i < 2; ++i) {
    const double var = std::exp(std::min(double(projection.box_log_var[i]), max_log_var[i]));
    const double r = double(box_target[i]) - double(projection.box_mean[i]);
    ll += -0.5 * (r * r / var + std::log(var) + kLog2Pi);
  }
  return ll;
}

double DeepEkfLogLikelihood(const LatentGaussian& candidate, const LatentGaussian& projection,
                            const std::array<float, 4>& box_target) {
  return LatentLogLikelihood(candidate, projection) + BoxCentreLogLikelihood(projection, box_target);
}

struct DeepEkfModel::Impl {
  DeepEkfNet net{nullptr};
  int parameters = 0;
};

DeepEkfModel::DeepEkfModel(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
DeepEkfModel::~DeepEkfModel() = default;

std::unique_ptr<DeepEkfModel> DeepEkfModel::Load(const std::string& model_path, int threads) {
  if (threads < 1) throw std::invalid_argument("DeepEkfModel: threads must be >= 1");
  KeepAllocatorBuffers();
  torch::set_num_threads(threads);
  auto impl = std::make_unique<Impl>();
  impl->net = LoadDeepEkfNet(model_path);
  impl->net->eval();
  for (const auto& p : impl->net->parameters()) impl->parameters += static_cast<int>(p.numel());
  return std::unique_ptr<DeepEkfModel>(new DeepEkfModel(std::move(impl)));
}

void DeepEkfModel::WriteUntrained(const std::string& model_path, const DeepEkfConfig& config,
                                  uint64_t seed) {
  torch::manual_seed(seed);
  DeepEkfNet net(config);
  SaveDeepEkfNet(net, model_path);
}

const DeepEkfConfig& DeepEkfModel::config() const { return impl_->net->config(); }
int DeepEkfModel::parameters() const { return impl_->parameters; }

namespace {

// [B, len] tensor of rows (null rows: zeros).
torch::Tensor RowsTensor(const std::vector<const std::vector<float>*>& rows, int64_t len) {
  torch::Tensor t = torch::zeros({int64_t(rows.size()), len});
  float* d = t.data_ptr<float>();
  for (size_t i = 0; i < rows.size(); ++i) {
    if (!rows[i]) continue;
    if (int64_t(rows[i]->size()) != len)
      throw std::invalid_argument("DeepEKF: a feature row has the wrong length");
    std::memcpy(d + int64_t(i) * len, rows[i]->data(), sizeof(float) * size_t(len));
  }
  return t;
}

// Encoded rows from encodings (padded to the longest). Filled through raw pointers: indexing a
// tensor per row costs a dispatch each (microseconds), more than the copy itself.
DeepEkfNetImpl::Encoded Gather(const std::vector<const TrackletEncoding*>& enc, int64_t H) {
  const int64_t B = int64_t(enc.size());
  int64_t T = 1;
  for (const TrackletEncoding* e : enc) T = std::max<int64_t>(T, e->steps);
  torch::Tensor outputs = torch::zeros({B, T, H}), mask = torch::zeros({B, T});
  torch::Tensor h = torch::empty({B, H}), c = torch::empty({B, H});
  float *po = outputs.data_ptr<float>(), *pm = mask.data_ptr<float>(), *ph = h.data_ptr<float>(),
        *pc = c.data_ptr<float>();
  for (int64_t b = 0; b < B; ++b) {
    const TrackletEncoding& e = *enc[size_t(b)];
    if (int64_t(e.h.size()) != H || int64_t(e.c.size()) != H ||
        int64_t(e.outputs.size()) != int64_t(e.steps) * H || e.steps > T)
      throw std::invalid_argument("DeepEKF: an encoding has the wrong size");
    std::memcpy(ph + b * H, e.h.data(), sizeof(float) * size_t(H));
    std::memcpy(pc + b * H, e.c.data(), sizeof(float) * size_t(H));
    std::memcpy(po + b * T * H, e.outputs.data(), sizeof(float) * e.outputs.size());
    std::fill(pm + b * T, pm + b * T + e.steps, 1.0f);
  }
  return {outputs, mask, h, c, torch::Tensor()};
}

// The rows of a batch's heads, read through raw pointers of contiguous copies (see Gather).
std::vector<LatentGaussian> RowsOf(const DeepEkfNetImpl::Latent& l) {
  const torch::Tensor mean = l.mean.contiguous(), log_var = l.log_var.contiguous(),
                      box_mean = l.box_mean.contiguous(), box_log_var = l.box_log_var.contiguous();
  const int64_t B = mean.size(0), n = mean.size(1);
  if (box_mean.size(1) != 4 || box_log_var.size(1) != 4 || log_var.size(1) != n)
    throw std::invalid_argument("DeepEKF: heads of unexpected sizes");
  const float *pm = mean.data_ptr<float>(), *pv = log_var.data_ptr<float>(),
              *pbm = box_mean.data_ptr<float>(), *pbv = box_log_var.data_ptr<float>();
  std::vector<LatentGaussian> out(static_cast<size_t>(B));
  for (int64_t b = 0; b < B; ++b) {
    LatentGaussian& g = out[size_t(b)];
    g.mean.assign(pm + b * n, pm + (b + 1) * n);
    g.log_var.assign(pv + b * n, pv + (b + 1) * n);
    for (int i = 0; i < 4; ++i) {
      g.box_mean[size_t(i)] = pbm[b * 4 + i];
      g.box_log_var[size_t(i)] = pbv[b * 4 + i];
    }
  }
  return out;
}

}  // namespace

namespace {

// Each row of t (its first dimension) appended to *out as its own vector of floats.
void AppendRows(const torch::Tensor& t_in, std::vector<std::shared_ptr<const std::vector<float>>>* out) {
  const torch::Tensor t = t_in.contiguous();
  const int64_t n = t.numel() / std::max<int64_t>(1, t.size(0));
  const float* p = t.data_ptr<float>();
  for (int64_t k = 0; k < t.size(0); ++k)
    out->push_back(std::make_shared<const std::vector<float>>(p + k * n, p + (k + 1) * n));
}

// Encode's input rule: every tracklet has steps, one embedding (or null) per step, each of the
// model's length; std::invalid_argument otherwise.
void CheckTracklets(const std::vector<TrackletInput>& tracklets, int64_t embedding_dim) {
  for (const TrackletInput& t : tracklets) {
    if (t.steps.empty() || t.embeddings.size() != t.steps.size())
      throw std::invalid_argument("DeepEkfModel::Encode: a tracklet without steps or embeddings");
    for (const auto& e : t.embeddings)
      if (e && int64_t(e->size()) != embedding_dim)
        throw std::invalid_argument("DeepEkfModel::Encode: embedding length differs from the model's");
  }
}

}  // namespace

std::vector<std::shared_ptr<const std::vector<float>>> DeepEkfModel::ContextFeatures(
    const std::vector<cv::Mat>& crops) const {
  std::vector<std::shared_ptr<const std::vector<float>>> out;
  if (crops.empty()) return out;
  torch::NoGradGuard no_grad;
  // In chunks of kContextChunk crops: each distinct batch size costs libtorch's oneDNN
  // convolution a new primitive (8-20 ms the first time it is seen), and a frame's detection
  // count changes from frame to frame; chunks keep the sizes to kContextChunk and fewer. Each
  // crop's map does not depend on the others.
  std::vector<cv::Mat> chunk;
  for (size_t i = 0; i < crops.size(); i += size_t(kContextChunk)) {
    chunk.assign(crops.begin() + std::ptrdiff_t(i),
                 crops.begin() + std::ptrdiff_t(std::min(crops.size(), i + size_t(kContextChunk))));
    AppendRows(impl_->net->ContextTokens(ContextsToTensor(chunk, torch::MemoryFormat::ChannelsLast)), &out);
  }
  return out;
}

std::vector<std::shared_ptr<const std::vector<float>>> DeepEkfModel::ContextFeaturesAsTrained(
    const std::vector<cv::Mat>& crops) const {
  std::vector<std::shared_ptr<const std::vector<float>>> out;
  if (crops.empty()) return out;
  torch::NoGradGuard no_grad;
  AppendRows(impl_->net->ContextTokens(ContextsToTensor(crops)), &out);
  return out;
}

std::vector<std::shared_ptr<const TrackletEncoding>> DeepEkfModel::Encode(
    const std::vector<TrackletInput>& tracklets) const {
  std::vector<std::shared_ptr<const TrackletEncoding>> out;
  if (tracklets.empty()) return out;
  torch::NoGradGuard no_grad;
  const DeepEkfConfig& cfg = config();
  const int64_t B = int64_t(tracklets.size()), E = cfg.embedding_dim, H = cfg.hidden;
  CheckTracklets(tracklets, E);
  // Rows longest first, packed time-major (DeepEkfNetImpl::EncodePacked): a frame's tracklets
  // are 1 to max_steps long, and the padded batch ran every row for the longest one's steps.
  std::vector<int64_t> order(size_t(B), 0);
  for (int64_t b = 0; b < B; ++b) order[size_t(b)] = b;
  std::stable_sort(order.begin(), order.end(), [&](int64_t x, int64_t y) {
    return tracklets[size_t(x)].steps.size() > tracklets[size_t(y)].steps.size();
  });
  const int64_t T = int64_t(tracklets[size_t(order[0])].steps.size());
  std::vector<int64_t> active(size_t(T), 0), first(size_t(T), 0);  // rows at step t, their first packed row
  for (const TrackletInput& t : tracklets)
    for (size_t k = 0; k < t.steps.size(); ++k) ++active[k];
  for (int64_t k = 1; k < T; ++k) first[size_t(k)] = first[size_t(k - 1)] + active[size_t(k - 1)];
  const int64_t N = first[size_t(T - 1)] + active[size_t(T - 1)];
  torch::Tensor steps = torch::empty({N, kStepFeatures}), emb = torch::zeros({N, E});
  float *ps = steps.data_ptr<float>(), *pe = emb.data_ptr<float>();
  for (int64_t r = 0; r < B; ++r) {
    const TrackletInput& t = tracklets[size_t(order[size_t(r)])];
    for (size_t k = 0; k < t.steps.size(); ++k) {
      const int64_t row = first[k] + r;
      std::memcpy(ps + row * kStepFeatures, t.steps[k].data(), sizeof(float) * kStepFeatures);
      if (t.embeddings[k]) std::memcpy(pe + row * E, t.embeddings[k]->data(), sizeof(float) * size_t(E));
    }
  }
  const DeepEkfNetImpl::Encoded e = impl_->net->EncodePacked(steps, emb, active);
  const torch::Tensor eh = e.h.contiguous(), ec = e.c.contiguous(), eo = e.outputs.contiguous();
  const float *ph = eh.data_ptr<float>(), *pc = ec.data_ptr<float>(), *po = eo.data_ptr<float>();
  out.resize(size_t(B));
  for (int64_t r = 0; r < B; ++r) {
    auto enc = std::make_shared<TrackletEncoding>();
    enc->steps = int(tracklets[size_t(order[size_t(r)])].steps.size());
    enc->h.assign(ph + r * H, ph + (r + 1) * H);
    enc->c.assign(pc + r * H, pc + (r + 1) * H);
    enc->outputs.resize(size_t(enc->steps * H));
    for (int k = 0; k < enc->steps; ++k)
      std::memcpy(enc->outputs.data() + size_t(k * H), po + (first[size_t(k)] + r) * H, sizeof(float) * size_t(H));
    out[size_t(order[size_t(r)])] = std::move(enc);
  }
  return out;
}

std::vector<std::shared_ptr<const TrackletEncoding>> DeepEkfModel::EncodeAsTrained(
    const std::vector<TrackletInput>& tracklets) const {
  std::vector<std::shared_ptr<const TrackletEncoding>> out;
  if (tracklets.empty()) return out;
  torch::NoGradGuard no_grad;
  const DeepEkfConfig& cfg = config();
  const int64_t B = int64_t(tracklets.size()), E = cfg.embedding_dim, H = cfg.hidden;
  CheckTracklets(tracklets, E);
  int64_t T = 1;
  for (const TrackletInput& t : tracklets) T = std::max<int64_t>(T, int64_t(t.steps.size()));
  torch::Tensor steps = torch::zeros({B, T, kStepFeatures}), emb = torch::zeros({B, T, E}),
                mask = torch::zeros({B, T});
  float *ps = steps.data_ptr<float>(), *pe = emb.data_ptr<float>(), *pm = mask.data_ptr<float>();
  for (int64_t b = 0; b < B; ++b) {
    const TrackletInput& t = tracklets[size_t(b)];
    for (size_t k = 0; k < t.steps.size(); ++k) {
      const int64_t bk = b * T + int64_t(k);
      std::memcpy(ps + bk * kStepFeatures, t.steps[k].data(), sizeof(float) * kStepFeatures);
      if (t.embeddings[k]) std::memcpy(pe + bk * E, t.embeddings[k]->data(), sizeof(float) * size_t(E));
      pm[bk] = 1.0f;
    }
  }
  const DeepEkfNetImpl::Encoded e = impl_->net->Encode(steps, emb, mask);
  const torch::Tensor eh = e.h.contiguous(), ec = e.c.contiguous(), eo = e.outputs.contiguous();
  const float *ph = eh.data_ptr<float>(), *pc = ec.data_ptr<float>(), *po = eo.data_ptr<float>();
  for (int64_t b = 0; b < B; ++b) {
    auto enc = std::make_shared<TrackletEncoding>();
    enc->steps = int(tracklets[size_t(b)].steps.size());
    enc->h.assign(ph + b * H, ph + (b + 1) * H);
    enc->c.assign(pc + b * H, pc + (b + 1) * H);
    enc->outputs.assign(po + b * T * H, po + (b * T + enc->steps) * H);
    out.push_back(std::move(enc));
  }
  return out;
}

std::vector<LatentGaussian> DeepEkfModel::ProjectAsTrained(const std::vector<ProjectionInput>& inputs) const {
  std::vector<LatentGaussian> out;
  if (inputs.empty()) return out;
  torch::NoGradGuard no_grad;
  const DeepEkfConfig& cfg = config();
  const int64_t B = int64_t(inputs.size()), H = cfg.hidden,
                L = int64_t(kContextTokens) * cfg.context_channels;
  int64_t D = 1;
  // Leaves that took the same detection share its context: its tokens and their attention keys
  // are made once and gathered per row.
  std::vector<const TrackletEncoding*> enc;
  std::vector<const std::vector<float>*> ctx;
  std::map<const std::vector<float>*, int64_t> ctx_at;
  std::vector<int64_t> ctx_index;
  for (const ProjectionInput& p : inputs) {
    if (!p.encoding || p.horizon.empty() || int(p.horizon.size()) > cfg.max_horizon)
      throw std::invalid_argument("DeepEkfModel::Project: horizon must be in [1, max_horizon]");
    D = std::max<int64_t>(D, int64_t(p.horizon.size()));
    enc.push_back(p.encoding);
    auto x = ctx_at.emplace(p.anchor_context, int64_t(ctx.size()));
    if (x.second) ctx.push_back(p.anchor_context);
    ctx_index.push_back(x.first->second);
  }
  torch::Tensor horizon = torch::zeros({B, D, kDecoderFeatures});
  torch::Tensor lengths = torch::zeros({B}, torch::kInt64);
  float* ph = horizon.data_ptr<float>();
  int64_t* pl = lengths.data_ptr<int64_t>();
  for (int64_t b = 0; b < B; ++b) {
    const ProjectionInput& p = inputs[size_t(b)];
    for (size_t j = 0; j < p.horizon.size(); ++j)
      std::memcpy(ph + (b * D + int64_t(j)) * kDecoderFeatures, p.horizon[j].data(),
                  sizeof(float) * kDecoderFeatures);
    pl[b] = int64_t(p.horizon.size());
  }
  const torch::Tensor unique_context =
      RowsTensor(ctx, L).view({int64_t(ctx.size()), kContextTokens, cfg.context_channels});
  const torch::Tensor ci = torch::tensor(ctx_index, torch::kInt64);
  const torch::Tensor context_keys = impl_->net->ContextKeys(unique_context).index_select(0, ci);
  const DeepEkfNetImpl::Latent l = impl_->net->Decode(
      Gather(enc, H), unique_context.index_select(0, ci), horizon, lengths, context_keys);
  return RowsOf(l);
}

std::vector<LatentGaussian> DeepEkfModel::EncodeCandidatesAsTrained(
    const std::vector<CandidateInput>& inputs) const {
  std::vector<LatentGaussian> out;
  if (inputs.empty()) return out;
  torch::NoGradGuard no_grad;
  const DeepEkfConfig& cfg = config();
  const int64_t B = int64_t(inputs.size()), H = cfg.hidden, E = cfg.embedding_dim,
                L = int64_t(kContextTokens) * cfg.context_channels;
  // A frame's pairs repeat their tracklets and their detections: the encoder outputs' and the
  // context tokens' attention keys are computed once for each and gathered per pair.
  std::vector<const TrackletEncoding*> enc;
  std::vector<const std::vector<float>*> emb, ctx;
  std::map<const TrackletEncoding*, int64_t> enc_at;
  std::map<const std::vector<float>*, int64_t> ctx_at;
  std::vector<int64_t> enc_index, ctx_index;
  torch::Tensor step = torch::zeros({B, kStepFeatures}), dec = torch::zeros({B, kDecoderFeatures});
  float *pstep = step.data_ptr<float>(), *pdec = dec.data_ptr<float>();
  for (int64_t b = 0; b < B; ++b) {
    const CandidateInput& c = inputs[size_t(b)];
    if (!c.encoding) throw std::invalid_argument("DeepEkfModel::EncodeCandidates: no encoding");
    auto e = enc_at.emplace(c.encoding, int64_t(enc.size()));
    if (e.second) enc.push_back(c.encoding);
    enc_index.push_back(e.first->second);
    auto x = ctx_at.emplace(c.context, int64_t(ctx.size()));
    if (x.second) ctx.push_back(c.context);
    ctx_index.push_back(x.first->second);
    emb.push_back(c.embedding);
    std::memcpy(pstep + b * kStepFeatures, c.step.data(), sizeof(float) * kStepFeatures);
    std::memcpy(pdec + b * kDecoderFeatures, c.decoder.data(), sizeof(float) * kDecoderFeatures);
  }
  const torch::Tensor ei = torch::tensor(enc_index, torch::kInt64);
  const torch::Tensor ci = torch::tensor(ctx_index, torch::kInt64);
  DeepEkfNetImpl::Encoded unique = Gather(enc, H);
  const torch::Tensor keys = impl_->net->EncoderKeys(unique.outputs);
  const DeepEkfNetImpl::Encoded per_pair{unique.outputs.index_select(0, ei),
                                         unique.mask.index_select(0, ei),
                                         unique.h.index_select(0, ei), unique.c.index_select(0, ei),
                                         keys.index_select(0, ei)};
  const torch::Tensor context =
      RowsTensor(ctx, L).view({int64_t(ctx.size()), kContextTokens, cfg.context_channels});
  const torch::Tensor context_keys = impl_->net->ContextKeys(context);
  const DeepEkfNetImpl::Latent l = impl_->net->EncodeCandidate(
      per_pair, step, RowsTensor(emb, E), context.index_select(0, ci), dec,
      context_keys.index_select(0, ci));
  return RowsOf(l);
}

namespace {

// One copy of each distinct source row (by address) and each input row's index into them.
template <typename T>
struct Distinct {
  std::vector<const T*> rows;
  std::vector<int64_t> index;
  void Add(const T* p) {
    auto x = at.emplace(p, int64_t(rows.size()));
    if (x.second) rows.push_back(p);
    index.push_back(x.first->second);
  }
  std::map<const T*, int64_t> at;
};

// The encodings' outputs as a shared source (their keys computed once each) and, when asked,
// each row's final encoder state [B, H].
DeepEkfNetImpl::SharedSource EncoderSource(DeepEkfNetImpl& net, const Distinct<TrackletEncoding>& enc,
                                           int64_t H, torch::Tensor* h = nullptr,
                                           torch::Tensor* c = nullptr) {
  const DeepEkfNetImpl::Encoded unique = Gather(enc.rows, H);
  if (h || c) {
    const torch::Tensor i = torch::tensor(enc.index, torch::kInt64);
    if (h) *h = unique.h.index_select(0, i);
    if (c) *c = unique.c.index_select(0, i);
  }
  return {unique.outputs, net.EncoderKeys(unique.outputs).contiguous(), unique.mask, enc.index};
}

DeepEkfNetImpl::SharedSource ContextSource(DeepEkfNetImpl& net, const Distinct<std::vector<float>>& ctx,
                                           const DeepEkfConfig& cfg) {
  const torch::Tensor values =
      RowsTensor(ctx.rows, int64_t(kContextTokens) * cfg.context_channels)
          .view({int64_t(ctx.rows.size()), kContextTokens, cfg.context_channels});
  return {values, net.ContextKeys(values).contiguous(), torch::Tensor(), ctx.index};
}

}  // namespace

std::vector<LatentGaussian> DeepEkfModel::Project(
    const std::vector<ProjectionInput>& inputs,
    std::vector<std::shared_ptr<const DecoderCarry>>* carries) const {
  if (carries) carries->clear();
  if (inputs.empty()) return {};
  torch::NoGradGuard no_grad;
  const DeepEkfConfig& cfg = config();
  const int64_t B = int64_t(inputs.size()), H = cfg.hidden;
  // The frames each row still decodes: after its carry, if any.
  std::vector<int64_t> first(inputs.size(), 0);
  for (size_t b = 0; b < inputs.size(); ++b) {
    const ProjectionInput& p = inputs[b];
    if (!p.encoding || p.horizon.empty() || int(p.horizon.size()) > cfg.max_horizon)
      throw std::invalid_argument("DeepEkfModel::Project: horizon must be in [1, max_horizon]");
    if (p.carry) {
      if (p.carry->steps < 1 || p.carry->steps >= int(p.horizon.size()) ||
          int64_t(p.carry->h.size()) != H || int64_t(p.carry->c.size()) != H ||
          int64_t(p.carry->out.size()) != H)
        throw std::invalid_argument("DeepEkfModel::Project: a carry must hold fewer frames than the horizon");
      first[b] = p.carry->steps;
    }
  }
  // Rows by decreasing frames to decode (stable): the rows still decoding at step k are a prefix.
  std::vector<size_t> order(inputs.size());
  std::iota(order.begin(), order.end(), size_t{0});
  const auto remaining = [&](size_t b) { return int64_t(inputs[b].horizon.size()) - first[b]; };
  std::stable_sort(order.begin(), order.end(),
                   [&](size_t a, size_t b) { return remaining(a) > remaining(b); });
  const int64_t D = remaining(order[0]);
  Distinct<TrackletEncoding> enc;
  Distinct<std::vector<float>> ctx;
  std::vector<int64_t> lengths;
  torch::Tensor horizon = torch::zeros({B, D, kDecoderFeatures});
  torch::Tensor h0 = torch::empty({B, H}), c0 = torch::empty({B, H}), out0 = torch::zeros({B, H});
  float *ph = horizon.data_ptr<float>(), *p_h0 = h0.data_ptr<float>(), *p_c0 = c0.data_ptr<float>(),
        *p_out0 = out0.data_ptr<float>();
  for (int64_t r = 0; r < B; ++r) {
    const size_t b = order[size_t(r)];
    const ProjectionInput& p = inputs[b];
    enc.Add(p.encoding);
    ctx.Add(p.anchor_context);
    lengths.push_back(remaining(b));
    for (int64_t k = 0; k < remaining(b); ++k)
      std::memcpy(ph + (r * D + k) * kDecoderFeatures, p.horizon[size_t(first[b] + k)].data(),
                  sizeof(float) * kDecoderFeatures);
    const std::vector<float>& hs = p.carry ? p.carry->h : p.encoding->h;
    const std::vector<float>& cs = p.carry ? p.carry->c : p.encoding->c;
    if (int64_t(hs.size()) != H || int64_t(cs.size()) != H)
      throw std::invalid_argument("DeepEKF: an encoding has the wrong size");
    std::memcpy(p_h0 + r * H, hs.data(), sizeof(float) * size_t(H));
    std::memcpy(p_c0 + r * H, cs.data(), sizeof(float) * size_t(H));
    if (p.carry) std::memcpy(p_out0 + r * H, p.carry->out.data(), sizeof(float) * size_t(H));
  }
  DeepEkfNetImpl& net = *impl_->net;
  torch::Tensor h_end, c_end, out_end;
  const DeepEkfNetImpl::SharedSource es = EncoderSource(net, enc, H);
  const DeepEkfNetImpl::SharedSource cs = ContextSource(net, ctx, cfg);
  std::vector<LatentGaussian> sorted =
      RowsOf(net.DecodeShared(h0, c0, out0, es, cs, horizon, lengths, carries ? &h_end : nullptr,
                              carries ? &c_end : nullptr, carries ? &out_end : nullptr));
  std::vector<LatentGaussian> out(inputs.size());
  for (size_t r = 0; r < order.size(); ++r) out[order[r]] = std::move(sorted[r]);
  if (carries) {
    carries->assign(inputs.size(), nullptr);
    const torch::Tensor he = h_end.contiguous(), ce = c_end.contiguous(), oe = out_end.contiguous();
    const float *p_he = he.data_ptr<float>(), *p_ce = ce.data_ptr<float>(), *p_oe = oe.data_ptr<float>();
    for (size_t r = 0; r < order.size(); ++r) {
      auto carry = std::make_shared<DecoderCarry>();
      carry->steps = int(inputs[order[r]].horizon.size());
      carry->h.assign(p_he + int64_t(r) * H, p_he + int64_t(r + 1) * H);
      carry->c.assign(p_ce + int64_t(r) * H, p_ce + int64_t(r + 1) * H);
      carry->out.assign(p_oe + int64_t(r) * H, p_oe + int64_t(r + 1) * H);
      (*carries)[order[r]] = std::move(carry);
    }
  }
  return out;
}

std::vector<LatentGaussian> DeepEkfModel::EncodeCandidates(const std::vector<CandidateInput>& inputs) const {
  if (inputs.empty()) return {};
  torch::NoGradGuard no_grad;
  const DeepEkfConfig& cfg = config();
  const int64_t B = int64_t(inputs.size());
  Distinct<TrackletEncoding> enc;
  Distinct<std::vector<float>> ctx;
  std::vector<const std::vector<float>*> emb;
  torch::Tensor step = torch::zeros({B, kStepFeatures}), dec = torch::zeros({B, kDecoderFeatures});
  float *pstep = step.data_ptr<float>(), *pdec = dec.data_ptr<float>();
  for (int64_t b = 0; b < B; ++b) {
    const CandidateInput& in = inputs[size_t(b)];
    if (!in.encoding) throw std::invalid_argument("DeepEkfModel::EncodeCandidates: no encoding");
    enc.Add(in.encoding);
    ctx.Add(in.context);
    emb.push_back(in.embedding);
    std::memcpy(pstep + b * kStepFeatures, in.step.data(), sizeof(float) * kStepFeatures);
    std::memcpy(pdec + b * kDecoderFeatures, in.decoder.data(), sizeof(float) * kDecoderFeatures);
  }
  DeepEkfNetImpl& net = *impl_->net;
  torch::Tensor h, c;
  const DeepEkfNetImpl::SharedSource es = EncoderSource(net, enc, cfg.hidden, &h, &c);
  const DeepEkfNetImpl::SharedSource cs = ContextSource(net, ctx, cfg);
  return RowsOf(net.EncodeCandidateShared(h, c, es, step, RowsTensor(emb, cfg.embedding_dim), cs, dec));
}

}  // namespace skytrack::tracker::learned
