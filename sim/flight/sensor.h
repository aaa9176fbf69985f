#pragma once
// Camera assembly (platform pose + gimbal angles + zoom -> PinholeCamera) and the per-frame
// MISB ST 0601 metadata row.
//
// Time stamps: precision_time_stamp_us = kScenarioEpochUs + round(t_s * 1e6), where the scenario
// epoch is 2024-01-01T00:00:00Z (Unix time 1704067200 s; MISB ST 0601 tag 2 counts microseconds
// since 1970-01-01 UTC, leap seconds ignored as in POSIX time). Fixed so runs are reproducible.
//
// Frame centre: the first hit of the optical axis with the ground, found by a ray-cast callback
// (plug in the world's Bullet ray test; FlatGround() is the plane z = 0). Slant range = distance
// from the camera centre to that point. When the axis misses the ground (looking above the
// horizon, or beyond the ray caster's range) slant_range_m and frame_center_* are NaN.
#include <cstdint>
#include <functional>
#include <optional>

#include <Eigen/Core>

#include "core/types.h"
#include "geometry/attitude.h"
#include "geometry/camera.h"
#include "geometry/geodesy.h"
#include "geometry/ray.h"
#include "sim/flight/platform.h"

namespace skytrack::sim::flight {

// 2024-01-01T00:00:00Z in microseconds since the Unix epoch.
constexpr int64_t kScenarioEpochUs = 1704067200LL * 1000000LL;
int64_t PrecisionTimeStampUs(double t_s);

// First intersection of the ray from origin_W along unit dir_W with the ground, or nullopt.
using GroundRayCaster =
    std::function<std::optional<Eigen::Vector3d>(const Eigen::Vector3d& origin_W,
                                                 const Eigen::Vector3d& dir_W)>;
// The plane z = height_m.
GroundRayCaster FlatGround(double height_m = 0);
// A height field z = height(e, n) (ray marching + bisection, geometry/ray.h).
GroundRayCaster HeightFieldGround(geometry::TerrainHeightFn height, double max_range_m = 20000,
                                  double step_m = 1.0);

// Camera on the aircraft: p_WC = p_W + R_WB lever_arm_B (lever arm in the body frame, 0 by
// default), R_WC = CameraRotation_WC(platform attitude, gimbal pointing), intrinsics from hfov.
geometry::PinholeCamera AssembleCamera(const PlatformState& platform,
                                       const geometry::GimbalAngles& pointing, double hfov_deg,
                                       int width_px, int height_px,
                                       const Eigen::Vector3d& lever_arm_B = Eigen::Vector3d::Zero());

// The metadata row for `frame` (1-based) at time t_s seen through `camera` (from AssembleCamera
// with these platform and pointing values). Angles are wrapped to MISB ranges: heading and
// relative azimuth [0, 360), rolls (-180, 180].
FrameMetadata MakeFrameMetadata(int frame, double t_s, const PlatformState& platform,
                                const geometry::GimbalAngles& pointing,
                                const geometry::PinholeCamera& camera,
                                const geometry::LocalFrame& local_frame,
                                const GroundRayCaster& ground);

}  // namespace skytrack::sim::flight
