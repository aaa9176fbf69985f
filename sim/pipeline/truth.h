#pragma once
// Ground truth of one frame from the renderer's id buffer and the entities' unoccluded
// silhouettes (the rule in sim/README.md "Truth rule"):
//  - visible box: tight around the entity's pixels in the id buffer;
//  - full box: tight around its silhouette drawn alone (unoccluded), in the image;
//  - visibility = visible pixels / silhouette pixels (in [0, 1]);
//  - an entity with no visible pixel (out of frame or fully hidden) is not in gt;
//  - the gt box is the full box (MOTChallenge: the whole object, with a visibility column); it
//    is clipped to the image because it is measured in the image.
#include <cstdint>
#include <map>
#include <vector>

#include "core/types.h"

namespace skytrack::sim::pipeline {

// Pixels of one entity in one image (id buffer or silhouette).
struct PixelRegion {
  int64_t pixel_count = 0;
  BoundingBox box;  // tight, integral; zero when pixel_count == 0
};

// Truth for one entity in one frame.
struct EntityTruth {
  int id = 0;                 // 1-based entity index (gt id)
  bool target = true;
  int class_id = 1;           // MOT17: 1 pedestrian, 3 car
  int64_t visible_px = 0;
  int64_t silhouette_px = 0;
  BoundingBox visible_box;
  BoundingBox full_box;
  double visibility = 0;
};

// What truth needs to know about each entity (index = id - 1).
struct TruthEntityInfo {
  bool target = true;
  int class_id = 1;
};

// What hides part or all of an entity in one frame: one blocker and the share of the blocked
// sight lines it stops (sim/pipeline/occlusion.h).
struct OcclusionCause {
  enum class By { kTerrain, kOccluder, kEntity };
  By by = By::kOccluder;
  int index = -1;             // kOccluder: index in Scenario::occluders; kEntity: entity index
                              // (gt id - 1); kTerrain: -1
  double share = 0;           // its blocked sight lines / all blocked sight lines, in (0, 1]
};

// What the simulator knows of one entity in one frame, whether it shows or not (the event
// truth, sim/pipeline/events.h, is found from these).
struct EntityFrameState {
  bool active = false;        // exists now (start_s..end_s, leader active)
  double east_m = 0, north_m = 0;  // ground point, ENU
  double up_m = 0;                 // its height (the terrain's under it)
  int64_t silhouette_px = 0;  // unoccluded silhouette pixels in the image; 0: out of view
  int64_t visible_px = 0;
  double visibility = 0;      // as in gt (0 when it does not show)
  // Filled when some of its in-image silhouette is hidden (visible_px < silhouette_px); empty
  // when no sight line to its body is blocked (the drawn mesh is hidden where the collision
  // shapes do not reach), largest share first.
  std::vector<OcclusionCause> occluded_by;
};

// The sensor in one frame without the jitter: the zoom, the gimbal's servo angles (MISB
// relative angles, geometry/attitude.h) and the aircraft's heading (clockwise from north).
struct SensorState {
  double hfov_deg = 0;
  double gimbal_pan_deg = 0, gimbal_tilt_deg = 0, gimbal_roll_deg = 0;
  double platform_heading_deg = 0;
};

// Combines visible regions (by id) and silhouettes (by id) into truth rows, in id order, for
// every entity with at least one visible pixel. A silhouette smaller than the visible region
// (cannot happen with one projection, but guards rounding) counts as the visible region.
std::vector<EntityTruth> CombineTruth(const std::map<uint32_t, PixelRegion>& visible,
                                      const std::map<uint32_t, PixelRegion>& silhouettes,
                                      const std::vector<TruthEntityInfo>& entities);

// gt.txt rows of one frame: full box, consider = target, class, visibility.
std::vector<GroundTruthBox> GroundTruthRows(int frame, const std::vector<EntityTruth>& truth);

}  // namespace skytrack::sim::pipeline
