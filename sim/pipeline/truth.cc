#include "sim/pipeline/truth.h"

#include <algorithm>
#include <cmath>

namespace skytrack::sim::pipeline {

std::vector<EntityTruth> CombineTruth(const std::map<uint32_t, PixelRegion>& visible,
                                      const std::map<uint32_t, PixelRegion>& silhouettes,
                                      const std::vector<TruthEntityInfo>& entities) {
  std::vector<EntityTruth> out;
  for (const auto& [id, vis] : visible) {
    if (id == 0 || vis.pixel_count <= 0 || id > entities.size()) continue;
    EntityTruth t;
    t.id = int(id);
    t.target = entities[id - 1].target;
    t.class_id = entities[id - 1].class_id;
    t.visible_px = vis.pixel_count;
    t.visible_box = vis.box;
    auto it = silhouettes.find(id);
    if (it != silhouettes.end() && it->second.pixel_count >= vis.pixel_count) {
      t.silhouette_px = it->second.pixel_count;
      t.full_box = it->second.box;
    } else {
      t.silhouette_px = vis.pixel_count;
      t.full_box = vis.box;
    }
    // Rounded to 1e-4 so gt.txt stays readable.
    t.visibility = std::round(1e4 * std::clamp(double(t.visible_px) / double(t.silhouette_px), 0.0, 1.0)) / 1e4;
    out.push_back(t);
  }
  return out;
}

std::vector<GroundTruthBox> GroundTruthRows(int frame, const std::vector<EntityTruth>& truth) {
  std::vector<GroundTruthBox> rows;
  rows.reserve(truth.size());
  for (const auto& t : truth) {
    GroundTruthBox g;
    g.frame = frame;
    g.id = t.id;
    g.box = t.full_box;
    g.consider = t.target;
    g.class_id = t.class_id;
    g.visibility = t.visibility;
    rows.push_back(g);
  }
  return rows;
}

}  // namespace skytrack::sim::pipeline
