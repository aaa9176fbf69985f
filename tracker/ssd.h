#pragma once
// SSD signature comparator: appearance by the sum of squared differences of normalised image chips
// (the paper's visual baseline, section 5, after Kim and Rehg 2015).
//
// Chips are kChipSizePx x kChipSizePx x 3, CV_32F, each channel normalised to zero mean and unit
// variance (observation.h), so with N = 100*100*3 values
//   SSD / N = 2 (1 - rho)    (rho: the chips' mean per-channel correlation; 0 identical .. ~2
//                             unrelated .. 4 inverted).
// The track keeps a gallery of its most recent chips (default 5); a detection is compared with
// every gallery chip and the smallest SSD counts. Score (a Gaussian-like likelihood):
//   log_likelihood      = -(SSD_min / N) / sigma2           (exp(-SSD/(N sigma2)), unnormalised)
//   log_likelihood_null = -null_ssd_per_value / sigma2      (the level where "same target" and
//                                                            "other" are equally likely)
//   llr = (null_ssd_per_value - SSD_min/N) / sigma2
// Defaults sigma2 = 0.1, null_ssd_per_value = 1.3 (rho = 0.35): llr +13 for identical chips,
// 0 at SSD/N = 1.3, -7 for unrelated ones (SSD/N = 2). The null level sits between the SSD/N of
// two chips of the same person and of two different persons on simulated walkers (the medians
// and the tuning: docs/experiments.md, "SSD null level").
// The SSD comparator never gates (in_gate is always true); the kinematic comparator gates.
// Speed: within one frame the SSD of a (gallery chip, detection) pair is computed once and cached
// (MHT leaves of one tree share gallery chips). The cache is set up by the per-frame hook
// BeginFrame (comparator.h): it is emptied there and keyed by the detection's
// Observation::index and the gallery chip's identity (the frame and detection index it was cut
// for, recorded in the gallery when Initiate/Update take a detection of a begun frame). Chips
// without an identity (a frame not announced by BeginFrame, Observation::index -1) are compared
// without the cache; the scores are the same either way.
// Counters()["ssd_computed"] counts the SSDs actually computed.
// No chip (no images, a detection outside the image, or an empty gallery): a neutral score
// (log_likelihood = log_likelihood_null, llr 0), counted in Counters()["ssd_no_chip"].
#include <cstdint>
#include <deque>
#include <map>
#include <memory>
#include <string>
#include <unordered_map>
#include <vector>

#include <opencv2/core.hpp>

#include "tracker/comparator.h"
#include "tracker/options.h"
#include "tracker/reacquire_appearance.h"

namespace skytrack::tracker {

struct SsdOptions {
  int gallery_size = 5;             // most recent chips kept per track
  double sigma2 = 0.1;              // scale of SSD/N in the likelihood
  double null_ssd_per_value = 1.3;  // SSD/N at which llr = 0

