#include "sim/render/renderer.h"

#include <cmath>
#include <cstdlib>
#include <memory>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "tests/sim/render/scene_fixture.h"

namespace skytrack::sim::render {
namespace {

using testing::LookAt;
using testing::SceneBuilder;

constexpr double kPi = 3.14159265358979323846;

// Renderers are made once per size and backend (context creation is the slow part). They are
// never destroyed: Mesa's exit handlers run before the destructors of statics made before Mesa
// was loaded, and a renderer torn down after them would crash (see sim/render/README.md).
Renderer& Shared(RenderBackend backend, int w, int h) {
  static auto* cache = new std::map<std::tuple<int, int, int>, std::unique_ptr<Renderer>>;
  auto& r = (*cache)[{static_cast<int>(backend), w, h}];
  if (!r) r = MakeRenderer(backend, w, h);
  return *r;
}

SceneBuilder& Builder() {
  static SceneBuilder b(SKYTRACK_SCENES_DIR);
  return b;
}

// Pixel-centre centroid of an id in an id buffer.
Eigen::Vector2d Centroid(const FrameBuffers& f, uint32_t id, int64_t* count) {
  Eigen::Vector2d s(0, 0);
  *count = 0;
  for (int y = 0; y < f.height_px; ++y)
    for (int x = 0; x < f.width_px; ++x)
      if (f.ids[static_cast<size_t>(y) * f.width_px + x] == id) {
        s += Eigen::Vector2d(x + 0.5, y + 0.5);
        ++*count;
      }
  return *count ? Eigen::Vector2d(s / static_cast<double>(*count)) : s;
}

void MaybeDump(const FrameBuffers& f, const std::string& name) {
  const char* dir = std::getenv("SKYTRACK_RENDER_DUMP_DIR");
  if (dir == nullptr || f.rgb.empty()) return;
  cv::Mat rgb(f.height_px, f.width_px, CV_8UC3, const_cast<uint8_t*>(f.rgb.data()));
  cv::Mat bgr;
  cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
  cv::imwrite(std::string(dir) + "/" + name + ".png", bgr);
}

// A world point lands on the pixel PinholeCamera::Project gives: small flat markers on the
// ground, oblique and nadir views, centre and corners of the image.
TEST(Renderer, MarkerOnTheGroundLandsOnTheProjectedPixel) {
  const int W = 320, H = 240;
  Renderer& r = Shared(RenderBackend::kOsMesa, W, H);
  const geometry::PinholeCamera cams[] = {
      LookAt({-40, -60, 45}, {0, 0, 0}, 25, W, H),
      LookAt({3, 2, 80}, {3, 2, 0}, 20, W, H),
  };
  for (const auto& cam : cams) {
    RenderScene scene(cam);
    scene.terrain = Terrain::Flat(400, 400, {0.3f, 0.45f, 0.2f}, GroundTexture::kGrass);
    // Markers at the image centre and towards the corners.
    std::vector<Eigen::Vector3d> points;
    for (const Eigen::Vector2d& uv : {Eigen::Vector2d(W / 2.0, H / 2.0), Eigen::Vector2d(40.3, 30.7),
                                     Eigen::Vector2d(290.2, 200.9), Eigen::Vector2d(270.6, 45.1)}) {
      const Eigen::Vector3d d = cam.RayDirection_W(uv);
      const double t = -cam.pose().p_WC.z() / d.z();
      points.push_back(cam.pose().p_WC + t * d);
    }
    for (size_t k = 0; k < points.size(); ++k)
      scene.items.push_back(Builder().Place("wall.gltf", static_cast<uint32_t>(k + 1), points[k], 0.3,
                                            Eigen::Vector3d(0.6, 0.6, 0.02)));
    const FrameBuffers f = r.Render(scene);
    for (size_t k = 0; k < points.size(); ++k) {
      int64_t n = 0;
      const Eigen::Vector2d c = Centroid(f, static_cast<uint32_t>(k + 1), &n);
      Eigen::Vector2d uv;
      ASSERT_TRUE(cam.Project(points[k] + Eigen::Vector3d(0, 0, 0.02), &uv));
      ASSERT_GT(n, 4) << "marker " << k << " not drawn";
      EXPECT_LT((c - uv).norm(), 1.0) << "marker " << k << " centroid " << c.transpose()
                                       << " projected " << uv.transpose();
    }
  }
}

// A walker facing the camera, its left half behind a wall whose edge is on the camera's
// line through the walker's plane of symmetry: visibility = visible / silhouette ~ 0.5.
TEST(Renderer, EntityHalfBehindAWallIsHalfVisible) {
  const int W = 320, H = 240;
  Renderer& r = Shared(RenderBackend::kOsMesa, W, H);
  RenderScene scene(LookAt({0, -12, 1.0}, {0, 0, 0.9}, 20, W, H));
  scene.terrain = Terrain::Flat(200, 200, {0.3f, 0.45f, 0.2f}, GroundTexture::kGrass);
  scenario::Appearance app;
  scene.items.push_back(Builder().Person(1, 0, 0, -kPi / 2, app, assets::Gait::kStand));
  // Wall from x = -3 to 0 at y = -5, 3 m tall: covers x < 0 of the walker as seen from x = 0.
  scene.items.push_back(Builder().Place("wall.gltf", 0, {-1.5, -5, 0}, 0, {3, 0.2, 3}));
  const FrameBuffers f = r.Render(scene);
  const auto visible = CountIdPixels(f.ids, W, H);
  const auto full = r.RenderSilhouettes(scene, {1});
  ASSERT_EQ(full.size(), 1u);
  ASSERT_EQ(visible.count(1), 1u);
  ASSERT_GT(full[0].pixel_count, 500);
  const double visibility = double(visible.at(1).pixel_count) / full[0].pixel_count;
  EXPECT_NEAR(visibility, 0.5, 0.05);
  // The visible box is the right half of the full box (the wall hides image-left).
  EXPECT_NEAR(visible.at(1).box.x_px, W / 2.0, 1.0);
  EXPECT_NEAR(visible.at(1).box.x_px + visible.at(1).box.w_px, full[0].box.x_px + full[0].box.w_px, 1.0);
  EXPECT_NEAR(visible.at(1).box.h_px, full[0].box.h_px, 1.0);
  // With the wall gone the whole silhouette is visible.
  scene.items.pop_back();
  const auto open = CountIdPixels(r.Render(scene, Passes::kIdsOnly).ids, W, H);
  EXPECT_EQ(open.at(1).pixel_count, full[0].pixel_count);
}

TEST(Renderer, OccludersAndGroundWriteIdZeroButStillHide) {
  const int W = 160, H = 120;
  Renderer& r = Shared(RenderBackend::kOsMesa, W, H);
  RenderScene scene(LookAt({0, -30, 20}, {0, 0, 0}, 30, W, H));
  scenario::Appearance app;
  scene.items.push_back(Builder().Person(3, 0, 0, 0, app));
  scene.items.push_back(Builder().Place("building.gltf", 0, {0, -8, 0}, 0, {10, 4, 8}));
  const FrameBuffers f = r.Render(scene);
  EXPECT_EQ(CountIdPixels(f.ids, W, H).count(3), 0u);  // fully behind the building
  const auto s = r.RenderSilhouettes(scene, {3, 9});
  EXPECT_GT(s[0].pixel_count, 20);                     // but it has a silhouette
  EXPECT_EQ(s[1].pixel_count, 0);                      // id 9 is not in the scene
  EXPECT_TRUE(CountIdPixels(f.ids, W, H).empty());     // ground, building, sky: all 0
}

TEST(Renderer, SilhouetteMatchesAnUnoccludedRenderAndIsZeroOutOfView) {
  const int W = 160, H = 120;
  Renderer& r = Shared(RenderBackend::kOsMesa, W, H);
  RenderScene scene(LookAt({-20, -25, 25}, {0, 0, 0}, 30, W, H));
  scenario::Appearance app;
  scene.items.push_back(Builder().Person(1, 0, 0, 0.4, app, assets::Gait::kRun, 1.0));
  scene.items.push_back(Builder().Place("car.gltf", 2, {4, 2, 0}, 1.0));
  scene.items.push_back(Builder().Person(3, 500, 500, 0, app));  // far out of view
  scene.items.push_back(Builder().Person(4, -22, -27, 0, app));  // behind the camera
  const auto ids = CountIdPixels(r.Render(scene).ids, W, H);
  const auto s = r.RenderSilhouettes(scene, {1, 2, 3, 4});
  for (int k = 0; k < 2; ++k) {
    ASSERT_EQ(ids.count(k + 1), 1u);
    EXPECT_EQ(s[k].pixel_count, ids.at(k + 1).pixel_count) << k;  // nothing occludes them
    EXPECT_EQ(s[k].box.x_px, ids.at(k + 1).box.x_px);
    EXPECT_EQ(s[k].box.h_px, ids.at(k + 1).box.h_px);
  }
  EXPECT_EQ(s[2].pixel_count, 0);
  EXPECT_EQ(s[3].pixel_count, 0);
  EXPECT_EQ(s[2].entity_id, 3u);
}

TEST(Renderer, ColourPassShowsSkyTexturedGroundAndClothing) {
  const int W = 320, H = 240;
  Renderer& r = Shared(RenderBackend::kOsMesa, W, H);
  // A low oblique view: sky in the top rows, ground below, a red-shirted walker in the middle.
  RenderScene scene(LookAt({0, -25, 4}, {0, 0, 0.5}, 30, W, H));
  scene.terrain = Terrain::Flat(2000, 2000, {0.3f, 0.45f, 0.2f}, GroundTexture::kGrass);
  scenario::Appearance app;
  app.shirt = {0.9, 0.05, 0.05};
  scene.items.push_back(Builder().Person(1, 0, 0, 0.3, app, assets::Gait::kWalk, 0.8));
  const FrameBuffers f = r.Render(scene);
  MaybeDump(f, "render_test_colour");
  auto px = [&](int x, int y) { return &f.rgb[(static_cast<size_t>(y) * W + x) * 3]; };
  // Sky: the clear colour, sRGB-encoded.
  const uint8_t* sky = px(5, 2);
  EXPECT_NEAR(sky[0], std::lround(255 * std::pow(0.55, 1 / 2.2)), 1);
  EXPECT_NEAR(sky[2], std::lround(255 * std::pow(0.90, 1 / 2.2)), 1);
  // Ground: green and textured (its pixels vary).
  double mean = 0, var = 0;
  int n = 0;
  for (int x = 0; x < W; ++x) {
    const uint8_t* g = px(x, H - 3);
    EXPECT_GT(g[1], g[2]);
    mean += g[1];
    var += g[1] * g[1];
    ++n;
  }
  mean /= n;
  var = var / n - mean * mean;
  EXPECT_GT(std::sqrt(var), 3.0) << "ground has no visible texture";
  // The shirt: red pixels where the walker's id is.
  int red = 0;
  for (int i = 0; i < W * H; ++i)
    if (f.ids[i] == 1 && f.rgb[3 * i] > 2 * f.rgb[3 * i + 1] + 20) ++red;
  EXPECT_GT(red, 30);
}

TEST(Renderer, RejectsScenesThatDoNotFit) {
  Renderer& r = Shared(RenderBackend::kOsMesa, 160, 120);
  RenderScene wrong_size(LookAt({0, -30, 20}, {0, 0, 0}, 30, 320, 240));
  EXPECT_THROW(r.Render(wrong_size), std::invalid_argument);
  RenderScene scene(LookAt({0, -30, 20}, {0, 0, 0}, 30, 160, 120));
  scene.items.push_back(Builder().Place("car.gltf", 1, {0, 0, 0}, 0));
  scene.items.back().X_WN.pop_back();
  EXPECT_THROW(r.Render(scene), std::invalid_argument);
  scene.items.back().model = nullptr;
  EXPECT_THROW(r.RenderSilhouettes(scene, {1}), std::invalid_argument);
  EXPECT_THROW(MakeRenderer(RenderBackend::kOsMesa, 0, 10), std::invalid_argument);
}

// A small scene with everything in it: people, vehicles, trees, a building, hills, a road.
RenderScene MixedScene(int W, int H) {
  RenderScene scene(LookAt({-35, -45, 30}, {0, 0, 0}, 35, W, H));
  Terrain& t = scene.terrain;
  t.x0_m = t.y0_m = -100;
  t.spacing_x_m = t.spacing_y_m = 4;
  t.nx = t.ny = 51;
  t.heights_m.resize(51 * 51);
  for (int j = 0; j < 51; ++j)
    for (int i = 0; i < 51; ++i)
      t.heights_m[j * 51 + i] = static_cast<float>(1.5 * std::sin(0.05 * (i * 4 - 100)) *
                                                   std::cos(0.04 * (j * 4 - 100)));
  scene.roads.push_back(Road{{{-100, -6}, {0, -6}, {60, 20}}, 6, {0.25f, 0.25f, 0.27f}});
  scenario::Appearance a, b;
  b.shirt = {0.9, 0.9, 0.9};
  b.hat = true;
  auto on_ground = [&](double x, double y) { return Eigen::Vector3d(x, y, t.HeightAt_m(x, y)); };
  uint32_t id = 1;
  for (int k = 0; k < 4; ++k) {
    DrawItem p = Builder().Person(id++, -4 + 3 * k, 2 + k, 0.3 * k, k % 2 ? a : b, assets::Gait::kWalk, k);
    const Eigen::Vector3d g = on_ground(-4 + 3 * k, 2 + k);
    for (auto& X : p.X_WN) X(2, 3) += g.z();
    scene.items.push_back(p);
  }
  scene.items.push_back(Builder().Place("car.gltf", id++, on_ground(-10, -6), 0));
  scene.items.push_back(Builder().Place("truck.gltf", id++, on_ground(8, -1), 0.4));
  for (int k = 0; k < 5; ++k)
    scene.items.push_back(Builder().Place("tree.gltf", 0, on_ground(-22 + 6 * k, 10 + 3 * (k % 2)), 0,
                                          {5, 5, 7}));
  scene.items.push_back(Builder().Place("building.gltf", 0, on_ground(12, 14), 0.2, {12, 8, 6}));
  return scene;
}

TEST(Renderer, OsMesaAndEglGiveTheSameIdBuffer) {
  const int W = 160, H = 120;
  std::unique_ptr<Renderer> egl;
  try {
    egl = MakeRenderer(RenderBackend::kEgl, W, H);
  } catch (const std::runtime_error& e) {
    GTEST_SKIP() << "EGL backend cannot start here: " << e.what();
  }
  Renderer& osmesa = Shared(RenderBackend::kOsMesa, W, H);
  const RenderScene scene = MixedScene(W, H);
  const FrameBuffers a = osmesa.Render(scene);
  // The EGL renderer first uploads something else, so its GL object names differ from the
  // OSMesa renderer's: had both drawn into one context, the outputs below would not match.
  RenderScene other(LookAt({0, -20, 10}, {0, 0, 0}, 40, W, H));
  other.items.push_back(Builder().Place("truck.gltf", 1, {0, 0, 0}, 0.5));
  other.items.push_back(Builder().Place("tree.gltf", 0, {3, 3, 0}, 0, {4, 4, 6}));
  EXPECT_EQ(CountIdPixels(egl->Render(other).ids, W, H).size(), 1u);
  const FrameBuffers b = egl->Render(scene);
  EXPECT_EQ(CountIdPixels(a.ids, W, H).size(), 6u);
  EXPECT_TRUE(a.ids == b.ids);
  EXPECT_TRUE(a.rgb == b.rgb);
  EXPECT_EQ(osmesa.RenderSilhouettes(scene, {1, 5}).at(1).pixel_count,
            egl->RenderSilhouettes(scene, {1, 5}).at(1).pixel_count);
  // Switching back and forth keeps each context's own state.
  EXPECT_TRUE(osmesa.Render(scene).ids == a.ids);
  EXPECT_TRUE(egl->Render(scene).ids == a.ids);
  EXPECT_TRUE(osmesa.Render(other).ids == egl->Render(other).ids);
}

// The EGL device platform (EGL_EXT_platform_device, NVIDIA's usual headless route) draws the
// same ids as OSMesa too. Forced through SKYTRACK_EGL_PLATFORM in a child process, since the
// EGL display is chosen once per process.
TEST(Renderer, EglDevicePlatformGivesTheSameIds) {
  if (std::getenv("SKYTRACK_EGL_PLATFORM") == nullptr) {
    const std::string cmd = std::string("SKYTRACK_EGL_PLATFORM=device ") +
                            ::testing::internal::GetArgvs()[0] +
                            " --gtest_filter=Renderer.EglDevicePlatformGivesTheSameIds > /dev/null 2>&1";
    EXPECT_EQ(std::system(cmd.c_str()), 0) << cmd;
    return;
  }
  const int W = 160, H = 120;
  std::unique_ptr<Renderer> egl;
  try {
    egl = MakeRenderer(RenderBackend::kEgl, W, H);
  } catch (const std::runtime_error& e) {
    GTEST_SKIP() << "EGL device platform cannot start here: " << e.what();
  }
  const RenderScene scene = MixedScene(W, H);
  EXPECT_TRUE(Shared(RenderBackend::kOsMesa, W, H).Render(scene).ids == egl->Render(scene).ids);
}

TEST(Renderer, MixedSceneLargerFrame) {
  const int W = 640, H = 480;
  std::unique_ptr<Renderer> r = MakeRenderer(RenderBackend::kOsMesa, W, H);
  const RenderScene scene = MixedScene(W, H);
  const FrameBuffers f = r->Render(scene);
  MaybeDump(f, "render_test_mixed");
  const auto ids = CountIdPixels(f.ids, W, H);
  EXPECT_EQ(ids.size(), 6u);  // four people, the car and the truck are in view
  EXPECT_NE(r->description().find("|"), std::string::npos);
}

// The default scenario's geometry: 250 m up, ~390 m slant range, 30 deg HFOV at 1280x720.
// Every walker is drawn with some pixels and its own id.
TEST(Renderer, AircraftViewShowsSmallWalkers) {
  const int W = 1280, H = 720;
  std::unique_ptr<Renderer> r = MakeRenderer(RenderBackend::kOsMesa, W, H);
  RenderScene scene(LookAt({-300, -40, 250}, {0, 0, 0}, 30, W, H));
  scene.terrain = Terrain::Flat(2000, 2000, {0.3f, 0.45f, 0.2f}, GroundTexture::kGrass);
  scene.roads.push_back(Road{{{-200, -10}, {0, -10}, {200, 40}}, 7, {0.25f, 0.25f, 0.27f}});
  scenario::Appearance a;
  const scenario::Colour shirts[] = {{0.05, 0.05, 0.05}, {0.9, 0.9, 0.9}, {0.2, 0.3, 0.7}};
  for (int k = 0; k < 3; ++k) {
    a.shirt = shirts[k];
    scene.items.push_back(Builder().Person(k + 1, -6 + 4 * k, 3 * k, 0.5 * k, a, assets::Gait::kWalk, k));
  }
  scene.items.push_back(Builder().Place("car.gltf", 4, {10, -10, 0}, 0));
  scene.items.push_back(Builder().Place("tree.gltf", 0, {-20, 20, 0}, 0, {6, 6, 8}));
  scene.items.push_back(Builder().Place("building.gltf", 0, {25, 25, 0}, 0.3, {15, 10, 7}));
  const FrameBuffers f = r->Render(scene);
  MaybeDump(f, "render_test_aircraft");
  const auto ids = CountIdPixels(f.ids, W, H);
  for (uint32_t id = 1; id <= 4; ++id) {
    ASSERT_EQ(ids.count(id), 1u) << id;
    EXPECT_GT(ids.at(id).pixel_count, 8) << id;
  }
  EXPECT_GT(ids.at(1).box.h_px, 5);  // a 1.75 m walker at ~390 m is several pixels tall
}

// Vehicles take their body colour from the appearance; glass and tyres stay dark.
TEST(Renderer, VehiclesShowBodyColourGlassAndTyres) {
  const int W = 320, H = 240;
  Renderer& r = Shared(RenderBackend::kOsMesa, W, H);
  RenderScene scene(LookAt({-9, -14, 7}, {2, 0, 1}, 50, W, H));
  scenario::Appearance blue;
  blue.body = {0.1, 0.2, 0.8};
  DrawItem car = Builder().Place("car.gltf", 1, {-2, 0, 0}, 0.3);
  car.material_rgb = assets::VehicleLook(*car.model, blue).material_rgb;
  scene.items.push_back(car);
  scene.items.push_back(Builder().Place("truck.gltf", 2, {6, 4, 0}, 0.0));
  scene.items.push_back(Builder().Place("tree.gltf", 0, {-6, 6, 0}, 0, {4, 4, 6}));
  const FrameBuffers f = r.Render(scene);
  MaybeDump(f, "render_test_vehicles");
  int blue_px = 0, dark_px = 0, white_px = 0;
  for (int i = 0; i < W * H; ++i) {
    const uint8_t* c = &f.rgb[3 * i];
    if (f.ids[i] == 1 && c[2] > c[0] + 60) ++blue_px;
    if (f.ids[i] == 1 && c[0] < 70 && c[1] < 70 && c[2] < 80) ++dark_px;
    if (f.ids[i] == 2 && c[0] > 180 && c[1] > 180) ++white_px;
  }
  EXPECT_GT(blue_px, 500);
  EXPECT_GT(dark_px, 50);    // windows and tyres
  EXPECT_GT(white_px, 500);  // the truck's file colour
}

TEST(Renderer, CloseUpShowsLimbsClothesAndTheHatOnlyWhenAsked) {
  const int W = 320, H = 240;
  Renderer& r = Shared(RenderBackend::kOsMesa, W, H);
  RenderScene scene(LookAt({1, -7, 2.2}, {0.6, 0, 0.9}, 30, W, H));
  scenario::Appearance plain, hatted;
  plain.shirt = {0.05, 0.05, 0.05};  // black shirt
  hatted.shirt = {0.9, 0.9, 0.9};    // white shirt, green hat
  hatted.hat = true;
  hatted.hat_colour = {0.1, 0.8, 0.1};
  scene.items.push_back(Builder().Person(1, 0, 0, 0, plain, assets::Gait::kWalk, kPi / 2));
  scene.items.push_back(Builder().Person(2, 1.4, 0.5, 0.2, hatted, assets::Gait::kRun, 0.3));
  const FrameBuffers f = r.Render(scene);
  MaybeDump(f, "render_test_closeup");
  int green[3] = {0, 0, 0};
  for (int i = 0; i < W * H; ++i) {
    const uint8_t* c = &f.rgb[3 * i];
    if (c[1] > c[0] + 60 && c[1] > c[2] + 60) ++green[f.ids[i]];
  }
  EXPECT_EQ(green[1], 0);   // no hat on walker 1
  EXPECT_GT(green[2], 20);  // walker 2's green hat
  // Walker 1 at phase pi/2: left leg forward, so its silhouette is wider at the feet than a
  // standing person's.
  const auto walking = CountIdPixels(f.ids, W, H).at(1).box;
  scene.items[0] = Builder().Person(1, 0, 0, 0, plain, assets::Gait::kStand);
  const auto standing = CountIdPixels(r.Render(scene, Passes::kIdsOnly).ids, W, H).at(1).box;
  EXPECT_GT(walking.w_px, standing.w_px + 5);
}

}  // namespace
}  // namespace skytrack::sim::render
