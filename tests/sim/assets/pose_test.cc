#include "sim/assets/pose.h"

#include <cmath>

#include <gtest/gtest.h>

#include "sim/assets/gait.h"

namespace skytrack::sim::assets {
namespace {

const std::string kScenes = SKYTRACK_SCENES_DIR;
constexpr double kPi = 3.14159265358979323846;

Eigen::Vector3d Origin(const Eigen::Matrix4d& X) { return X.block<3, 1>(0, 3); }

// Highest and lowest world z over a node's mesh vertices.
std::pair<double, double> ZRange(const Model& m, const std::vector<Eigen::Matrix4d>& X_WN) {
  double lo = 1e9, hi = -1e9;
  for (size_t i = 0; i < m.nodes.size(); ++i)
    if (m.nodes[i].name != "hat")
    for (int k : m.nodes[i].meshes)
      for (const Vec3f& p : m.meshes[k].positions_N_m) {
        const Eigen::Vector4d w = X_WN[i] * Eigen::Vector4d(p[0], p[1], p[2], 1);
        lo = std::min(lo, w.z());
        hi = std::max(hi, w.z());
      }
  return {lo, hi};
}

TEST(PoseNodes, PersonStandsOnTheGroundAt175mAndJointsAreWhereTheyShouldBe) {
  ModelHandle m = LoadModel(kScenes + "/person.gltf");
  auto X = PoseNodes(*m, Eigen::Matrix4d::Identity());
  const auto [lo, hi] = ZRange(*m, X);
  EXPECT_NEAR(lo, 0.0, 0.01);
  EXPECT_NEAR(hi, 1.75, 0.01);  // head top, without the hat
  // Hips ~0.91 m, knees ~0.47 m, shoulders ~1.46 m; left is +y.
  EXPECT_NEAR(Origin(X[m->FindNode("upper_leg_l")]).z(), 0.91, 0.02);
  EXPECT_GT(Origin(X[m->FindNode("upper_leg_l")]).y(), 0.05);
  EXPECT_LT(Origin(X[m->FindNode("upper_leg_r")]).y(), -0.05);
  EXPECT_NEAR(Origin(X[m->FindNode("lower_leg_l")]).z(), 0.47, 0.02);
  EXPECT_NEAR(Origin(X[m->FindNode("upper_arm_l")]).z(), 1.46, 0.02);
}

TEST(PoseNodes, RotatingTheHipSwingsTheWholeLegForwardAboutTheHip) {
  ModelHandle m = LoadModel(kScenes + "/person.gltf");
  JointAngles a;
  a.hip_l_rad = 0.5;
  auto X = PoseNodes(*m, Eigen::Matrix4d::Identity(), GaitRotations(a));
  auto X0 = PoseNodes(*m, Eigen::Matrix4d::Identity());
  const int hip = m->FindNode("upper_leg_l"), knee = m->FindNode("lower_leg_l");
  EXPECT_LT((Origin(X[hip]) - Origin(X0[hip])).norm(), 1e-9);  // the pivot stays put
  const Eigen::Vector3d thigh = Origin(X[knee]) - Origin(X[hip]);
  EXPECT_NEAR(std::atan2(thigh.x(), -thigh.z()), 0.5, 1e-6);  // knee swung forward (+x) by 0.5
  // The right leg did not move.
  EXPECT_LT((Origin(X[m->FindNode("lower_leg_r")]) - Origin(X0[m->FindNode("lower_leg_r")])).norm(), 1e-9);
}

TEST(Gait, LegsAndArmsSwingInOpposition) {
  for (Gait g : {Gait::kWalk, Gait::kRun}) {
    for (double phase = 0; phase < 2 * kPi; phase += 0.3) {
      const JointAngles a = GaitAngles(g, phase);
      const JointAngles b = GaitAngles(g, phase + kPi);
      // Half a cycle later the sides have swapped.
      EXPECT_NEAR(a.hip_l_rad, b.hip_r_rad, 1e-9);
      EXPECT_NEAR(a.shoulder_l_rad, b.shoulder_r_rad, 1e-9);
      // The left arm swings with the right leg (against the left leg).
      EXPECT_LE((a.hip_l_rad - 0.1) * a.shoulder_l_rad, 0.08) << ToString(g) << " " << phase;
    }
    const JointAngles q = GaitAngles(g, kPi / 2);  // left leg at full forward swing
    EXPECT_GT(q.hip_l_rad, 0.3);
    EXPECT_LT(q.hip_r_rad, 0.0);
    EXPECT_LT(q.shoulder_l_rad, 0.0);
    EXPECT_GT(q.shoulder_r_rad, 0.0);
  }
  EXPECT_GT(GaitAngles(Gait::kRun, 0).knee_l_rad, GaitAngles(Gait::kWalk, 0).knee_l_rad);
  EXPECT_NEAR(StrideLength_m(Gait::kWalk, 1.75) / 1.4, 1.04, 0.1);  // ~1 stride/s at 1.4 m/s
  EXPECT_EQ(PhaseAdvance_rad(Gait::kStand, 1.75, 10), 0.0);
}

}  // namespace
}  // namespace skytrack::sim::assets
