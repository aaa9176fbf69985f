// The one torch translation unit of learn/: the training loop.
#include "learn/train.h"


#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <map>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <torch/torch.h>

#include "core/error.h"
#include "learn/market.h"
#include "sim/pipeline/random.h"
#include "tracker/learned/embedder.h"
#include "tracker/learned/reid_net.h"
#include "tracker/sequence.h"

namespace skytrack::learn {
namespace {

using sim::pipeline::Rng;
using sim::pipeline::Uniform01;
using tracker::learned::ReidNet;

constexpr double kBackgroundSwap = 0.5;  // share of training chips given a random ground

double U(Rng& rng, double lo, double hi) { return lo + (hi - lo) * Uniform01(rng); }
size_t Pick(Rng& rng, size_t n) { return std::min(n - 1, static_cast<size_t>(Uniform01(rng) * double(n))); }

template <typename T>
void Shuffle(Rng& rng, std::vector<T>* v) {
  for (size_t i = v->size(); i > 1; --i) std::swap((*v)[i - 1], (*v)[Pick(rng, i)]);
}

// A random ground behind the target: a colour (a value level times per-channel factors) with a
// blurred noise texture.
cv::Mat RandomBackground(Rng& rng, cv::Size size) {
  const double v = U(rng, 40, 200);
  cv::Mat bg(size, CV_32FC3, cv::Scalar(v * U(rng, 0.6, 1.2), v * U(rng, 0.6, 1.2), v * U(rng, 0.6, 1.2)));
  cv::Mat noise(size, CV_32FC3);
  cv::RNG cvrng(rng());  // seeded from the run's generator
  cvrng.fill(noise, cv::RNG::NORMAL, 0, U(rng, 5, 30));
  cv::GaussianBlur(noise, noise, cv::Size(0, 0), U(rng, 0.7, 4));
  bg += noise;
  return bg;
}

// The chip with its background (outside the target's mask) replaced by a random ground.
cv::Mat SwapBackground(const cv::Mat& chip, const cv::Mat& mask, Rng& rng) {
  cv::Mat c, m, m3;
  chip.convertTo(c, CV_32FC3);
  mask.convertTo(m, CV_32F, 1.0 / 255);
  cv::merge(std::vector<cv::Mat>{m, m, m}, m3);
  const cv::Mat bg = RandomBackground(rng, chip.size());
  cv::Mat out32 = c.mul(m3) + bg.mul(cv::Scalar::all(1) - m3), out;
  out32.convertTo(out, CV_8UC3);  // saturating
  return out;
}

// The augmented 8-bit chip of an 8-bit 100x100 chip (mask: its target's pixels, may be empty).
cv::Mat Augment(const cv::Mat& chip_in, const cv::Mat& mask, const TrainOptions& o, Rng& rng) {
  const cv::Mat chip = !mask.empty() && Uniform01(rng) < kBackgroundSwap ? SwapBackground(chip_in, mask, rng) : chip_in;
  cv::Mat img = chip;
  if (Uniform01(rng) < 0.5) cv::flip(chip, img, 1);
  const double sw = U(rng, 0.85, 1.0), sh = U(rng, 0.85, 1.0);
  const double w = sw * img.cols, h = sh * img.rows;
  const BoundingBox crop{U(rng, 0, img.cols - w), U(rng, 0, img.rows - h), w, h};
  cv::Mat out = tracker::CutChipPixels(img, crop);
  // Lighting: overall brightness (sun, ambient, gain of the scenes) and a small per-channel tint.
  const double bright = U(rng, o.brightness_min, o.brightness_max);
  const cv::Scalar gain(bright * U(rng, 0.92, 1.08), bright * U(rng, 0.92, 1.08),
                        bright * U(rng, 0.92, 1.08));
  cv::multiply(out, gain, out);  // saturating on 8 bits
  if (Uniform01(rng) < 0.3) {
    const double sigma = U(rng, 0.5, 1.5);
    cv::GaussianBlur(out, out, cv::Size(0, 0), sigma);
  }
  if (o.random_erasing > 0 && Uniform01(rng) < o.random_erasing) {  // no draw when off: old runs reproduce
    // Random erasing (Zhong et al. 2020): a rectangle of 2-40 % of the chip, aspect 0.3-3.3,
    // filled with one random colour (an occluder).
    const double area = U(rng, 0.02, 0.4) * out.rows * out.cols, aspect = std::exp(U(rng, std::log(0.3), std::log(3.3)));
    const int h = std::min(out.rows, std::max(1, int(std::lround(std::sqrt(area * aspect)))));
    const int w = std::min(out.cols, std::max(1, int(std::lround(std::sqrt(area / aspect)))));
    const int x0 = int(Pick(rng, size_t(out.cols - w + 1))), y0 = int(Pick(rng, size_t(out.rows - h + 1)));
    const cv::Scalar fill(U(rng, 0, 255), U(rng, 0, 255), U(rng, 0, 255));
    out(cv::Rect(x0, y0, w, h)).setTo(fill);
  }
  if (Uniform01(rng) < o.downscale_fraction) {  // a farther target: down to 12-40 px and back
    const int side = static_cast<int>(U(rng, 12, 40));
    cv::Mat small;
    cv::resize(out, small, cv::Size(side, side), 0, 0, cv::INTER_AREA);
    cv::resize(small, out, out.size(), 0, 0, cv::INTER_LINEAR);
  }
  return out;
}

// Batch-hard triplet loss over a batch of embeddings with labels.
torch::Tensor BatchHardTriplet(const torch::Tensor& e, const torch::Tensor& labels, double margin) {
  const torch::Tensor sq = (e * e).sum(1, true);
  const torch::Tensor d2 = (sq + sq.t() - 2 * torch::matmul(e, e.t())).clamp_min(1e-12);
  const torch::Tensor d = d2.sqrt();
  const torch::Tensor same = labels.unsqueeze(0).eq(labels.unsqueeze(1));
  const torch::Tensor hardest_pos = (d * same.to(torch::kFloat32)).amax(1);
  const torch::Tensor hardest_neg = d.masked_fill(same, 1e9).amin(1);
  return torch::relu(hardest_pos - hardest_neg + margin).mean();
}

}  // namespace

std::vector<size_t> RoundRobinOverCameras(const std::vector<size_t>& shuffled,
                                          const std::vector<int>& camera_of) {
  std::vector<int> order_of_cameras;
  std::map<int, std::vector<size_t>> by_camera;
  for (size_t i : shuffled) {
    if (i >= camera_of.size()) throw std::invalid_argument("RoundRobinOverCameras: chip index out of range");
    if (by_camera[camera_of[i]].empty()) order_of_cameras.push_back(camera_of[i]);
    by_camera[camera_of[i]].push_back(i);
  }
  std::vector<size_t> out;
  for (size_t round = 0; out.size() < shuffled.size(); ++round)
    for (int c : order_of_cameras)
      if (round < by_camera[c].size()) out.push_back(by_camera[c][round]);
  return out;
}

bool TrainOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& f, const std::string& v, const std::string& rule) {
    *error = f + ": " + v + ": " + rule;
    return false;
  };
  if (arch != "plain" && arch != "attention") return fail("--arch", arch, "must be plain or attention");
  if (data_dir.empty()) return fail("--data", "\"\"", "required");
  if (out_path.empty()) return fail("--out", "\"\"", "required");
  {  // checked before any training: the first checkpoint is written after an epoch
    const std::filesystem::path parent = std::filesystem::path(out_path).parent_path();
    if (!parent.empty() && !std::filesystem::is_directory(parent))
      return fail("--out", out_path, "its folder " + parent.string() + " must exist");
  }
  if (epochs < 1 || epochs > 10000) return fail("--epochs", std::to_string(epochs), "must be in [1, 10000]");
  if (threads < 1 || threads > 256) return fail("--threads", std::to_string(threads), "must be in [1, 256]");
  if (p < 2 || p > 1024) return fail("--p", std::to_string(p), "must be in [2, 1024]");
  if (k < 2 || k > 64) return fail("--k", std::to_string(k), "must be in [2, 64]");
  if (max_steps < 0) return fail("max_steps", std::to_string(max_steps), "must be >= 0");
  if (!(learning_rate > 0 && learning_rate < 1))
    return fail("learning_rate", std::to_string(learning_rate), "must be in (0, 1)");
  if (!(validation_fraction >= 0 && validation_fraction <= 0.5))
    return fail("validation_fraction", std::to_string(validation_fraction), "must be in [0, 0.5]");
  if (input_px < 32 || input_px > 100)
    return fail("--input-px", std::to_string(input_px), "must be in [32, 100]");
  if (!(downscale_fraction >= 0 && downscale_fraction <= 1))
    return fail("--downscale-fraction", std::to_string(downscale_fraction), "must be in [0, 1]");
  if (!(brightness_min > 0 && brightness_min <= brightness_max && brightness_max <= 10))
    return fail("--brightness-min/--brightness-max",
                std::to_string(brightness_min) + ", " + std::to_string(brightness_max),
                "must satisfy 0 < min <= max <= 10");
  if (!tracker::learned::IsReidInputNorm(input_norm))
    return fail("--input-norm", input_norm, "must be fixed, chip-brightness, chip-colour or frame-grey-world");
  if (!(weight_decay >= 0 && weight_decay < 1))
    return fail("--weight-decay", std::to_string(weight_decay), "must be in [0, 1)");
  if (lr_schedule != "step" && lr_schedule != "cosine")
    return fail("--lr-schedule", lr_schedule, "must be step or cosine");
  if (!(label_smoothing >= 0 && label_smoothing < 0.5))
    return fail("--label-smoothing", std::to_string(label_smoothing), "must be in [0, 0.5)");
  if (!(random_erasing >= 0 && random_erasing <= 1))
    return fail("--random-erasing", std::to_string(random_erasing), "must be in [0, 1]");
  if (base_channels < tracker::learned::kMinBaseChannels || base_channels > tracker::learned::kMaxBaseChannels)
    return fail("--base-channels", std::to_string(base_channels),
                "must be in [" + std::to_string(tracker::learned::kMinBaseChannels) + ", " +
                    std::to_string(tracker::learned::kMaxBaseChannels) + "]");
  if (extra_blocks < 0 || extra_blocks > tracker::learned::kMaxExtraBlocks)
    return fail("--extra-blocks", std::to_string(extra_blocks),
                "must be in [0, " + std::to_string(tracker::learned::kMaxExtraBlocks) + "]");
  if (embedding_dim < 1 || heads < 1 || embedding_dim % heads != 0)
    return fail("embedding_dim", std::to_string(embedding_dim), "must be a positive multiple of heads");
  return true;
}

