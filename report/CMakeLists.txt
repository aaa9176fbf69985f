# report: `skytrack report`, one self-contained HTML page of a run or sweep folder (inline CSS,
# SVG charts, the overlay frames as JPEG data URIs). Depends on core, nlohmann_json and OpenCV
# (imgproc, imgcodecs: drawing boxes, decoding and encoding frames); reads the folders' files.
add_library(skytrack_report html.cc overlay.cc report.cc)
target_include_directories(skytrack_report PUBLIC ${SKYTRACK_ROOT})
target_link_libraries(skytrack_report
  PUBLIC skytrack_core nlohmann_json::nlohmann_json
  PRIVATE skytrack_opencv skytrack_warnings)
