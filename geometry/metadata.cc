#include "geometry/metadata.h"

namespace skytrack::geometry {

PlatformAttitude PlatformAttitudeOf(const FrameMetadata& md) {
  return {md.platform_heading_deg, md.platform_pitch_deg, md.platform_roll_deg};
}

GimbalAngles GimbalAnglesOf(const FrameMetadata& md) {
  return {md.sensor_relative_azimuth_deg, md.sensor_relative_elevation_deg,
          md.sensor_relative_roll_deg};
}

PinholeCamera CameraFromMetadata(const FrameMetadata& md, const LocalFrame& frame, int width_px,
                                 int height_px) {
  CameraPose pose;
  pose.p_WC = frame.ToEnu(md.sensor_latitude_deg, md.sensor_longitude_deg,
                          md.sensor_true_altitude_m);
  pose.R_WC = CameraRotation_WC(PlatformAttitudeOf(md), GimbalAnglesOf(md));
  return PinholeCamera(Intrinsics::FromHfov(md.sensor_hfov_deg, width_px, height_px), pose);
}

}  // namespace skytrack::geometry
