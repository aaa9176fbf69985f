// The shared scene randomizer: every drawn tracklet scene is a valid scenario, the draws cover
// the variations the dataset promises, and the same generator state gives the same scene.
#include "learn/scene_randomizer.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <set>

#include <gtest/gtest.h>

#include "core/error.h"
#include "scenario/load.h"

namespace skytrack::learn {
namespace {

TrackletSceneOptions Options(int frames = 150, int width_px = 640, int height_px = 480) {
  TrackletSceneOptions o;
  o.name = "scene";
  o.assets_dir = std::filesystem::absolute(SKYTRACK_SCENES_DIR).lexically_normal().string();
  o.frames = frames;
  o.width_px = width_px;
  o.height_px = height_px;
  return o;
}

TEST(SceneRandomizer, EveryDrawnTrackletSceneIsValidAndTheDrawsCoverEveryVariation) {
  std::map<std::string, int> seen;
  int min_entities = 100, max_entities = 0, with_gaps = 0, pauses = 0, timed = 0, follows = 0;
  double min_h = 1e9, max_h = 0, max_zoom_ratio = 1;
  const std::vector<TrackletSceneOptions> sizes = {Options(), Options(16, 160, 120), Options(300, 1280, 720)};
  for (int i = 0; i < 600; ++i) {
    Rng rng(uint64_t(1000 + i));
    const TrackletSceneOptions& o = sizes[size_t(i) % sizes.size()];
    const TrackletScene t = DrawTrackletScene(rng, o);
    const scenario::Scenario& s = t.scenario;
    try {
      scenario::ValidateScenario(s);
    } catch (const InputError& e) {
      FAIL() << "draw " << i << ": " << e.what();
    }
    EXPECT_EQ(s.frame_count, o.frames);
    EXPECT_EQ(s.image.width_px, o.width_px);
    EXPECT_EQ(int(s.entities.size()), t.draw.entities);
    EXPECT_GE(t.draw.entities, 1);
    EXPECT_LE(t.draw.entities, 20);
    EXPECT_LE(s.occluders.size(), 4u);
    EXPECT_TRUE(s.frame_rate_hz == 2 || s.frame_rate_hz == 5 || s.frame_rate_hz == 10) << s.frame_rate_hz;
    EXPECT_LE(t.draw.zoom_ratio, 3.0 + 1e-9);
    if (s.gimbal.mode == scenario::GimbalMode::kScripted) {
      EXPECT_EQ(s.platform.pattern, scenario::FlightPattern::kOrbit) << "scripted only on an orbit";
    }
    min_entities = std::min(min_entities, t.draw.entities);
    max_entities = std::max(max_entities, t.draw.entities);
    min_h = std::min(min_h, t.draw.person_height_px);
    max_h = std::max(max_h, t.draw.person_height_px);
    max_zoom_ratio = std::max(max_zoom_ratio, t.draw.zoom_ratio);
    ++seen[std::string("flight ") + scenario::ToString(s.platform.pattern)];
    ++seen[std::string("gimbal ") + scenario::ToString(s.gimbal.mode)];
    ++seen["zoom " + t.draw.zoom];
    ++seen["rate " + std::to_string(int(s.frame_rate_hz))];
    ++seen["texture " + s.terrain.texture];
    for (const auto& oc : s.occluders) ++seen[std::string("occluder ") + scenario::ToString(oc.kind)];
    for (const auto& e : s.entities) {
      ++seen[std::string("entity ") + scenario::ToString(e.kind)];
      follows += e.follow.has_value();
      if (!e.waypoints.empty() && e.waypoints[0].t_s) ++timed;
      for (const auto& w : e.waypoints) pauses += w.pause_s > 0;
    }
    for (const auto& ev : s.events) ++seen[std::string("event ") + scenario::ToString(ev.kind)];
    with_gaps += t.draw.detection_gaps > 0;
    if (t.draw.groups) ++seen["groups"];
    if (t.draw.crossing_pairs) ++seen["crossings"];
    if (t.draw.lookalikes) ++seen["lookalikes"];
    if (t.draw.late_starts) ++seen["late starts"];
    if (t.draw.early_ends) ++seen["early ends"];
    if (s.detector.clutter_per_frame == 0) ++seen["no clutter"];
  }
  for (const char* what :
       {"flight orbit", "flight racetrack", "flight waypoints", "gimbal stare", "gimbal follow",
        "gimbal scripted", "zoom constant", "zoom smooth", "zoom stepped", "rate 2", "rate 5", "rate 10",
        "texture grass", "texture dirt", "texture asphalt", "occluder building", "occluder tree",
        "occluder wall", "entity walker", "entity runner", "entity vehicle", "event detection_gap",
        "event motion_blur", "event sensor_noise", "event illumination", "groups", "crossings",
        "lookalikes", "late starts", "early ends", "no clutter"})
    EXPECT_GT(seen[what], 5) << what;
  EXPECT_EQ(min_entities, 1);
  EXPECT_EQ(max_entities, 20);
  EXPECT_LT(min_h, 11);
  EXPECT_GT(max_h, 50);
  EXPECT_GT(max_zoom_ratio, 2.0);
  EXPECT_GT(with_gaps, 300);
  EXPECT_GT(pauses, 500);
  EXPECT_GT(timed, 100);
  EXPECT_GT(follows, 100);
}

TEST(SceneRandomizer, RoadsWithFastVehiclesAndHillsAreDrawnOnlyWhenAskedAndLeaveTheRestAsItWas) {
  int roads = 0, hills = 0;
  for (int i = 0; i < 60; ++i) {
    TrackletSceneOptions with = Options();
    with.road_fraction = 1;
    with.hill_fraction = 0.5;
    Rng a(uint64_t(5000 + i)), b(uint64_t(5000 + i));
    const TrackletScene plain = DrawTrackletScene(a, Options());
    const TrackletScene extra = DrawTrackletScene(b, with);
    EXPECT_TRUE(plain.scenario.roads.empty());
    EXPECT_EQ(plain.scenario.terrain.kind, scenario::TerrainKind::kFlat);
    EXPECT_EQ(plain.draw.road_vehicles, 0);
    ASSERT_NO_THROW(scenario::ValidateScenario(extra.scenario)) << i;
    // Everything drawn before the extras is the plain scene's.
    ASSERT_GE(extra.scenario.entities.size(), plain.scenario.entities.size());
    for (size_t k = 0; k < plain.scenario.entities.size(); ++k)
      EXPECT_TRUE(extra.scenario.entities[k] == plain.scenario.entities[k]) << i << " " << k;
    EXPECT_TRUE(extra.scenario.occluders == plain.scenario.occluders);
    EXPECT_TRUE(extra.scenario.events == plain.scenario.events);
    if (!extra.scenario.roads.empty()) {
      ++roads;
      const int added = int(extra.scenario.entities.size() - plain.scenario.entities.size());
      EXPECT_EQ(added, extra.draw.road_vehicles);
      EXPECT_GE(added, 1);
      EXPECT_LE(added, 3);
      const auto& road = extra.scenario.roads[0];
      const double half_m = 0.5 * std::hypot(road.points_m[1][0] - road.points_m[0][0],
                                             road.points_m[1][1] - road.points_m[0][1]);
      // The road's ends are out of the area the other paths keep to (so out of view).
      EXPECT_GE(half_m, 2.0 * extra.draw.area_radius_m - 1e-9);
      for (size_t k = plain.scenario.entities.size(); k < extra.scenario.entities.size(); ++k) {
        const auto& e = extra.scenario.entities[k];
        EXPECT_EQ(e.kind, scenario::EntityKind::kVehicle);
        EXPECT_GE(e.speed_mps, 15.0);
        EXPECT_LE(e.speed_mps, 30.0);
        EXPECT_TRUE(e.loop);
      }
    }
    if (extra.scenario.terrain.kind == scenario::TerrainKind::kHeightField) {
      ++hills;
      EXPECT_GE(extra.draw.hill_amplitude_m, 3.0);
      EXPECT_LE(extra.draw.hill_amplitude_m, 15.0);
    }
  }
  EXPECT_GT(roads, 40);  // the road fails only where occluders block every heading tried
  EXPECT_GT(hills, 15);
  EXPECT_LT(hills, 45);
}

TEST(SceneRandomizer, AWideViewShowsFewPixelPeopleDetectedNowAndThenAndLeavesTheRestAsItWas) {
  int wide = 0;
  for (int i = 0; i < 60; ++i) {
    TrackletSceneOptions with = Options();
    with.small_fraction = 0.5;
    Rng a(uint64_t(7000 + i)), b(uint64_t(7000 + i));
    const TrackletScene plain = DrawTrackletScene(a, Options());
    const TrackletScene extra = DrawTrackletScene(b, with);
    EXPECT_FALSE(plain.draw.small_view);
    ASSERT_NO_THROW(scenario::ValidateScenario(extra.scenario)) << i;
    EXPECT_TRUE(extra.scenario.entities == plain.scenario.entities);
    EXPECT_TRUE(extra.scenario.events == plain.scenario.events);
    EXPECT_TRUE(extra.scenario.platform == plain.scenario.platform);
    if (!extra.draw.small_view) {
      EXPECT_EQ(extra.scenario.camera.hfov_deg, plain.scenario.camera.hfov_deg);
      continue;
    }
    ++wide;
    // People 5-12 px tall at the base zoom (or as small as the widest view allows), the view wider
    // and the zoom schedule widened alike.
    EXPECT_LE(extra.draw.person_height_px, std::max(12.0, plain.draw.person_height_px) + 1e-9) << i;
    EXPECT_GE(extra.draw.person_height_px, 5.0 - 1e-9) << i;
    EXPECT_GE(extra.scenario.camera.hfov_deg, plain.scenario.camera.hfov_deg);
    ASSERT_EQ(extra.scenario.camera.zoom.size(), plain.scenario.camera.zoom.size());
    for (size_t k = 0; k < plain.scenario.camera.zoom.size(); ++k)
      EXPECT_GE(extra.scenario.camera.zoom[k].hfov_deg, plain.scenario.camera.zoom[k].hfov_deg);
    EXPECT_GE(extra.scenario.detector.area_half_px2, 20.0);
    EXPECT_LE(extra.scenario.detector.area_half_px2, 80.0);
  }
  EXPECT_GT(wide, 15);
  EXPECT_LT(wide, 45);
}

TEST(SceneRandomizer, TheSameGeneratorStateGivesTheSameScene) {
  Rng a(9), b(9), c(10);
  const TrackletScene sa = DrawTrackletScene(a, Options()), sb = DrawTrackletScene(b, Options());
  const TrackletScene sc = DrawTrackletScene(c, Options());
  EXPECT_TRUE(sa.scenario == sb.scenario);
  EXPECT_FALSE(sa.scenario == sc.scenario);
  EXPECT_EQ(a(), b()) << "the same number of draws";
}

TEST(SceneRandomizer, HfovShowsAReferencePersonAtTheDrawnHeight) {
  // f = h * range / 1.75 and hfov = 2 atan(w / 2 f): 20 px at 300 m in a 640 px image.
  const double hfov = HfovForPersonHeight_deg(20, 300, 640);
  const double f_px = 320 / std::tan(hfov * 3.14159265358979323846 / 360);
  EXPECT_NEAR(kReferenceHeight_m * f_px / 300, 20, 1e-9);
  EXPECT_EQ(HfovForPersonHeight_deg(1e-6, 300, 640), 119.0);
  EXPECT_EQ(HfovForPersonHeight_deg(1e6, 300, 640), 0.6);
}

}  // namespace
}  // namespace skytrack::learn

