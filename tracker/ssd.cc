#include "tracker/ssd.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>

#include <opencv2/core/hal/hal.hpp>
#include <opencv2/imgproc.hpp>

namespace skytrack::tracker {

const OptionTable<SsdOptions>& SsdOptionTable() {
  using O = SsdOptions;
  static const auto t = OptionTable<O>()
      .Int("gallery_size", &O::gallery_size, OptionRange::Closed(1, 100),
           "most recent chips kept per track")
      .Real("sigma2", &O::sigma2, OptionRange::Above(0), "scale of SSD/N in the likelihood")
      .Real("null_ssd_per_value", &O::null_ssd_per_value, OptionRange::AtLeast(0),
            "SSD/N at which the llr is 0");
  return t;
}

bool SsdOptions::IsValid(std::string* error) const { return SsdOptionTable().Check(*this, error); }

double ChipSsd(const cv::Mat& a, const cv::Mat& b) {
  if (a.depth() == CV_32F && a.type() == b.type() && a.size() == b.size() && a.isContinuous() &&
      b.isContinuous()) {
    const size_t n = a.total() * a.channels();
    if (n <= static_cast<size_t>(std::numeric_limits<int>::max()))
      return cv::hal::normL2Sqr_(a.ptr<float>(), b.ptr<float>(), static_cast<int>(n));
  }
  return cv::norm(a, b, cv::NORM_L2SQR);
}

std::shared_ptr<const ChipPlanes> MakeChipPlanes(const cv::Mat& chip_8u) {
  if (chip_8u.empty() || chip_8u.type() != CV_8UC3) return nullptr;
  auto p = std::make_shared<ChipPlanes>();
  p->values_per_channel = static_cast<int>(chip_8u.total());
  cv::split(chip_8u, p->plane);
  for (int c = 0; c < 3; ++c) {
    p->plane[c] = p->plane[c].reshape(1, 1);
    // Exact: integers far below 2^53.
    p->sum[c] = static_cast<int64_t>(cv::sum(p->plane[c])[0]);
    p->sum_squares[c] = static_cast<int64_t>(p->plane[c].dot(p->plane[c]));
  }
  return p;
}

double ChipPlanesSsd(const ChipPlanes& a, const ChipPlanes& b) {
  const int64_t n = a.values_per_channel;
  double ssd = 0;
  for (int c = 0; c < 3; ++c) {
    const int64_t da = n * a.sum_squares[c] - a.sum[c] * a.sum[c];
    const int64_t db = n * b.sum_squares[c] - b.sum[c] * b.sum[c];
    double sc = (da > 0 ? double(n) : 0.0) + (db > 0 ? double(n) : 0.0);
    if (da > 0 && db > 0) {
      const int64_t sab = static_cast<int64_t>(a.plane[c].dot(b.plane[c]));
      const double cross = double(n) * double(n * sab - a.sum[c] * b.sum[c]) / std::sqrt(double(da) * double(db));
      sc -= 2.0 * cross;
    }
    ssd += std::max(0.0, sc);
  }
  return ssd;
}

SsdComparator::SsdComparator(SsdOptions options) : options_(options) {
  std::string error;
  if (!options_.IsValid(&error)) throw std::invalid_argument("SsdOptions: " + error);
}

void SsdComparator::BeginFrame(const FrameInput& frame) {
  frame_begun_ = true;
  frame_number_ = frame.context.frame;
  ++frame_serial_;
  frame_chips_.clear();
  frame_planes_.clear();
  for (const Observation& o : frame.observations) {
    frame_chips_.push_back(o.chip.data);
    frame_planes_.push_back(o.chip.empty() || o.chip_pixels.size() != o.chip.size() ? nullptr
                                                                                    : MakeChipPlanes(o.chip_pixels));
  }
  cache_.assign(frame.observations.size(), {});
}

int SsdComparator::FrameIndex(const Observation& obs, const FrameContext& frame) const {
  if (!frame_begun_ || frame.frame != frame_number_ || obs.index < 0 ||
      obs.index >= static_cast<int>(frame_chips_.size()) || obs.chip.empty() ||
      frame_chips_[obs.index] != obs.chip.data) {
    return -1;
  }
  return obs.index;
}

SsdState::Chip SsdComparator::GalleryChip(const Observation& obs, const FrameContext& frame) const {
  SsdState::Chip c;
  c.pixels = obs.chip;
  const int j = FrameIndex(obs, frame);
  if (j >= 0) {
    c.id = (frame_serial_ << 32) | static_cast<int64_t>(j);
    c.planes = frame_planes_[static_cast<size_t>(j)];
  } else if (obs.chip_pixels.size() == obs.chip.size()) {
    c.planes = MakeChipPlanes(obs.chip_pixels);
  }
  return c;
}

std::unique_ptr<SignatureState> SsdComparator::Initiate(const Observation& obs,
                                                        const FrameContext& frame) const {
  auto s = std::make_unique<SsdState>();
  if (!obs.chip.empty()) s->gallery.push_back(GalleryChip(obs, frame));
  return s;
}

void SsdComparator::Predict(SignatureState&, const FrameContext&) const {}

Score SsdComparator::Compare(const SignatureState& state, const Observation& obs,
                             const FrameContext& frame) const {
  const auto& s = static_cast<const SsdState&>(state);
  Score score;
  score.in_gate = true;
  score.log_likelihood_null = -options_.null_ssd_per_value / options_.sigma2;
  score.log_likelihood = score.log_likelihood_null;
  if (obs.chip.empty() || s.gallery.empty()) {
    ++no_chip_;
    return score;
  }
  // Smallest SSD over the gallery (chips of another size or type are skipped and counted),
  // through the frame's cache when both chips have an identity.
  const int j = FrameIndex(obs, frame);
  std::shared_ptr<const ChipPlanes> own;
  const ChipPlanes* planes = nullptr;
  if (j >= 0) {
    planes = frame_planes_[static_cast<size_t>(j)].get();
  } else if (obs.chip_pixels.size() == obs.chip.size()) {
    own = MakeChipPlanes(obs.chip_pixels);
    planes = own.get();
  }
  // Both chips' planes: the integer form; else the float chips.
  const auto ssd_of = [&](const SsdState::Chip& g) {
    return planes && g.planes && g.planes->values_per_channel == planes->values_per_channel
               ? ChipPlanesSsd(*g.planes, *planes)
               : ChipSsd(g.pixels, obs.chip);
  };
  double best = std::numeric_limits<double>::infinity();
  for (const SsdState::Chip& g : s.gallery) {
    if (g.pixels.size() != obs.chip.size() || g.pixels.type() != obs.chip.type()) {
      ++size_mismatch_;
      continue;
    }
    double ssd;
    if (j >= 0 && g.id >= 0) {
      auto [it, inserted] = cache_[j].try_emplace(g.id, 0.0);
      if (inserted) {
        ++computed_;
        it->second = ssd_of(g);
      }
      ssd = it->second;
    } else {
      ++computed_;
      ssd = ssd_of(g);
    }
    best = std::min(best, ssd);
  }
  if (!std::isfinite(best)) {
    ++no_chip_;
    return score;
  }
  const double n = static_cast<double>(obs.chip.total()) * obs.chip.channels();
  score.log_likelihood = -(best / n) / options_.sigma2;
  return score;
}

std::unique_ptr<SignatureState> SsdComparator::Update(const SignatureState& predicted,
                                                      const Observation& obs,
                                                      const FrameContext& frame) const {
  auto s = std::make_unique<SsdState>(static_cast<const SsdState&>(predicted));
  if (!obs.chip.empty()) {
    s->gallery.push_back(GalleryChip(obs, frame));
    while (static_cast<int>(s->gallery.size()) > options_.gallery_size) s->gallery.pop_front();
  }
  return s;
}

std::map<std::string, double> SsdComparator::Counters() const {
  return {{"ssd_no_chip", static_cast<double>(no_chip_)},
          {"ssd_computed", static_cast<double>(computed_)},
          {"ssd_chip_size_mismatch", static_cast<double>(size_mismatch_)}};
}

namespace {

// Per channel: zero mean, unit (population) standard deviation, as cv::meanStdDev; `v` holds
// `pixels` interleaved BGR values.
template <typename T>
void NormalisePerChannel(const T* v, int pixels, std::vector<float>* out) {
  out->resize(static_cast<size_t>(pixels) * 3);
  for (int c = 0; c < 3; ++c) {
    double sum = 0, sum2 = 0;
    for (int r = 0; r < pixels; ++r) {
      const double x = v[r * 3 + c];
      sum += x;
      sum2 += x * x;
    }
    const double mean = sum / pixels;
    const double sd_raw = std::sqrt(std::max(0.0, sum2 / pixels - mean * mean));
    const double sd = sd_raw > 1e-6 ? sd_raw : 1.0;
    for (int r = 0; r < pixels; ++r)
      (*out)[static_cast<size_t>(r) * 3 + c] = static_cast<float>((double(v[r * 3 + c]) - mean) / sd);
  }
}

}  // namespace

void SsdComparator::Describe(const FrameInput& frame,
                             std::vector<AppearanceFeature>* features) const {
  features->assign(frame.observations.size(), {});
  constexpr int pixels = kReacquireChipPx * kReacquireChipPx, block = kChipSizePx / kReacquireChipPx;
  std::vector<int32_t> blocks(static_cast<size_t>(pixels) * 3);
  for (size_t i = 0; i < frame.observations.size(); ++i) {
    const Observation& o = frame.observations[i];
    if (o.chip.empty()) continue;
    AppearanceFeature& f = (*features)[i];
    const cv::Mat& p8 = o.chip_pixels;
    if (kChipSizePx % kReacquireChipPx == 0 && p8.type() == CV_8UC3 && p8.rows == kChipSizePx &&
        p8.cols == kChipSizePx) {
      // From the 8-bit chip: its block means are the float chip's area average up to the
      // per-channel affine map of NormalizeChip, which normalising again removes (the same
      // feature within float rounding, without resizing 120 kB of floats per detection).
      // Integer sums, block by block along each row (the same sums as any order).
      std::fill(blocks.begin(), blocks.end(), 0);
      for (int y = 0; y < kChipSizePx; ++y) {
        const uchar* row = p8.ptr<uchar>(y);
        int32_t* b = blocks.data() + static_cast<size_t>((y / block) * kReacquireChipPx) * 3;
        for (int bx = 0; bx < kReacquireChipPx; ++bx) {
          const uchar* px = row + bx * block * 3;
          int32_t s0 = 0, s1 = 0, s2 = 0;
          for (int k = 0; k < block; ++k) {
            s0 += px[3 * k];
            s1 += px[3 * k + 1];
            s2 += px[3 * k + 2];
          }
          b[3 * bx] += s0;
          b[3 * bx + 1] += s1;
          b[3 * bx + 2] += s2;
        }
      }
      f.kind = AppearanceFeature::Kind::kChip;
      NormalisePerChannel(blocks.data(), pixels, &f.values);
      continue;
    }
    cv::Mat small;
    cv::resize(o.chip, small, cv::Size(kReacquireChipPx, kReacquireChipPx), 0, 0, cv::INTER_AREA);
    if (small.type() != CV_32FC3) continue;  // what CutChip gives; anything else has no feature
    if (!small.isContinuous()) small = small.clone();
    f.kind = AppearanceFeature::Kind::kChip;
    NormalisePerChannel(small.ptr<float>(), pixels, &f.values);
  }
}

bool SsdComparator::Distance(const std::vector<AppearanceFeature>& a,
                             const std::vector<AppearanceFeature>& b, double* distance) const {
  return SmallestPairDistance(a, b, [](const float* x, const float* y, size_t n) {
    double ssd = 0;
    for (size_t k = 0; k < n; ++k) ssd += (double(x[k]) - double(y[k])) * (double(x[k]) - double(y[k]));
    return ssd / static_cast<double>(n);  // SSD / N
  }, distance);
}

}  // namespace skytrack::tracker
