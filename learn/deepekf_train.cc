// The torch translation unit of DeepEKF training.
#include "learn/deepekf_train.h"


#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <limits>
#include <sstream>

#include <torch/torch.h>

#include "core/error.h"
#include "learn/calibration.h"
#include "learn/deepekf_data.h"
#include "learn/tracklets.h"
#include "tracker/learned/deepekf_net.h"
#include "tracker/learned/embedder.h"

namespace skytrack::learn {
namespace {

using tracker::learned::DeepEkfNet;
using tracker::learned::DeepEkfNetImpl;
using tracker::learned::kDecoderFeatures;
using tracker::learned::kStepFeatures;

struct Batch {
  torch::Tensor steps, embeddings, mask;         // [B, T, *]
  torch::Tensor anchor_context;                  // [B, 3, 64, 64]
  torch::Tensor horizon, lengths;                // [B, D, Fd], [B]
  torch::Tensor cand_steps, cand_embeddings, cand_context, cand_decoder;  // [P, *]
  torch::Tensor owner;                           // [P] int64: sample of each candidate
  torch::Tensor slot;                            // [P] int64: owner * K + k
  torch::Tensor truth;                           // [B] int64: true candidate
  torch::Tensor box_target;                      // [B, 4]
  int64_t B = 0, K = 0;
};

void Copy(torch::Tensor dst, const float* src, size_t n) {
  std::memcpy(dst.data_ptr<float>(), src, n * sizeof(float));
}

Batch MakeBatch(const std::vector<DeepEkfSample>& samples, int64_t E) {
  Batch b;
  b.B = int64_t(samples.size());
  int64_t T = 1, D = 1, P = 0;
  for (const DeepEkfSample& s : samples) {
    T = std::max<int64_t>(T, int64_t(s.steps.size()));
    D = std::max<int64_t>(D, int64_t(s.horizon.size()));
    b.K = std::max<int64_t>(b.K, int64_t(s.candidate_steps.size()));
    P += int64_t(s.candidate_steps.size());
  }
  b.steps = torch::zeros({b.B, T, kStepFeatures});
  b.embeddings = torch::zeros({b.B, T, E});
  b.mask = torch::zeros({b.B, T});
  b.horizon = torch::zeros({b.B, D, kDecoderFeatures});
  b.lengths = torch::zeros({b.B}, torch::kInt64);
  b.cand_steps = torch::zeros({P, kStepFeatures});
  b.cand_embeddings = torch::zeros({P, E});
  b.cand_decoder = torch::zeros({P, kDecoderFeatures});
  b.owner = torch::zeros({P}, torch::kInt64);
  b.slot = torch::zeros({P}, torch::kInt64);
  b.truth = torch::zeros({b.B}, torch::kInt64);
  b.box_target = torch::zeros({b.B, 4});
  std::vector<cv::Mat> anchor_ctx, cand_ctx;
  int64_t p = 0;
  for (int64_t i = 0; i < b.B; ++i) {
    const DeepEkfSample& s = samples[size_t(i)];
    for (size_t k = 0; k < s.steps.size(); ++k) {
      Copy(b.steps[i][int64_t(k)], s.steps[k].data(), kStepFeatures);
      if (s.embeddings[k]) Copy(b.embeddings[i][int64_t(k)], s.embeddings[k]->data(), size_t(E));
      b.mask[i][int64_t(k)] = 1.0;
    }
    for (size_t j = 0; j < s.horizon.size(); ++j)
      Copy(b.horizon[i][int64_t(j)], s.horizon[j].data(), kDecoderFeatures);
    b.lengths[i] = int64_t(s.horizon.size());
    anchor_ctx.push_back(s.anchor_context);
    for (size_t k = 0; k < s.candidate_steps.size(); ++k, ++p) {
      Copy(b.cand_steps[p], s.candidate_steps[k].data(), kStepFeatures);
      if (s.candidate_embeddings[k]) Copy(b.cand_embeddings[p], s.candidate_embeddings[k]->data(), size_t(E));
      Copy(b.cand_decoder[p], s.candidate_decoder.data(), kDecoderFeatures);
      cand_ctx.push_back(s.candidate_contexts[k]);
      b.owner[p] = i;
      b.slot[p] = i * b.K + int64_t(k);
    }
    b.truth[i] = s.true_candidate;
    Copy(b.box_target[i], s.box_target.data(), 4);
  }
  b.anchor_context = tracker::learned::ContextsToTensor(anchor_ctx);
  b.cand_context = tracker::learned::ContextsToTensor(cand_ctx);
  return b;
}

struct Forward {
  torch::Tensor logits;     // [B, K], -inf where no candidate
  torch::Tensor assoc_loss, box_loss;  // scalars
  torch::Tensor box_mean, box_log_var;  // [B, 4]: the tracklets' box heads
};

Forward Run(DeepEkfNet& net, const Batch& b) {
  const DeepEkfNetImpl::Encoded enc = net->Encode(b.steps, b.embeddings, b.mask);
  const torch::Tensor anchor_tokens = net->ContextTokens(b.anchor_context);
  const DeepEkfNetImpl::Latent track = net->Decode(enc, anchor_tokens, b.horizon, b.lengths);
  DeepEkfNetImpl::Encoded g{enc.outputs.index_select(0, b.owner), enc.mask.index_select(0, b.owner),
                            enc.h.index_select(0, b.owner), enc.c.index_select(0, b.owner),
                            torch::Tensor()};
  const DeepEkfNetImpl::Latent cand = net->EncodeCandidate(
      g, b.cand_steps, b.cand_embeddings, net->ContextTokens(b.cand_context), b.cand_decoder);
  DeepEkfNetImpl::Latent track_g{track.mean.index_select(0, b.owner),
                                 track.log_var.index_select(0, b.owner), torch::Tensor(),
                                 torch::Tensor()};
  const torch::Tensor ll = tracker::learned::LatentLogLikelihood(cand, track_g);  // [P]
  torch::Tensor logits = torch::full({b.B * b.K}, -1e9);
  logits = logits.index_put({b.slot}, ll).view({b.B, b.K});
  Forward f;
  f.logits = logits;
  f.assoc_loss = torch::nn::functional::cross_entropy(logits, b.truth);
  const torch::Tensor r = b.box_target - track.box_mean;
  f.box_loss = (0.5 * (r * r * torch::exp(-track.box_log_var) + track.box_log_var)).sum(1).mean();
  f.box_mean = track.box_mean;
  f.box_log_var = track.box_log_var;
  return f;
}

std::string BlasLine() {
  std::istringstream in(torch::show_config());
  std::string line;
  while (std::getline(in, line))
    if (line.find("BLAS_INFO") != std::string::npos) return line.substr(line.find_first_not_of(' '));
  return "unknown";
}

// The sampler of training and validation: input 1 to max_steps frames, horizon 1-15 frames.
SamplerOptions TrainingSampler(const tracker::learned::DeepEkfConfig& cfg) {
  SamplerOptions so;
  so.min_input = 1;
  so.max_input = cfg.max_steps;
  so.min_horizon = 1;
  so.max_horizon = 15;
  so.min_detections_in_input = 1;
  return so;
}

// The validation samples (their own seeded stream, the same for training and recalibration).
std::vector<DeepEkfSample> ValidationSamples(const DeepEkfTrainOptions& o,
                                             const tracker::learned::DeepEkfConfig& cfg,
                                             const std::vector<TrackletSequence>& val,
                                             const std::vector<PreparedSequence>& pval,
                                             tracker::learned::FeatureTrouble* trouble) {
  std::vector<DeepEkfSample> samples;
  for (const TrackletSample& s :
       DrawSamples(val, TrainingSampler(cfg), o.validation_samples, o.seed * 7919 + 2))
    samples.push_back(BuildSample(pval, s, cfg.max_steps, o.max_candidates, trouble));
  return samples;
}

// The likelihood calibration on the validation samples: true vs other candidates, with the
// comparator's two terms (tracker/learned/deepekf.h): the latent log-likelihood (the training's
// logits) gets a fitted scale, the box head's log-density of the candidate's centre enters with
// weight 1 (it is a Gaussian log-density, trained as one): llr = a + b latent + box.
void Calibrate(DeepEkfNet& net, const std::vector<DeepEkfSample>& val_samples, int64_t E,
               int max_candidates, DeepEkfTrainResult* r) {
  r->negatives_log_density = NegativesLogDensity(val_samples, max_candidates);
  torch::NoGradGuard ng;
  net->eval();
  std::vector<double> same_x, same_box, other_x, other_box;
  std::vector<int> same_h, other_h;
  for (size_t i = 0; i < val_samples.size(); i += 256) {
    const std::vector<DeepEkfSample> chunk(val_samples.begin() + long(i),
                                           val_samples.begin() + long(std::min(val_samples.size(), i + 256)));
    const Batch b = MakeBatch(chunk, E);
    const Forward f = Run(net, b);
    const torch::Tensor lg = f.logits.contiguous();
    const torch::Tensor bm = f.box_mean.contiguous(), bv = f.box_log_var.contiguous();
    for (int64_t s = 0; s < b.B; ++s) {
      const DeepEkfSample& sample = chunk[size_t(s)];
      tracker::learned::LatentGaussian projection;
      for (int q = 0; q < 4; ++q) {
        projection.box_mean[size_t(q)] = bm[s][q].item<float>();
        projection.box_log_var[size_t(q)] = bv[s][q].item<float>();
      }
      for (int64_t k = 0; k < int64_t(sample.candidate_steps.size()); ++k) {
        const double box = tracker::learned::BoxCentreLogLikelihood(
            projection, tracker::learned::BoxTarget(*sample.anchor, sample.candidate_boxes[size_t(k)]));
        const bool truth = k == sample.true_candidate;
        (truth ? same_x : other_x).push_back(lg[s][k].item<double>());
        (truth ? same_box : other_box).push_back(box);
        (truth ? same_h : other_h).push_back(int(sample.horizon.size()));
      }
    }
  }
  r->llr_a = 0;
  r->llr_b = 0;
  if (!same_x.empty() && !other_x.empty()) {
    const OffsetLogisticFit fit = FitLogisticWithOffset(same_x, same_box, other_x, other_box);
    r->llr_a = fit.a;
    r->llr_b = fit.b;
  }
  // The horizon level and the fit against it.
  {
    const auto [c0, c1] = LatentHorizonLevel(same_h, same_x);
    r->level_c0 = c0;
    r->level_c1 = c1;
    if (std::isfinite(c0) && !other_x.empty()) {
      const auto standardise = [&](const std::vector<double>& x, const std::vector<int>& h) {
        std::vector<double> out(x.size());
        for (size_t i = 0; i < x.size(); ++i)
          out[i] = x[i] - c0 - c1 * std::log(double(std::max(1, h[i])));
        return out;
      };
      const OffsetLogisticFit fit = FitLogisticWithOffset(standardise(same_x, same_h), same_box,
                                                          standardise(other_x, other_h), other_box);
      r->level_a = fit.a;
      r->level_b = fit.b;
    }
    if (!std::isfinite(r->level_c0) || !std::isfinite(r->level_c1) || !(r->level_b > 0) ||
        !std::isfinite(r->level_a)) {
      // A degenerate fit (e.g. a few training steps), as for llr_a and llr_b below: the latent
      // term nearly neutral.
      r->level_c0 = 0;
      r->level_c1 = 0;
      r->level_a = 0;
      r->level_b = 1e-3;
    }
  }
  r->llr_box_weight = 1.0;
  r->calibration_true = int(same_x.size());
  r->calibration_other = int(other_x.size());
  if (!(r->llr_b > 0) || !std::isfinite(r->llr_a)) {
    r->llr_a = 0;
    r->llr_b = 1e-3;  // a degenerate fit (e.g. a few training steps): the latent term nearly neutral
  }
}

}  // namespace

std::pair<double, double> LatentHorizonLevel(const std::vector<int>& horizons,
                                             const std::vector<double>& latents) {
  const size_t n = latents.size();
  if (n == 0 || horizons.size() != n) return {std::numeric_limits<double>::quiet_NaN(), 0.0};
  double sx = 0, sy = 0;
  for (size_t i = 0; i < n; ++i) {
    sx += std::log(double(std::max(1, horizons[i])));
    sy += latents[i];
  }
  const double mx = sx / double(n), my = sy / double(n);
  double sxx = 0, sxy = 0;
  for (size_t i = 0; i < n; ++i) {
    const double dx = std::log(double(std::max(1, horizons[i]))) - mx;
    sxx += dx * dx;
    sxy += dx * (latents[i] - my);
  }
  const double c1 = sxx > 0 ? sxy / sxx : 0.0;
  return {my - c1 * mx, c1};
}

double NegativesLogDensity(const std::vector<DeepEkfSample>& samples, int max_candidates) {
  double sum = 0;
  int n = 0;
  for (const DeepEkfSample& s : samples) {
    const int others = int(s.candidate_boxes.size()) - 1;
    if (others < 1 || !s.anchor) continue;
    const double h0 = std::max(1.0, s.anchor->box.h_px);
    double area_h2;
    if (int(s.candidate_boxes.size()) >= max_candidates) {
      const double ax = s.anchor->box.x_px + 0.5 * s.anchor->box.w_px,
                   ay = s.anchor->box.y_px + 0.5 * s.anchor->box.h_px;
      double d2 = 0;
      for (const BoundingBox& b : s.candidate_boxes) {
        const double dx = b.x_px + 0.5 * b.w_px - ax, dy = b.y_px + 0.5 * b.h_px - ay;
        d2 = std::max(d2, dx * dx + dy * dy);
      }
      area_h2 = M_PI * std::max(d2, 1.0) / (h0 * h0);
    } else {
      area_h2 = double(s.anchor->width_px) * double(s.anchor->height_px) / (h0 * h0);
    }
    if (!(area_h2 > 0)) continue;
    sum += std::log(double(others) / area_h2);
    ++n;
  }
  return n > 0 ? sum / n : std::numeric_limits<double>::quiet_NaN();
}


bool DeepEkfTrainOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& f, const std::string& v, const std::string& rule) {
    *error = f + ": " + v + ": " + rule;
    return false;
  };
  if (data_dir.empty()) return fail("--data", "\"\"", "required");
  if (out_path.empty()) return fail("--out", "\"\"", "required");
  {
    const std::filesystem::path parent = std::filesystem::path(out_path).parent_path();
    if (!parent.empty() && !std::filesystem::is_directory(parent))
      return fail("--out", out_path, "its folder " + parent.string() + " must exist");
  }
  if (reid_model.empty()) return fail("--reid-model", "\"\"", "required");
  if (epochs < 1 || epochs > 10000) return fail("--epochs", std::to_string(epochs), "must be in [1, 10000]");
  if (steps_per_epoch < 1 || steps_per_epoch > 1000000)
    return fail("--steps-per-epoch", std::to_string(steps_per_epoch), "must be in [1, 1000000]");
  if (batch < 1 || batch > 4096) return fail("--batch", std::to_string(batch), "must be in [1, 4096]");
  if (max_steps < 0) return fail("--max-steps", std::to_string(max_steps), "must be >= 0");
  if (!(learning_rate > 0) || !std::isfinite(learning_rate))
    return fail("--lr", std::to_string(learning_rate), "must be finite and > 0");
  if (!(box_weight >= 0) || !std::isfinite(box_weight))
    return fail("--box-weight", std::to_string(box_weight), "must be finite and >= 0");
  if (max_candidates < 2 || max_candidates > 256)
    return fail("--max-candidates", std::to_string(max_candidates), "must be in [2, 256]");
  if (validation_samples < 10 || validation_samples > 1000000)
    return fail("--validation-samples", std::to_string(validation_samples), "must be in [10, 1000000]");
  if (threads < 1 || threads > 256) return fail("--threads", std::to_string(threads), "must be in [1, 256]");
  if (config.hidden < 4 || config.hidden > 1024)
    return fail("--hidden", std::to_string(config.hidden), "must be in [4, 1024]");
  if (config.latent < 1 || config.latent > 256)
    return fail("--latent", std::to_string(config.latent), "must be in [1, 256]");
  return true;
}

