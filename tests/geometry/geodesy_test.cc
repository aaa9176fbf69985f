#include "geometry/geodesy.h"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

namespace skytrack::geometry {
namespace {

TEST(LocalFrameTest, OriginMapsToZero) {
  const LocalFrame f(51.5, -0.12, 45.0);
  EXPECT_LT(f.ToEnu(51.5, -0.12, 45.0).norm(), 1e-9);
}

TEST(LocalFrameTest, AxesAreEastNorthUp) {
  const LocalFrame f(40.0, 10.0, 100.0);
  const Eigen::Vector3d north = f.ToEnu(40.001, 10.0, 100.0);
  const Eigen::Vector3d east = f.ToEnu(40.0, 10.001, 100.0);
  const Eigen::Vector3d up = f.ToEnu(40.0, 10.0, 150.0);
  // 0.001 deg of latitude at 40 N is about 111.0 m; of longitude about 85.4 m (WGS-84).
  EXPECT_NEAR(north.y(), 111.04, 0.05);
  EXPECT_NEAR(std::abs(north.x()), 0.0, 1e-6);
  EXPECT_NEAR(east.x(), 85.39, 0.05);
  EXPECT_NEAR(up.z(), 50.0, 1e-9);
  EXPECT_LT(up.head<2>().norm(), 1e-9);
}

TEST(LocalFrameTest, RoundTripIsExact) {
  const LocalFrame f(-33.9, 151.2, 30.0);
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> xy(-5000, 5000), z(-100, 3000);
  for (int i = 0; i < 200; ++i) {
    const Eigen::Vector3d p{xy(rng), xy(rng), z(rng)};  // braces: drawn left to right
    const Geodetic g = f.ToGeodetic(p);
    EXPECT_LT((f.ToEnu(g) - p).norm(), 1e-6);
  }
}

TEST(LocalFrameTest, RejectsBadOrigin) {
  EXPECT_THROW(LocalFrame(91, 0, 0), std::invalid_argument);
  EXPECT_THROW(LocalFrame(0, 181, 0), std::invalid_argument);
}

}  // namespace
}  // namespace skytrack::geometry
