// Geo EKF: analytic Jacobian of the whole measurement function against central differences, and
// the behaviour it exists for: platform motion, gimbal slew and zoom are explained by the camera,
// not mistaken for target motion.
#include "tracker/geo_ekf.h"

#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "geometry/geodesy.h"
#include "geometry/metadata.h"
#include "tracker/pixel_ekf.h"

namespace skytrack::tracker {
namespace {

constexpr int kW = 1280, kH = 720;
const geometry::LocalFrame kOrigin(47.0, 8.0, 400.0);

// A metadata row: the aircraft at ENU p_W, heading, gimbal angles, hfov. Frame centre = origin.
FrameMetadata Row(int frame, const Eigen::Vector3d& p_W, double heading_deg, double az_deg,
                  double el_deg, double hfov_deg) {
  FrameMetadata m;
  m.frame = frame;
  const geometry::Geodetic g = kOrigin.ToGeodetic(p_W);
  m.sensor_latitude_deg = g.latitude_deg;
  m.sensor_longitude_deg = g.longitude_deg;
  m.sensor_true_altitude_m = g.altitude_m;
  m.platform_heading_deg = heading_deg;
  m.sensor_relative_azimuth_deg = az_deg;
  m.sensor_relative_elevation_deg = el_deg;
  m.sensor_hfov_deg = hfov_deg;
  m.sensor_vfov_deg = hfov_deg * kH / kW;
  m.frame_center_latitude_deg = 47.0;
  m.frame_center_longitude_deg = 8.0;
  m.frame_center_elevation_m = 400.0;
  return m;
}

FrameContext Ctx(int frame, const FrameMetadata* md, double fps = 30) {
  FrameContext c;
  c.frame = frame;
  c.t_s = (frame - 1) / fps;
  c.dt_s = 1 / fps;
  c.image_width_px = kW;
  c.image_height_px = kH;
  c.metadata = md;
  return c;
}

// The detection a target of size w_m x h_m standing at ground point p_W makes.
Observation Detect(const geometry::PinholeCamera& cam, const Eigen::Vector3d& p_W, double w_m,
                   double h_m) {
  Vector6d x;
  x << p_W.x(), p_W.y(), 0, 0, w_m, h_m;
  Vector4d z;
  EXPECT_TRUE(GeoEkfComparator::Measure(x, p_W.z(), cam, &z, nullptr));
  Observation o;
  o.detection.box = FootMeasurementToBox(z);
  return o;
}

TEST(GeoEkf, AnalyticJacobianMatchesNumericalDerivativeOfTheMeasurementFunction) {
  const FrameMetadata md = Row(1, {-150, -200, 300}, 35, 10, -40, 12);
  const geometry::PinholeCamera cam = geometry::CameraFromMetadata(md, kOrigin, kW, kH);
  // A ground point near the image centre.
  const Eigen::Vector3d c = cam.pose().p_WC, dir = cam.OpticalAxis_W();
  const Eigen::Vector3d p = c + dir * (-c.z() / dir.z());
  for (const Eigen::Vector2d& offset : {Eigen::Vector2d(0, 0), Eigen::Vector2d(12, -7),
                                       Eigen::Vector2d(-30, 25)}) {
    Vector6d x;
    x << p.x() + offset.x(), p.y() + offset.y(), 1.2, -0.4, 0.6, 1.8;
    Vector4d z;
    Matrix46d H;
    ASSERT_TRUE(GeoEkfComparator::Measure(x, 0.0, cam, &z, &H));
    Matrix46d Hn;
    for (int j = 0; j < 6; ++j) {
      const double step = j < 4 ? 1e-3 : 1e-5;
      Vector6d xp = x, xm = x;
      xp(j) += step;
      xm(j) -= step;
      Vector4d zp, zm;
      ASSERT_TRUE(GeoEkfComparator::Measure(xp, 0.0, cam, &zp, nullptr));
      ASSERT_TRUE(GeoEkfComparator::Measure(xm, 0.0, cam, &zm, nullptr));
      Hn.col(j) = (zp - zm) / (2 * step);
    }
    EXPECT_LT((H - Hn).cwiseAbs().maxCoeff(), 1e-6 * (1 + H.cwiseAbs().maxCoeff()))
        << "analytic\n" << H << "\nnumerical\n" << Hn;
    // Velocities do not enter the measurement.
    EXPECT_EQ(H.col(2).norm(), 0.0);
    EXPECT_EQ(H.col(3).norm(), 0.0);
  }
}

TEST(GeoEkf, InitiationPlacesTheTargetWhereTheFootRayMeetsTheGround) {
  const FrameMetadata md = Row(1, {0, -400, 300}, 0, 0, -35, 15);
  const FrameContext ctx = Ctx(1, &md);
  GeoEkfComparator geo({}, geometry::Geodetic{47.0, 8.0, 400.0});
  const geometry::PinholeCamera& cam = *geo.CameraFor(ctx);
  const Eigen::Vector3d target(5, -10, 0);
  auto st = geo.Initiate(Detect(cam, target, 0.5, 1.75), ctx);
  const auto& s = static_cast<const GeoEkfState&>(*st);
  EXPECT_NEAR(s.x(0), 5, 1e-6);
  EXPECT_NEAR(s.x(1), -10, 1e-6);
  EXPECT_NEAR(s.x(4), 0.5, 1e-6);
  EXPECT_NEAR(s.x(5), 1.75, 1e-6);
  EXPECT_NEAR(s.ground_z_m, 0, 1e-6);
}

// A stationary target filmed while the aircraft flies, the gimbal slews and the zoom steps 2x:
// the geo EKF keeps the detection deep inside its gate; the pixel EKF, which sees the image
// motion as target motion, loses it at the zoom step.
TEST(GeoEkf, PlatformMotionGimbalSlewAndZoomAreExplainedNotMistakenForTargetMotion) {
  const Eigen::Vector3d target(0, 0, 0);
  std::vector<FrameMetadata> rows;
  for (int f = 1; f <= 40; ++f) {
    const double t = (f - 1) / 30.0;
    const Eigen::Vector3d p(25 * t, -400 + 0 * t, 300);  // 25 m/s east
    // Point at the target, with a slew of 0.5 deg/frame added after frame 10.
    const Eigen::Vector3d los = target - p;
    const double az = std::atan2(los.x(), los.y()) * 180 / M_PI + (f > 10 ? 0.5 * (f - 10) : 0);
    const double el = std::atan2(los.z(), std::hypot(los.x(), los.y())) * 180 / M_PI;
    const double hfov = f >= 25 ? 6 : 12;  // zoom step at frame 25
    rows.push_back(Row(f, p, 0, az, el, hfov));
  }
  GeoEkfComparator geo({}, geometry::Geodetic{47.0, 8.0, 400.0});
  PixelEkfComparator pix;
  std::unique_ptr<SignatureState> gs, ps;
  int pixel_out_of_gate = 0;
  for (int f = 1; f <= 40; ++f) {
    const FrameContext ctx = Ctx(f, &rows[f - 1]);
    const Observation o = Detect(*geo.CameraFor(ctx), target, 0.5, 1.75);
    if (f == 1) {
      gs = geo.Initiate(o, ctx);
      ps = pix.Initiate(o, ctx);
      continue;
    }
    geo.Predict(*gs, ctx);
    pix.Predict(*ps, ctx);
    const auto& g = static_cast<const GeoEkfState&>(*gs);
    const Vector4d nu = BoxToFootMeasurement(o.detection.box) - g.z_pred;
    const double d2 = g.S_factor.Mahalanobis2(nu);
    EXPECT_LT(d2, 1.0) << "frame " << f;
    EXPECT_TRUE(geo.Compare(*gs, o, ctx).in_gate) << "frame " << f;
    if (!pix.Compare(*ps, o, ctx).in_gate) ++pixel_out_of_gate;
    gs = geo.Update(*gs, o, ctx);
    ps = pix.Update(*ps, o, ctx);
  }
  EXPECT_GT(pixel_out_of_gate, 0);
  const auto& g = static_cast<const GeoEkfState&>(*gs);
  EXPECT_NEAR(g.x(0), 0, 0.05);
  EXPECT_NEAR(g.x(1), 0, 0.05);
  EXPECT_NEAR(g.x(2), 0, 0.2);
  EXPECT_NEAR(g.x(3), 0, 0.2);
  EXPECT_EQ(geo.health().non_positive_definite, 0);
  // The predicted box on the last frame is the target's box there.
  const FrameContext last = Ctx(40, &rows[39]);
  const Observation o40 = Detect(*geo.CameraFor(last), target, 0.5, 1.75);
  geo.Predict(*gs, last);
  BoundingBox b;
  ASSERT_TRUE(geo.PredictedBox(*gs, &b));
  EXPECT_GT(IoU(b, o40.detection.box), 0.95);
}

// A car at road speed (25 m/s east, 10 frames/s, 2.5 m between frames): started by a car-class
// detection, its second detection is inside the gate and the velocity is learned from it; the
// same detections labelled pedestrian (a person's initial speed std of 2 m/s) leave the gate.
TEST(GeoEkf, AVehicleClassDetectionStartsATrackThatGatesRoadSpeeds) {
  EXPECT_TRUE(IsVehicleClass(3));
  EXPECT_TRUE(IsVehicleClass(6));
  EXPECT_FALSE(IsVehicleClass(1));
  EXPECT_FALSE(IsVehicleClass(2));
  EXPECT_FALSE(IsVehicleClass(7));
  const FrameMetadata md1 = Row(1, {0, -400, 300}, 0, 0, -36, 10);
  FrameMetadata md2 = md1;
  md2.frame = 2;
  const GeoEkfOptions options;
  for (const int class_id : {3, 1}) {
    GeoEkfComparator geo(options, geometry::Geodetic{47.0, 8.0, 400.0});
    const FrameContext c1 = Ctx(1, &md1, 10), c2 = Ctx(2, &md2, 10), c3 = Ctx(3, &md2, 10);
    const auto& cam = *geo.CameraFor(c1);
    Observation o1 = Detect(cam, {0, 0, 0}, 1.8, 1.5);
    Observation o2 = Detect(cam, {2.5, 0, 0}, 1.8, 1.5);
    Observation o3 = Detect(cam, {5.0, 0, 0}, 1.8, 1.5);
    o1.detection.class_id = o2.detection.class_id = o3.detection.class_id = class_id;
    auto st = geo.Initiate(o1, c1);
    const auto& s0 = static_cast<const GeoEkfState&>(*st);
    const double v = class_id == 3 ? options.init_speed_std_vehicle_m_s : options.init_speed_std_m_s;
    EXPECT_DOUBLE_EQ(s0.P(2, 2), v * v);
    EXPECT_DOUBLE_EQ(s0.P(3, 3), v * v);
    geo.Predict(*st, c2);
    const bool in_gate = geo.Compare(*st, o2, c2).in_gate;
    if (class_id == 1) {
      EXPECT_FALSE(in_gate) << "a person's 2 m/s std should not reach 25 m/s in one frame";
      continue;
    }
    ASSERT_TRUE(in_gate);
    st = geo.Update(*st, o2, c2);
    geo.Predict(*st, c3);
    const auto& s = static_cast<const GeoEkfState&>(*st);
    EXPECT_GT(s.x(2), 15) << "the east speed is taken from the two detections";
    const Vector4d nu = BoxToFootMeasurement(o3.detection.box) - s.z_pred;
    EXPECT_LT(s.S_factor.Mahalanobis2(nu), 4.0);
  }
}

TEST(GeoEkf, AFrameWithoutMetadataIsCountedAndGatesNothing) {
  GeoEkfComparator geo({}, geometry::Geodetic{47.0, 8.0, 400.0});
  Observation o;
  o.detection.box = {600, 300, 10, 30};
  auto st = geo.Initiate(o, Ctx(1, nullptr));
  geo.Predict(*st, Ctx(2, nullptr));
  EXPECT_FALSE(geo.Compare(*st, o, Ctx(2, nullptr)).in_gate);
  EXPECT_GE(geo.Counters().at("geo_ekf_no_metadata_frames"), 1);
}

// A frame whose camera looks above the horizon has no frame centre ("nan" in metadata.csv): the
// ground height carries over from the last frame that had one, and the frame is counted; before
// any frame centre nothing anchors the local frame and the frame is like one without metadata.
TEST(GeoEkf, AFrameWithoutFrameCentreKeepsTheLastGroundHeight) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  FrameMetadata up = Row(1, {0, -400, 300}, 0, 0, -35, 15);
  up.frame_center_latitude_deg = up.frame_center_longitude_deg = up.frame_center_elevation_m = nan;
  GeoEkfComparator fresh;
  EXPECT_EQ(fresh.CameraFor(Ctx(1, &up)), nullptr);
  EXPECT_FALSE(fresh.local_frame().has_value());
  EXPECT_EQ(fresh.Counters().at("geo_ekf_no_frame_center_frames"), 1);