TrainResult TrainReid(const TrainOptions& o, const std::function<void(const TrainProgress&)>& progress) {
  std::string error;
  if (!o.IsValid(&error)) throw InputError("skytrack train reid", error);
  tracker::learned::KeepAllocatorBuffers();
  torch::set_num_threads(o.threads);
  torch::manual_seed(o.seed);
  std::seed_seq seq{o.seed, uint64_t{0x7a41}};
  Rng rng(seq);

  // Chips by identity; a seeded validation split of the identities.
  std::map<int, std::vector<MarketImage>> by_id;
  for (MarketImage& im : ReadMarketSplit(o.data_dir, kTrainDir))
    if (im.name.identity > 0) by_id[im.name.identity].push_back(std::move(im));
  std::vector<int> ids;
  for (const auto& [id, list] : by_id) ids.push_back(id);
  Shuffle(rng, &ids);
  const size_t n_val = ids.size() >= 10 ? static_cast<size_t>(std::lround(o.validation_fraction * double(ids.size()))) : 0;
  TrainResult result;
  std::vector<int> train_ids(ids.begin() + static_cast<long>(n_val), ids.end());
  std::sort(train_ids.begin(), train_ids.end());
  for (size_t i = 0; i < n_val; ++i)
    for (const MarketImage& im : by_id[ids[i]])
      result.validation.push_back({im.path, im.name.identity, im.name.camera});
  std::sort(result.validation.begin(), result.validation.end(),
            [](const LabelledImage& a, const LabelledImage& b) { return a.path < b.path; });
  if (static_cast<int>(train_ids.size()) < o.p)
    throw InputError((std::string(o.data_dir) + "/" + kTrainDir),
                     "has " + std::to_string(train_ids.size()) +
                         " training identities, fewer than P = " + std::to_string(o.p));
  std::vector<std::vector<cv::Mat>> chips(train_ids.size()), masks(train_ids.size());
  std::vector<std::vector<int>> cameras(train_ids.size());  // each chip's camera
  const std::filesystem::path mask_dir = std::filesystem::path(o.data_dir) / kMaskDir;
  // The frame-grey-world input: every chip balanced by its frame's colour before anything else
  // (what ChipEmbedder does for the tracker).
  const bool balance = o.input_norm == "frame-grey-world";
  const std::map<std::string, cv::Scalar> colours = balance ? ReadFrameColours(o.data_dir) : std::map<std::string, cv::Scalar>{};
  if (balance && colours.empty())
    throw InputError((std::filesystem::path(o.data_dir) / kFrameColourFile).string(),
                     "--input-norm frame-grey-world needs each chip's frame colour (made by skytrack dataset reid)");
  for (size_t c = 0; c < train_ids.size(); ++c)
    for (const MarketImage& im : by_id[train_ids[c]]) {
      cv::Mat img = cv::imread(im.path, cv::IMREAD_COLOR);
      if (img.empty()) throw InputError(im.path, "cannot read the image");
      cv::Mat chip = tracker::CutChipPixels(img, {0, 0, double(img.cols), double(img.rows)});
      if (balance) {
        const std::string file = std::filesystem::path(im.path).filename().string();
        const auto it = colours.find(file);
        if (it == colours.end())
          throw InputError((std::filesystem::path(o.data_dir) / kFrameColourFile).string(),
                           "has no row for " + file);
        chip = tracker::BalanceChipToFrame(chip, it->second);
      }
      chips[c].push_back(chip);
      cameras[c].push_back(im.name.camera);
      // Its mask, when the dataset has one (a bad one is bad input, named).
      cv::Mat mask;
      const std::filesystem::path mp = mask_dir / (std::filesystem::path(im.path).stem().string() + ".png");
      if (std::filesystem::is_regular_file(mp)) {
        mask = cv::imread(mp.string(), cv::IMREAD_GRAYSCALE);
        if (mask.empty()) throw InputError(mp.string(), "cannot read the mask");
        if (mask.size() != chip.size()) cv::resize(mask, mask, chip.size(), 0, 0, cv::INTER_AREA);
        ++result.training_masks;
      }
      masks[c].push_back(mask);
      ++result.training_chips;
    }
  result.training_identities = static_cast<int>(train_ids.size());

  tracker::learned::ReidNetConfig config;
  config.arch = o.arch;
  config.embedding_dim = o.embedding_dim;
  config.heads = o.heads;
  config.input_px = o.input_px;
  config.input_norm = o.input_norm;
  config.base_channels = o.base_channels;
  config.extra_blocks = o.extra_blocks;
  config.num_classes = static_cast<int64_t>(train_ids.size());
  ReidNet net(config);
  net->train();
  torch::optim::Adam optimizer(net->parameters(),
                               torch::optim::AdamOptions(o.learning_rate).weight_decay(o.weight_decay));
  // An epoch: as many chips as the training split holds.
  const int steps_per_epoch = std::max(1, result.training_chips / (o.p * o.k));
  const int total_steps = o.max_steps > 0 ? std::min(o.max_steps, steps_per_epoch * o.epochs)
                                          : steps_per_epoch * o.epochs;
  const std::string config_text = at::show_config();
  const size_t blas_at = config_text.find("BLAS_INFO=");
  result.blas = blas_at == std::string::npos
                    ? "unknown"
                    : config_text.substr(blas_at + 10, config_text.find_first_of(", \n", blas_at + 10) - blas_at - 10);
  const auto t0 = std::chrono::steady_clock::now();
  const int batch = o.p * o.k;
  for (int epoch = 1; epoch <= o.epochs && result.steps < total_steps; ++epoch) {
    // Step decay: x0.1 for the last 30 % of the epochs (cosine: set per step below).
    const double lr = o.learning_rate * (epoch > std::max(1, int(0.7 * o.epochs)) ? 0.1 : 1.0);
    for (auto& group : optimizer.param_groups())
      static_cast<torch::optim::AdamOptions&>(group.options()).lr(lr);
    // Identities in shuffled passes, as many passes as the epoch needs.
    std::vector<int> order;
    while (static_cast<int>(order.size()) < steps_per_epoch * o.p) {
      std::vector<int> pass(train_ids.size());
      for (size_t i = 0; i < pass.size(); ++i) pass[i] = static_cast<int>(i);
      Shuffle(rng, &pass);
      order.insert(order.end(), pass.begin(), pass.end());
    }
    double epoch_sum = 0;
    int epoch_steps = 0;
    for (int s = 0; s < steps_per_epoch && result.steps < total_steps; ++s) {
      std::vector<cv::Mat> batch_chips;
      std::vector<int64_t> labels;
      for (int pi = 0; pi < o.p; ++pi) {
        const int cls = order[size_t(s * o.p + pi)];
        const auto& mine = chips[size_t(cls)];
        std::vector<size_t> pick(mine.size());
        for (size_t i = 0; i < pick.size(); ++i) pick[i] = i;
        Shuffle(rng, &pick);
        if (o.camera_balanced) pick = RoundRobinOverCameras(pick, cameras[size_t(cls)]);
        for (int ki = 0; ki < o.k; ++ki) {
          const size_t at = ki < static_cast<int>(pick.size()) ? pick[size_t(ki)] : Pick(rng, mine.size());
          batch_chips.push_back(Augment(mine[at], masks[size_t(cls)][at], o, rng));
          labels.push_back(cls);
        }
      }
      const torch::Tensor x = tracker::learned::ChipsToTensor(batch_chips);
      const torch::Tensor y = torch::tensor(labels, torch::kInt64);
      if (o.lr_schedule == "cosine") {
        // Cosine from the learning rate down to 1 % of it over all steps, after the warm-up.
        const double t = double(result.steps) / std::max(1, total_steps - 1);
        const double cos_lr = o.learning_rate * (0.01 + 0.99 * 0.5 * (1 + std::cos(3.14159265358979323846 * t)));
        for (auto& group : optimizer.param_groups())
          static_cast<torch::optim::AdamOptions&>(group.options())
              .lr(epoch == 1 ? o.learning_rate * (s + 1) / steps_per_epoch : cos_lr);
      } else if (epoch == 1) {  // linear warm-up over the first epoch
        for (auto& group : optimizer.param_groups())
          static_cast<torch::optim::AdamOptions&>(group.options()).lr(lr * (s + 1) / steps_per_epoch);
      }
      optimizer.zero_grad();
      const torch::Tensor e = net->Embed(x);
      const torch::Tensor loss =
          BatchHardTriplet(e, y, o.margin) +
          torch::nn::functional::cross_entropy(
              net->Classify(e), y, torch::nn::functional::CrossEntropyFuncOptions().label_smoothing(o.label_smoothing));
      loss.backward();
      optimizer.step();
      const double l = loss.item<double>();
      result.step_loss.push_back(l);
      epoch_sum += l;
      ++epoch_steps;
      ++result.steps;
      if (progress) {
        TrainProgress p;
        p.epoch = epoch;
        p.epochs = o.epochs;
        p.step = s + 1;
        p.steps_per_epoch = steps_per_epoch;
        p.loss = l;
        p.elapsed_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        p.remaining_s = p.elapsed_s / result.steps * (total_steps - result.steps);
        progress(p);
      }
    }
    result.epoch_loss.push_back(epoch_sum / std::max(1, epoch_steps));
    net->eval();
    tracker::learned::SaveReidNet(net, o.out_path);  // the checkpoint of this epoch
    net->train();
  }
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  result.chips_per_s = result.seconds > 0 ? result.steps * double(batch) / result.seconds : 0;
  return result;
}

}  // namespace skytrack::learn
