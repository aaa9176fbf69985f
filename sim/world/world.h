#pragma once
// The simulated ground world, on Bullet: terrain and static occluders as collision objects,
// entities (walkers, runners, vehicles) as kinematic bodies following their scripted paths.
//
// Model / state split (STYLE.md, after MuJoCo's mjModel/mjData): a WorldModel is built once from
// a Scenario and is const afterwards; a WorldState is a plain copyable value; Step advances a
// state by dt with a fixed internal time step. The Bullet collision world lives in the model;
// Step writes the entity objects' transforms from the state before each query, so any state can
// be stepped with any model built from the same scenario (replays, side-by-side runs). A model
// must not be stepped from two threads at once.
//
// Motion rules (documented in sim/README.md):
//  - Timed paths (every waypoint has t_s): the entity stands at waypoint 0 until t_0 (+ pause),
//    then on each leg moves at speed = remaining distance / remaining time, so it arrives at t_k
//    (within one internal step) unless it was held up; waypoint pause_s delays the departure.
//  - Speed paths: leg speed = the leaving waypoint's speed_mps, else the entity's speed_mps, else
//    scenario::DefaultSpeed(kind). Speeds are capped at WorldOptions' plausible maxima.
//  - loop: after the last waypoint the entity heads back to waypoint 0 and repeats (timed paths
//    shift their times by one period). start_s / end_s bound when the entity exists.
//  - follow: the entity keeps {ahead_m, left_m} in its leader's heading frame, closing on that
//    point at up to WorldOptions::follow_speed_factor times its own default speed. An entity with
//    both waypoints and follow walks its waypoints first, then joins its leader.
//  - People move straight toward the next waypoint; vehicles steer toward it with curvature
//    limited by a minimum turn radius (they drive straight while the waypoint lies inside their
//    turning circle).
//  - No interpenetration: each proposed move is checked with btCollisionWorld::contactTest
//    against occluders and other active entities; a blocked person side-steps (directions turned
//    by +-35, +-70, +-105 degrees, left first), a blocked vehicle holds for that step.
//  - Ground height by a ray test against the terrain; heading (yaw) from the motion; gait phase
//    advanced by distance walked (one cycle per stride length).
#include <Eigen/Core>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "scenario/scenario.h"
#include "sim/world/terrain.h"

class btCollisionWorld;

namespace skytrack::sim::world {

struct WorldOptions {
  double fixed_step_s = 0.02;              // internal time step; Step subdivides dt into these
  double car_min_turn_radius_m = 5.5;      // vehicles whose mesh is not a truck
  double truck_min_turn_radius_m = 9.0;    // mesh file name contains "truck"
  double max_walker_speed_mps = 2.5;       // plausible caps on any commanded speed
  double max_runner_speed_mps = 8.0;
  double max_vehicle_speed_mps = 45.0;
  double follow_speed_factor = 1.6;        // followers close on their slot at up to this x default
  double person_radius_per_build_m = 0.22; // capsule radius = this * appearance.build
  double stride_per_height_walker = 0.83;  // gait cycle length (two steps) / body height, as
  double stride_per_height_runner = 1.5;   // sim/assets StrideLength_m (no foot sliding)
  double penetration_tolerance_m = 0.005;  // contact depth below this does not count as overlap
  // Vehicle box size {length, width, height} by mesh file name (the simulator fills it from the
  // loaded meshes); missing names fall back to a car 4.5x1.8x1.5 m or a truck 8x2.5x3.2 m.
  std::map<std::string, Eigen::Vector3d> vehicle_size_m;
};

// Collision body of an entity in its own frame (x forward, z up, standing on z = 0).
struct EntityBody {
  bool capsule = true;                     // person: capsule; vehicle: box
  double radius_m = 0.22;                  // capsule
  double height_m = 1.75;                  // capsule and box
  Eigen::Vector3d size_m{0, 0, 0};         // box {length, width, height}
};

// What the world knows about one entity (built once from its EntitySpec).
struct EntityModel {
  int index = 0;                           // 0-based index in Scenario::entities (gt id - 1)
  std::string id;
  scenario::EntityKind kind = scenario::EntityKind::kWalker;
  std::vector<scenario::Waypoint> waypoints;
  bool timed = false;                      // every waypoint has t_s
  bool loop = false;
  double start_s = 0;
  double end_s = 1e300;
  double default_speed_mps = 1.4;
  double max_speed_mps = 2.5;
  int leader = -1;                         // follow: leader's index, or -1
  Eigen::Vector2d follow_offset_m{0, 0};   // {ahead, left} in the leader's heading frame
  EntityBody body;
  double min_turn_radius_m = 0;            // vehicles only (0 for people)
  double stride_m = 1.4;                   // people: distance per gait cycle
};

// A static occluder as placed on the terrain: a box (buildings, walls) spanning
// [base_z_m, base_z_m + height_m] or a tree (trunk cylinder + crown sphere) standing at base_z_m.
struct OccluderModel {
  scenario::OccluderSpec spec;
  double base_z_m = 0;                     // bottom of the drawn/collision shape
  double height_m = 0;                     // total height above base_z_m (boxes: sunk into slopes)
};

struct EntityState {
  bool active = false;                     // exists now (start_s <= t <= end_s, leader active)
  Eigen::Vector3d p_W{0, 0, 0};            // ground contact point (centre of the footprint), ENU
  double yaw_rad = 0;                      // facing, counter-clockwise from east
  double speed_mps = 0;                    // over the last internal step
  double gait_phase_rad = 0;               // [0, 2 pi), advanced by distance / stride
  double distance_m = 0;                   // walked so far
  size_t next_waypoint = 1;                // index of the waypoint being approached
  double wait_until_s = 0;                 // do not leave the current waypoint before this
  double loop_offset_s = 0;                // timed loops: added to every t_s
  bool route_done = false;                 // last waypoint reached (not looping)
};

struct WorldState {
  double t_s = 0;
  std::vector<EntityState> entities;
  int64_t steps = 0;                       // internal steps taken
  int64_t side_steps = 0;                  // moves deflected around an obstacle
  int64_t holds = 0;                       // moves refused (entity held for a step)
};

// What a sight line meets first (WorldModel::FirstHits).
struct RayHit {
  enum class Kind { kTerrain, kOccluder, kEntity };
  Kind kind = Kind::kTerrain;
  int index = -1;                          // occluder index (occluders()) or entity index
  double distance_m = 0;                   // from the ray's start
};

class WorldModel final {
 public:
  // Builds terrain, occluders and entity bodies. Throws std::invalid_argument on a scenario the
  // validator should have rejected (e.g. an unknown follow leader).
  WorldModel(const scenario::Scenario& scenario, const WorldOptions& options = {});
  ~WorldModel();
  WorldModel(const WorldModel&) = delete;
  WorldModel& operator=(const WorldModel&) = delete;

