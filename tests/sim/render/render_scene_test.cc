#include "sim/render/render_scene.h"

#include <gtest/gtest.h>

#include "sim/render/renderer.h"

namespace skytrack::sim::render {
namespace {

TEST(Terrain, HeightAtFollowsTheDrawnTriangles) {
  Terrain t;
  t.x0_m = 0;
  t.y0_m = 0;
  t.spacing_x_m = t.spacing_y_m = 10;
  t.nx = t.ny = 2;
  t.heights_m = {0, 10, 20, 30};  // (0,0) (10,0) (0,10) (10,10)
  EXPECT_DOUBLE_EQ(t.HeightAt_m(0, 0), 0);
  EXPECT_DOUBLE_EQ(t.HeightAt_m(10, 10), 30);
  EXPECT_DOUBLE_EQ(t.HeightAt_m(10, 0), 10);
  EXPECT_DOUBLE_EQ(t.HeightAt_m(5, 5), 15);      // on the diagonal
  EXPECT_DOUBLE_EQ(t.HeightAt_m(7.5, 2.5), 12.5);  // lower triangle: (0,0),(10,0),(10,10)
  EXPECT_DOUBLE_EQ(t.HeightAt_m(-5, -5), 0);     // clamped
  EXPECT_DOUBLE_EQ(Terrain::Flat(100, 50, {0.3f, 0.4f, 0.2f}, GroundTexture::kDirt).HeightAt_m(3, 4), 0);
}

TEST(RenderNames, RoundTrip) {
  for (RenderBackend b : {RenderBackend::kOsMesa, RenderBackend::kEgl})
    EXPECT_EQ(ParseRenderBackend(ToString(b)), b);
  EXPECT_EQ(ToString(RenderBackend::kOsMesa), "osmesa");
  EXPECT_EQ(ToString(RenderBackend::kEgl), "egl");
  EXPECT_FALSE(ParseRenderBackend("vulkan").has_value());
  for (GroundTexture t : {GroundTexture::kNone, GroundTexture::kGrass, GroundTexture::kDirt,
                          GroundTexture::kAsphalt})
    EXPECT_EQ(ParseGroundTexture(ToString(t)), t);
  EXPECT_FALSE(ParseGroundTexture("lava").has_value());
}

TEST(CountIdPixels, CountsAndTightBoxes) {
  // 4x3 image, top row first.
  const std::vector<uint32_t> ids = {0, 0, 0, 0,
                                     0, 7, 7, 0,
                                     0, 0, 7, 2};
  const auto m = CountIdPixels(ids, 4, 3);
  ASSERT_EQ(m.size(), 2u);
  EXPECT_EQ(m.at(7).pixel_count, 3);
  EXPECT_EQ(m.at(7).box.x_px, 1);
  EXPECT_EQ(m.at(7).box.y_px, 1);
  EXPECT_EQ(m.at(7).box.w_px, 2);
  EXPECT_EQ(m.at(7).box.h_px, 2);
  EXPECT_EQ(m.at(2).box.x_px, 3);
  EXPECT_EQ(m.at(2).box.y_px, 2);
  EXPECT_THROW(CountIdPixels(ids, 5, 3), std::invalid_argument);
}

}  // namespace
}  // namespace skytrack::sim::render
