#include "tracker/ssd.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace skytrack::tracker {

bool SsdOptions::IsValid(std::string* error) const {
  if (gallery_size < 1) {
    if (error) *error = "gallery_size: " + std::to_string(gallery_size) + ": must be >= 1";
    return false;
  }
  if (!std::isfinite(sigma2) || sigma2 <= 0) {
    if (error) *error = "sigma2: must be finite and > 0";
    return false;
  }
  if (!std::isfinite(null_ssd_per_value) || null_ssd_per_value < 0) {
    if (error) *error = "null_ssd_per_value: must be finite and >= 0";
    return false;
  }
  return true;
}

double ChipSsd(const cv::Mat& a, const cv::Mat& b) { return cv::norm(a, b, cv::NORM_L2SQR); }

SsdComparator::SsdComparator(SsdOptions options) : options_(options) {
  std::string error;
  if (!options_.IsValid(&error)) throw std::invalid_argument("SsdOptions: " + error);
}

std::unique_ptr<SignatureState> SsdComparator::Initiate(const Observation& obs,
                                                        const FrameContext&) const {
  auto s = std::make_unique<SsdState>();
  if (!obs.chip.empty()) s->gallery.push_back(obs.chip);
  return s;
}

void SsdComparator::Predict(SignatureState&, const FrameContext&) const {}

double SsdComparator::CachedChipSsd(const cv::Mat& gallery_chip, const cv::Mat& detection_chip,
                                    int frame) const {
  if (frame != cache_frame_) {
    cache_.clear();
    cache_frame_ = frame;
  }
  // Chips are continuous (created by CutChip or clone); a non-continuous view is not cached.
  if (!gallery_chip.isContinuous() || !detection_chip.isContinuous()) {
    ++computed_;
    return ChipSsd(gallery_chip, detection_chip);
  }
  const auto key = std::make_pair(gallery_chip.data, detection_chip.data);
  auto it = cache_.find(key);
  if (it == cache_.end()) {
    ++computed_;
    it = cache_.emplace(key, CachedSsd{gallery_chip, detection_chip,
                                       ChipSsd(gallery_chip, detection_chip)}).first;
  }
  return it->second.ssd;
}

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
  // Smallest SSD over the gallery (chips of another size or type are skipped and counted).
  double best = std::numeric_limits<double>::infinity();
  for (const cv::Mat& g : s.gallery) {
    if (g.size() != obs.chip.size() || g.type() != obs.chip.type()) {
      ++size_mismatch_;
      continue;
    }
    best = std::min(best, CachedChipSsd(g, obs.chip, frame.frame));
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
                                                      const FrameContext&) const {
  auto s = std::make_unique<SsdState>(static_cast<const SsdState&>(predicted));
  if (!obs.chip.empty()) {
    s->gallery.push_back(obs.chip);
    while (static_cast<int>(s->gallery.size()) > options_.gallery_size) s->gallery.pop_front();
  }
  return s;
}

std::map<std::string, double> SsdComparator::Counters() const {
  return {{"ssd_no_chip", static_cast<double>(no_chip_)},
          {"ssd_computed", static_cast<double>(computed_)},
          {"ssd_chip_size_mismatch", static_cast<double>(size_mismatch_)}};
}

}  // namespace skytrack::tracker