  const WorldOptions& options() const { return options_; }
  const TerrainGrid& terrain() const { return terrain_; }
  const std::vector<EntityModel>& entities() const { return entities_; }
  const std::vector<OccluderModel>& occluders() const { return occluders_; }
  // Leaders before followers: the order Step moves entities in.
  const std::vector<int>& update_order() const { return order_; }

  // Ground height at (east, north) by a vertical ray test against the terrain collision shape
  // (outside the terrain: the grid's edge height).
  double TerrainHeight_m(double east_m, double north_m) const;
  // First hit of a ray from `from_W` along unit `dir_W` within max_m against the terrain and
  // (when with_occluders) the occluders; false when nothing is hit. The metadata's frame centre
  // uses the terrain alone (a DEM intersection, as an aircraft would compute it).
  bool RayCast(const Eigen::Vector3d& from_W, const Eigen::Vector3d& dir_W, double max_m,
               Eigen::Vector3d* hit_W, bool with_occluders = true) const;
  // For each end point in to_W: the first collision shape the segment from_W -> to_W meets
  // (terrain, an occluder, or an entity active in `state` other than skip_entity), or nullopt
  // when it meets none. The entity bodies are placed at their `state` poses first. This is how
  // the truth says *what* hides an entity (sim/pipeline/occlusion.h): the same shapes the world
  // collides with, not the drawn meshes.
  std::vector<std::optional<RayHit>> FirstHits(const WorldState& state,
                                               const Eigen::Vector3d& from_W,
                                               const std::vector<Eigen::Vector3d>& to_W,
                                               int skip_entity = -1) const;
  // Deepest penetration (m, >= 0) of entity `index` at its state pose into occluders and the
  // other active entities of `state` (used by Step and by tests).
  double Penetration_m(const WorldState& state, int index) const;

 private:
  friend void Step(const WorldModel&, WorldState*, double);
  struct Bullet;
  void SetEntityPose(int index, const Eigen::Vector3d& p_W, double yaw_rad) const;
  double PenetrationAt(const WorldState& state, int index, const Eigen::Vector3d& p_W,
                       double yaw_rad) const;

  WorldOptions options_;
  TerrainGrid terrain_;
  std::vector<EntityModel> entities_;
  std::vector<OccluderModel> occluders_;
  std::vector<int> order_;
  std::unique_ptr<Bullet> bullet_;
};

// The state at t = 0 (entities placed at their first waypoint or their leader's slot).
WorldState InitialState(const WorldModel& model);
// Advances `state` by dt_s in internal steps of at most options().fixed_step_s.
void Step(const WorldModel& model, WorldState* state, double dt_s);

// Yaw (counter-clockwise from east) to MISB-style heading (clockwise from north), degrees [0,360).
double YawToHeading_deg(double yaw_rad);

}  // namespace skytrack::sim::world
