#include "sim/flight/sensor.h"

#include <cmath>
#include <limits>
#include <utility>

namespace skytrack::sim::flight {

int64_t PrecisionTimeStampUs(double t_s) {
  return kScenarioEpochUs + static_cast<int64_t>(std::llround(t_s * 1e6));
}

GroundRayCaster FlatGround(double height_m) {
  return [height_m](const Eigen::Vector3d& o, const Eigen::Vector3d& d) {
    return geometry::IntersectHorizontalPlane(o, d, height_m);
  };
}

GroundRayCaster HeightFieldGround(geometry::TerrainHeightFn height, double max_range_m,
                                  double step_m) {
  return [height = std::move(height), max_range_m, step_m](const Eigen::Vector3d& o,
                                                           const Eigen::Vector3d& d) {
    return geometry::IntersectTerrain(o, d, height, max_range_m, step_m);
  };
}

geometry::PinholeCamera AssembleCamera(const PlatformState& platform,
                                       const geometry::GimbalAngles& pointing, double hfov_deg,
                                       int width_px, int height_px,
                                       const Eigen::Vector3d& lever_arm_B) {
  const geometry::PlatformAttitude attitude = AttitudeOf(platform);
  geometry::CameraPose pose;
  pose.p_WC = platform.p_W + geometry::BodyRotation_WB(attitude) * lever_arm_B;
  pose.R_WC = geometry::CameraRotation_WC(attitude, pointing);
  return geometry::PinholeCamera(geometry::Intrinsics::FromHfov(hfov_deg, width_px, height_px),
                                 pose);
}

FrameMetadata MakeFrameMetadata(int frame, double t_s, const PlatformState& platform,
                                const geometry::GimbalAngles& pointing,
                                const geometry::PinholeCamera& camera,
                                const geometry::LocalFrame& local_frame,
                                const GroundRayCaster& ground) {
  FrameMetadata md;
  md.frame = frame;
  md.precision_time_stamp_us = PrecisionTimeStampUs(t_s);
  const geometry::PlatformAttitude attitude = AttitudeOf(platform);
  md.platform_heading_deg = geometry::Wrap360(attitude.heading_deg);
  md.platform_pitch_deg = attitude.pitch_deg;
  md.platform_roll_deg = geometry::Wrap180(attitude.roll_deg);
  const geometry::Geodetic sensor = local_frame.ToGeodetic(camera.pose().p_WC);
  md.sensor_latitude_deg = sensor.latitude_deg;
  md.sensor_longitude_deg = sensor.longitude_deg;
  md.sensor_true_altitude_m = sensor.altitude_m;
  md.sensor_hfov_deg = camera.intrinsics().hfov_deg();
  md.sensor_vfov_deg = camera.intrinsics().vfov_deg();
  md.sensor_relative_azimuth_deg = geometry::Wrap360(pointing.azimuth_deg);
  md.sensor_relative_elevation_deg = pointing.elevation_deg;
  md.sensor_relative_roll_deg = geometry::Wrap180(pointing.roll_deg);
  // Frame centre: the optical axis on the ground.
  const std::optional<Eigen::Vector3d> centre =
      ground ? ground(camera.pose().p_WC, camera.OpticalAxis_W()) : std::nullopt;
  if (centre) {
    md.slant_range_m = (*centre - camera.pose().p_WC).norm();
    const geometry::Geodetic fc = local_frame.ToGeodetic(*centre);
    md.frame_center_latitude_deg = fc.latitude_deg;
    md.frame_center_longitude_deg = fc.longitude_deg;
    md.frame_center_elevation_m = fc.altitude_m;
  } else {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    md.slant_range_m = md.frame_center_latitude_deg = md.frame_center_longitude_deg =
        md.frame_center_elevation_m = nan;
  }
  return md;
}

}  // namespace skytrack::sim::flight
