# sim/world: Bullet world (terrain, occluders, scripted kinematic entities). Depends on scenario/,
# Eigen and Bullet only.
find_package(Bullet REQUIRED CONFIG PATHS /usr/lib/x86_64-linux-gnu/cmake/bullet)
# The terrain heights alone (terrain.h: no Bullet), also used by sim/flight's aim keyframes.
add_library(skytrack_terrain terrain.cc)
target_include_directories(skytrack_terrain PUBLIC ${SKYTRACK_ROOT})
target_link_libraries(skytrack_terrain PRIVATE skytrack_warnings)
add_library(skytrack_world
  world.cc
)
target_include_directories(skytrack_world SYSTEM PUBLIC ${BULLET_ROOT_DIR}/${BULLET_INCLUDE_DIR})
target_link_libraries(skytrack_world PUBLIC skytrack_terrain skytrack_scenario Eigen3::Eigen
  BulletCollision LinearMath PRIVATE skytrack_warnings)
