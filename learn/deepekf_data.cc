#include "learn/deepekf_data.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace skytrack::learn {

using tracker::learned::DecoderFeatures;
using tracker::learned::DeepEkfFrameView;
using tracker::learned::DeepEkfStep;
using tracker::learned::DeepEkfViewBuilder;
using tracker::learned::StepFeatures;
using tracker::learned::ViewOfStep;

std::vector<PreparedSequence> PrepareSequences(const std::vector<TrackletSequence>& sequences,
                                               const tracker::learned::ChipEmbedder& embedder,
                                               const std::function<void(int, int)>& progress) {
  std::vector<PreparedSequence> out;
  out.reserve(sequences.size());
  for (size_t si = 0; si < sequences.size(); ++si) {
    const TrackletSequence& seq = sequences[si];
    PreparedSequence p;
    p.sequence = &seq;
    DeepEkfViewBuilder builder;
    const int n = seq.num_frames();
    const double rate = seq.info().frame_rate_hz;
    p.views.reserve(size_t(n));
    p.steps.resize(size_t(n));
    std::vector<cv::Mat> chips;
    std::vector<std::pair<int, int>> where;  // (frame - 1, detection)
    auto flush = [&] {
      if (chips.empty()) return;
      const tracker::learned::Embeddings e = embedder.Embed(chips);
      for (size_t k = 0; k < where.size(); ++k) {
        auto step = std::make_shared<DeepEkfStep>(
            *p.steps[size_t(where[k].first)][size_t(where[k].second)]);
        step->embedding = std::make_shared<const std::vector<float>>(
            e.row(int(k)), e.row(int(k)) + e.dim);
        p.steps[size_t(where[k].first)][size_t(where[k].second)] = std::move(step);
      }
      chips.clear();
      where.clear();
    };
    for (int f = 1; f <= n; ++f) {
      const FrameMetadata* md =
          size_t(f) <= seq.metadata().size() ? &seq.metadata()[size_t(f - 1)] : nullptr;
      p.views.push_back(builder.View(f, (f - 1) / rate, seq.info().image_width_px,
                                     seq.info().image_height_px, md));
      const auto& dets = seq.detections()[size_t(f - 1)];
      auto& row = p.steps[size_t(f - 1)];
      row.resize(dets.size());
      if (dets.empty()) continue;
      const std::vector<cv::Mat> frame_chips = seq.Chips(f);
      for (size_t d = 0; d < dets.size(); ++d) {
        row[d] = std::make_shared<DeepEkfStep>(
            tracker::learned::MakeStep(dets[d].detection, p.views.back()));
        chips.push_back(frame_chips[d]);
        where.emplace_back(f - 1, int(d));
      }
      if (chips.size() >= 64) flush();
    }
    flush();
    out.push_back(std::move(p));
    if (progress) progress(int(si) + 1, int(sequences.size()));
  }
  return out;
}

DeepEkfSample BuildSample(const std::vector<PreparedSequence>& prepared, const TrackletSample& s,
                          int max_steps, int max_candidates,
                          tracker::learned::FeatureTrouble* trouble) {
  if (s.sequence < 0 || size_t(s.sequence) >= prepared.size())
    throw std::invalid_argument("BuildSample: sequence index out of range");
  const PreparedSequence& p = prepared[size_t(s.sequence)];
  const TrackletSequence& seq = *p.sequence;
  // The entity's detected steps in the window.
  std::vector<const DeepEkfStep*> history;
  const TrackletStep* target_row = nullptr;
  int target_det = -1;
  for (const TrackletStep& row : seq.steps(s.entity)) {
    if (row.frame == s.target_frame) {
      target_row = &row;
      target_det = row.det_index;
    }
    if (row.frame < s.first_input_frame || row.frame > s.last_input_frame || row.det_index < 0)
      continue;
    history.push_back(p.steps[size_t(row.frame - 1)][size_t(row.det_index)].get());
  }
  if (history.empty() || history.back()->frame != s.last_input_frame || !target_row ||
      target_det < 0)
    throw std::invalid_argument("BuildSample: the entity is not detected on the sample's last "
                                "input frame and its target frame");
  if (int(history.size()) > max_steps)
    history.erase(history.begin(), history.end() - max_steps);

  DeepEkfSample out;
  const DeepEkfStep& anchor = *history.back();
  out.anchor = &anchor;
  const tracker::learned::GeoPrior prior = tracker::learned::FilterGeoPrior(history, trouble);
  const DeepEkfStep* previous = nullptr;
  for (const DeepEkfStep* step : history) {
    out.steps.push_back(StepFeatures(anchor, *step, previous, ViewOfStep(*step), trouble));
    out.embeddings.push_back(step->embedding);
    previous = step;
  }
  {
    // The anchor's context crop.
    const auto& dets = seq.detections()[size_t(anchor.frame - 1)];
    (void)dets;
    int anchor_det = -1;
    for (const TrackletStep& row : seq.steps(s.entity))
      if (row.frame == anchor.frame) anchor_det = row.det_index;
    const std::vector<cv::Mat> ctx = seq.Contexts(anchor.frame);
    if (anchor_det >= 0 && size_t(anchor_det) < ctx.size()) out.anchor_context = ctx[size_t(anchor_det)];
  }
  for (int f = s.last_input_frame + 1; f <= s.target_frame; ++f) {
    const DeepEkfFrameView* prev = f - 1 > s.last_input_frame ? &p.views[size_t(f - 2)] : nullptr;
    out.horizon.push_back(
        DecoderFeatures(anchor, prior, p.views[size_t(f - 1)], prev, f - s.last_input_frame,
                        trouble, &out.prior_excess));
  }
  // Candidates: the true detection and the others nearest to the anchor.
  const DeepEkfFrameView& view = p.views[size_t(s.target_frame - 1)];
  const auto& row = p.steps[size_t(s.target_frame - 1)];
  std::vector<int> order;
  for (int d = 0; d < int(row.size()); ++d)
    if (d != target_det) order.push_back(d);
  const double ax = anchor.box.x_px + 0.5 * anchor.box.w_px, ay = anchor.box.y_px + 0.5 * anchor.box.h_px;
  auto dist = [&](int d) {
    const BoundingBox& b = row[size_t(d)]->box;
    return std::hypot(b.x_px + 0.5 * b.w_px - ax, b.y_px + 0.5 * b.h_px - ay);
  };
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return dist(a) < dist(b); });
  if (int(order.size()) > max_candidates - 1) order.resize(size_t(std::max(0, max_candidates - 1)));
  order.insert(order.begin(), target_det);
  std::sort(order.begin(), order.end());  // file order: the true one is not always first
  const std::vector<cv::Mat> ctx = seq.Contexts(s.target_frame);
  for (int d : order) {
    const DeepEkfStep& c = *row[size_t(d)];
    if (d == target_det) out.true_candidate = int(out.candidate_steps.size());
    out.candidate_steps.push_back(StepFeatures(anchor, c, &anchor, view, trouble));
    out.candidate_embeddings.push_back(c.embedding);
    out.candidate_contexts.push_back(size_t(d) < ctx.size() ? ctx[size_t(d)] : cv::Mat());
    out.candidate_boxes.push_back(c.box);
  }
  out.candidate_decoder = DecoderFeatures(anchor, prior, view, nullptr, 0, trouble);
  out.truth = target_row->truth;
  out.box_target = tracker::learned::BoxTarget(anchor, target_row->truth);
  return out;
}

}  // namespace skytrack::learn
