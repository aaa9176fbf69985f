#include "sim/pipeline/detector.h"

#include <algorithm>
#include <cmath>
#include <map>

namespace skytrack::sim::pipeline {
namespace {

// Clips a box to the image; empty boxes keep zero size.
BoundingBox ClipToImage(const BoundingBox& b, int w, int h) {
  const double x0 = std::clamp(b.x_px, 0.0, double(w)), y0 = std::clamp(b.y_px, 0.0, double(h));
  const double x1 = std::clamp(b.x_px + b.w_px, 0.0, double(w));
  const double y1 = std::clamp(b.y_px + b.h_px, 0.0, double(h));
  return {x0, y0, std::max(0.0, x1 - x0), std::max(0.0, y1 - y0)};
}

// Rounded to 1/100 px (det.txt stays readable; far below the jitter).
double R2(double v) { return std::round(v * 100.0) / 100.0; }

}  // namespace

DetectorModel::DetectorModel(const scenario::Scenario& scenario) : spec_(scenario.detector) {
  std::map<std::string, int> id_of;
  for (size_t i = 0; i < scenario.entities.size(); ++i) id_of[scenario.entities[i].id] = int(i) + 1;
  for (const auto& ev : scenario.events) {
    if (ev.kind != scenario::EventKind::kDetectionGap) continue;
    Gap g;
    g.first_frame = ev.first_frame;
    g.last_frame = ev.last_frame;
    for (const auto& name : ev.entities) {
      auto it = id_of.find(name);
      if (it != id_of.end()) g.ids.insert(it->second);
    }
    // A gap that names only unknown entities affects nobody (not everybody).
    if (!ev.entities.empty() && g.ids.empty()) continue;
    gaps_.push_back(g);
  }
}

double DetectorModel::DetectionProbability(double visible_px, double visibility,
                                           const BoundingBox& visible_box) const {
  if (visibility < spec_.min_visibility) return 0.0;
  if (visible_box.w_px < spec_.min_box_px || visible_box.h_px < spec_.min_box_px) return 0.0;
  if (!(visible_px > 0)) return 0.0;
  return spec_.pd_max * visible_px / (visible_px + spec_.area_half_px2);
}

bool DetectorModel::InGap(int frame, int id) const {
  for (const auto& g : gaps_)
    if (frame >= g.first_frame && frame <= g.last_frame && (g.ids.empty() || g.ids.count(id)))
      return true;
  return false;
}

std::vector<Detection> DetectorModel::Detect(int frame, const std::vector<EntityTruth>& truth,
                                             int width_px, int height_px, Rng& rng,
                                             std::vector<int>* sources) const {
  std::vector<Detection> out;
  if (sources) sources->clear();
  const double jf = spec_.jitter_fraction;
  for (const auto& t : truth) {
    // Always the same seven draws per entity, so one entity's outcome never shifts another's.
    const double u_detect = Uniform01(rng);
    const double n_x = StandardNormal(rng), n_y = StandardNormal(rng);
    const double n_w = StandardNormal(rng), n_h = StandardNormal(rng);
    const double n_score = StandardNormal(rng);
    const double u_class = Uniform01(rng);
    if (!t.target || InGap(frame, t.id)) continue;
    const double pd = DetectionProbability(double(t.visible_px), t.visibility, t.visible_box);
    if (!(u_detect < pd)) continue;
    const BoundingBox& v = t.visible_box;
    const double w = std::max(1.0, v.w_px * (1.0 + jf * n_w));
    const double h = std::max(1.0, v.h_px * (1.0 + jf * n_h));
    const double cx = v.cx_px() + jf * v.w_px * n_x, cy = v.cy_px() + jf * v.h_px * n_y;
    BoundingBox b = ClipToImage({cx - 0.5 * w, cy - 0.5 * h, w, h}, width_px, height_px);
    if (b.w_px <= 0 || b.h_px <= 0) continue;
    Detection d;
    d.frame = frame;
    d.box = {R2(b.x_px), R2(b.y_px), R2(b.w_px), R2(b.h_px)};
    d.score = R2(std::clamp(spec_.score_mean + spec_.score_sigma * n_score, 0.01, 1.0));
    d.class_id = t.class_id;
    if (u_class < spec_.class_confusion) d.class_id = t.class_id == 1 ? 3 : 1;
    out.push_back(d);
    if (sources) sources->push_back(t.id);
  }
  // Clutter: false alarms of plausible sizes anywhere in the image.
  const int n_clutter = Poisson(rng, spec_.clutter_per_frame);
  for (int i = 0; i < n_clutter; ++i) {
    const double h0 = spec_.clutter_size_px * std::exp(0.4 * StandardNormal(rng));
    const bool person = Uniform01(rng) < 0.7;
    const double aspect = person ? 0.35 + 0.25 * Uniform01(rng) : 1.3 + 0.9 * Uniform01(rng);
    const double h = std::min(h0, 0.9 * height_px), w = std::min(aspect * h, 0.9 * width_px);
    const double x = Uniform01(rng) * (width_px - w), y = Uniform01(rng) * (height_px - h);
    const double score = std::clamp(spec_.clutter_score_mean + spec_.score_sigma * StandardNormal(rng), 0.01, 1.0);
    Detection d;
    d.frame = frame;
    d.box = {R2(x), R2(y), R2(w), R2(h)};
    d.score = R2(score);
    d.class_id = person ? 1 : 3;
    out.push_back(d);
    if (sources) sources->push_back(0);
  }
  return out;
}

}  // namespace skytrack::sim::pipeline
