// The event truth (events.h): the finder on hand-made frames (each rule and threshold), then on
// constructed scenes rendered at 320x180 (an occluder between camera and target, a target
// leaving the view and coming back, two crossing targets), and the scripted rows and
// events.csv as SimulateToDirectory writes it.
#include "sim/pipeline/events.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <set>
#include <sstream>
#include <string>

#include "core/mot_io.h"
#include "geometry/geodesy.h"
#include "geometry/metadata.h"

namespace skytrack::sim::pipeline {
namespace {
namespace fs = std::filesystem;

std::string Param(const EventRecord& r, const std::string& key) {
  for (const auto& [k, v] : r.params)
    if (k == key) return v;
  return "";
}

std::vector<EventRecord> OfKind(const std::vector<EventRecord>& rows, EventKind kind) {
  std::vector<EventRecord> out;
  for (const auto& r : rows)
    if (r.kind == kind) out.push_back(r);
  return out;
}

std::string Text(const std::vector<EventRecord>& rows) {
  std::ostringstream out;
  WriteEvents(out, rows);
  return out.str();
}

// ---------------------------------------------------------------------------------------------
// The finder on hand-made frames.

scenario::Scenario Bare(int entities, double fps = 10) {
  scenario::Scenario s;
  s.frame_rate_hz = fps;
  for (int i = 0; i < entities; ++i) {
    scenario::EntitySpec e;
    e.id = "e" + std::to_string(i + 1);
    s.entities.push_back(e);
  }
  scenario::OccluderSpec a, b;
  a.id = "shed";
  b.id = "wall";
  s.occluders = {a, b};
  return s;
}

// Frame k with every entity active, in view and fully visible at (k, 0) (1 m per frame).
SimFrame Plain(const scenario::Scenario& s, int k) {
  SimFrame f;
  f.frame = k;
  f.entities.resize(s.entities.size());
  for (auto& e : f.entities) {
    e.active = true;
    e.east_m = k;
    e.silhouette_px = e.visible_px = 100;
    e.visibility = 1;
  }
  f.sensor.hfov_deg = 30;
  f.sensor.gimbal_tilt_deg = -45;
  return f;
}

// Runs frames 1..n through a finder; edit(k, &frame) changes frame k.
std::vector<EventRecord> Find(const scenario::Scenario& s, int n,
                              const std::function<void(int, SimFrame*)>& edit) {
  EventFinder finder(s);
  for (int k = 1; k <= n; ++k) {
    SimFrame f = Plain(s, k);
    edit(k, &f);
    finder.Add(f);
  }
  return finder.Finish();
}

TEST(EventFinderTest, NothingHappensInPlainFrames) {
  EXPECT_TRUE(Find(Bare(2), 20, [](int, SimFrame*) {}).empty());
}

TEST(EventFinderTest, OcclusionNamesEachBlockerWithEnoughShareAndItsMinimumVisibility) {
  const auto rows = Find(Bare(2), 12, [](int k, SimFrame* f) {
    EntityFrameState& e = f->entities[0];
    if (k >= 4 && k <= 8) {
      e.visibility = k == 6 ? 0.0 : 0.3;
      e.visible_px = k == 6 ? 0 : 30;
      e.occluded_by = {{OcclusionCause::By::kOccluder, 1, 0.8}, {OcclusionCause::By::kEntity, 1, 0.2}};
      if (k >= 7) e.occluded_by = {{OcclusionCause::By::kOccluder, 1, 0.6}, {OcclusionCause::By::kEntity, 1, 0.4}};
    }
    if (k == 10) {  // above the threshold: partly hidden is not an occlusion event
      e.visibility = 0.6;
      e.occluded_by = {{OcclusionCause::By::kTerrain, -1, 1.0}};
    }
    if (k == 11) e.visibility = 0.1;  // hidden by nothing a sight line finds
  });
  const auto occ = OfKind(rows, EventKind::kOcclusion);
  ASSERT_EQ(occ.size(), 3u) << Text(rows);
  EXPECT_EQ(occ[0].first_frame, 4);
  EXPECT_EQ(occ[0].last_frame, 8);
  EXPECT_EQ(occ[0].entities, std::vector<int>{1});
  EXPECT_EQ(Param(occ[0], "by"), "occluder");
  EXPECT_EQ(Param(occ[0], "occluder"), "wall") << "index 1 of the scenario's occluders";
  EXPECT_EQ(Param(occ[0], "min_visibility"), "0");
  EXPECT_EQ(occ[1].first_frame, 7) << "the other walker blocks 40 % from frame 7 (20 % is below 25 %)";
  EXPECT_EQ(occ[1].last_frame, 8);
  EXPECT_EQ(Param(occ[1], "by"), "entity");
  EXPECT_EQ(Param(occ[1], "occluding_entity"), "2");
  EXPECT_EQ(Param(occ[1], "min_visibility"), "0.3");
  EXPECT_EQ(occ[2].first_frame, 11);
  EXPECT_EQ(Param(occ[2], "by"), "unknown");
}

TEST(EventFinderTest, OutOfViewIsAnActiveEntityWithoutSilhouetteNotAnAbsentOne) {
  const auto rows = Find(Bare(2), 12, [](int k, SimFrame* f) {
    if (k >= 3 && k <= 5) f->entities[1].silhouette_px = f->entities[1].visible_px = 0;
    if (k >= 3 && k <= 5) f->entities[1].visibility = 0;
    if (k >= 8) f->entities[0] = EntityFrameState{};  // gone (end_s passed)
  });
  ASSERT_EQ(rows.size(), 1u) << Text(rows);
  EXPECT_EQ(rows[0].kind, EventKind::kOutOfView);
  EXPECT_EQ(rows[0].entities, std::vector<int>{2});
  EXPECT_EQ(rows[0].first_frame, 3);
  EXPECT_EQ(rows[0].last_frame, 5);
  EXPECT_TRUE(rows[0].params.empty());
}

TEST(EventFinderTest, OverlapIsGtBoxesWithIouAboveThreshold) {
  const auto rows = Find(Bare(3), 10, [](int k, SimFrame* f) {
    // Boxes 10 wide; entity 3 slides over entity 1 and away: offsets 6, 4, 2, 0, 2, 4, 6.
    const int d = std::abs(k - 5) * 2 + (k < 2 || k > 8 ? 100 : 0);
    f->gt = {{k, 1, {100, 50, 10, 20}, true, 1, 1.0},
             {k, 2, {200, 50, 10, 20}, true, 1, 1.0},
             {k, 3, {100.0 + d, 50, 10, 20}, true, 1, 1.0}};
  });
  ASSERT_EQ(rows.size(), 1u) << Text(rows);
  EXPECT_EQ(rows[0].kind, EventKind::kOverlap);
  EXPECT_EQ(rows[0].entities, (std::vector<int>{1, 3}));
  // IoU (10 - d) / (10 + d) > 0.3 for d < 5.38: d = 4, 2, 0, 2, 4 at frames 3..7.
  EXPECT_EQ(rows[0].first_frame, 3);
  EXPECT_EQ(rows[0].last_frame, 7);
  EXPECT_EQ(Param(rows[0], "max_iou"), "1");
}

TEST(EventFinderTest, StopIsAPauseOfAtLeastASecondAfterMovingAndSaysWhetherItResumes) {
  // 10 frames/s, 1 m per frame when moving. Entity 1 holds from frame 5 to 15 (speed 0 in
  // frames 6..15: 1 s) and from 20 to 22 (0.2 s, too short); entity 2 holds from frame 30 to the
  // end; entity 3 never moves (standing still from the start is not a stop).
  const auto rows = Find(Bare(3), 40, [](int k, SimFrame* f) {
    double e1 = std::min(k, 5);
    if (k > 15) e1 = 5 + std::min(k - 15, 5);
    if (k > 22) e1 = 10 + (k - 22);
    f->entities[0].east_m = e1;
    f->entities[1].east_m = std::min(k, 30);
    f->entities[2].east_m = 0;
  });
  const auto stops = OfKind(rows, EventKind::kStop);
  ASSERT_EQ(stops.size(), 2u) << Text(rows);
  EXPECT_EQ(stops[0].entities, std::vector<int>{1});
  EXPECT_EQ(stops[0].first_frame, 6);
  EXPECT_EQ(stops[0].last_frame, 15);
  EXPECT_EQ(Param(stops[0], "resumes"), "1");
  EXPECT_EQ(stops[1].entities, std::vector<int>{2});
  EXPECT_EQ(stops[1].first_frame, 31);
  EXPECT_EQ(stops[1].last_frame, 40);
  EXPECT_EQ(Param(stops[1], "resumes"), "0");
}

TEST(EventFinderTest, ZoomIsTheImageScaleRateAboveTenPercentPerSecond) {
  // 10 frames/s: hfov 30 until frame 5, then 1 degree per frame down to 20 at frame 15, then a
  // slow drift (0.02 degree per frame, ~0.9 %/s), then a jump at frame 30.
  const auto rows = Find(Bare(1), 35, [](int k, SimFrame* f) {
    double h = 30;
    if (k > 5) h = 30 - std::min(k - 5, 10);
    if (k > 15) h = 20 - 0.02 * (k - 15);
    if (k >= 30) h = 10;
    f->sensor.hfov_deg = h;
  });
  const auto zoom = OfKind(rows, EventKind::kZoom);
  ASSERT_EQ(zoom.size(), 2u) << Text(rows);
  EXPECT_EQ(zoom[0].first_frame, 6);
  EXPECT_EQ(zoom[0].last_frame, 15);
  EXPECT_EQ(Param(zoom[0], "from_hfov_deg"), "30");
  EXPECT_EQ(Param(zoom[0], "to_hfov_deg"), "20");
  EXPECT_EQ(zoom[1].first_frame, 30);
  EXPECT_EQ(zoom[1].last_frame, 30);
  EXPECT_EQ(Param(zoom[1], "from_hfov_deg"), "19.72");
  EXPECT_EQ(Param(zoom[1], "to_hfov_deg"), "10");
}

TEST(EventFinderTest, GimbalSlewIsServoRotationAbove20DegreesPerSecond) {
  // 10 frames/s: pan 3 degrees per frame (30 deg/s) in frames 4..9; 1 degree per frame
  // (10 deg/s) in frames 15..20; tilt 3 degrees per frame in frames 25..26.
  const auto rows = Find(Bare(1), 30, [](int k, SimFrame* f) {
    double pan = 3.0 * std::min(std::max(k - 3, 0), 6);
    pan += 1.0 * std::min(std::max(k - 14, 0), 6);
    f->sensor.gimbal_pan_deg = pan;
    f->sensor.gimbal_tilt_deg = -45 + 3.0 * std::min(std::max(k - 24, 0), 2);
  });
  const auto slew = OfKind(rows, EventKind::kGimbalSlew);
  ASSERT_EQ(slew.size(), 2u) << Text(rows);
  EXPECT_EQ(slew[0].first_frame, 4);
  EXPECT_EQ(slew[0].last_frame, 9);
  EXPECT_EQ(Param(slew[0], "from_pan_deg"), "0");
  EXPECT_EQ(Param(slew[0], "to_pan_deg"), "18");
  // A pan of 3 degrees at tilt -45 turns the line of sight by less than 3 degrees, but the
  // servo (the whole gimbal rotation) turns by 3: 30 deg/s.
  EXPECT_EQ(Param(slew[0], "max_rate_dps"), "30");
  EXPECT_EQ(slew[1].first_frame, 25);
  EXPECT_EQ(slew[1].last_frame, 26);
  EXPECT_EQ(Param(slew[1], "to_tilt_deg"), "-39");
}

TEST(EventFinderTest, PlatformTurnIsHeadingRateAboveTwoDegreesPerSecondForTwoSeconds) {
  // 10 frames/s: 0.5 degree per frame clockwise (5 deg/s) in frames 11..40 across north
  // (350 -> 5), 0.5 per frame counter-clockwise for 1 s (too short) in 51..60.
  const auto rows = Find(Bare(1), 70, [](int k, SimFrame* f) {
    double h = 350 + 0.5 * std::min(std::max(k - 10, 0), 30);
    h -= 0.5 * std::min(std::max(k - 50, 0), 10);
    f->sensor.platform_heading_deg = std::fmod(h, 360.0);
  });
  const auto turns = OfKind(rows, EventKind::kPlatformTurn);
  ASSERT_EQ(turns.size(), 1u) << Text(rows);
  EXPECT_EQ(turns[0].first_frame, 11);
  EXPECT_EQ(turns[0].last_frame, 40);
  EXPECT_EQ(Param(turns[0], "direction"), "clockwise");
  EXPECT_EQ(Param(turns[0], "heading_change_deg"), "15");
}

TEST(EventFinderTest, ScriptedEventsAreRowsWithGtIdsAndSettingsSortedWithTheFoundOnes) {
  scenario::Scenario s = Bare(3);
  scenario::EventSpec gap;
  gap.first_frame = 4;
  gap.last_frame = 6;
  gap.entities = {"e3", "e1"};
  scenario::EventSpec all = gap;
  all.first_frame = 2;
  all.entities.clear();
  scenario::EventSpec light;
  light.kind = scenario::EventKind::kIllumination;
  light.first_frame = 4;
  light.last_frame = 9;
  light.gain = 1.5;
  light.tint = {1, 0.9, 0.75};
  scenario::EventSpec blur;
  blur.kind = scenario::EventKind::kMotionBlur;
  blur.blur_px = 4;
  blur.blur_angle_deg = 30;
  scenario::EventSpec noise;
  noise.kind = scenario::EventKind::kSensorNoise;
  noise.first_frame = 3;
  noise.last_frame = 3;
  noise.noise_sigma = 6;
  s.events = {gap, all, light, blur, noise};
  const auto rows = Find(s, 10, [](int k, SimFrame* f) {
    if (k == 4) f->entities[1].silhouette_px = f->entities[1].visible_px = 0;
  });
  EXPECT_EQ(Text(rows),
            "kind,first_frame,last_frame,entities,params\n"
            "motion_blur,1,1,,blur_px=4;blur_angle_deg=30\n"
            "detection_gap,2,6,,\n"
            "sensor_noise,3,3,,noise_sigma=6\n"
            "detection_gap,4,6,1;3,\n"
            "illumination,4,9,,gain=1.5;tint_r=1;tint_g=0.9;tint_b=0.75\n"
            "out_of_view,4,4,2,\n");
}

TEST(EventFinderTest, FramesMustComeInOrder) {
  const scenario::Scenario s = Bare(1);
  EventFinder finder(s);
  EXPECT_THROW(finder.Add(Plain(s, 2)), std::logic_error);
}

// ---------------------------------------------------------------------------------------------
// Constructed scenes, rendered (ids only) at 320x180.
//
// The camera: an aircraft 300 m east of the origin, 100 m up, flying a slow (6 m/s) orbit, so
// over the few seconds of a test it moves ~10 degrees round; the gimbal stares at (0, 0, 0.9);
// hfov 3 degrees: the image spans ~16.6 m north-south at the origin and a person is ~34 px tall.

scenario::Scenario Scene() {
  scenario::Scenario s;
  s.name = "events";
  s.assets_dir = SKYTRACK_SCENES_DIR;
  s.origin = {47.0, 8.0, 400};
  s.frame_rate_hz = 5;
  s.image = {320, 180};
  s.terrain.size_m = {300, 300};
  s.platform.radius_m = 300;
  s.platform.altitude_m = 100;
  s.platform.airspeed_mps = 6;
  s.platform.initial_phase_deg = 0;
  s.gimbal.stare_point_m = {0, 0, 0.9};
  s.camera.hfov_deg = 3;
  s.detector.clutter_per_frame = 0;
  return s;
}

scenario::EntitySpec Walker(const std::string& id, std::vector<scenario::Waypoint> path,
                            double speed_mps = 1.4) {
  scenario::EntitySpec e;
  e.id = id;
  e.mesh = scenario::DefaultMesh(e.kind);
  e.speed_mps = speed_mps;
  e.waypoints = std::move(path);
  return e;
}

scenario::Waypoint At(double e, double n, std::optional<double> t = std::nullopt, double pause = 0) {
  scenario::Waypoint w;
  w.position_m = {e, n};
  w.t_s = t;
  w.pause_s = pause;
  return w;
}

// What a run gives: the rows and, per frame, the camera and the entities' ground points.
struct SceneRun {
  std::vector<EventRecord> rows;
  std::vector<geometry::PinholeCamera> cameras;      // index frame - 1
  std::vector<std::vector<Eigen::Vector3d>> p_W;     // [frame - 1][entity]
};

SceneRun Simulate(const scenario::Scenario& in) {
  const scenario::Scenario s = ApplyOverrides(in, {});
  Simulator sim(s, false);
  EventFinder finder(s);
  const geometry::LocalFrame local(s.origin.latitude_deg, s.origin.longitude_deg, s.origin.altitude_m);
  SceneRun run;
  for (int k = 1; k <= s.frame_count; ++k) {
    const SimFrame f = sim.Next();
    finder.Add(f);
    run.cameras.push_back(geometry::CameraFromMetadata(f.metadata, local, s.image.width_px, s.image.height_px));
    std::vector<Eigen::Vector3d> p;
    for (const auto& e : sim.world_state().entities) p.push_back(e.p_W);
    run.p_W.push_back(p);
  }
  run.rows = finder.Finish();
  return run;
}

bool Covers(const EventRecord& r, int frame) { return r.first_frame <= frame && frame <= r.last_frame; }

// A person walks north along east = 0 behind a wall 3 m nearer the camera (east = 3, north
// -1.5..1.5, 4 m tall; it hides the whole person where it is in the way). Expected from the
// geometry alone: a frame whose sight line to the person's middle crosses the wall's plane
// more than 1 m inside its ends is occluded by the wall; one crossing it more than 0.5 m beyond
// its ends is not occluded at all.
TEST(EventsSceneTest, AnOccluderBetweenCameraAndTargetIsAnOcclusionNamingIt) {
  scenario::Scenario s = Scene();
  s.frame_count = 45;
  s.entities = {Walker("walker", {At(0, -6), At(0, 6)})};
  scenario::OccluderSpec far_tree;  // occluder 0, far out of view: the wall is index 1
  far_tree.id = "far_tree";
  far_tree.kind = scenario::OccluderKind::kTree;
  far_tree.mesh = scenario::DefaultMesh(far_tree.kind);
  far_tree.position_m = {-100, 100};
  scenario::OccluderSpec wall;
  wall.id = "wall";
  wall.kind = scenario::OccluderKind::kWall;
  wall.mesh = scenario::DefaultMesh(wall.kind);
  wall.position_m = {3, 0};
  wall.size_m = {0.2, 3, 4};
  s.occluders = {far_tree, wall};
  const SceneRun run = Simulate(s);
  const auto occ = OfKind(run.rows, EventKind::kOcclusion);
  std::vector<EventRecord> by_wall;
  for (const auto& r : occ)
    if (Param(r, "occluder") == "wall") by_wall.push_back(r);
  ASSERT_EQ(by_wall.size(), 1u) << Text(run.rows);
  const EventRecord& r = by_wall[0];
  EXPECT_EQ(r.entities, std::vector<int>{1});
  EXPECT_EQ(Param(r, "by"), "occluder");
  EXPECT_EQ(Param(r, "min_visibility"), "0") << "fully hidden at some point";
  int deep = 0, clear = 0;
  for (int k = 1; k <= s.frame_count; ++k) {
    const Eigen::Vector3d c = run.cameras[size_t(k - 1)].pose().p_WC;
    const Eigen::Vector3d p = run.p_W[size_t(k - 1)][0] + Eigen::Vector3d(0, 0, 0.9);
    const double north_at_wall = (c + (c.x() - 3.0) / (c.x() - p.x()) * (p - c)).y();
    if (std::abs(north_at_wall) < 1.5 - 1.0) {
      ++deep;
      EXPECT_TRUE(Covers(r, k)) << "frame " << k << ", sight line at north " << north_at_wall;
    }
    if (std::abs(north_at_wall) > 1.5 + 0.5) {
      ++clear;
      for (const auto& o : occ) EXPECT_FALSE(Covers(o, k)) << "frame " << k << "\n" << Text(run.rows);
    }
  }
  EXPECT_GE(deep, 3);
  EXPECT_GE(clear, 20);
  EXPECT_TRUE(OfKind(run.rows, EventKind::kOutOfView).empty()) << Text(run.rows);
}

// A runner goes 22 m north (the image's half-width there is ~8.3 m), waits 1 s and comes back.
// Expected from projecting its middle with each frame's camera: out of view where that point is
// more than 20 px outside the image, in view where it is more than 20 px inside. The wait at the
// far end is a stop (1 s, then it runs again).
TEST(EventsSceneTest, ATargetLeavingTheViewAndComingBackIsOneOutOfViewRow) {
  scenario::Scenario s = Scene();
  s.frame_count = 50;
  scenario::EntitySpec runner = Walker("runner", {At(0, -2, 0.0), At(0, 20, 4.0, 1.0), At(0, -2, 9.0)});
  runner.kind = scenario::EntityKind::kRunner;
  runner.speed_mps = scenario::DefaultSpeed(runner.kind);
  s.entities = {Walker("stays", {At(1, -3)}), runner};
  const SceneRun run = Simulate(s);
  const auto out = OfKind(run.rows, EventKind::kOutOfView);
  ASSERT_EQ(out.size(), 1u) << Text(run.rows);
  EXPECT_EQ(out[0].entities, std::vector<int>{2});
  int outside = 0, inside = 0;
  for (int k = 1; k <= s.frame_count; ++k) {
    Eigen::Vector2d uv;
    const Eigen::Vector3d p = run.p_W[size_t(k - 1)][1] + Eigen::Vector3d(0, 0, 0.9);
    ASSERT_TRUE(run.cameras[size_t(k - 1)].Project(p, &uv));
    const double margin = 20;
    if (uv.x() < -margin || uv.x() > 320 + margin || uv.y() < -margin || uv.y() > 180 + margin) {
      ++outside;
      EXPECT_TRUE(Covers(out[0], k)) << "frame " << k << " u " << uv.x();
    }
    if (uv.x() > margin && uv.x() < 320 - margin && uv.y() > margin && uv.y() < 180 - margin) {
      ++inside;
      EXPECT_FALSE(Covers(out[0], k)) << "frame " << k << " u " << uv.x();
    }
  }
  EXPECT_GE(outside, 10);
  EXPECT_GE(inside, 10);
  // Waits at (0, 20) from t = 4 s (frame 21) to 5 s (frame 26): speed 0 in frames 22..26.
  const auto stops = OfKind(run.rows, EventKind::kStop);
  ASSERT_EQ(stops.size(), 1u) << Text(run.rows);
  EXPECT_EQ(stops[0].entities, std::vector<int>{2});
  EXPECT_NEAR(stops[0].first_frame, 22, 1);
  EXPECT_NEAR(stops[0].last_frame, 26, 1);
  EXPECT_EQ(Param(stops[0], "resumes"), "1");
  EXPECT_TRUE(OfKind(run.rows, EventKind::kOcclusion).empty()) << Text(run.rows);
}

// Two walkers 1 m apart in depth cross each other's line of sight at 0.3 m/s each: the nearer
// one (east 0.5, entity 2) passes in front of the farther (east -0.5, entity 1). Expected: one
// overlap row for the pair around the frame where their middles project closest, and the
// farther one occluded by the nearer (by=entity), never the other way round.
TEST(EventsSceneTest, TwoCrossingTargetsOverlapAndTheFartherIsOccludedByTheNearer) {
  scenario::Scenario s = Scene();
  s.frame_count = 50;
  s.entities = {Walker("far", {At(-0.5, -1.5), At(-0.5, 3)}, 0.3),
                Walker("near", {At(0.5, 1.5), At(0.5, -3)}, 0.3)};
  s.entities[1].appearance.shirt = {0.9, 0.9, 0.9};
  const SceneRun run = Simulate(s);
  int closest = 0;
  double best = 1e9;
  for (int k = 1; k <= s.frame_count; ++k) {
    Eigen::Vector2d a, b;
    const auto& cam = run.cameras[size_t(k - 1)];
    ASSERT_TRUE(cam.Project(run.p_W[size_t(k - 1)][0] + Eigen::Vector3d(0, 0, 0.9), &a));
    ASSERT_TRUE(cam.Project(run.p_W[size_t(k - 1)][1] + Eigen::Vector3d(0, 0, 0.9), &b));
    if (std::abs(a.x() - b.x()) < best) {
      best = std::abs(a.x() - b.x());
      closest = k;
    }
  }
  ASSERT_GT(closest, 5);
  ASSERT_LT(closest, 45);
  const auto overlap = OfKind(run.rows, EventKind::kOverlap);
  ASSERT_EQ(overlap.size(), 1u) << Text(run.rows);
  EXPECT_EQ(overlap[0].entities, (std::vector<int>{1, 2}));
  EXPECT_TRUE(Covers(overlap[0], closest)) << "closest at frame " << closest << "\n" << Text(run.rows);
  EXPECT_GE(overlap[0].last_frame - overlap[0].first_frame, 1);
  EXPECT_LE(overlap[0].last_frame - overlap[0].first_frame, 16);
  EXPECT_GT(std::stod(Param(overlap[0], "max_iou")), 0.5);
  const auto occ = OfKind(run.rows, EventKind::kOcclusion);
  ASSERT_FALSE(occ.empty()) << Text(run.rows);
  bool far_by_near = false;
  for (const auto& r : occ) {
    EXPECT_EQ(r.entities, std::vector<int>{1}) << "the nearer one is never hidden\n" << Text(run.rows);
    if (Param(r, "by") == "entity" && Param(r, "occluding_entity") == "2") {
      far_by_near = true;
      EXPECT_NEAR(r.first_frame, closest, 4);
      EXPECT_TRUE(Covers(r, closest) || std::abs(r.first_frame - closest) <= 2) << Text(run.rows);
    }
  }
  EXPECT_TRUE(far_by_near) << Text(run.rows);
}

// ---------------------------------------------------------------------------------------------
// events.csv as SimulateToDirectory writes it: scripted gap, illumination and a zoom keyframe.

TEST(EventsFileTest, SimulateWritesScriptedEventsAndTheZoomTheKeyframesMake) {
  scenario::Scenario s = Scene();
  s.frame_count = 14;
  s.entities = {Walker("a", {At(0, -3)}), Walker("b", {At(0, 3)})};
  scenario::EventSpec gap;
  gap.first_frame = 3;
  gap.last_frame = 5;
  gap.entities = {"b"};
  scenario::EventSpec light;
  light.kind = scenario::EventKind::kIllumination;
  light.first_frame = 2;
  light.last_frame = 4;
  light.gain = 1.5;
  light.tint = {1, 0.9, 0.8};
  s.events = {gap, light};
  // hfov 3 until t = 1 s (frame 6), eased to 2 at t = 2 s (frame 11): the image scale changes
  // by more than 10 %/s in each frame from 7 to 11 (at least 19 %/s, at the ends of the ease).
  s.camera.zoom = {{1.0, 3.0}, {2.0, 2.0}};
  const fs::path dir = fs::temp_directory_path() / "skytrack_events_test_file";
  fs::remove_all(dir);
  SimulateOptions no_images;
  no_images.write_images = false;
  SimulateToDirectory(s, no_images, dir.string());
  const auto rows = ReadEvents((dir / "events.csv").string());
  std::ostringstream expected_start;
  expected_start << "kind,first_frame,last_frame,entities,params\n"
                 << "illumination,2,4,,gain=1.5;tint_r=1;tint_g=0.9;tint_b=0.8\n"
                 << "detection_gap,3,5,2,\n"
                 << "zoom,7,11,,from_hfov_deg=3;to_hfov_deg=2;max_rate_per_s=";
  std::ifstream in(dir / "events.csv");
  std::stringstream text;
  text << in.rdbuf();
  EXPECT_EQ(text.str().substr(0, expected_start.str().size()), expected_start.str()) << text.str();
  ASSERT_EQ(rows.size(), 3u) << text.str();
  EXPECT_GT(std::stod(Param(rows[2], "max_rate_per_s")), 0.5);
  // With images the file is the same (the effects change pixels, not the truth).
  const fs::path with = fs::temp_directory_path() / "skytrack_events_test_file_images";
  fs::remove_all(with);
  SimulateToDirectory(s, {}, with.string());
  std::ifstream in2(with / "events.csv");
  std::stringstream text2;
  text2 << in2.rdbuf();
  EXPECT_EQ(text2.str(), text.str());
  fs::remove_all(dir);
  fs::remove_all(with);
}

}  // namespace
}  // namespace skytrack::sim::pipeline
