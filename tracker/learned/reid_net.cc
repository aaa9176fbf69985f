// The one torch translation unit of tracker/learned: the networks, their file format and the
// chip embedder behind tracker/learned/embedder.h.
#include "tracker/learned/reid_net.h"

#include <malloc.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <map>
#include <mutex>
#include <stdexcept>

#include "core/error.h"
#include "tracker/learned/embedder.h"
#include "tracker/observation.h"
#include "tracker/sequence.h"

namespace skytrack::tracker::learned {
namespace {

// Chips a forward pass of inference embeds at most (ChipEmbedder::Run).
constexpr int64_t kEmbedChunk = 16;

namespace nn = torch::nn;
constexpr int64_t kNeckDim = 64;
constexpr const char* kFormat = "skytrack-reid-1";
constexpr float kInputMean = 0.45f, kInputSd = 0.25f;  // of pixel / 255, every channel
constexpr float kMinChipMean = 0.02f;  // of pixel / 255: the floor of a chip's mean brightness

// 3x3 conv (no bias), batch norm, ReLU, appended to `seq` (nn::Sequential cannot nest).
void AddConvBlock(nn::Sequential& seq, int64_t in, int64_t out, int64_t stride) {
  seq->push_back(nn::Conv2d(nn::Conv2dOptions(in, out, 3).stride(stride).padding(1).bias(false)));
  seq->push_back(nn::BatchNorm2d(out));
  seq->push_back(nn::ReLU());
}

}  // namespace

bool IsReidInputNorm(const std::string& name) {
  return name == "fixed" || name == "chip-brightness" || name == "chip-colour" || name == "frame-grey-world";
}

bool NormalisesByChipMean(const std::string& input_norm) {
  return input_norm == "chip-brightness" || input_norm == "chip-colour";
}

int64_t FeatureMapSide(int64_t input_px) {
  const int64_t conv1 = (input_px - 1) / 2 + 1;  // 3x3, stride 2, padding 1
  return conv1 / 2 / 2;                          // two 2x2 max-pools
}

ReidNetImpl::ReidNetImpl(const ReidNetConfig& c) : config_(c) {
  if (c.input_px < kMinInputPx || c.input_px > kChipSizePx)
    throw std::invalid_argument("ReidNet: input_px must be in [" + std::to_string(kMinInputPx) +
                                ", " + std::to_string(kChipSizePx) + "]");
  const int64_t side = FeatureMapSide(c.input_px), tokens = side * side;
  if (c.arch != "plain" && c.arch != "attention")
    throw std::invalid_argument("ReidNet: unknown arch " + c.arch);
  if (!IsReidInputNorm(c.input_norm))
    throw std::invalid_argument("ReidNet: unknown input_norm " + c.input_norm);
  if (c.embedding_dim < 1 || c.heads < 1 || c.embedding_dim % c.heads != 0)
    throw std::invalid_argument("ReidNet: embedding_dim must be a positive multiple of heads");
  if (c.base_channels < kMinBaseChannels || c.base_channels > kMaxBaseChannels)
    throw std::invalid_argument("ReidNet: base_channels must be in [" + std::to_string(kMinBaseChannels) +
                                ", " + std::to_string(kMaxBaseChannels) + "]");
  if (c.extra_blocks < 0 || c.extra_blocks > kMaxExtraBlocks)
    throw std::invalid_argument("ReidNet: extra_blocks must be in [0, " + std::to_string(kMaxExtraBlocks) + "]");
  const int64_t n = c.base_channels, top = 4 * n;
  nn::Sequential backbone;
  AddConvBlock(backbone, 3, n, 2);
  backbone->push_back(nn::MaxPool2d(2));
  AddConvBlock(backbone, n, 2 * n, 1);
  backbone->push_back(nn::MaxPool2d(2));
  AddConvBlock(backbone, 2 * n, top, 1);
  for (int64_t i = 0; i <= c.extra_blocks; ++i) AddConvBlock(backbone, top, top, 1);
  backbone_ = register_module("backbone", backbone);
  if (c.arch == "plain") {
    mlp_ = register_module(
        "mlp", nn::Sequential(nn::MaxPool2d(2), nn::Flatten(), nn::Linear(top * (side / 2) * (side / 2), 256),
                              nn::BatchNorm1d(256), nn::ReLU(), nn::Linear(256, c.embedding_dim)));
  } else {
    neck_ = register_module("neck", nn::Sequential(nn::Conv2d(nn::Conv2dOptions(top, kNeckDim, 1)),
                                                   nn::BatchNorm2d(kNeckDim), nn::ReLU()));
    position_ = register_parameter("position", torch::randn({1, tokens, kNeckDim}) * 0.02);
    qkv_ = register_module("qkv", nn::Linear(kNeckDim, 3 * kNeckDim));
    attn_out_ = register_module("attn_out", nn::Linear(kNeckDim, kNeckDim));
    gate_ = register_module("gate", nn::Linear(kNeckDim, 1));
    norm1_ = register_module("norm1", nn::LayerNorm(nn::LayerNormOptions({kNeckDim})));
    ffn1_ = register_module("ffn1", nn::Linear(kNeckDim, 2 * kNeckDim));
    ffn2_ = register_module("ffn2", nn::Linear(2 * kNeckDim, kNeckDim));
    norm2_ = register_module("norm2", nn::LayerNorm(nn::LayerNormOptions({kNeckDim})));
    head_queries_ = register_parameter("head_queries", torch::randn({c.heads, kNeckDim}) * 0.1);
    head_proj_ = register_module("head_proj", nn::Linear(kNeckDim, c.embedding_dim / c.heads));
  }
  if (c.num_classes > 0) {
    // BNNeck (Luo et al. 2019): the classifier sees the batch-normalised embedding, the triplet
    // loss and inference the embedding itself.
    bnneck_ = register_module("bnneck", nn::BatchNorm1d(nn::BatchNormOptions(c.embedding_dim)));
    classifier_ = register_module(
        "classifier", nn::Linear(nn::LinearOptions(c.embedding_dim, c.num_classes).bias(false)));
  }
}

namespace {

// A Sequential's (conv, batch norm, ReLU) triples folded into steps, its max-pools kept.
std::vector<ReidNetImpl::FoldedStep> FoldSequential(const nn::Sequential& seq) {
  std::vector<ReidNetImpl::FoldedStep> steps;
  for (size_t i = 0; i < seq->size(); ++i) {
    if (seq->ptr(i)->as<nn::MaxPool2d>()) {
      steps.emplace_back();
      continue;
    }
    auto* conv = seq->ptr(i)->as<nn::Conv2d>();
    auto* bn = i + 2 < seq->size() ? seq->ptr(i + 1)->as<nn::BatchNorm2d>() : nullptr;
    if (!conv || !bn || !seq->ptr(i + 2)->as<nn::ReLU>())
      throw std::logic_error("ReidNet::FoldBatchNorm: not a (conv, batch norm, ReLU) sequence");
    const double eps = bn->options.eps();
    const torch::Tensor scale = bn->weight / torch::sqrt(bn->running_var + eps);  // [out]
    ReidNetImpl::FoldedStep s;
    s.weight = (conv->weight * scale.view({-1, 1, 1, 1})).contiguous(torch::MemoryFormat::ChannelsLast);
    const torch::Tensor b = conv->options.bias() ? conv->bias : torch::zeros_like(bn->running_mean);
    s.bias = ((b - bn->running_mean) * scale + bn->bias).contiguous();
    s.stride = conv->options.stride()->at(0);
    s.padding = c10::get<torch::ExpandingArray<2>>(conv->options.padding())->at(0);
    steps.push_back(s);
    i += 2;
  }
  return steps;
}

torch::Tensor RunFolded(const std::vector<ReidNetImpl::FoldedStep>& steps, torch::Tensor x) {
  for (const ReidNetImpl::FoldedStep& s : steps) {
    if (!s.weight.defined()) {
      x = torch::max_pool2d(x, 2);
      continue;
    }
    x = torch::conv2d(x, s.weight, s.bias, s.stride, s.padding);
    x.relu_();
  }
  return x;
}

}  // namespace

torch::Tensor AreaAverageChannelsLast(const torch::Tensor& x_in, int64_t out_px) {
  const torch::Tensor x = x_in.contiguous();
  const int64_t b = x.size(0), c = x.size(1), h = x.size(2), w = x.size(3), p = out_px;
  // adaptive_avg_pool2d's windows: [floor(i in / out), ceil((i + 1) in / out)).
  auto windows = [p](int64_t in) {
    std::vector<std::pair<int64_t, int64_t>> win(static_cast<size_t>(p));
    for (int64_t i = 0; i < p; ++i) win[size_t(i)] = {i * in / p, ((i + 1) * in + p - 1) / p};
    return win;
  };
  const auto rows = windows(h), cols = windows(w);
  torch::Tensor out = torch::empty({b, c, p, p}, x.options().memory_format(torch::MemoryFormat::ChannelsLast));
  const float* src = x.data_ptr<float>();
  float* dst = out.data_ptr<float>();  // [b][y][x][c]
  std::vector<float> across(size_t(h * p));  // one plane averaged along its rows: [y][ox]
  for (int64_t bi = 0; bi < b; ++bi)
    for (int64_t ci = 0; ci < c; ++ci) {
      const float* plane = src + (bi * c + ci) * h * w;
      for (int64_t y = 0; y < h; ++y)
        for (int64_t ox = 0; ox < p; ++ox) {
          const auto [x0, x1] = cols[size_t(ox)];
          float s = 0;
          for (int64_t xx = x0; xx < x1; ++xx) s += plane[y * w + xx];
          across[size_t(y * p + ox)] = s / float(x1 - x0);
        }
      for (int64_t oy = 0; oy < p; ++oy) {
        const auto [y0, y1] = rows[size_t(oy)];
        for (int64_t ox = 0; ox < p; ++ox) {
          float s = 0;
          for (int64_t y = y0; y < y1; ++y) s += across[size_t(y * p + ox)];
          dst[((bi * p + oy) * p + ox) * c + ci] = s / float(y1 - y0);
        }
      }
    }
  return out;
}

torch::Tensor ReidNetImpl::Embed(torch::Tensor x) {
  if (!is_training()) {
    // Inference: the same arithmetic in channels-last memory (libtorch's CPU max-pooling is much
    // faster there), the area average by AreaAverageChannelsLast instead of adaptive_avg_pool2d,
    // and the input normalisation, an affine map per chip, after the average (they commute; the
    // chip's mean is still taken over the chip as cut). BM_EmbedPerChip measures it
    // (bench/README.md). Training keeps EmbedAsTrained: its numerics stay.
    const torch::Tensor mx = NormalisesByChipMean(config_.input_norm) ? ChipMean(x) : torch::Tensor();
    x = x.size(2) != config_.input_px || x.size(3) != config_.input_px
            ? AreaAverageChannelsLast(x, config_.input_px)
            : x.contiguous(torch::MemoryFormat::ChannelsLast);
    if (mx.defined()) x = NormaliseByChipMean(x, mx);
    return Head(Backbone(x), true);
  }
  return EmbedAsTrained(x);
}

namespace {

// The scaled chips' area average to p x p ([B, 3, p, p] channels-last; adaptive_avg_pool2d's
// windows [floor(i in / p), ceil((i + 1) in / p))) and each chip's mean of the scaled chip over
// all channels [B, 1, 1, 1] and per channel [B, 3, 1, 1], from integer sums of the 8-bit chips.
torch::Tensor ChipsToInputChannelsLast(const std::vector<cv::Mat>& chips, int64_t p,
                                       torch::Tensor* mean_all, torch::Tensor* mean_channel) {
  const int64_t n = static_cast<int64_t>(chips.size()), s = kChipSizePx;
  constexpr float kScale = 1.0f / (255.0f * kInputSd), kShift = -kInputMean / kInputSd;
  std::vector<std::pair<int, int>> win(static_cast<size_t>(p));
  for (int64_t i = 0; i < p; ++i) win[size_t(i)] = {int(i * s / p), int(((i + 1) * s + p - 1) / p)};
  torch::Tensor out = torch::empty({n, 3, p, p}, torch::TensorOptions(torch::kFloat32).memory_format(torch::MemoryFormat::ChannelsLast));
  *mean_all = torch::empty({n, 1, 1, 1});
  *mean_channel = torch::empty({n, 3, 1, 1});
  float *dst = out.data_ptr<float>(), *pa = mean_all->data_ptr<float>(), *pc = mean_channel->data_ptr<float>();
  // Rows first, then columns: each output row's window of rows summed into `rows_sum` (a
  // contiguous run of 3 s values, which the compiler vectorises), then its column windows.
  // Integer sums, so the input is the same whatever the order.
  std::vector<int32_t> rows_sum(size_t(s * 3)), all_rows(size_t(s * 3));
  for (int64_t i = 0; i < n; ++i) {
    const cv::Mat& c = chips[size_t(i)];
    if (c.type() != CV_8UC3 || c.rows != s || c.cols != s)
      throw std::invalid_argument("ChipEmbedder: a chip is not CV_8UC3 kChipSizePx square (CutChipPixels)");
    const int row_values = int(s * 3);
    std::fill(all_rows.begin(), all_rows.end(), 0);
    for (int y = 0; y < s; ++y) {
      const uchar* row = c.ptr<uchar>(y);
      int32_t* acc = all_rows.data();
      for (int k = 0; k < row_values; ++k) acc[k] += row[k];
    }
    int64_t total[3] = {0, 0, 0};
    for (int x = 0; x < s; ++x)
      for (int ch = 0; ch < 3; ++ch) total[ch] += all_rows[size_t(3 * x + ch)];
    float* o = dst + i * p * p * 3;  // [oy][ox][c]
    for (int64_t oy = 0; oy < p; ++oy) {
      const auto [y0, y1] = win[size_t(oy)];
      int32_t* acc = rows_sum.data();
      std::fill(rows_sum.begin(), rows_sum.end(), 0);
      for (int y = y0; y < y1; ++y) {
        const uchar* row = c.ptr<uchar>(y);
        for (int k = 0; k < row_values; ++k) acc[k] += row[k];
      }
      for (int64_t ox = 0; ox < p; ++ox) {
        const auto [x0, x1] = win[size_t(ox)];
        const float inv = 1.0f / float((y1 - y0) * (x1 - x0));
        for (int ch = 0; ch < 3; ++ch) {
          int32_t sum = 0;
          for (int x = x0; x < x1; ++x) sum += acc[3 * x + ch];
          o[(oy * p + ox) * 3 + ch] = float(sum) * inv * kScale + kShift;
        }
      }
    }
    const double values = double(s) * double(s);
    for (int ch = 0; ch < 3; ++ch) pc[i * 3 + ch] = float(double(total[ch]) / values) * kScale + kShift;
    pa[i] = float(double(total[0] + total[1] + total[2]) / (3 * values)) * kScale + kShift;
  }
  return out;
}

}  // namespace

torch::Tensor ReidNetImpl::EmbedChips(const std::vector<cv::Mat>& chips) {
  torch::Tensor mean_all, mean_channel;
  torch::Tensor x = ChipsToInputChannelsLast(chips, config_.input_px, &mean_all, &mean_channel);
  if (NormalisesByChipMean(config_.input_norm))
    x = NormaliseByChipMean(x, config_.input_norm == "chip-brightness" ? mean_all : mean_channel);
  return Head(Backbone(x), true);
}

torch::Tensor ReidNetImpl::EmbedAsTrained(torch::Tensor x) {
  if (NormalisesByChipMean(config_.input_norm)) x = NormaliseByChipMean(x, ChipMean(x));
  if (x.size(2) != config_.input_px || x.size(3) != config_.input_px)
    x = torch::adaptive_avg_pool2d(x, {config_.input_px, config_.input_px});
  return Head(backbone_->forward(x), false);
}

torch::Tensor ReidNetImpl::ChipMean(const torch::Tensor& x) const {
  return config_.input_norm == "chip-brightness" ? x.mean({1, 2, 3}, /*keepdim=*/true)
                                                 : x.mean({2, 3}, /*keepdim=*/true);
}

torch::Tensor ReidNetImpl::NormaliseByChipMean(const torch::Tensor& x, const torch::Tensor& mx) const {
  // Back to p = pixel / 255 = sd x + mean, divided by the chip's mean m (of all channels, or of
  // each; floored: a black chip stays finite), centred at the typical ratio 1 with the fixed
  // spread: k (p / m - 1), k = mean / sd. As one multiply-add, x (k sd / m) + (k mean / m - k),
  // with m = sd mean(x) + mean.
  constexpr float k = kInputMean / kInputSd;
  const torch::Tensor inv_m = (mx * kInputSd + kInputMean).clamp_min(kMinChipMean).reciprocal();
  return torch::addcmul(inv_m * (k * kInputMean) - k, x, inv_m * (k * kInputSd));
}

torch::Tensor ReidNetImpl::Head(torch::Tensor x, bool folded) {  // x: the backbone's [B, 4 base, S, S]
  if (config_.arch == "plain") return mlp_->forward(x);
  const int64_t b = x.size(0), heads = config_.heads, d = kNeckDim, dh = kNeckDim / heads;
  // Neck: project, tokens [B, L, d] with positions.
  const torch::Tensor projected = folded && !folded_neck_.empty() ? RunFolded(folded_neck_, x) : neck_->forward(x);
  torch::Tensor t = projected.flatten(2).transpose(1, 2) + position_;
  const int64_t l = t.size(1);
  // Decoder: global multi-head self-attention over the spatial tokens.
  const auto qkv = qkv_->forward(t).view({b, l, 3, heads, dh}).permute({2, 0, 3, 1, 4});
  const torch::Tensor q = qkv[0], k = qkv[1], v = qkv[2];  // [B, h, L, dh]
  const torch::Tensor att = torch::softmax(torch::matmul(q, k.transpose(-2, -1)) / std::sqrt(double(dh)), -1);
  const torch::Tensor mixed = torch::matmul(att, v).transpose(1, 2).reshape({b, l, d});
  t = norm1_->forward(t + attn_out_->forward(mixed));
  t = norm2_->forward(t + ffn2_->forward(torch::relu(ffn1_->forward(t))));
  // Suppress irrelevant locations: a learned gate in [0, 1] per token.
  t = t * torch::sigmoid(gate_->forward(t));
  // Head: each query pools its own areas (softmax over locations) into its own embedding.
  const torch::Tensor scores = torch::matmul(t, head_queries_.t()) / std::sqrt(double(d));  // [B, L, H]
  const torch::Tensor weights = torch::softmax(scores, 1);
  const torch::Tensor pooled = torch::matmul(weights.transpose(1, 2), t);  // [B, H, d]
  return head_proj_->forward(pooled).reshape({b, config_.embedding_dim});
}

void ReidNetImpl::FoldBatchNorm() {
  if (is_training()) throw std::logic_error("ReidNet::FoldBatchNorm: eval mode only");
  torch::NoGradGuard no_grad;
  folded_ = FoldSequential(backbone_);
  if (neck_) folded_neck_ = FoldSequential(neck_);
}

void ReidNetImpl::train(bool on) {
  if (on) {
    folded_.clear();
    folded_neck_.clear();
  }
  torch::nn::Module::train(on);
}

torch::Tensor ReidNetImpl::Backbone(const torch::Tensor& x) {
  return folded_.empty() ? backbone_->forward(x) : RunFolded(folded_, x);
}

torch::Tensor ReidNetImpl::Classify(const torch::Tensor& embedding) {
  if (!classifier_) throw std::logic_error("ReidNet: no classifier");
  return classifier_->forward(bnneck_->forward(embedding));
}

void SaveReidNet(ReidNet& net, const std::string& path) {
  torch::serialize::OutputArchive archive;
  const ReidNetConfig& c = net->config();
  archive.write("skytrack_format", torch::IValue(std::string(kFormat)));
  archive.write("skytrack_arch", torch::IValue(c.arch));
  archive.write("skytrack_embedding_dim", torch::IValue(c.embedding_dim));
  archive.write("skytrack_num_classes", torch::IValue(c.num_classes));
  archive.write("skytrack_heads", torch::IValue(c.heads));
  archive.write("skytrack_input_px", torch::IValue(c.input_px));
  archive.write("skytrack_input_norm", torch::IValue(c.input_norm));
  archive.write("skytrack_base_channels", torch::IValue(c.base_channels));
  archive.write("skytrack_extra_blocks", torch::IValue(c.extra_blocks));
  net->save(archive);
  const std::string tmp = path + ".tmp";
  archive.save_to(tmp);
  std::filesystem::rename(tmp, path);
}

ReidNet LoadReidNet(const std::string& path) {
  if (!std::filesystem::is_regular_file(path))
    throw InputError(path, "model file not found (expected a MODEL.pt written by skytrack train reid)");
  try {
    torch::serialize::InputArchive archive;
    archive.load_from(path);
    torch::IValue v;
    if (!archive.try_read("skytrack_format", v) || !v.isString() || v.toStringRef() != kFormat)
      throw InputError(path, "not a skytrack re-identification model (no skytrack_format '" +
                                 std::string(kFormat) + "')");
    ReidNetConfig c;
    archive.read("skytrack_arch", v);
    c.arch = v.toStringRef();
    archive.read("skytrack_embedding_dim", v);
    c.embedding_dim = v.toInt();
    archive.read("skytrack_num_classes", v);
    c.num_classes = v.toInt();
    archive.read("skytrack_heads", v);
    c.heads = v.toInt();
    if (archive.try_read("skytrack_input_px", v)) c.input_px = v.toInt();
    if (archive.try_read("skytrack_input_norm", v)) {
      if (!v.isString() || !IsReidInputNorm(v.toStringRef()))
        throw InputError(path, "skytrack_input_norm must be fixed, chip-brightness, chip-colour or frame-grey-world");
      c.input_norm = v.toStringRef();
    }
    if (archive.try_read("skytrack_base_channels", v)) c.base_channels = v.toInt();
    if (archive.try_read("skytrack_extra_blocks", v)) c.extra_blocks = v.toInt();
    if (c.base_channels < kMinBaseChannels || c.base_channels > kMaxBaseChannels ||
        c.extra_blocks < 0 || c.extra_blocks > kMaxExtraBlocks)
      throw InputError(path, "skytrack_base_channels " + std::to_string(c.base_channels) +
                                 " must be in [" + std::to_string(kMinBaseChannels) + ", " +
                                 std::to_string(kMaxBaseChannels) + "] and skytrack_extra_blocks " +
                                 std::to_string(c.extra_blocks) + " in [0, " +
                                 std::to_string(kMaxExtraBlocks) + "]");
    if (c.input_px < kMinInputPx || c.input_px > kChipSizePx)
      throw InputError(path, "skytrack_input_px " + std::to_string(c.input_px) + " must be in [" +
                                 std::to_string(kMinInputPx) + ", " +
                                 std::to_string(kChipSizePx) + "]");
    ReidNet net(c);
    net->load(archive);
    return net;
  } catch (const InputError&) {
    throw;
  } catch (const std::exception& e) {  // c10::Error and friends: corrupt, truncated, wrong file
    std::string what = e.what();
    what = what.substr(0, what.find('\n'));
    throw InputError(path, "cannot read the model: " + what);
  }
}

torch::Tensor ChipsToTensor(const std::vector<cv::Mat>& chips) {
  const int64_t n = static_cast<int64_t>(chips.size()), s = kChipSizePx;
  torch::Tensor out = torch::empty({n, 3, s, s}, torch::kFloat32);
  float* dst = out.data_ptr<float>();
  // Fixed scaling, the same for every chip (absolute colour is what tells people apart).
  constexpr float kScale = 1.0f / (255.0f * kInputSd), kShift = -kInputMean / kInputSd;
  for (int64_t i = 0; i < n; ++i) {
    const cv::Mat& c = chips[size_t(i)];
    if (c.type() != CV_8UC3 || c.rows != s || c.cols != s)
      throw std::invalid_argument(
          "ChipEmbedder: a chip is not CV_8UC3 kChipSizePx square (CutChipPixels)");
    for (int y = 0; y < s; ++y) {
      const uchar* row = c.ptr<uchar>(y);
      for (int x = 0; x < s; ++x)
        for (int ch = 0; ch < 3; ++ch)
          dst[((i * 3 + ch) * s + y) * s + x] = float(row[x * 3 + ch]) * kScale + kShift;
    }
  }
  return out;
}

// ---------------------------------------------------------------------------------------------
float EuclideanDistance(const float* a, const float* b, int dim) {
  double s = 0;
  for (int i = 0; i < dim; ++i) {
    const double d = double(a[i]) - double(b[i]);
    s += d * d;
  }
  return static_cast<float>(std::sqrt(s));
}

struct ChipEmbedder::Impl {
  ReidNet net{nullptr};
  int parameters = 0;
  // The previous batch (deep copies) and its rows.
  mutable std::mutex mutex;
  mutable std::vector<cv::Mat> last_chips;
  mutable Embeddings last;
  mutable long reused = 0;
};

namespace {

bool SameChips(const std::vector<cv::Mat>& a, const std::vector<cv::Mat>& b) {
  if (a.size() != b.size()) return false;
  for (size_t i = 0; i < a.size(); ++i) {
    const cv::Mat& x = a[i];
    const cv::Mat& y = b[i];
    if (x.type() != y.type() || x.rows != y.rows || x.cols != y.cols) return false;
    const size_t row_bytes = size_t(x.cols) * x.elemSize();
    for (int r = 0; r < x.rows; ++r)
      if (std::memcmp(x.ptr(r), y.ptr(r), row_bytes) != 0) return false;
  }
  return true;
}

}  // namespace

ChipEmbedder::ChipEmbedder(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
ChipEmbedder::~ChipEmbedder() = default;

void KeepAllocatorBuffers() {
  static std::once_flag once;
  std::call_once(once, [] {
    mallopt(M_MMAP_THRESHOLD, 32 * 1024 * 1024);
    mallopt(M_TRIM_THRESHOLD, 1024 * 1024 * 1024);
  });
}

std::unique_ptr<ChipEmbedder> ChipEmbedder::Load(const std::string& model_path, int threads) {
  if (threads < 1) throw std::invalid_argument("ChipEmbedder: threads must be >= 1");
  KeepAllocatorBuffers();
  torch::set_num_threads(threads);
  auto impl = std::make_unique<Impl>();
  impl->net = LoadReidNet(model_path);
  impl->net->eval();
  impl->net->FoldBatchNorm();
  for (const auto& p : impl->net->parameters()) impl->parameters += static_cast<int>(p.numel());
  return std::unique_ptr<ChipEmbedder>(new ChipEmbedder(std::move(impl)));
}

std::shared_ptr<const ChipEmbedder> ChipEmbedder::Shared(const std::string& model_path, int threads) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::path canonical = fs::weakly_canonical(model_path, ec);
  const std::string name = ec ? model_path : canonical.string();
  const auto size = fs::file_size(model_path, ec);
  const auto time = ec ? fs::file_time_type{} : fs::last_write_time(model_path, ec);
  const std::string key = name + "|" + std::to_string(threads) + "|" +
                          std::to_string(ec ? 0 : size) + "|" +
                          std::to_string(time.time_since_epoch().count());
  static std::mutex mutex;
  static std::map<std::string, std::weak_ptr<const ChipEmbedder>> registry;
  std::lock_guard<std::mutex> lock(mutex);
  if (auto alive = registry[key].lock()) return alive;
  std::shared_ptr<const ChipEmbedder> loaded = Load(model_path, threads);
  registry[key] = loaded;
  return loaded;
}

long ChipEmbedder::reused_batches() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  return impl_->reused;
}

