# sim/world: Bullet world (terrain, occluders, scripted kinematic entities). Depends on scenario/,
# Eigen and Bullet only.
find_package(Bullet REQUIRED CONFIG PATHS /usr/lib/x86_64-linux-gnu/cmake/bullet)
add_library(skytrack_world
  terrain.cc
  world.cc
)
target_include_directories(skytrack_world SYSTEM PUBLIC ${BULLET_ROOT_DIR}/${BULLET_INCLUDE_DIR})
target_link_libraries(skytrack_world PUBLIC skytrack_scenario Eigen3::Eigen
  BulletCollision LinearMath PRIVATE skytrack_warnings)
