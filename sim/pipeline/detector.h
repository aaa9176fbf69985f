#pragma once
// The detector model: turns one frame's truth into detector output (det/det.txt rows) with
// misses, box jitter, clutter, scores, class confusion and scripted gaps. Every draw comes from
// the run's generator, in a fixed order (entities in id order, 7 draws each whether detected or
// not, then the clutter), so a run is reproducible from its seed.
//
// Model (parameters in scenario::DetectorSpec, documented in docs/scenarios.md "detector"):
//   pd = pd_max * A / (A + area_half_px2)   with A the VISIBLE pixel count (so pd rises with both
//        the entity's size in the image and its visibility, which scales A), and pd = 0 when
//        visibility < min_visibility, when the visible box is smaller than min_box_px on a side,
//        for non-targets (target: false), and inside a detection_gap event for the entity.
//   box: the visible box (what a detector sees of a partly hidden object) with centre jitter
//        N(0, (jitter_fraction * w)^2), N(0, (jitter_fraction * h)^2) and size factors
//        1 + N(0, jitter_fraction^2), clipped to the image.
//   score: clamp(N(score_mean, score_sigma^2), 0.01, 1).
//   class: the truth class, swapped (pedestrian <-> car) with probability class_confusion.
//   clutter: Poisson(clutter_per_frame) false alarms per frame; height clutter_size_px *
//        exp(N(0, 0.4^2)); 70% person-like (w/h in [0.35, 0.6], class 1), 30% vehicle-like
//        (w/h in [1.3, 2.2], class 3); uniform position inside the image; score
//        clamp(N(clutter_score_mean, score_sigma^2), 0.01, 1).
#include <set>
#include <string>
#include <vector>

#include "core/types.h"
#include "scenario/scenario.h"
#include "sim/pipeline/random.h"
#include "sim/pipeline/truth.h"

namespace skytrack::sim::pipeline {

class DetectorModel final {
 public:
  // `scenario` gives the detector parameters, the detection_gap events and the entity ids that
  // gap events name (unknown names are ignored here; the scenario validator reports them).
  explicit DetectorModel(const scenario::Scenario& scenario);

  // pd of an entity with `visible_px` pixels and `visibility`, before gaps and target checks.
  double DetectionProbability(double visible_px, double visibility, const BoundingBox& visible_box) const;
  // True when a detection_gap event covers this frame for entity `id` (1-based).
  bool InGap(int frame, int id) const;
  // Detections of one frame (true ones in id order, then clutter). When `sources` is given it
  // receives, per returned detection, the gt id of the entity it came from (0 for clutter); the
  // draws and the detections are the same with and without it.
  std::vector<Detection> Detect(int frame, const std::vector<EntityTruth>& truth, int width_px,
                                int height_px, Rng& rng, std::vector<int>* sources = nullptr) const;

 private:
  struct Gap {
    int first_frame = 1, last_frame = 1;
    std::set<int> ids;  // empty: all
  };
  scenario::DetectorSpec spec_;
  std::vector<Gap> gaps_;
};

}  // namespace skytrack::sim::pipeline
