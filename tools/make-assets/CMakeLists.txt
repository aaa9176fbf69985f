# make-assets: writes the glTF 2.0 meshes of scenes/ (person, car, truck, tree, building, wall).
add_executable(make-assets make_assets.cc gltf_writer.cc primitives.cc)
target_include_directories(make-assets PRIVATE ${SKYTRACK_ROOT})
target_link_libraries(make-assets PRIVATE nlohmann_json::nlohmann_json skytrack_warnings)
set_target_properties(make-assets PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
