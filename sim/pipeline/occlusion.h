#pragma once
// Who hides an entity: the renderer's id buffer says how much of an entity shows (truth.h), but
// occluders and terrain all write id 0, so it cannot say what covers the rest. This answers it
// with sight lines against the world's collision shapes (world::WorldModel::FirstHits):
//  - samples on the entity's collision body: people (capsules) at 5 heights (0.1, 0.3, ..., 0.9
//    of the body height) x 3 offsets across the line of sight (-0.6 r, 0, +0.6 r); vehicles
//    (boxes) at 3 x 3 x 3 points (-1/3, 0, +1/3 of each side about the box centre);
//  - a sample counts only when it projects inside the image (the border is out of view, not
//    occlusion); it is blocked when the segment from the camera centre to it meets terrain, an
//    occluder or another active entity first (terrain hits within 0.5 m of the sample are its
//    own ground and do not count);
//  - each blocker's share = the samples it blocks / all blocked samples.
// The collision shapes are the world's (boxes for buildings and walls, trunk + crown for trees,
// capsules and boxes for entities), not the drawn meshes, so a mesh detail (an arm, a roof
// overhang) can hide pixels no sight line finds: then no cause is returned.
#include <vector>

#include "geometry/camera.h"
#include "sim/pipeline/truth.h"
#include "sim/world/world.h"

namespace skytrack::sim::pipeline {

// Sample points on entity `index`'s body at its `state` pose, seen from `p_WC` (the people's
// offsets are across the horizontal line of sight).
std::vector<Eigen::Vector3d> BodySamples_W(const world::WorldModel& world,
                                           const world::WorldState& state, int index,
                                           const Eigen::Vector3d& p_WC);

// The blockers of entity `index` as seen by `camera`, largest share first (ties: terrain, then
// occluders, then entities, by index); empty when no sample is blocked or none is in the image.
std::vector<OcclusionCause> FindOcclusionCauses(const world::WorldModel& world,
                                                const world::WorldState& state,
                                                const geometry::PinholeCamera& camera, int index);

}  // namespace skytrack::sim::pipeline
