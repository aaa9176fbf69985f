#include "learn/tracklet_sampler.h"

#include <algorithm>
#include <string>
#include <vector>

#include "core/error.h"
#include "sim/pipeline/random.h"

namespace skytrack::learn {

using sim::pipeline::Rng;
using sim::pipeline::Uniform01;

bool SamplerOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& field, int value, const std::string& rule) {
    *error = field + ": " + std::to_string(value) + ": " + rule;
    return false;
  };
  if (min_input < 1 || min_input > 64) return fail("min_input", min_input, "must be in [1, 64]");
  if (max_input < min_input || max_input > 64) return fail("max_input", max_input, "must be in [min_input, 64]");
  if (min_horizon < 1 || min_horizon > 64) return fail("min_horizon", min_horizon, "must be in [1, 64]");
  if (max_horizon < min_horizon || max_horizon > 64)
    return fail("max_horizon", max_horizon, "must be in [min_horizon, 64]");
  if (min_detections_in_input < 1 || min_detections_in_input > max_input)
    return fail("min_detections_in_input", min_detections_in_input, "must be in [1, max_input]");
  return true;
}

std::vector<TrackletSample> DrawSamples(const std::vector<TrackletSequence>& sequences,
                                        const SamplerOptions& o, int count, uint64_t seed) {
  std::string error;
  if (!o.IsValid(&error)) throw InputError("sampler", error);
  if (count < 0) throw InputError("sampler", "count: " + std::to_string(count) + ": must be >= 0");
  // Candidates: (sequence, entity, last input frame) with a valid horizon and input length.
  struct Anchor {
    int sequence, entity, last, len_lo, len_hi;
    const std::vector<char>* detected;  // by frame (index f), of the sequence's entity
  };
  std::vector<std::vector<char>> detected_by_entity;
  // Flags first (the anchors point into them, so they must not move).
  size_t total_entities = 0;
  for (const auto& s : sequences) total_entities += s.entity_ids().size();
  detected_by_entity.reserve(total_entities);
  std::vector<Anchor> anchors;
  for (size_t si = 0; si < sequences.size(); ++si) {
    const TrackletSequence& s = sequences[si];
    const int n = s.num_frames();
    for (int id : s.entity_ids()) {
      detected_by_entity.emplace_back(size_t(n + 1), 0);
      std::vector<char>& det = detected_by_entity.back();
      int first = 0;
      for (const TrackletStep& st : s.steps(id))
        if (st.det_index >= 0) {
          det[size_t(st.frame)] = 1;
          if (first == 0) first = st.frame;
        }
      if (first == 0) continue;
      std::vector<int> prefix(size_t(n + 1), 0);  // detected frames in 1..f
      for (int f = 1; f <= n; ++f) prefix[size_t(f)] = prefix[size_t(f - 1)] + det[size_t(f)];
      for (int last = first; last <= n; ++last) {
        if (!det[size_t(last)]) continue;
        bool target = false;
        for (int h = o.min_horizon; h <= o.max_horizon && last + h <= n && !target; ++h)
          target = det[size_t(last + h)] != 0;
        if (!target) continue;
        const int len_hi = std::min(o.max_input, last - first + 1);
        int len_lo = o.min_input;
        while (len_lo <= len_hi && prefix[size_t(last)] - prefix[size_t(last - len_lo)] < o.min_detections_in_input)
          ++len_lo;
        if (len_lo > len_hi) continue;
        anchors.push_back({int(si), id, last, len_lo, len_hi, &det});
      }
    }
  }
  std::vector<TrackletSample> out;
  if (anchors.empty()) return out;
  Rng rng(seed);
  auto index = [&](size_t n) { return std::min(n - 1, static_cast<size_t>(Uniform01(rng) * double(n))); };
  out.reserve(size_t(count));
  for (int k = 0; k < count; ++k) {
    const Anchor& a = anchors[index(anchors.size())];
    const int n = sequences[size_t(a.sequence)].num_frames();
    std::vector<int> horizons;
    for (int h = o.min_horizon; h <= o.max_horizon && a.last + h <= n; ++h)
      if ((*a.detected)[size_t(a.last + h)]) horizons.push_back(h);
    const int h = horizons[index(horizons.size())];
    const int len = a.len_lo + static_cast<int>(index(size_t(a.len_hi - a.len_lo + 1)));
    TrackletSample s;
    s.sequence = a.sequence;
    s.entity = a.entity;
    s.last_input_frame = a.last;
    s.first_input_frame = a.last - len + 1;
    s.target_frame = a.last + h;
    out.push_back(s);
  }
  return out;
}

}  // namespace skytrack::learn
