#include "sim/world/world.h"

#include <btBulletCollisionCommon.h>
#include <BulletCollision/CollisionShapes/btHeightfieldTerrainShape.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <stdexcept>

namespace skytrack::sim::world {
namespace {

// Collision filter groups (custom bits, above Bullet's default filter bits).
constexpr int kTerrainGroup = 1 << 8;
constexpr int kOccluderGroup = 1 << 9;
constexpr int kEntityGroup = 1 << 10;
constexpr int kAllGroups = -1;
// Bodies float this far above the ground so ground contact never registers as overlap.
constexpr double kLift_m = 0.02;

btVector3 Bt(const Eigen::Vector3d& v) { return btVector3(btScalar(v.x()), btScalar(v.y()), btScalar(v.z())); }

double WrapAngle(double a) {
  while (a > M_PI) a -= 2 * M_PI;
  while (a < -M_PI) a += 2 * M_PI;
  return a;
}

bool IsPerson(scenario::EntityKind k) { return k != scenario::EntityKind::kVehicle; }

// Reports the deepest contact of one query object, skipping terrain, itself and inactive
// entities.
struct PenetrationCallback final : btCollisionWorld::ContactResultCallback {
  const std::vector<EntityState>* states = nullptr;
  int self = -1;
  double depth_m = 0;
  bool needsCollision(btBroadphaseProxy* proxy) const override {
    if (proxy->m_collisionFilterGroup & kTerrainGroup) return false;
    if (proxy->m_collisionFilterGroup & kEntityGroup) {
      const auto* obj = static_cast<const btCollisionObject*>(proxy->m_clientObject);
      const int k = obj->getUserIndex();
      if (k == self || k < 0 || size_t(k) >= states->size() || !(*states)[size_t(k)].active)
        return false;
    }
    return true;
  }
  btScalar addSingleResult(btManifoldPoint& cp, const btCollisionObjectWrapper*, int, int,
                           const btCollisionObjectWrapper*, int, int) override {
    depth_m = std::max(depth_m, -double(cp.getDistance()));
    return 0;
  }
};

}  // namespace

struct WorldModel::Bullet {
  btDefaultCollisionConfiguration config;
  btCollisionDispatcher dispatcher{&config};
  btDbvtBroadphase broadphase;
  btCollisionWorld world{&dispatcher, &broadphase, &config};
  std::vector<std::unique_ptr<btCollisionShape>> shapes;
  std::vector<std::unique_ptr<btCollisionObject>> objects;
  std::vector<btCollisionObject*> entity_objects;
  ~Bullet() {
    for (auto& o : objects) world.removeCollisionObject(o.get());
  }
  btCollisionObject* Add(std::unique_ptr<btCollisionShape> shape, const btTransform& X, int group,
                         int mask, int user_index, bool kinematic) {
    auto obj = std::make_unique<btCollisionObject>();
    obj->setCollisionShape(shape.get());
    obj->setWorldTransform(X);
    obj->setUserIndex(user_index);
    obj->setCollisionFlags(kinematic ? btCollisionObject::CF_KINEMATIC_OBJECT
                                     : btCollisionObject::CF_STATIC_OBJECT);
    world.addCollisionObject(obj.get(), group, mask);
    shapes.push_back(std::move(shape));
    objects.push_back(std::move(obj));
    return objects.back().get();
  }
};

double YawToHeading_deg(double yaw_rad) {
  double h = 90.0 - yaw_rad * 180.0 / M_PI;
  h = std::fmod(h, 360.0);
  if (h < 0) h += 360.0;
  return h;
}

WorldModel::WorldModel(const scenario::Scenario& sc, const WorldOptions& options)
    : options_(options), terrain_(MakeTerrainGrid(sc.terrain)), bullet_(std::make_unique<Bullet>()) {
  Bullet& b = *bullet_;
  // Terrain: a static plane when flat, else a height field over the same samples and triangles
  // the renderer draws (flipQuadEdges: diagonal (i,j)-(i+1,j+1); the shape centres its AABB on
  // the object origin).
  if (sc.terrain.kind == scenario::TerrainKind::kFlat) {
    btTransform X;
    X.setIdentity();
    b.Add(std::make_unique<btStaticPlaneShape>(btVector3(0, 0, 1), 0), X, kTerrainGroup,
          kAllGroups, -1, false);
  } else {
    const float lo = terrain_.min_height_m();
    const float hi = std::max(terrain_.max_height_m(), lo + 0.01f);
    auto hf = std::make_unique<btHeightfieldTerrainShape>(
        terrain_.nx, terrain_.ny, terrain_.heights_m.data(), btScalar(lo), btScalar(hi), 2, true);
    hf->setLocalScaling(btVector3(btScalar(terrain_.spacing_m), btScalar(terrain_.spacing_m), 1));
    btTransform X;
    X.setIdentity();
    X.setOrigin(btVector3(btScalar(terrain_.east0_m + 0.5 * terrain_.east_extent_m()),
                          btScalar(terrain_.north0_m + 0.5 * terrain_.north_extent_m()),
                          btScalar(0.5 * (lo + hi))));
    b.Add(std::move(hf), X, kTerrainGroup, kAllGroups, -1, false);
  }

  // Static occluders. Boxes are sunk to the lowest ground under their footprint so no gap shows
  // on a slope; trees stand on the ground at their centre.
  for (const auto& spec : sc.occluders) {
    OccluderModel om;
    om.spec = spec;
    const double e = spec.position_m[0], n = spec.position_m[1];
    const double ground = terrain_.Height_m(e, n);
    const double yaw = spec.yaw_deg * M_PI / 180.0;
    const double c = std::cos(yaw), s = std::sin(yaw);
    btTransform X;
    X.setIdentity();
    X.setRotation(btQuaternion(btVector3(0, 0, 1), btScalar(yaw)));
    if (spec.kind == scenario::OccluderKind::kTree) {
      const double d = spec.size_m[0], H = spec.size_m[2];
      om.base_z_m = ground;
      om.height_m = H;
      auto compound = std::make_unique<btCompoundShape>();
      // The shapes of scenes/tree.gltf scaled by (d, d, H): a trunk cylinder of radius 0.07 d up
      // to 0.45 H, and a crown ellipsoid centred at 0.645 H with radii 0.47 d, 0.47 d, 0.33 H
      // (a convex hull of points on it).
      const double trunk_r = 0.07 * d, trunk_h = 0.45 * H;
      auto trunk = std::make_unique<btCylinderShapeZ>(
          btVector3(btScalar(trunk_r), btScalar(trunk_r), btScalar(0.5 * trunk_h)));
      auto crown = std::make_unique<btConvexHullShape>();
      for (int a = 0; a < 12; ++a)
        for (int el = -2; el <= 2; ++el) {
          const double az = a * M_PI / 6, elv = el * M_PI / 5;
          crown->addPoint(btVector3(btScalar(0.47 * d * std::cos(elv) * std::cos(az)),
                                    btScalar(0.47 * d * std::cos(elv) * std::sin(az)),
                                    btScalar(0.33 * H * std::sin(elv))), false);
        }
      crown->addPoint(btVector3(0, 0, btScalar(0.33 * H)), false);
      crown->addPoint(btVector3(0, 0, btScalar(-0.33 * H)), true);
      btTransform Xt, Xc;
      Xt.setIdentity();
      Xt.setOrigin(btVector3(0, 0, btScalar(0.5 * trunk_h)));
      Xc.setIdentity();
      Xc.setOrigin(btVector3(0, 0, btScalar(0.645 * H)));
      compound->addChildShape(Xt, trunk.get());
      compound->addChildShape(Xc, crown.get());
      X.setOrigin(btVector3(btScalar(e), btScalar(n), btScalar(ground)));
      b.shapes.push_back(std::move(trunk));
      b.shapes.push_back(std::move(crown));
      b.Add(std::move(compound), X, kOccluderGroup, kAllGroups, int(occluders_.size()), false);
    } else {
      double lowest = ground;
      for (int sx = -1; sx <= 1; sx += 2)
        for (int sy = -1; sy <= 1; sy += 2) {
          const double de = 0.5 * (sx * spec.size_m[0] * c - sy * spec.size_m[1] * s);
          const double dn = 0.5 * (sx * spec.size_m[0] * s + sy * spec.size_m[1] * c);
          lowest = std::min(lowest, terrain_.Height_m(e + de, n + dn));
        }
      om.base_z_m = lowest;
      om.height_m = ground + spec.size_m[2] - lowest;
      auto box = std::make_unique<btBoxShape>(btVector3(btScalar(0.5 * spec.size_m[0]),
                                                        btScalar(0.5 * spec.size_m[1]),
                                                        btScalar(0.5 * om.height_m)));
      X.setOrigin(btVector3(btScalar(e), btScalar(n), btScalar(lowest + 0.5 * om.height_m)));
      b.Add(std::move(box), X, kOccluderGroup, kAllGroups, int(occluders_.size()), false);
    }
    occluders_.push_back(om);
  }

  // Entities: scripts, bodies and kinematic collision objects.
  std::map<std::string, int> index_of;
  for (size_t i = 0; i < sc.entities.size(); ++i) index_of[sc.entities[i].id] = int(i);
  for (size_t i = 0; i < sc.entities.size(); ++i) {
    const auto& spec = sc.entities[i];
    EntityModel em;
    em.index = int(i);
    em.id = spec.id;
    em.kind = spec.kind;
    em.waypoints = spec.waypoints;
    em.timed = !spec.waypoints.empty() &&
               std::all_of(spec.waypoints.begin(), spec.waypoints.end(),
                           [](const scenario::Waypoint& w) { return w.t_s.has_value(); });
    em.loop = spec.loop;
    em.start_s = spec.start_s;
    em.end_s = spec.end_s ? *spec.end_s : 1e300;
    em.default_speed_mps = spec.speed_mps > 0 ? spec.speed_mps : scenario::DefaultSpeed(spec.kind);
    switch (spec.kind) {
      case scenario::EntityKind::kWalker: em.max_speed_mps = options_.max_walker_speed_mps; break;
      case scenario::EntityKind::kRunner: em.max_speed_mps = options_.max_runner_speed_mps; break;
      case scenario::EntityKind::kVehicle: em.max_speed_mps = options_.max_vehicle_speed_mps; break;
    }
    em.max_speed_mps = std::max(em.max_speed_mps, em.default_speed_mps);
    if (spec.follow) {
      auto it = index_of.find(spec.follow->entity);
      if (it == index_of.end() || it->second == int(i))
        throw std::invalid_argument("entity " + spec.id + ": follow: unknown leader '" +
                                    spec.follow->entity + "'");
      em.leader = it->second;
      em.follow_offset_m = {spec.follow->offset_m[0], spec.follow->offset_m[1]};
    }
    if (em.waypoints.empty() && em.leader < 0)
      throw std::invalid_argument("entity " + spec.id + ": needs waypoints or follow");
    const std::string mesh = spec.mesh.empty() ? scenario::DefaultMesh(spec.kind) : spec.mesh;
    if (IsPerson(spec.kind)) {
      em.body.capsule = true;
      em.body.height_m = spec.appearance.height_m;
      em.body.radius_m = options_.person_radius_per_build_m * spec.appearance.build;
      em.stride_m = spec.appearance.height_m * (spec.kind == scenario::EntityKind::kRunner
                                                    ? options_.stride_per_height_runner
                                                    : options_.stride_per_height_walker);
    } else {
      const bool truck = mesh.find("truck") != std::string::npos;
      em.body.capsule = false;
      auto it = options_.vehicle_size_m.find(mesh);
      em.body.size_m = it != options_.vehicle_size_m.end()
                           ? it->second
                           : (truck ? Eigen::Vector3d(8.0, 2.5, 3.2) : Eigen::Vector3d(4.5, 1.8, 1.5));
      em.body.height_m = em.body.size_m.z();
      em.min_turn_radius_m = truck ? options_.truck_min_turn_radius_m : options_.car_min_turn_radius_m;
    }
    std::unique_ptr<btCollisionShape> shape;
    if (em.body.capsule)
      shape = std::make_unique<btCapsuleShapeZ>(
          btScalar(em.body.radius_m),
          btScalar(std::max(0.01, em.body.height_m - 2 * em.body.radius_m)));
    else
      shape = std::make_unique<btBoxShape>(Bt(0.5 * em.body.size_m));
    btTransform X;
    X.setIdentity();
    X.setOrigin(btVector3(0, 0, -1e4f));
    b.entity_objects.push_back(
        b.Add(std::move(shape), X, kEntityGroup, kOccluderGroup | kEntityGroup, int(i), true));
    entities_.push_back(std::move(em));
  }

  // Update order: leaders before followers; a follow cycle is a scenario error.
  std::vector<int> state(entities_.size(), 0);  // 0 new, 1 visiting, 2 done
  std::function<void(int)> visit = [&](int k) {
    if (state[size_t(k)] == 2) return;
    if (state[size_t(k)] == 1)
      throw std::invalid_argument("entity " + entities_[size_t(k)].id + ": follow cycle");
    state[size_t(k)] = 1;
    if (entities_[size_t(k)].leader >= 0) visit(entities_[size_t(k)].leader);
    state[size_t(k)] = 2;
    order_.push_back(k);
  };
  for (size_t k = 0; k < entities_.size(); ++k) visit(int(k));
}

WorldModel::~WorldModel() = default;

double WorldModel::TerrainHeight_m(double east_m, double north_m) const {
  const double top = terrain_.max_height_m() + 100.0, bottom = terrain_.min_height_m() - 100.0;
  const btVector3 from{btScalar(east_m), btScalar(north_m), btScalar(top)};
  const btVector3 to{btScalar(east_m), btScalar(north_m), btScalar(bottom)};
  btCollisionWorld::ClosestRayResultCallback cb(from, to);
  cb.m_collisionFilterGroup = kAllGroups;
  cb.m_collisionFilterMask = kTerrainGroup;
  bullet_->world.rayTest(from, to, cb);
  if (!cb.hasHit()) return terrain_.Height_m(east_m, north_m);
  return double(cb.m_hitPointWorld.z());
}

bool WorldModel::RayCast(const Eigen::Vector3d& from_W, const Eigen::Vector3d& dir_W, double max_m,
                         Eigen::Vector3d* hit_W, bool with_occluders) const {
  const btVector3 from = Bt(from_W), to = Bt(from_W + max_m * dir_W);
  btCollisionWorld::ClosestRayResultCallback cb(from, to);
  cb.m_collisionFilterGroup = kAllGroups;
  cb.m_collisionFilterMask = with_occluders ? (kTerrainGroup | kOccluderGroup) : kTerrainGroup;
  bullet_->world.rayTest(from, to, cb);
  if (!cb.hasHit()) return false;
  if (hit_W) *hit_W = {cb.m_hitPointWorld.x(), cb.m_hitPointWorld.y(), cb.m_hitPointWorld.z()};
  return true;
}

namespace {

// Closest hit along a ray, skipping inactive entities and one given entity.
struct SightLineCallback final : btCollisionWorld::ClosestRayResultCallback {
  SightLineCallback(const btVector3& from, const btVector3& to) : ClosestRayResultCallback(from, to) {}
  const std::vector<EntityState>* states = nullptr;
  int skip = -1;
  bool needsCollision(btBroadphaseProxy* proxy) const override {
    if (proxy->m_collisionFilterGroup & kEntityGroup) {
      const auto* obj = static_cast<const btCollisionObject*>(proxy->m_clientObject);
      const int k = obj->getUserIndex();
      if (k == skip || k < 0 || size_t(k) >= states->size() || !(*states)[size_t(k)].active)
        return false;
    }
    return ClosestRayResultCallback::needsCollision(proxy);
  }
};

}  // namespace

std::vector<std::optional<RayHit>> WorldModel::FirstHits(const WorldState& state,
                                                         const Eigen::Vector3d& from_W,
                                                         const std::vector<Eigen::Vector3d>& to_W,
                                                         int skip_entity) const {
  for (size_t k = 0; k < entities_.size(); ++k)
    SetEntityPose(int(k), state.entities[k].p_W, state.entities[k].yaw_rad);
  std::vector<std::optional<RayHit>> out;
  out.reserve(to_W.size());
  const btVector3 from = Bt(from_W);
  for (const Eigen::Vector3d& p : to_W) {
    const btVector3 to = Bt(p);
    SightLineCallback cb(from, to);
    cb.states = &state.entities;
    cb.skip = skip_entity;
    cb.m_collisionFilterGroup = kAllGroups;
    cb.m_collisionFilterMask = kTerrainGroup | kOccluderGroup | kEntityGroup;
    bullet_->world.rayTest(from, to, cb);
    if (!cb.hasHit()) {
      out.emplace_back();
      continue;
    }
    RayHit hit;
    const int group = cb.m_collisionObject->getBroadphaseHandle()->m_collisionFilterGroup;
    hit.kind = (group & kEntityGroup)     ? RayHit::Kind::kEntity
               : (group & kOccluderGroup) ? RayHit::Kind::kOccluder
                                          : RayHit::Kind::kTerrain;
    hit.index = hit.kind == RayHit::Kind::kTerrain ? -1 : cb.m_collisionObject->getUserIndex();
    hit.distance_m = double(cb.m_closestHitFraction) * (p - from_W).norm();
    out.push_back(hit);
  }
  return out;
}

void WorldModel::SetEntityPose(int index, const Eigen::Vector3d& p_W, double yaw_rad) const {
  const EntityModel& em = entities_[size_t(index)];
  btTransform X;
  X.setIdentity();
  X.setRotation(btQuaternion(btVector3(0, 0, 1), btScalar(yaw_rad)));
  X.setOrigin(btVector3(btScalar(p_W.x()), btScalar(p_W.y()),
                        btScalar(p_W.z() + kLift_m + 0.5 * em.body.height_m)));
  btCollisionObject* obj = bullet_->entity_objects[size_t(index)];
  obj->setWorldTransform(X);
  bullet_->world.updateSingleAabb(obj);
}

double WorldModel::PenetrationAt(const WorldState& state, int index, const Eigen::Vector3d& p_W,
                                 double yaw_rad) const {
  SetEntityPose(index, p_W, yaw_rad);
  PenetrationCallback cb;
  cb.states = &state.entities;
  cb.self = index;
  bullet_->world.contactTest(bullet_->entity_objects[size_t(index)], cb);
  return cb.depth_m;
}

double WorldModel::Penetration_m(const WorldState& state, int index) const {
  for (size_t k = 0; k < entities_.size(); ++k)
    SetEntityPose(int(k), state.entities[k].p_W, state.entities[k].yaw_rad);
  const auto& es = state.entities[size_t(index)];
  return es.active ? PenetrationAt(state, index, es.p_W, es.yaw_rad) : 0.0;
}

namespace {

// Speed on the leg that leaves waypoint k.
double LegSpeed(const EntityModel& em, size_t k) {
  const auto& w = em.waypoints[k % em.waypoints.size()];
  return std::min(w.speed_mps ? *w.speed_mps : em.default_speed_mps, em.max_speed_mps);
}

Eigen::Vector2d Pos(const scenario::Waypoint& w) { return {w.position_m[0], w.position_m[1]}; }

// Arrival time at waypoint k of a timed path (including the loop shift).
double ArrivalTime(const EntityModel& em, const EntityState& es, size_t k) {
  return *em.waypoints[k].t_s + es.loop_offset_s;
}

// The entity reached waypoint `next_waypoint` at time t: set up the next leg.
void Arrive(const EntityModel& em, EntityState* es, double t_s) {
  const size_t k = es->next_waypoint;
  const auto& w = em.waypoints[k];
  es->wait_until_s = em.timed ? std::max(t_s, ArrivalTime(em, *es, k) + w.pause_s) : t_s + w.pause_s;
  if (k + 1 < em.waypoints.size()) {
    es->next_waypoint = k + 1;
    return;
  }
  if (!em.loop || em.waypoints.size() < 2) {
    es->route_done = true;
    return;
  }
  es->next_waypoint = 0;
  if (em.timed) {
    // One period: the path's own duration plus the leg back to waypoint 0 at the leg speed.
    const double back_s =
        (Pos(em.waypoints.back()) - Pos(em.waypoints.front())).norm() / LegSpeed(em, k);
    es->loop_offset_s += *em.waypoints.back().t_s + w.pause_s + back_s - *em.waypoints.front().t_s;
  }
}

Eigen::Vector2d FollowSlot(const EntityModel& em, const EntityState& leader) {
  const double c = std::cos(leader.yaw_rad), s = std::sin(leader.yaw_rad);
  return Eigen::Vector2d(leader.p_W.x(), leader.p_W.y()) +
         em.follow_offset_m.x() * Eigen::Vector2d(c, s) +
         em.follow_offset_m.y() * Eigen::Vector2d(-s, c);
}

}  // namespace

WorldState InitialState(const WorldModel& model) {
  WorldState st;
  st.entities.resize(model.entities().size());
  for (int k : model.update_order()) {
    const EntityModel& em = model.entities()[size_t(k)];
    EntityState& es = st.entities[size_t(k)];
    Eigen::Vector2d p(0, 0);
    if (!em.waypoints.empty()) {
      p = Pos(em.waypoints[0]);
      if (em.waypoints.size() > 1) {
        const Eigen::Vector2d d = Pos(em.waypoints[1]) - p;
        if (d.norm() > 1e-9) es.yaw_rad = std::atan2(d.y(), d.x());
      }
    } else {
      const EntityState& leader = st.entities[size_t(em.leader)];
      p = FollowSlot(em, leader);
      es.yaw_rad = leader.yaw_rad;
      es.route_done = true;
    }
    es.p_W = {p.x(), p.y(), model.TerrainHeight_m(p.x(), p.y())};
    es.active = em.start_s <= 0.0 && 0.0 <= em.end_s &&
                (em.leader < 0 || !es.route_done || st.entities[size_t(em.leader)].active);
  }
  // Waypoint 0 is "arrived at" the moment the entity appears: its pause starts then.
  for (size_t k = 0; k < st.entities.size(); ++k) {
    const EntityModel& em = model.entities()[k];
    if (em.waypoints.empty()) continue;
    EntityState& es = st.entities[k];
    const double t0 = em.timed ? std::max(em.start_s, *em.waypoints[0].t_s) : em.start_s;
    es.next_waypoint = 0;
    Arrive(em, &es, t0);
  }
  return st;
}

void Step(const WorldModel& model, WorldState* state, double dt_s) {
  if (!(dt_s > 0)) return;
  const WorldOptions& opt = model.options();
  const int n = std::max(1, int(std::ceil(dt_s / opt.fixed_step_s - 1e-9)));
  const double h = dt_s / n;
  auto& ents = state->entities;
  // Sync the Bullet objects with this state (it may not be the one stepped last).
  for (size_t k = 0; k < ents.size(); ++k) model.SetEntityPose(int(k), ents[k].p_W, ents[k].yaw_rad);

  for (int step = 0; step < n; ++step) {
    const double t0 = state->t_s;
    const double t1 = t0 + h;
    for (int k : model.update_order()) {
      const EntityModel& em = model.entities()[size_t(k)];
      EntityState& es = ents[size_t(k)];
      const bool following = es.route_done && em.leader >= 0;
      es.active = em.start_s <= t1 && t1 <= em.end_s &&
                  (!following || ents[size_t(em.leader)].active);
      es.speed_mps = 0;
      if (!es.active) continue;

      // Where to go this step and how fast.
      Eigen::Vector2d p(es.p_W.x(), es.p_W.y());
      Eigen::Vector2d target = p;
      double speed = 0;
      bool to_waypoint = false;
      if (following) {
        target = FollowSlot(em, ents[size_t(em.leader)]);
        speed = std::min((target - p).norm() / h, opt.follow_speed_factor * em.default_speed_mps);
      } else if (!es.route_done && t1 > es.wait_until_s) {
        to_waypoint = true;
        target = Pos(em.waypoints[es.next_waypoint]);
        const double dist = (target - p).norm();
        if (em.timed) {
          const double left_s = ArrivalTime(em, es, es.next_waypoint) - t0;
          speed = std::min(dist / std::max(left_s, h), em.max_speed_mps);
        } else {
          const size_t from = (es.next_waypoint + em.waypoints.size() - 1) % em.waypoints.size();
          speed = LegSpeed(em, from);
        }
      }
      const Eigen::Vector2d to = target - p;
      const double dist = to.norm();
      if (speed <= 0 || (dist < 1e-9 && !to_waypoint)) {
        if (following) es.yaw_rad = ents[size_t(em.leader)].yaw_rad;
        model.SetEntityPose(k, es.p_W, es.yaw_rad);
        continue;
      }

      Eigen::Vector2d p_new = p;
      double yaw_new = es.yaw_rad;
      bool moved = false, arrived = false;
      double travelled = 0;  // path length of the accepted move (arc length for vehicles)
      const double depth_now = model.PenetrationAt(*state, k, es.p_W, es.yaw_rad);
      auto free_at = [&](const Eigen::Vector2d& q, double yaw) {
        const Eigen::Vector3d q3(q.x(), q.y(), model.TerrainHeight_m(q.x(), q.y()));
        const double depth_new = model.PenetrationAt(*state, k, q3, yaw);
        // Free, or at least escaping an overlap it was already in.
        return depth_new <= opt.penetration_tolerance_m || depth_new < depth_now - 1e-4;
      };
      if (IsPerson(em.kind) || following) {
        // People walk straight at the target; blocked, they try turned directions.
        if (dist < 1e-9) {
          arrived = to_waypoint;
        } else {
          const double len = std::min(speed * h, dist);
          const Eigen::Vector2d dir = to / dist;
          static const double kTurns_deg[] = {0, 35, -35, 70, -70, 105, -105};
          for (double turn : kTurns_deg) {
            const double a = turn * M_PI / 180.0;
            const Eigen::Vector2d d(std::cos(a) * dir.x() - std::sin(a) * dir.y(),
                                    std::sin(a) * dir.x() + std::cos(a) * dir.y());
            const Eigen::Vector2d q = p + len * d;
            const double yaw = std::atan2(d.y(), d.x());
            if (free_at(q, yaw)) {
              p_new = q;
              yaw_new = yaw;
              moved = true;
              travelled = len;
              if (turn != 0) ++state->side_steps;
              arrived = to_waypoint && turn == 0 && len >= dist - 1e-9;
              break;
            }
          }
          if (!moved) ++state->holds;
        }
      } else {
        // Vehicles: curvature-limited steering (turn rate <= v / R_min) toward the waypoint;
        // straight ahead while the waypoint is inside the turning circle on the side it lies.
        const double R = em.min_turn_radius_m;
        const double bearing = std::atan2(to.y(), to.x());
        const double err = WrapAngle(bearing - es.yaw_rad);
        const double side = err >= 0 ? 1.0 : -1.0;
        const Eigen::Vector2d fwd(std::cos(es.yaw_rad), std::sin(es.yaw_rad));
        const Eigen::Vector2d centre = p + side * R * Eigen::Vector2d(-fwd.y(), fwd.x());
        const double len = std::min(speed * h, std::max(dist, 0.0));
        double dyaw = 0;
        if ((target - centre).norm() >= R * 0.999) {
          const double max_dyaw = len / R;
          dyaw = std::clamp(err, -max_dyaw, max_dyaw);
        }
        // Arc of length len with constant curvature dyaw/len (exact chord).
        const double yaw_mid = es.yaw_rad + 0.5 * dyaw;
        const double chord = std::abs(dyaw) > 1e-12 ? 2.0 * len / dyaw * std::sin(0.5 * dyaw) : len;
        const Eigen::Vector2d q = p + chord * Eigen::Vector2d(std::cos(yaw_mid), std::sin(yaw_mid));
        if (free_at(q, es.yaw_rad + dyaw)) {
          p_new = q;
          yaw_new = WrapAngle(es.yaw_rad + dyaw);
          moved = true;
          travelled = len;
          const double capture = std::max(1.0, 1.5 * len);
          const double rem = (target - q).norm();
          const double err_new = WrapAngle(bearing - yaw_new);
          arrived = to_waypoint && (rem < capture || (rem < R && std::abs(err_new) > M_PI / 2));
        } else {
          ++state->holds;
        }
      }

      if (moved) {
        const double d = travelled;
        es.speed_mps = d / h;
        es.distance_m += d;
        if (IsPerson(em.kind))
          es.gait_phase_rad = std::fmod(es.gait_phase_rad + 2 * M_PI * d / em.stride_m, 2 * M_PI);
        es.p_W = {p_new.x(), p_new.y(), model.TerrainHeight_m(p_new.x(), p_new.y())};
        es.yaw_rad = yaw_new;
      }
      model.SetEntityPose(k, es.p_W, es.yaw_rad);
      if (arrived) Arrive(em, &es, t1);
    }
    state->t_s = t1;
    ++state->steps;
  }
}

}  // namespace skytrack::sim::world
