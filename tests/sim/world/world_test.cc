// The Bullet world: scripted paths, speeds, pauses, loops, follow, vehicle turning, no overlaps,
// ground height and gait.
#include "sim/world/world.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

#include "scenario/load.h"

namespace skytrack::sim::world {
namespace {

using scenario::EntityKind;
using scenario::EntitySpec;
using scenario::Scenario;
using scenario::Waypoint;

Waypoint Wp(double e, double n, std::optional<double> t = std::nullopt, double pause = 0) {
  Waypoint w;
  w.position_m = {e, n};
  w.t_s = t;
  w.pause_s = pause;
  return w;
}

EntitySpec Entity(const std::string& id, EntityKind kind, std::vector<Waypoint> wps) {
  EntitySpec e;
  e.id = id;
  e.kind = kind;
  e.waypoints = std::move(wps);
  e.speed_mps = scenario::DefaultSpeed(kind);
  return e;
}

Scenario Base() {
  Scenario s;
  s.name = "world_test";
  return s;
}

// Steps the state to time t_s in frames of dt.
void RunTo(const WorldModel& m, WorldState* st, double t_s, double dt = 0.1) {
  while (st->t_s < t_s - 1e-9) Step(m, st, std::min(dt, t_s - st->t_s));
}

Eigen::Vector2d Xy(const EntityState& e) { return {e.p_W.x(), e.p_W.y()}; }

TEST(WorldTest, TimedWaypointsArriveOnTime) {
  Scenario s = Base();
  s.entities.push_back(Entity("a", EntityKind::kWalker,
                              {Wp(0, 0, 0.0), Wp(14, 0, 10.0), Wp(14, 14, 20.0, 3.0), Wp(0, 14, 30.0)}));
  const WorldModel m(s);
  WorldState st = InitialState(m);
  RunTo(m, &st, 5.0);
  EXPECT_NEAR((Xy(st.entities[0]) - Eigen::Vector2d(7, 0)).norm(), 0.0, 0.05);
  EXPECT_NEAR(st.entities[0].speed_mps, 1.4, 0.01);
  RunTo(m, &st, 10.0);
  EXPECT_NEAR((Xy(st.entities[0]) - Eigen::Vector2d(14, 0)).norm(), 0.0, 0.05);
  RunTo(m, &st, 20.0);
  EXPECT_NEAR((Xy(st.entities[0]) - Eigen::Vector2d(14, 14)).norm(), 0.0, 0.05);
  // Paused 3 s at the third waypoint, then 14 m in the 7 s left: 2 m/s.
  RunTo(m, &st, 22.9);
  EXPECT_NEAR((Xy(st.entities[0]) - Eigen::Vector2d(14, 14)).norm(), 0.0, 0.05);
  RunTo(m, &st, 30.0);
  EXPECT_NEAR((Xy(st.entities[0]) - Eigen::Vector2d(0, 14)).norm(), 0.0, 0.05);
}

TEST(WorldTest, SpeedPathsUseKindDefaultsAndPause) {
  Scenario s = Base();
  s.entities.push_back(Entity("walker", EntityKind::kWalker, {Wp(0, 0, {}, 2.0), Wp(100, 0)}));
  s.entities.push_back(Entity("runner", EntityKind::kRunner, {Wp(0, 10), Wp(100, 10)}));
  const WorldModel m(s);
  WorldState st = InitialState(m);
  RunTo(m, &st, 1.9);
  EXPECT_NEAR(st.entities[0].p_W.x(), 0.0, 1e-9) << "still pausing at the first waypoint";
  RunTo(m, &st, 12.0);
  EXPECT_NEAR(st.entities[0].p_W.x(), 1.4 * 10.0, 0.05);
  EXPECT_NEAR(st.entities[1].p_W.x(), 3.5 * 12.0, 0.05);
  EXPECT_NEAR(st.entities[1].speed_mps, 3.5, 1e-6);
}

TEST(WorldTest, ImplausibleTimedSpeedIsCapped) {
  Scenario s = Base();
  s.entities.push_back(Entity("a", EntityKind::kWalker, {Wp(0, 0, 0.0), Wp(100, 0, 10.0)}));
  const WorldModel m(s);
  WorldState st = InitialState(m);
  double max_speed = 0;
  while (st.t_s < 10.0 - 1e-9) {
    Step(m, &st, 0.1);
    max_speed = std::max(max_speed, st.entities[0].speed_mps);
  }
  EXPECT_LE(max_speed, m.options().max_walker_speed_mps + 1e-9);
  EXPECT_LT(st.entities[0].p_W.x(), 26.0);
}

TEST(WorldTest, StartEndAndLoop) {
  Scenario s = Base();
  EntitySpec e = Entity("a", EntityKind::kWalker, {Wp(0, 0), Wp(7, 0), Wp(7, 7), Wp(0, 7)});
  e.loop = true;
  e.start_s = 2.0;
  e.end_s = 40.0;
  s.entities.push_back(e);
  const WorldModel m(s);
  WorldState st = InitialState(m);
  EXPECT_FALSE(st.entities[0].active);
  RunTo(m, &st, 1.9);
  EXPECT_FALSE(st.entities[0].active);
  // One lap of 28 m at 1.4 m/s takes 20 s: back at the start at t = 22 s, then on again.
  RunTo(m, &st, 22.0);
  EXPECT_TRUE(st.entities[0].active);
  EXPECT_NEAR(Xy(st.entities[0]).norm(), 0.0, 0.1);
  RunTo(m, &st, 27.0);
  EXPECT_NEAR((Xy(st.entities[0]) - Eigen::Vector2d(7, 0)).norm(), 0.0, 0.1);
  RunTo(m, &st, 40.5);
  EXPECT_FALSE(st.entities[0].active);
}

TEST(WorldTest, TimedLoopRepeatsWithPeriod) {
  Scenario s = Base();
  EntitySpec e = Entity("a", EntityKind::kWalker, {Wp(0, 0, 0.0), Wp(14, 0, 10.0)});
  e.loop = true;
  s.entities.push_back(e);
  const WorldModel m(s);
  WorldState st = InitialState(m);
  // Back leg 14 m at 1.4 m/s = 10 s: period 20 s.
  RunTo(m, &st, 20.0);
  EXPECT_NEAR(Xy(st.entities[0]).norm(), 0.0, 0.1);
  RunTo(m, &st, 30.0);
  EXPECT_NEAR(st.entities[0].p_W.x(), 14.0, 0.1);
}

TEST(WorldTest, FollowerKeepsItsSlot) {
  Scenario s = Base();
  s.entities.push_back(Entity("leader", EntityKind::kWalker, {Wp(0, 0), Wp(0, 100)}));
  EntitySpec f;
  f.id = "f";
  f.kind = EntityKind::kWalker;
  f.speed_mps = 1.4;
  f.follow = scenario::FollowSpec{"leader", {-1.5, 1.0}};
  s.entities.push_back(f);
  const WorldModel m(s);
  WorldState st = InitialState(m);
  RunTo(m, &st, 20.0);
  // Leader heads north (yaw 90 deg): 1.5 m behind and 1 m to its left is (-1, -1.5).
  const Eigen::Vector2d want = Xy(st.entities[0]) + Eigen::Vector2d(-1.0, -1.5);
  EXPECT_NEAR((Xy(st.entities[1]) - want).norm(), 0.0, 0.05);
  EXPECT_NEAR(st.entities[1].speed_mps, 1.4, 0.05);
}

// Waypoints and follow (sim/README.md): the entity walks its own waypoints first, then closes
// on its slot beside the leader (at up to follow_speed_factor x its speed) and keeps it.
TEST(WorldTest, FollowerWithWaypointsWalksThemThenJoinsItsLeader) {
  Scenario s = Base();
  s.entities.push_back(Entity("leader", EntityKind::kWalker, {Wp(0, 0), Wp(100, 0)}));
  EntitySpec f = Entity("f", EntityKind::kWalker, {Wp(0, 6), Wp(3, 6)});
  f.follow = scenario::FollowSpec{"leader", {-1.5, 0}};
  s.entities.push_back(f);
  const WorldModel m(s);
  WorldState st = InitialState(m);
  EXPECT_NEAR((Xy(st.entities[1]) - Eigen::Vector2d(0, 6)).norm(), 0.0, 1e-9);
  RunTo(m, &st, 1.0);
  // On its own route: 1.4 m along (0, 6) -> (3, 6), nowhere near the slot (-0.1, 0).
  EXPECT_NEAR((Xy(st.entities[1]) - Eigen::Vector2d(1.4, 6)).norm(), 0.0, 0.05);
  EXPECT_FALSE(st.entities[1].route_done);
  RunTo(m, &st, 2.5);
  EXPECT_TRUE(st.entities[1].route_done);  // reached (3, 6) at ~2.1 s
  RunTo(m, &st, 20.0);
  // Leader heads east (yaw 0): 1.5 m behind it.
  const Eigen::Vector2d want = Xy(st.entities[0]) + Eigen::Vector2d(-1.5, 0);
  EXPECT_NEAR((Xy(st.entities[1]) - want).norm(), 0.0, 0.05);
  EXPECT_NEAR(st.entities[1].speed_mps, 1.4, 0.05);
}

TEST(WorldTest, VehicleTurnsNoTighterThanMinimumRadius) {
  Scenario s = Base();
  s.entities.push_back(Entity("car", EntityKind::kVehicle, {Wp(0, 0), Wp(60, 0), Wp(60, 60), Wp(0, 60)}));
  const WorldModel m(s);
  const double R = m.entities()[0].min_turn_radius_m;
  ASSERT_GT(R, 0.0);
  WorldState st = InitialState(m);
  double max_curvature = 0;
  for (int i = 0; i < 400 && !st.entities[0].route_done; ++i) {
    const double yaw0 = st.entities[0].yaw_rad;
    const double d0 = st.entities[0].distance_m;
    Step(m, &st, 0.1);
    const double ds = st.entities[0].distance_m - d0;
    double dyaw = std::abs(st.entities[0].yaw_rad - yaw0);
    if (dyaw > M_PI) dyaw = 2 * M_PI - dyaw;
    if (ds > 1e-6) max_curvature = std::max(max_curvature, dyaw / ds);
  }
  EXPECT_TRUE(st.entities[0].route_done) << "the car reaches its last waypoint";
  EXPECT_GT(max_curvature, 0.5 / R) << "it did turn";
  EXPECT_LE(max_curvature, 1.0 / R + 1e-6);
  EXPECT_NEAR((Xy(st.entities[0]) - Eigen::Vector2d(0, 60)).norm(), 0.0, 6.0);
}

TEST(WorldTest, NoInterpenetrationWithWallsAndEachOther) {
  Scenario s = Base();
  scenario::OccluderSpec wall;
  wall.id = "wall";
  wall.kind = scenario::OccluderKind::kWall;
  wall.position_m = {10, 0};
  wall.size_m = {0.4, 6, 2.5};  // across the walkers' line
  s.occluders.push_back(wall);
  scenario::OccluderSpec tree;
  tree.id = "tree";
  tree.kind = scenario::OccluderKind::kTree;
  tree.position_m = {20, 3};
  tree.size_m = {4, 4, 6};  // crown from 1.9 m up: only the trunk is in a walker's way
  s.occluders.push_back(tree);
  s.entities.push_back(Entity("a", EntityKind::kWalker, {Wp(0, 0), Wp(20, 0)}));
  s.entities.push_back(Entity("b", EntityKind::kWalker, {Wp(30, 0.1), Wp(0, 0.1)}));
  s.entities.push_back(Entity("c", EntityKind::kRunner, {Wp(20, -10), Wp(20, 10)}));
  s.entities.push_back(Entity("car", EntityKind::kVehicle, {Wp(-20, 20), Wp(40, 20)}));
  s.entities.push_back(Entity("d", EntityKind::kWalker, {Wp(10, 30), Wp(10, 10)}));
  const WorldModel m(s);
  WorldState st = InitialState(m);
  double worst = 0;
  for (int i = 0; i < 300; ++i) {
    Step(m, &st, 0.1);
    for (size_t k = 0; k < st.entities.size(); ++k) worst = std::max(worst, m.Penetration_m(st, int(k)));
  }
  EXPECT_LE(worst, m.options().penetration_tolerance_m);
  EXPECT_GT(st.side_steps, 0) << "someone had to walk around the wall or another walker";
  // The walker blocked by the wall and the runner blocked by the tree still got past them.
  EXPECT_GT(st.entities[0].p_W.x(), 15.0);
  EXPECT_GT(st.entities[2].p_W.y(), 9.0);
}

TEST(WorldTest, EntitiesStandOnHeightFieldTerrain) {
  Scenario s = Base();
  s.terrain.kind = scenario::TerrainKind::kHeightField;
  s.terrain.hill_amplitude_m = 6;
  s.terrain.hill_wavelength_m = 60;
  s.terrain.size_m = {200, 200};
  s.entities.push_back(Entity("a", EntityKind::kWalker, {Wp(-30, -20), Wp(40, 35)}));
  const WorldModel m(s);
  const TerrainGrid& g = m.terrain();
  EXPECT_GT(g.max_height_m() - g.min_height_m(), 3.0);
  for (double e = -50; e <= 50; e += 7.3)
    for (double n = -50; n <= 50; n += 9.1) {
      EXPECT_NEAR(m.TerrainHeight_m(e, n), g.Height_m(e, n), 2e-3) << e << "," << n;
      EXPECT_NEAR(g.Height_m(e, n), RollingHillsHeight_m(s.terrain, e, n), 0.25);
    }
  WorldState st = InitialState(m);
  for (int i = 0; i < 30; ++i) {
    Step(m, &st, 0.1);
    const auto& p = st.entities[0].p_W;
    EXPECT_NEAR(p.z(), g.Height_m(p.x(), p.y()), 2e-3);
  }
}

TEST(WorldTest, HeadingAndGaitFollowMotion) {
  Scenario s = Base();
  s.entities.push_back(Entity("a", EntityKind::kWalker, {Wp(0, 0), Wp(0, -50)}));
  const WorldModel m(s);
  WorldState st = InitialState(m);
  RunTo(m, &st, 3.0);
  const EntityState& e = st.entities[0];
  EXPECT_NEAR(YawToHeading_deg(e.yaw_rad), 180.0, 1e-6) << "walking south";
  EXPECT_NEAR(e.distance_m, 4.2, 1e-6);
  const double stride = m.entities()[0].stride_m;
  EXPECT_NEAR(std::remainder(e.gait_phase_rad - 2 * M_PI * 4.2 / stride, 2 * M_PI), 0.0, 1e-6);
  EXPECT_GE(e.gait_phase_rad, 0.0);
  EXPECT_LT(e.gait_phase_rad, 2 * M_PI);
}

// Sight lines name what they meet first: an occluder by index, an active entity by index, the
// terrain; inactive entities and the skipped one are not there.
TEST(WorldTest, FirstHitsNamesTheOccluderOrEntityASightLineMeetsFirst) {
  Scenario s = Base();
  scenario::OccluderSpec tree;
  tree.id = "tree";
  tree.kind = scenario::OccluderKind::kTree;
  tree.position_m = {-30, 30};
  s.occluders.push_back(tree);
  scenario::OccluderSpec wall;
  wall.id = "wall";
  wall.kind = scenario::OccluderKind::kWall;
  wall.position_m = {10, 0};
  wall.size_m = {0.4, 6, 3};
  s.occluders.push_back(wall);
  s.entities.push_back(Entity("a", EntityKind::kWalker, {Wp(0, 0)}));
  s.entities.push_back(Entity("b", EntityKind::kWalker, {Wp(0, 10)}));
  EntitySpec late = Entity("late", EntityKind::kWalker, {Wp(5, 10)});
  late.start_s = 100;  // not there yet
  s.entities.push_back(late);
  const WorldModel m(s);
  const WorldState st = InitialState(m);
  ASSERT_FALSE(st.entities[2].active);
  const Eigen::Vector3d camera(20, 0, 1);
  const auto hits = m.FirstHits(st, camera,
                                {{0, 0, 1},       // behind the wall: the wall (index 1)
                                 {0, 10, 1},      // b, seen past the wall's end
                                 {-10, 20, 1},    // past b's side, through the late walker's place
                                 {0, -20, -5}},   // below the ground
                                0);
  ASSERT_EQ(hits.size(), 4u);
  ASSERT_TRUE(hits[0]);
  EXPECT_EQ(hits[0]->kind, RayHit::Kind::kOccluder);
  EXPECT_EQ(hits[0]->index, 1);
  EXPECT_NEAR(hits[0]->distance_m, 9.8, 0.05);
  ASSERT_TRUE(hits[1]);
  EXPECT_EQ(hits[1]->kind, RayHit::Kind::kEntity);
  EXPECT_EQ(hits[1]->index, 1);
  EXPECT_FALSE(hits[2]) << "the inactive walker is not in the way";
  ASSERT_TRUE(hits[3]);
  EXPECT_EQ(hits[3]->kind, RayHit::Kind::kTerrain);
  // Skipping b leaves the sight line to b's middle free.
  const auto past = m.FirstHits(st, camera, {{0, 10, 1}}, 1);
  EXPECT_FALSE(past[0]);
}

TEST(WorldTest, UnknownLeaderIsRejected) {
  Scenario s = Base();
  EntitySpec f;
  f.id = "f";
  f.follow = scenario::FollowSpec{"nobody", {1, 0}};
  s.entities.push_back(f);
  EXPECT_THROW(WorldModel m(s), std::invalid_argument);
}

}  // namespace
}  // namespace skytrack::sim::world

namespace skytrack::sim::world {
namespace {

// Every shipped scenario, stepped frame by frame: nobody ever overlaps anything.
TEST(WorldScenarioTest, NoOverlapsThroughShippedScenarios) {
  for (const char* name : {"three_walkers_field.yaml", "two_runners_road.yaml"}) {
    const std::string path = std::string(SKYTRACK_SCENARIOS_DIR) + "/" + name;
    if (!std::ifstream(path)) {
      ADD_FAILURE() << "missing scenario " << path;
      continue;
    }
    const scenario::Scenario s = scenario::LoadScenario(path);
    const WorldModel m(s);
    WorldState st = InitialState(m);
    double worst = 0;
    for (int k = 2; k <= s.frame_count; ++k) {
      Step(m, &st, 1.0 / s.frame_rate_hz);
      for (size_t e = 0; e < st.entities.size(); ++e) worst = std::max(worst, m.Penetration_m(st, int(e)));
    }
    EXPECT_LE(worst, m.options().penetration_tolerance_m) << name;
  }
}

}  // namespace
}  // namespace skytrack::sim::world