DeepEkfTrainResult TrainDeepEkf(const DeepEkfTrainOptions& o,
                                const std::function<void(const DeepEkfTrainProgress&)>& progress) {
  std::string error;
  if (!o.IsValid(&error)) throw InputError("skytrack train deepekf", error);
  tracker::learned::KeepAllocatorBuffers();
  torch::set_num_threads(o.threads);
  torch::manual_seed(o.seed);
  DeepEkfTrainResult r;
  r.blas = BlasLine();
  const auto t0 = std::chrono::steady_clock::now();
  auto seconds_since = [](std::chrono::steady_clock::time_point t) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
  };

  const TrackletDataset data(o.data_dir);
  const std::vector<TrackletSequence> train = data.Load(Split::kTrain);
  const std::vector<TrackletSequence> val = data.Load(Split::kValidation);
  if (train.empty()) throw InputError(o.data_dir, "no training sequences");
  if (val.empty()) throw InputError(o.data_dir, "no validation sequences");
  r.train_sequences = int(train.size());
  r.validation_sequences = int(val.size());
  const auto embedder = tracker::learned::ChipEmbedder::Load(o.reid_model, o.threads);
  tracker::learned::DeepEkfConfig cfg = o.config;
  cfg.embedding_dim = embedder->dim();
  const int to_prepare = int(train.size() + val.size());
  auto prepared = [&](int offset) {
    return [&progress, offset, to_prepare](int k, int) {
      if (!progress) return;
      DeepEkfTrainProgress p;
      p.preparing = true;
      p.prepared = offset + k;
      p.to_prepare = to_prepare;
      progress(p);
    };
  };
  const std::vector<PreparedSequence> ptrain = PrepareSequences(train, *embedder, prepared(0));
  const std::vector<PreparedSequence> pval = PrepareSequences(val, *embedder, prepared(int(train.size())));
  r.prepare_seconds = seconds_since(t0);

  const SamplerOptions so = TrainingSampler(cfg);
  const int total_steps = o.max_steps > 0 ? std::min(o.max_steps, o.epochs * o.steps_per_epoch)
                                          : o.epochs * o.steps_per_epoch;
  const std::vector<TrackletSample> draws =
      DrawSamples(train, so, total_steps * o.batch, o.seed * 7919 + 1);
  tracker::learned::FeatureTrouble trouble;
  const std::vector<DeepEkfSample> val_samples = ValidationSamples(o, cfg, val, pval, &trouble);

  DeepEkfNet net(cfg);
  for (const auto& p : net->parameters()) r.parameters += int(p.numel());
  torch::optim::Adam adam(net->parameters(), torch::optim::AdamOptions(o.learning_rate));
  const int64_t E = cfg.embedding_dim;

  auto validate = [&](double* accuracy, double* loss) {
    torch::NoGradGuard ng;
    net->eval();
    long right = 0, n = 0;
    double sum = 0;
    for (size_t i = 0; i < val_samples.size(); i += 256) {
      const std::vector<DeepEkfSample> chunk(val_samples.begin() + long(i),
                                             val_samples.begin() + long(std::min(val_samples.size(), i + 256)));
      const Batch b = MakeBatch(chunk, E);
      const Forward f = Run(net, b);
      const torch::Tensor pred = f.logits.argmax(1);
      right += (pred == b.truth).sum().item<long>();
      n += b.B;
      sum += (f.assoc_loss.item<double>() + o.box_weight * f.box_loss.item<double>()) * double(b.B);
    }
    net->train();
    *accuracy = n ? double(right) / double(n) : 0;
    *loss = n ? sum / double(n) : 0;
  };

  const auto train_start = std::chrono::steady_clock::now();
  int step = 0;
  const int epochs_run = (total_steps + o.steps_per_epoch - 1) / o.steps_per_epoch;
  for (int epoch = 1; epoch <= epochs_run && step < total_steps; ++epoch) {
    const double lr = epoch > int(std::ceil(0.7 * o.epochs)) ? 0.1 * o.learning_rate : o.learning_rate;
    for (auto& g : adam.param_groups()) static_cast<torch::optim::AdamOptions&>(g.options()).lr(lr);
    double sum = 0, sum_a = 0, sum_b = 0;
    int n = 0;
    for (int k = 0; k < o.steps_per_epoch && step < total_steps; ++k, ++step) {
      std::vector<DeepEkfSample> samples;
      samples.reserve(size_t(o.batch));
      for (int i = 0; i < o.batch; ++i)
        samples.push_back(BuildSample(ptrain, draws[size_t(step) * size_t(o.batch) + size_t(i)],
                                      cfg.max_steps, o.max_candidates, &trouble));
      const Batch b = MakeBatch(samples, E);
      adam.zero_grad();
      const Forward f = Run(net, b);
      const torch::Tensor loss = f.assoc_loss + o.box_weight * f.box_loss;
      loss.backward();
      torch::nn::utils::clip_grad_norm_(net->parameters(), 5.0);
      adam.step();
      const double l = loss.item<double>();
      sum += l;
      sum_a += f.assoc_loss.item<double>();
      sum_b += f.box_loss.item<double>();
      ++n;
      if (r.first_steps_loss.size() < 10) r.first_steps_loss.push_back(l);
      if (progress) {
        DeepEkfTrainProgress p;
        p.epoch = epoch;
        p.epochs = epochs_run;
        p.step = k + 1;
        p.steps_per_epoch = o.steps_per_epoch;
        p.loss = l;
        p.elapsed_s = seconds_since(train_start);
        p.remaining_s = p.elapsed_s / double(step + 1) * double(total_steps - step - 1);
        progress(p);
      }
    }
    r.epoch_loss.push_back(sum / std::max(1, n));
    r.epoch_association_loss.push_back(sum_a / std::max(1, n));
    r.epoch_box_loss.push_back(sum_b / std::max(1, n));
    double acc = 0, vloss = 0;
    validate(&acc, &vloss);
    r.validation_accuracy.push_back(acc);
    r.validation_loss.push_back(vloss);
    tracker::learned::SaveDeepEkfNet(net, o.out_path);
    if (progress) {
      DeepEkfTrainProgress p;
      p.epoch = epoch;
      p.epochs = epochs_run;
      p.step = o.steps_per_epoch;
      p.steps_per_epoch = o.steps_per_epoch;
      p.loss = r.epoch_loss.back();
      p.elapsed_s = seconds_since(train_start);
      p.remaining_s = p.elapsed_s / double(step) * double(total_steps - step);
      p.epoch_done = true;
      p.validation_accuracy = acc;
      p.validation_loss = vloss;
      progress(p);
    }
  }
  r.steps = step;
  r.train_seconds = seconds_since(train_start);

  Calibrate(net, val_samples, E, o.max_candidates, &r);
  return r;
}

