#pragma once
// The adaptive similarity fuser (the paper's future work; docs/trackers.md "Adaptive fusion"):
// the fixed 50/50 weights of tracker/fuser.h replaced, per (hypothesis, detection) pair, by
// weights that depend on what the tracker sees there (FusionConditions: the detection's box
// height, the hypothesis' frames since its last detection, the camera's turn since the previous
// frame). The weights come from a logistic regression fitted on tracklet data
// (learn/fuser_calibration.h, `skytrack calibrate-fuser`):
//   logit P(same) = a + sum_j k_j phi_j(c) llr_kinematic + sum_j v_j phi_j(c) llr_visual,
//   phi(c) = (1, clamp(log2(h / 32 px), -2, 3), min(frames since update, 10) / 10,
//             min(camera turn, 5 deg) / 5),
// and the fuser weighs the two scores as the fit does at the pair, scaled so that the weights
// sum to 1 (the 50/50 fuser's sum) at the reference conditions phi = (1, 0, 0, 0) (a 32 px box,
// updated on the frame before, a still camera):
//   w_k = max(0, k . phi) / (k_1 + v_1),  w_v = max(0, v . phi) / (k_1 + v_1)
// so that the associator's scores keep their scale where the conditions are ordinary, and a
// pair under conditions the fit trusts less (a long gap, a slewing camera) scores less
// confidently either way; the fit's intercept (the score's offset at equal priors) is not used.
// The fused score ranks pairs as the fitted logit does. Requires k_1 + v_1 > 0.
#include <array>
#include <memory>
#include <string>

#include <nlohmann/json_fwd.hpp>

#include "tracker/fuser.h"
#include "tracker/options.h"

namespace skytrack::tracker {

inline constexpr int kFusionFeatures = 4;
// phi(c) above.
std::array<double, kFusionFeatures> FusionFeatures(const FusionConditions& c);

class AdaptiveFusionWeights final : public FusionWeightModel {
 public:
  AdaptiveFusionWeights() = default;
  AdaptiveFusionWeights(std::array<double, kFusionFeatures> kinematic,
                        std::array<double, kFusionFeatures> visual)
      : kinematic_(kinematic), visual_(visual) {}
  void Weights(const FusionConditions& c, double* kinematic, double* visual) const override;
  const std::array<double, kFusionFeatures>& kinematic() const { return kinematic_; }
  const std::array<double, kFusionFeatures>& visual() const { return visual_; }

 private:
  std::array<double, kFusionFeatures> kinematic_{}, visual_{};
};

// The weights file ("format": "skytrack-fuser-weights", "weights": {"kinematic": [4 numbers],
// "visual": [4 numbers]}, anything else free, e.g. the card). InputError naming the file and the
// field on anything else (not JSON, a missing field, a non-finite coefficient).
AdaptiveFusionWeights ReadAdaptiveFusionWeights(const std::string& path);
// Its "weights" object.
nlohmann::json AdaptiveFusionWeightsJson(const AdaptiveFusionWeights& w);

// The options of the "adaptive-fuser" part.
struct AdaptiveFuserOptions {
  std::string weights;  // the weights file (a model file: resolved against the models directory)
  bool IsValid(std::string* error) const;
};
const OptionTable<AdaptiveFuserOptions>& AdaptiveFuserOptionTable();

}  // namespace skytrack::tracker
