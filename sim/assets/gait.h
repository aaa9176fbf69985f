#pragma once
// Joint angles of a human walk and run cycle as a function of gait phase, and the rotations
// they give the nodes of person.gltf.
//
// Model: sinusoidal sagittal-plane approximation of normal gait (after Winter, "Biomechanics
// and Motor Control of Human Movement", 4th ed., ch. 7, typical joint-angle curves):
// hip flexion swings +-amp around a small offset with the left leg at phase, the right leg
// at phase + pi; the knee flexes mainly in swing (half-wave); arms swing in opposition to the
// legs (left arm with the right leg); elbows stay slightly bent (more when running).
// One phase cycle (2 pi) is one stride (two steps).
#include <string>

#include "sim/assets/pose.h"

namespace skytrack::sim::assets {

enum class Gait { kStand, kWalk, kRun };

std::string ToString(Gait gait);

// Joint angles in radians. Flexion positive: hip and shoulder swing the limb forward (+x of
// the person), knee bends the shank backward, elbow bends the forearm forward.
struct JointAngles {
  double hip_l_rad = 0, hip_r_rad = 0;
  double knee_l_rad = 0, knee_r_rad = 0;
  double shoulder_l_rad = 0, shoulder_r_rad = 0;
  double elbow_l_rad = 0, elbow_r_rad = 0;
  double torso_lean_rad = 0;         // forward lean of the torso
  double bob_m = 0;                  // vertical offset of the pelvis (whole body), metres
};

// Joint angles at gait phase phase_rad (any real; periodic with 2 pi).
JointAngles GaitAngles(Gait gait, double phase_rad);

// Stride length (one full cycle) for a person of height_m, metres; 0 for kStand.
double StrideLength_m(Gait gait, double height_m);

// Phase advance for a distance walked: 2 pi * distance / stride length (0 for kStand).
double PhaseAdvance_rad(Gait gait, double height_m, double distance_m);

// Node rotations (about each node's lateral y axis) for person.gltf's node names:
// upper_leg_l/r, lower_leg_l/r, upper_arm_l/r, lower_arm_l/r, torso.
NodeRotations GaitRotations(const JointAngles& angles);

}  // namespace skytrack::sim::assets
