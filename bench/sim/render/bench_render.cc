// Renderer speed at 1280x720 on the OSMesa backend (and EGL where it starts): a frame with
// ~10k and ~20k triangles of people, vehicles and trees on textured ground with a road, colour
// + id pass and ids only, and the silhouettes of 3 entities. Baseline in the same run: the
// same frame with no items (clear, ground, readback), so figures can be read as ratios.
//   ./build/bin/bench_sim_render [--benchmark_filter=...]
// Times are wall-clock (llvmpipe renders on its own threads), milliseconds per frame.
#include <benchmark/benchmark.h>

#include <cmath>
#include <map>
#include <memory>

#include "sim/render/renderer.h"
#include "tests/sim/render/scene_fixture.h"

namespace skytrack::sim::render {
namespace {

constexpr int kW = 1280, kH = 720;

testing::SceneBuilder& Builder() {
  static testing::SceneBuilder b(SKYTRACK_SCENES_DIR);
  return b;
}

Renderer* Shared(RenderBackend backend) {
  // Never destroyed: Mesa's exit handlers would run first (sim/render/README.md).
  static auto* cache = new std::map<RenderBackend, std::unique_ptr<Renderer>>;
  auto& r = (*cache)[backend];
  if (!r) {
    try {
      r = MakeRenderer(backend, kW, kH);
    } catch (const std::exception&) {
      return nullptr;
    }
  }
  return r.get();
}

size_t Triangles(const RenderScene& s) {
  size_t n = 2 * static_cast<size_t>(s.terrain.nx - 1) * (s.terrain.ny - 1);
  for (const DrawItem& item : s.items)
    for (size_t k = 0; k < item.model->nodes.size(); ++k)
      if (item.node_visible.empty() || item.node_visible[k])
        for (int m : item.model->nodes[k].meshes) n += item.model->meshes[m].triangle_count();
  return n;
}

// A view like the default scenario's: slant range ~390 m, 20 deg HFOV, entities within +-40 m.
// `people`, `vehicles` and `trees` set the triangle count (person 976, car 304, truck 424,
// tree 246 triangles).
RenderScene MakeScene(int people, int vehicles, int trees) {
  RenderScene s(testing::LookAt({-300, -40, 250}, {0, 0, 0}, 20, kW, kH));
  s.terrain = Terrain::Flat(2000, 2000, {0.3f, 0.45f, 0.2f}, GroundTexture::kGrass);
  s.roads.push_back(Road{{{-200, -10}, {0, -10}, {200, 40}}, 7, {0.25f, 0.25f, 0.27f}});
  scenario::Appearance app;
  uint32_t id = 1;
  for (int k = 0; k < people; ++k) {
    app.shirt = {0.1 + 0.07 * (k % 12), 0.3, 0.8 - 0.06 * (k % 12)};
    s.items.push_back(Builder().Person(id++, -30 + 5.3 * (k % 12), -20 + 7.1 * (k / 12), 0.5 * k, app,
                                       k % 3 ? assets::Gait::kWalk : assets::Gait::kRun, 0.7 * k));
  }
  for (int k = 0; k < vehicles; ++k)
    s.items.push_back(Builder().Place(k % 3 == 2 ? "truck.gltf" : "car.gltf", id++,
                                      {-40 + 16.0 * k, -10, 0}, 0.1));
  for (int k = 0; k < trees; ++k)
    s.items.push_back(Builder().Place("tree.gltf", 0, {-45 + 7.3 * (k % 13), 15 + 9.0 * (k / 13), 0},
                                      0.0, {5, 5, 7}));
  return s;
}

void Run(benchmark::State& state, RenderBackend backend, const RenderScene& scene, Passes passes) {
  Renderer* r = Shared(backend);
  if (r == nullptr) {
    state.SkipWithError("backend cannot start");
    return;
  }
  FrameBuffers f;
  for (auto _ : state) {
    r->Render(scene, passes, &f);
    benchmark::DoNotOptimize(f.ids.data());
  }
  state.counters["triangles"] = static_cast<double>(Triangles(scene));
}

void BM_Baseline_GroundOnly(benchmark::State& state) {
  Run(state, RenderBackend::kOsMesa, MakeScene(0, 0, 0), Passes::kColourAndIds);
}
void BM_Baseline_GroundOnly_Untextured(benchmark::State& state) {
  RenderScene s = MakeScene(0, 0, 0);
  s.terrain.texture = GroundTexture::kNone;
  Run(state, RenderBackend::kOsMesa, s, Passes::kColourAndIds);
}
void BM_Render10k_ColourAndIds(benchmark::State& state) {
  Run(state, RenderBackend::kOsMesa, MakeScene(6, 3, 12), Passes::kColourAndIds);
}
void BM_Render20k_ColourAndIds(benchmark::State& state) {
  Run(state, RenderBackend::kOsMesa, MakeScene(13, 5, 25), Passes::kColourAndIds);
}
void BM_Render20k_IdsOnly(benchmark::State& state) {
  Run(state, RenderBackend::kOsMesa, MakeScene(13, 5, 25), Passes::kIdsOnly);
}
void BM_Render20k_ColourAndIds_Egl(benchmark::State& state) {
  Run(state, RenderBackend::kEgl, MakeScene(13, 5, 25), Passes::kColourAndIds);
}
void BM_Silhouettes3(benchmark::State& state) {
  Renderer* r = Shared(RenderBackend::kOsMesa);
  const RenderScene scene = MakeScene(13, 5, 25);
  for (auto _ : state) {
    auto s = r->RenderSilhouettes(scene, {1, 2, 14});
    benchmark::DoNotOptimize(s.data());
  }
  state.counters["triangles"] = static_cast<double>(Triangles(scene));
}

BENCHMARK(BM_Baseline_GroundOnly)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_Baseline_GroundOnly_Untextured)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_Render10k_ColourAndIds)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_Render20k_ColourAndIds)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_Render20k_IdsOnly)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_Render20k_ColourAndIds_Egl)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_Silhouettes3)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
}  // namespace skytrack::sim::render