DeepEkfTrainResult RecalibrateDeepEkf(const DeepEkfTrainOptions& o) {
  std::string error;
  if (!o.IsValid(&error)) throw InputError("skytrack train deepekf", error);
  tracker::learned::KeepAllocatorBuffers();
  torch::set_num_threads(o.threads);
  DeepEkfTrainResult r;
  r.blas = BlasLine();
  const auto t0 = std::chrono::steady_clock::now();
  const TrackletDataset data(o.data_dir);
  const std::vector<TrackletSequence> val = data.Load(Split::kValidation);
  if (val.empty()) throw InputError(o.data_dir, "no validation sequences");
  r.validation_sequences = int(val.size());
  DeepEkfNet net = tracker::learned::LoadDeepEkfNet(o.out_path);
  const auto embedder = tracker::learned::ChipEmbedder::Load(o.reid_model, o.threads);
  const tracker::learned::DeepEkfConfig& cfg = net->config();
  if (embedder->dim() != cfg.embedding_dim)
    throw InputError(o.reid_model, "its embedding has " + std::to_string(embedder->dim()) +
                                       " values, the model " + o.out_path + " reads " +
                                       std::to_string(cfg.embedding_dim));
  for (const auto& p : net->parameters()) r.parameters += int(p.numel());
  const std::vector<PreparedSequence> pval = PrepareSequences(val, *embedder, nullptr);
  tracker::learned::FeatureTrouble trouble;
  const std::vector<DeepEkfSample> val_samples = ValidationSamples(o, cfg, val, pval, &trouble);
  r.prepare_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  Calibrate(net, val_samples, cfg.embedding_dim, o.max_candidates, &r);
  return r;
}

}  // namespace skytrack::learn
