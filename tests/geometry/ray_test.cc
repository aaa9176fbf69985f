#include "geometry/ray.h"

#include <cmath>

#include <gtest/gtest.h>

namespace skytrack::geometry {
namespace {

TEST(RayTest, HorizontalPlane) {
  const auto p = IntersectHorizontalPlane({0, 0, 100}, Eigen::Vector3d(1, 0, -1).normalized(), 0);
  ASSERT_TRUE(p.has_value());
  EXPECT_LT((*p - Eigen::Vector3d(100, 0, 0)).norm(), 1e-9);
  EXPECT_FALSE(IntersectHorizontalPlane({0, 0, 100}, {1, 0, 0}).has_value());   // parallel
  EXPECT_FALSE(IntersectHorizontalPlane({0, 0, 100}, {0, 0, 1}).has_value());   // away
  const auto q = IntersectHorizontalPlane({0, 0, 100}, {0, 0, -1}, 12.5);
  ASSERT_TRUE(q.has_value());
  EXPECT_DOUBLE_EQ(q->z(), 12.5);
}

TEST(RayTest, TerrainMatchesThePlaneOnFlatGround) {
  const Eigen::Vector3d o(10, -20, 250), d = Eigen::Vector3d(0.3, 0.5, -0.8).normalized();
  const auto flat = IntersectTerrain(o, d, [](double, double) { return 3.0; });
  const auto plane = IntersectHorizontalPlane(o, d, 3.0);
  ASSERT_TRUE(flat && plane);
  EXPECT_LT((*flat - *plane).norm(), 1e-5);
}

TEST(RayTest, TerrainHitLiesOnTheHills) {
  auto hills = [](double e, double n) { return 5.0 * std::sin(e / 20.0) * std::cos(n / 30.0); };
  const Eigen::Vector3d o(0, 0, 200), d = Eigen::Vector3d(0.6, 0.2, -0.5).normalized();
  const auto p = IntersectTerrain(o, d, hills);
  ASSERT_TRUE(p.has_value());
  EXPECT_NEAR(p->z(), hills(p->x(), p->y()), 1e-5);
  // On the ray.
  EXPECT_LT(((*p - o).normalized() - d).norm(), 1e-9);
  EXPECT_FALSE(IntersectTerrain(o, {0, 0, 1}, hills, 1000).has_value());
}

}  // namespace
}  // namespace skytrack::geometry
