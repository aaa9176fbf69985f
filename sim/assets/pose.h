#pragma once
// Articulated posing: node world transforms from per-node local rotations.
#include <map>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "sim/assets/model.h"

namespace skytrack::sim::assets {

// Extra rotation of a node about its own origin (its joint pivot), in the node's frame,
// keyed by node name. Names that the model does not have are ignored (a model without arms
// can take a full gait).
using NodeRotations = std::map<std::string, Eigen::Matrix3d>;

// World transform of every node (same order as model.nodes):
//   X_WN[root] = X_WM * X_PN[root] * R[root],  X_WN[i] = X_WN[parent] * X_PN[i] * R[i]
// where X_WM places the model in the world (may include scale) and R[i] is rotations[name]
// (identity when absent).
std::vector<Eigen::Matrix4d> PoseNodes(const Model& model, const Eigen::Matrix4d& X_WM,
                                       const NodeRotations& rotations = {});

// Model-to-world transform for an entity standing at p_W (base on the ground) with heading
// yaw_rad (counter-clockwise from east, about +z, the model's +x points along the heading),
// scaled by `scale` along the model's own axes (x forward, y left, z up).
Eigen::Matrix4d PlaceModel(const Eigen::Vector3d& p_W, double yaw_rad,
                           const Eigen::Vector3d& scale = Eigen::Vector3d::Ones());

}  // namespace skytrack::sim::assets
