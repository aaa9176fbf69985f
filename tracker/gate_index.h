#pragma once
// Per-frame index of detection centres, for the associators' gate-region queries
// (SignatureComparator::GateRegion): detections sorted by centre x, a query binary-searches the
// x range of the region and then checks y. Only finite centres are indexed (a non-finite centre
// is never in a gate).
#include <algorithm>
#include <cmath>
#include <vector>

#include "core/types.h"
#include "tracker/observation.h"

namespace skytrack::tracker {

class DetectionCentreIndex {
 public:
  void Build(const std::vector<Observation>& obs) {
    entries_.clear();
    for (size_t j = 0; j < obs.size(); ++j) {
      const BoundingBox& b = obs[j].detection.box;
      const double cx = b.cx_px(), cy = b.cy_px();
      if (std::isfinite(cx) && std::isfinite(cy)) entries_.push_back({cx, cy, static_cast<int>(j)});
    }
    std::sort(entries_.begin(), entries_.end(), [](const Entry& a, const Entry& b) {
      return a.cx != b.cx ? a.cx < b.cx : a.index < b.index;
    });
  }

  // Indices, ascending, of the detections whose centre lies in the closed box `region`
  // ([x, x + w] x [y, y + h]).
  void Query(const BoundingBox& region, std::vector<int>* out) const {
    out->clear();
    const double x0 = region.x_px, x1 = region.x_px + region.w_px;
    const double y0 = region.y_px, y1 = region.y_px + region.h_px;
    auto it = std::lower_bound(entries_.begin(), entries_.end(), x0,
                               [](const Entry& e, double x) { return e.cx < x; });
    for (; it != entries_.end() && it->cx <= x1; ++it) {
      if (it->cy >= y0 && it->cy <= y1) out->push_back(it->index);
    }
    std::sort(out->begin(), out->end());
  }

 private:
  struct Entry {
    double cx, cy;
    int index;
  };
  std::vector<Entry> entries_;
};

}  // namespace skytrack::tracker
