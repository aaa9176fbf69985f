// The closed loop's controller (control/controller.h) on hand-made frames: an aircraft 400 m
// south of the origin, 400 m up, its camera looking at the origin; tracks are boxes in that
// camera, so the ground points they stand for are known exactly.
#include "control/controller.h"

#include <cmath>

#include <gtest/gtest.h>

#include "geometry/metadata.h"
#include "sim/flight/sensor.h"

namespace skytrack::control {
namespace {

constexpr int kW = 640, kH = 360;
const geometry::LocalFrame kFrame(51.07, -1.8, 100);

struct View {
  FrameMetadata md;
  geometry::PinholeCamera camera;
};

// Looking north at the origin (pan 0, tilt -45 deg) with a field of view of hfov_deg.
View ViewAt(double hfov_deg) {
  sim::flight::PlatformState p;
  p.p_W = Eigen::Vector3d(0, -400, 400);
  p.heading_deg = 0;
  const geometry::GimbalAngles g{0, -45, 0};
  View v{{}, sim::flight::AssembleCamera(p, g, hfov_deg, kW, kH)};
  v.md = sim::flight::MakeFrameMetadata(1, 0, p, g, v.camera, kFrame, sim::flight::FlatGround());
  return v;
}

// The box of a person standing at (e, n): its foot pixel is the ground point's projection.
TrackBox PersonAt(const View& v, int id, double e, double n, double h_px = 30, double conf = 0.9) {
  Eigen::Vector2d uv;
  EXPECT_TRUE(v.camera.Project(Eigen::Vector3d(e, n, 0), &uv));
  return {1, id, {uv.x() - 0.2 * h_px, uv.y() - h_px, 0.4 * h_px, h_px}, conf, 1};
}

ControllerSetup DefaultSetup() {
  ControllerSetup s;
  s.servo_lag_s = 0.5;
  s.frame_period_s = 0.2;
  s.width_px = kW;
  s.height_px = kH;
  s.frame = kFrame;
  return s;
}

TEST(Controller, WithoutADesignationItCommandsNothing) {
  TrackController c(DefaultSetup());
  const View v = ViewAt(8);
  const auto row = c.Step(1, 0, &v.md, {PersonAt(v, 1, 0, 0)});
  EXPECT_EQ(row.state, "waiting");
  EXPECT_FALSE(row.command.aim_W);
  EXPECT_FALSE(row.command.hfov_deg);
}

TEST(Controller, ItLocksOnTheTrackAtTheDesignationAndAimsAtItsFootPointWithALead) {
  TrackController c(DefaultSetup());
  const View v = ViewAt(8);
  c.Designate(PersonAt(v, 0, 1, 0).box, 1);
  // A farther track of the same class and a near one of another class are not taken.
  TrackBox car = PersonAt(v, 3, 1.5, 0);
  car.class_id = 3;
  auto row = c.Step(1, 0, &v.md, {PersonAt(v, 2, 20, 5), car, PersonAt(v, 5, 2, 1)});
  EXPECT_EQ(row.state, "locked");
  EXPECT_EQ(row.track_id, 5);
  ASSERT_TRUE(row.command.aim_W);
  EXPECT_NEAR(row.command.aim_W->x(), 2, 1e-6);
  EXPECT_NEAR(row.command.aim_W->y(), 1, 1e-6);
  EXPECT_NEAR(row.command.aim_W->z(), 0.9, 1e-6);
  // Walking east at 1 m/s: the aim leads by the servo lag + the latency of two frames = 0.9 s.
  for (int k = 1; k <= 5; ++k) row = c.Step(1 + k, 0.2 * k, &v.md, {PersonAt(v, 5, 2 + 0.2 * k, 1)});
  EXPECT_NEAR(row.command.aim_W->x(), 3 + 0.9, 1e-6);
  EXPECT_NEAR(row.command.aim_W->y(), 1, 1e-6);
}

TEST(Controller, ItZoomsTheTargetIntoItsHeightBand) {
  TrackController c(DefaultSetup());  // band [40, 80] px
  const View v = ViewAt(8);
  c.Designate(PersonAt(v, 0, 0, 0).box, 1);
  auto row = c.Step(1, 0, &v.md, {PersonAt(v, 1, 0, 0, 20)});
  ASSERT_TRUE(row.command.hfov_deg);
  // tan(hfov'/2) = tan(4 deg) 20 / 60.
  EXPECT_NEAR(*row.command.hfov_deg, 2 * std::atan(std::tan(4 * M_PI / 180) / 3) * 180 / M_PI, 1e-9);
  row = c.Step(2, 0.2, &v.md, {PersonAt(v, 1, 0, 0, 60)});
  EXPECT_FALSE(row.command.hfov_deg);  // inside the band: no zoom
  row = c.Step(3, 0.4, &v.md, {PersonAt(v, 1, 0, 0, 120)});
  ASSERT_TRUE(row.command.hfov_deg);
  EXPECT_GT(*row.command.hfov_deg, 8);
}

TEST(Controller, ALostTrackIsHeldThenSearchedForAndANearTrackOfItsClassReDesignated) {
  TrackController c(DefaultSetup());  // hold 2 s, search at 40 deg, gate 8 m + 3 m/s
  const View v = ViewAt(8);
  c.Designate(PersonAt(v, 0, 0, 0).box, 1);
  for (int k = 0; k < 5; ++k)
    c.Step(1 + k, 0.2 * k, &v.md, {PersonAt(v, 1, 0.2 * k, 0), PersonAt(v, 4, 40, 30)});
  // Gone at t = 1.0 s: dead reckoning east at 1 m/s.
  auto row = c.Step(6, 1.0, &v.md, {});
  EXPECT_EQ(row.state, "holding");
  EXPECT_EQ(row.track_id, 1);
  EXPECT_NEAR(row.command.aim_W->x(), 0.8 + 1.0 * (0.2 + 0.9), 1e-6);
  EXPECT_FALSE(row.command.hfov_deg);
  row = c.Step(17, 3.2, &v.md, {});
  EXPECT_EQ(row.state, "searching");
  ASSERT_TRUE(row.command.hfov_deg);
  // Wider, up to where the 30 px target would be search_min_height_px (12) tall: below 40 deg.
  EXPECT_NEAR(*row.command.hfov_deg, 2 * std::atan(std::tan(4 * M_PI / 180) * 30 / 12) * 180 / M_PI, 1e-9);
  // A new track 30 m from the prediction is outside the gate (8 + 3 x 2.4 s); one 10 m away is
  // in; one as near that was already there before the loss is another walker.
  row = c.Step(18, 3.4, &v.md, {PersonAt(v, 9, 35, 0)});
  EXPECT_EQ(row.state, "searching");
  row = c.Step(19, 3.6, &v.md, {PersonAt(v, 9, 35, 0), PersonAt(v, 11, 12, 0), PersonAt(v, 4, 11, 0)});
  EXPECT_EQ(row.state, "locked");
  EXPECT_EQ(row.track_id, 11);
  EXPECT_EQ(c.Counters().at("redesignations"), 1);
  EXPECT_EQ(c.Counters().at("losses"), 1);
}

TEST(Controller, ADetectionTheTargetCannotHaveReachedIsNotTaken) {
  TrackController c(DefaultSetup());
  const View v = ViewAt(8);
  c.Designate(PersonAt(v, 0, 0, 0).box, 1);
  c.Step(1, 0, &v.md, {PersonAt(v, 1, 0, 0)});
  c.Step(2, 0.2, &v.md, {PersonAt(v, 1, 0, 0)});
  // 10 m in 0.2 s: a wrong association; the aim stays on the standing target.
  const auto row = c.Step(3, 0.4, &v.md, {PersonAt(v, 1, 10, 0)});
  EXPECT_EQ(row.state, "locked");
  EXPECT_NEAR(row.command.aim_W->x(), 0, 1e-6);
}

TEST(Controller, WithoutMetadataItHolds) {
  TrackController c(DefaultSetup());
  const View v = ViewAt(8);
  c.Designate(PersonAt(v, 0, 0, 0).box, 1);
  const auto row = c.Step(1, 0, nullptr, {PersonAt(v, 1, 0, 0)});
  EXPECT_FALSE(row.command.aim_W);
  EXPECT_EQ(c.Counters().at("frames_without_ground"), 1);
}

}  // namespace
}  // namespace skytrack::control
