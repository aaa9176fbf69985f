#include "sim/flight/zoom.h"

#include <cmath>

#include <gtest/gtest.h>

namespace skytrack::sim::flight {
namespace {

scenario::CameraSpec ZoomIn(scenario::ZoomInterpolation interp) {
  scenario::CameraSpec c;
  c.hfov_deg = 40;
  c.zoom = {{10.0, 40.0}, {14.0, 10.0}, {20.0, 25.0}};
  c.interpolation = interp;
  return c;
}

TEST(ZoomTest, SmoothEasesBetweenKeyframes) {
  const ZoomSchedule z(ZoomIn(scenario::ZoomInterpolation::kSmooth));
  EXPECT_DOUBLE_EQ(z.HfovDeg(0), 40);
  EXPECT_DOUBLE_EQ(z.HfovDeg(5), 40);
  EXPECT_DOUBLE_EQ(z.HfovDeg(10), 40);
  EXPECT_NEAR(z.HfovDeg(12), 25, 1e-12);               // halfway: the mean
  EXPECT_NEAR(z.HfovDeg(11), 40 - 30 * (1 - std::cos(M_PI / 4)) / 2, 1e-12);
  EXPECT_NEAR(z.HfovDeg(14), 10, 1e-12);
  EXPECT_NEAR(z.HfovDeg(17), 17.5, 1e-12);
  EXPECT_DOUBLE_EQ(z.HfovDeg(100), 25);
  // Zero zoom rate at a keyframe (cosine ease), full rate in the middle.
  const double h = 1e-4;
  EXPECT_NEAR((z.HfovDeg(14 + h) - z.HfovDeg(14 - h)) / (2 * h), 0, 1e-3);
  EXPECT_NEAR((z.HfovDeg(12 + h) - z.HfovDeg(12 - h)) / (2 * h), -30 * M_PI / 8, 1e-3);
}

TEST(ZoomTest, SteppedHoldsUntilTheNextKeyframe) {
  const ZoomSchedule z(ZoomIn(scenario::ZoomInterpolation::kStepped));
  EXPECT_DOUBLE_EQ(z.HfovDeg(9.99), 40);
  EXPECT_DOUBLE_EQ(z.HfovDeg(13.99), 40);
  EXPECT_DOUBLE_EQ(z.HfovDeg(14), 10);
  EXPECT_DOUBLE_EQ(z.HfovDeg(19.9), 10);
  EXPECT_DOUBLE_EQ(z.HfovDeg(20), 25);
}

TEST(ZoomTest, NoScheduleIsTheInitialHfovAndAKeyframeAtZeroReplacesIt) {
  scenario::CameraSpec c;
  c.hfov_deg = 33;
  EXPECT_DOUBLE_EQ(ZoomSchedule(c).HfovDeg(123), 33);
  c.zoom = {{0.0, 20.0}, {10.0, 30.0}};
  const ZoomSchedule z(c);
  EXPECT_DOUBLE_EQ(z.HfovDeg(0), 20);
  EXPECT_NEAR(z.HfovDeg(5), 25, 1e-12);
  EXPECT_EQ(z.keyframes().size(), 2u);
}

TEST(ZoomTest, RejectsBadSchedules) {
  scenario::CameraSpec c;
  c.zoom = {{5.0, 20.0}, {5.0, 10.0}};
  EXPECT_THROW(ZoomSchedule{c}, std::invalid_argument);
  c.zoom = {{5.0, 0.0}};
  EXPECT_THROW(ZoomSchedule{c}, std::invalid_argument);
}

}  // namespace
}  // namespace skytrack::sim::flight