  GeoEkfComparator geo({}, geometry::Geodetic{47.0, 8.0, 400.0});
  FrameMetadata md = Row(1, {0, -400, 300}, 0, 0, -35, 15);
  md.frame_center_elevation_m = 402.0;  // ground 2 m above the anchor's altitude
  ASSERT_NE(geo.CameraFor(Ctx(1, &md)), nullptr);
  FrameMetadata later = Row(2, {0, -400, 300}, 0, 0, -35, 15);
  later.frame_center_latitude_deg = later.frame_center_longitude_deg = later.frame_center_elevation_m = nan;
  const FrameContext ctx2 = Ctx(2, &later);
  const geometry::PinholeCamera* cam = geo.CameraFor(ctx2);
  ASSERT_NE(cam, nullptr);
  const Eigen::Vector3d target(5, -10, 0);
  auto st = geo.Initiate(Detect(*cam, target, 0.5, 1.75), ctx2);
  EXPECT_NEAR(static_cast<const GeoEkfState&>(*st).ground_z_m, 2.0, 1e-6);
  EXPECT_EQ(geo.Counters().at("geo_ekf_no_frame_center_frames"), 1);
}

TEST(GeoEkf, LocalFrameIsAnchoredAtTheFirstMetadataRowsFrameCentreWhenNotGiven) {
  const FrameMetadata md = Row(1, {0, -400, 300}, 0, 0, -35, 15);
  GeoEkfComparator geo;
  ASSERT_NE(geo.CameraFor(Ctx(1, &md)), nullptr);
  ASSERT_TRUE(geo.local_frame().has_value());
  EXPECT_DOUBLE_EQ(geo.local_frame()->origin().latitude_deg, 47.0);
  EXPECT_DOUBLE_EQ(geo.local_frame()->origin().altitude_m, 400.0);
}

bool CentreInRegion(const BoundingBox& r, const BoundingBox& b) {
  return b.cx_px() >= r.x_px && b.cx_px() <= r.x_px + r.w_px && b.cy_px() >= r.y_px &&
         b.cy_px() <= r.y_px + r.h_px;
}

// The gate region is a speed-up only: random tracks (positions, speeds, updates) and random
// detections around each prediction, many near the gate boundary: every detection the 4-d gate
// passes has its centre in the region (so the associators may skip the others), and the region
// is not the whole image.
TEST(GeoEkf, GateRegionContainsEveryDetectionCentreThatPassesTheGate) {
  std::mt19937_64 rng(23);
  std::uniform_real_distribution<double> u01(0, 1);
  std::normal_distribution<double> n01(0, 1);
  const FrameMetadata md = Row(1, {0, -400, 300}, 0, 0, -35, 15);
  long in_gate = 0, outside = 0, pairs = 0;
  for (int c = 0; c < 200; ++c) {
    GeoEkfOptions opt;
    opt.gate_chi2 = c % 3 == 0 ? kChi2Dof4P999 : kChi2Dof4P99;
    GeoEkfComparator geo(opt, geometry::Geodetic{47.0, 8.0, 400.0});
    std::vector<FrameMetadata> rows;
    for (int f = 1; f <= 12; ++f) rows.push_back(Row(f, {2.0 * f, -400, 300}, 0, 0, -35, 15));
    const FrameContext first = Ctx(1, &rows[0]);
    Eigen::Vector3d p(40 * (u01(rng) - 0.5), 40 * (u01(rng) - 0.5), 0);
    const Eigen::Vector3d v(3 * n01(rng), 3 * n01(rng), 0);
    auto st = geo.Initiate(Detect(*geo.CameraFor(first), p, 0.5, 1.7), first);
    int f = 1;
    for (int k = 0, updates = static_cast<int>(u01(rng) * 5); k < updates; ++k) {
      f += 1 + static_cast<int>(u01(rng) * 2);
      p += v * (1 / 30.0);
      const FrameContext ctx = Ctx(f, &rows[f - 1]);
      geo.Predict(*st, ctx);
      st = geo.Update(*st, Detect(*geo.CameraFor(ctx), p, 0.5, 1.7), ctx);
    }
    f += 1 + static_cast<int>(u01(rng) * 3);
    const FrameContext frame = Ctx(f, &rows[f - 1]);
    geo.Predict(*st, frame);
    BoundingBox region;
    ASSERT_TRUE(geo.GateRegion(*st, frame, &region)) << "case " << c;
    const auto& s = static_cast<const GeoEkfState&>(*st);
    for (int d = 0; d < 50; ++d) {
      Vector4d y{n01(rng), n01(rng), n01(rng), n01(rng)};
      y *= std::sqrt(opt.gate_chi2) * (0.5 + 1.5 * u01(rng)) / y.norm();
      Observation o;
      o.detection.box = FootMeasurementToBox(s.z_pred + s.S_factor.L * y);
      ++pairs;
      const bool inside = CentreInRegion(region, o.detection.box);
      if (geo.Compare(*st, o, frame).in_gate) {
        ++in_gate;
        EXPECT_TRUE(inside) << "case " << c << " det " << d;
      }
      if (!inside) ++outside;
    }
  }
  EXPECT_GT(in_gate, pairs / 5);
  EXPECT_GT(outside, pairs / 20);
  (void)md;
}

TEST(GeoEkf, NoGateRegionForAStateNotPredictedToTheFrame) {
  const FrameMetadata md1 = Row(1, {0, -400, 300}, 0, 0, -35, 15), md2 = Row(2, {1, -400, 300}, 0, 0, -35, 15);
  GeoEkfComparator geo({}, geometry::Geodetic{47.0, 8.0, 400.0});
  const FrameContext c1 = Ctx(1, &md1), c2 = Ctx(2, &md2);
  auto st = geo.Initiate(Detect(*geo.CameraFor(c1), {0, 0, 0}, 0.5, 1.7), c1);
  BoundingBox r;
  EXPECT_FALSE(geo.GateRegion(*st, c2, &r));
  geo.Predict(*st, c2);
  EXPECT_TRUE(geo.GateRegion(*st, c2, &r));
}

}  // namespace
}  // namespace skytrack::tracker
