# sim/assets: mesh files through assimp (node hierarchy, meshes, materials), the model cache,
# articulated posing, the walk/run gait and the appearance mapping.
# Depends on core, scenario (Appearance), Eigen and assimp.
find_package(assimp REQUIRED)
add_library(skytrack_assets
  model.cc
  pose.cc
  gait.cc
  appearance.cc
)
target_include_directories(skytrack_assets PUBLIC ${SKYTRACK_ROOT})
target_link_libraries(skytrack_assets
  PUBLIC skytrack_core skytrack_scenario Eigen3::Eigen
  PRIVATE assimp::assimp skytrack_warnings)
