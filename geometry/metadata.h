#pragma once
// Camera model from a frame's MISB ST 0601 metadata row (used by the tracker's geo EKF and by
// the simulator's consistency tests).
#include "core/types.h"
#include "geometry/attitude.h"
#include "geometry/camera.h"
#include "geometry/geodesy.h"

namespace skytrack::geometry {

// Camera at the sensor position (sensor_latitude/longitude/true_altitude -> ENU through `frame`),
// oriented by platform heading/pitch/roll and sensor relative azimuth/elevation/roll
// (attitude.h), intrinsics from sensor_hfov_deg and the image size (Intrinsics::FromHfov; the
// row's vfov is implied by hfov and the aspect ratio and is not used).
PinholeCamera CameraFromMetadata(const FrameMetadata& md, const LocalFrame& frame, int width_px,
                                 int height_px);

// The platform angles of a metadata row.
PlatformAttitude PlatformAttitudeOf(const FrameMetadata& md);
// The gimbal angles of a metadata row.
GimbalAngles GimbalAnglesOf(const FrameMetadata& md);

}  // namespace skytrack::geometry