const std::string& ChipEmbedder::arch() const { return impl_->net->config().arch; }
int ChipEmbedder::dim() const { return static_cast<int>(impl_->net->config().embedding_dim); }
int ChipEmbedder::parameters() const { return impl_->parameters; }
int ChipEmbedder::input_px() const { return static_cast<int>(impl_->net->config().input_px); }

Embeddings ChipEmbedder::Run(const std::vector<cv::Mat>& chips_in,
                             const std::vector<cv::Scalar>& frame_means_bgr, bool as_trained) const {
  Embeddings e;
  e.dim = dim();
  e.rows = static_cast<int>(chips_in.size());
  if (chips_in.empty()) return e;
  if (!frame_means_bgr.empty() && frame_means_bgr.size() != chips_in.size())
    throw std::invalid_argument("ChipEmbedder: " + std::to_string(frame_means_bgr.size()) +
                                " frame colours for " + std::to_string(chips_in.size()) + " chips");
  // A frame-grey-world model reads each chip balanced by its frame's colour.
  std::vector<cv::Mat> balanced;
  if (needs_frame_colour()) {
    balanced.reserve(chips_in.size());
    for (size_t i = 0; i < chips_in.size(); ++i) {
      if (chips_in[i].type() != CV_8UC3)
        throw std::invalid_argument("ChipEmbedder: a chip is not CV_8UC3 kChipSizePx square (CutChipPixels)");
      balanced.push_back(BalanceChipToFrame(
          chips_in[i], frame_means_bgr.empty() ? cv::Scalar(0, 0, 0) : frame_means_bgr[i]));
    }
  }
  const std::vector<cv::Mat>& chips = needs_frame_colour() ? balanced : chips_in;
  std::lock_guard<std::mutex> lock(impl_->mutex);
  if (!as_trained && SameChips(chips, impl_->last_chips)) {
    ++impl_->reused;
    return impl_->last;
  }
  torch::NoGradGuard no_grad;
  if (as_trained) {
    const torch::Tensor out = impl_->net->EmbedAsTrained(ChipsToTensor(chips)).contiguous();
    e.data.assign(out.data_ptr<float>(), out.data_ptr<float>() + out.numel());
  } else {
    // In chunks of kEmbedChunk chips: a frame's 30-50 chips in one batch ran 2-4x slower per
    // chip on the 2-core machine (intermediates of 10+ MB out of cache; docs/experiments.md,
    // "DeepEKF under crowds"), chunks of 16 3-5 % faster than chunks of 8 and level with 32
    // ("The re-identification networks' inference, again"); each chip's embedding does not
    // depend on the others. The input tensor too is made per chunk (one of the whole frame,
    // 4 MB, cost as much again).
    std::vector<cv::Mat> chunk;
    for (size_t i = 0; i < chips.size(); i += size_t(kEmbedChunk)) {
      chunk.assign(chips.begin() + std::ptrdiff_t(i),
                   chips.begin() + std::ptrdiff_t(std::min(chips.size(), i + size_t(kEmbedChunk))));
      const torch::Tensor out = impl_->net->EmbedChips(chunk).contiguous();
      e.data.insert(e.data.end(), out.data_ptr<float>(), out.data_ptr<float>() + out.numel());
    }
  }
  if (as_trained) return e;  // never kept for reuse
  impl_->last_chips.clear();
  for (const cv::Mat& c : chips) impl_->last_chips.push_back(c.clone());
  impl_->last = e;
  return e;
}

Embeddings ChipEmbedder::Embed(const std::vector<cv::Mat>& chips,
                               const std::vector<cv::Scalar>& frame_means_bgr) const {
  return Run(chips, frame_means_bgr, false);
}
Embeddings ChipEmbedder::EmbedAsTrained(const std::vector<cv::Mat>& chips,
                                        const std::vector<cv::Scalar>& frame_means_bgr) const {
  return Run(chips, frame_means_bgr, true);
}
const std::string& ChipEmbedder::input_norm() const { return impl_->net->config().input_norm; }
bool ChipEmbedder::needs_frame_colour() const { return input_norm() == "frame-grey-world"; }

}  // namespace skytrack::tracker::learned