  // Whether every option keeps its rule in SsdOptionTable() (gallery_size in [1, 100], sigma2
  // > 0, null_ssd_per_value >= 0); otherwise false and *error (when not null) is
  // "KEY: VALUE: RULE" of the first that does not.
  bool IsValid(std::string* error) const;
};

// The options of the "ssd" part (tracker/parts.h), what --set, a tracker file and IsValid check.
const OptionTable<SsdOptions>& SsdOptionTable();

class SsdState final : public SignatureState {
 public:
  std::unique_ptr<SignatureState> Clone() const override {
    return std::make_unique<SsdState>(*this);
  }
  struct Chip {
    cv::Mat pixels;  // shares pixels with the observation's chip; never written after creation
    // The observation's 8-bit chip as planes with their sums (null when it had none): the SSD
    // of the normalised chips from integer dot products (ChipPlanesSsd).
    std::shared_ptr<const struct ChipPlanes> planes;
    // Identity for the SSD comparator's per-frame cache: (BeginFrame serial << 32) | detection
    // index of the frame it was cut for; -1 when unknown (then never cached).
    int64_t id = -1;
  };
  // Most recent last.
  std::deque<Chip> gallery;
};

// Sum of squared differences of two chips of equal size and type. Continuous CV_32F chips (what
// CutChip gives) go through OpenCV's vectorised float kernel (cv::hal::normL2Sqr_, float
// accumulators; about 6 times faster than cv::norm, which accumulates in double, and within a
// relative 1e-6 of it: bench_crowd's ssd_per_frame counts the calls); anything else through
// cv::norm(NORM_L2SQR).
double ChipSsd(const cv::Mat& a, const cv::Mat& b);

// An 8-bit BGR chip as three planes with each plane's sum and sum of squares. The SSD of two
// chips normalised per channel (NormalizeChip: zero mean, unit population variance; a constant
// channel all zeros) needs only these and the planes' dot products:
//   SSD_c = n_a + n_b - 2 N (N S_ab - S_a S_b) / sqrt(D_a D_b),   D = N SS - S^2,
// n = N when D > 0 else 0 (the cross term 0 when either is constant). The dot products are
// exact integers over a quarter of the float chip's bytes, which is what makes it faster.
struct ChipPlanes {
  int values_per_channel = 0;  // N
  cv::Mat plane[3];            // CV_8UC1, continuous, N values each
  int64_t sum[3] = {0, 0, 0}, sum_squares[3] = {0, 0, 0};
};
// Planes of a CV_8UC3 chip; null when `chip_8u` is empty or of another type.
std::shared_ptr<const ChipPlanes> MakeChipPlanes(const cv::Mat& chip_8u);
// ChipSsd(NormalizeChip(a), NormalizeChip(b)) up to float rounding (a and b of one size).
double ChipPlanesSsd(const ChipPlanes& a, const ChipPlanes& b);

// Re-acquisition's appearance (reacquire_appearance.h): the chip shrunk to kReacquireChipPx square by
// area averaging and normalised again per channel (zero mean, unit variance); the distance is the
// smallest SSD / N over pairs (N = 20*20*3), the scale of this comparator's SSD / N.
class SsdComparator final : public SignatureComparator, public ReacquireAppearance {
 public:
  explicit SsdComparator(SsdOptions options = {});

  std::string name() const override { return "ssd"; }
  std::unique_ptr<SignatureState> Initiate(const Observation& obs,
                                           const FrameContext& frame) const override;
  void Predict(SignatureState& state, const FrameContext& frame) const override;
  Score Compare(const SignatureState& state, const Observation& obs,
                const FrameContext& frame) const override;
  std::unique_ptr<SignatureState> Update(const SignatureState& predicted, const Observation& obs,
                                         const FrameContext& frame) const override;
  // Starts the frame's SSD cache (one entry per detection, filled as pairs are compared).
  void BeginFrame(const FrameInput& frame) override;
  std::map<std::string, double> Counters() const override;
  const ReacquireAppearance* reacquire_appearance() const override { return this; }
  std::string appearance_name() const override { return "ssd"; }
  void Describe(const FrameInput& frame, std::vector<AppearanceFeature>* features) const override;
  bool Distance(const std::vector<AppearanceFeature>& a, const std::vector<AppearanceFeature>& b,
                double* distance) const override;

  const SsdOptions& options() const { return options_; }

 private:
  // Index of `obs` in the begun frame (-1 when `obs` is not one of its observations).
  int FrameIndex(const Observation& obs, const FrameContext& frame) const;
  SsdState::Chip GalleryChip(const Observation& obs, const FrameContext& frame) const;

  SsdOptions options_;
  // The begun frame: its number, a serial per BeginFrame call, each detection's chip pixels
  // (checked, so an observation from another FrameInput never hits the cache) and its cache of
  // SSDs keyed by gallery chip id.
  bool frame_begun_ = false;
  int frame_number_ = 0;
  int64_t frame_serial_ = 0;
  std::vector<const uchar*> frame_chips_;
  std::vector<std::shared_ptr<const ChipPlanes>> frame_planes_;
  mutable std::vector<std::unordered_map<int64_t, double>> cache_;
  mutable long computed_ = 0;
  mutable long no_chip_ = 0;
  mutable long size_mismatch_ = 0;
};

}  // namespace skytrack::tracker
