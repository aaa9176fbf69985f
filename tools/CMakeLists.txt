# tools: project programs that are not part of the skytrack command (asset generation, ...).
foreach(tool make-assets)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${tool}/CMakeLists.txt)
    add_subdirectory(${tool})
  endif()
endforeach()
