#include "tracker/hypothesiser.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "tracker/chi_square.h"

namespace skytrack::tracker {

Hypothesiser::Hypothesiser(SignatureComparator* comparator) : comparator_(comparator) {
  if (!comparator_) throw std::invalid_argument("Hypothesiser: the comparator is null");
}

void Hypothesiser::Hypothesise(const FrameInput& frame, const std::vector<SignatureState*>& states,
                               std::vector<GatedPair>* pairs, double gate_probability_cap) {
  if (!(gate_probability_cap > 0 && gate_probability_cap <= 1))
    throw std::invalid_argument("Hypothesiser: gate_probability_cap must be in (0, 1]");
  FrameContext ctx = frame.context;
  if (gate_probability_cap < 1) {
    if (gate_probability_cap != cap_probability_) {
      cap_probability_ = gate_probability_cap;
      cap_dof2_ = Chi2Dof2Quantile(gate_probability_cap);
      cap_dof4_ = Chi2Dof4Quantile(gate_probability_cap);
    }
    ctx.gate_cap_chi2_dof2 = std::min(ctx.gate_cap_chi2_dof2, cap_dof2_);
    ctx.gate_cap_chi2_dof4 = std::min(ctx.gate_cap_chi2_dof4, cap_dof4_);
  }
  const auto& obs = frame.observations;
  const int n_obs = static_cast<int>(obs.size());
  pairs->clear();
  comparator_->BeginFrame(frame);
  comparator_->PredictBatch(states, ctx);
  // Candidate pairs: per state, the detections in its gate region (all without a region).
  centre_index_.Build(obs);
  candidates_.clear();
  const_states_.assign(states.begin(), states.end());
  for (int i = 0; i < static_cast<int>(states.size()); ++i) {
    BoundingBox region;
    if (comparator_->GateRegion(*states[i], ctx, &region)) {
      centre_index_.Query(region, &in_region_);
      counters_.compare_skipped += n_obs - static_cast<long>(in_region_.size());
      for (int j : in_region_) candidates_.push_back({i, j});
    } else {
      for (int j = 0; j < n_obs; ++j) candidates_.push_back({i, j});
    }
  }
  if (candidates_.empty()) return;
  comparator_->CompareBatch(const_states_, obs, candidates_, ctx, &scores_);
  if (scores_.size() != candidates_.size())
    throw std::logic_error("Hypothesiser: " + comparator_->name() +
                           ": CompareBatch returned a wrong number of scores");
  counters_.compare_calls += static_cast<long>(candidates_.size());
  for (size_t k = 0; k < candidates_.size(); ++k) {
    const Score& s = scores_[k];
    if (!s.in_gate) continue;
    if (!std::isfinite(s.llr())) {
      ++counters_.non_finite_scores;
      continue;
    }
    pairs->push_back({candidates_[k].state, candidates_[k].observation, s});
  }
}

}  // namespace skytrack::tracker
