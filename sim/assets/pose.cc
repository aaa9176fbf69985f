#include "sim/assets/pose.h"

#include <cmath>

namespace skytrack::sim::assets {

std::vector<Eigen::Matrix4d> PoseNodes(const Model& model, const Eigen::Matrix4d& X_WM,
                                       const NodeRotations& rotations) {
  std::vector<Eigen::Matrix4d> X_WN(model.nodes.size());
  for (size_t i = 0; i < model.nodes.size(); ++i) {
    const Node& node = model.nodes[i];
    Eigen::Matrix4d local = node.X_PN;
    // The joint rotation acts about the node's own origin, after its rest placement.
    const auto r = rotations.find(node.name);
    if (r != rotations.end()) {
      Eigen::Matrix4d R = Eigen::Matrix4d::Identity();
      R.block<3, 3>(0, 0) = r->second;
      local = local * R;
    }
    X_WN[i] = (node.parent < 0 ? X_WM : X_WN[node.parent]) * local;
  }
  return X_WN;
}

Eigen::Matrix4d PlaceModel(const Eigen::Vector3d& p_W, double yaw_rad,
                           const Eigen::Vector3d& scale) {
  Eigen::Matrix4d X = Eigen::Matrix4d::Identity();
  X.block<3, 3>(0, 0) =
      Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix() * scale.asDiagonal();
  X.block<3, 1>(0, 3) = p_W;
  return X;
}

}  // namespace skytrack::sim::assets