namespace skytrack::learn {
namespace {

// The rich looks draw every part (sleeves, backpacks, hair, saturated and neutral garments);
// the basic ones none of the new parts, and the same draws as before them.
TEST(SceneRandomizer, RichLooksVaryEveryPartAndBasicLooksKeepTheFirstDraws) {
  Rng rich(5);
  int sleeves = 0, bags = 0, hair = 0, saturated = 0, neutral = 0;
  const int n = 400;
  for (int i = 0; i < n; ++i) {
    scenario::Appearance a;
    DrawPersonAppearance(rich, &a, LookStyle::kRich);
    sleeves += a.long_sleeves;
    bags += a.bag;
    hair += a.hair;
    const double hi = std::max({a.shirt[0], a.shirt[1], a.shirt[2]});
    const double lo = std::min({a.shirt[0], a.shirt[1], a.shirt[2]});
    for (double c : a.shirt) EXPECT_TRUE(c >= 0 && c <= 1) << c;
    if (hi > 0 && (hi - lo) / hi >= 0.3) ++saturated;
    if (hi > 0 && (hi - lo) / hi < 0.1) ++neutral;
  }
  EXPECT_NEAR(sleeves, n * 0.5, n * 0.1);
  EXPECT_NEAR(bags, n * 0.35, n * 0.1);
  EXPECT_NEAR(hair, n * 0.85, n * 0.1);
  EXPECT_NEAR(saturated, n * 0.7, n * 0.1);
  EXPECT_NEAR(neutral, n * 0.3, n * 0.1);

  // Basic: 25 draws as before (shirt 7, trousers 7, skin, hat, hat colour 7, height, build: the
  // first datasets' bytes depend on it), none of the new parts.
  Rng basic(5), count(5);
  scenario::Appearance b;
  DrawPersonAppearance(basic, &b, LookStyle::kBasic);
  for (int i = 0; i < 7 + 7 + 1 + 1 + 7 + 1 + 1; ++i) count();
  EXPECT_EQ(basic(), count());
  EXPECT_FALSE(b.long_sleeves || b.bag || b.hair);

  LookStyle s;
  EXPECT_TRUE(ParseLookStyle("rich", &s) && s == LookStyle::kRich);
  EXPECT_TRUE(ParseLookStyle("basic", &s) && s == LookStyle::kBasic);
  EXPECT_FALSE(ParseLookStyle("fancy", &s));
}

}  // namespace
}  // namespace skytrack::learn
