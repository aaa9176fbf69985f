# detect/: detectors that read the pixels (motion with the telemetry's camera motion removed, HOG
# people), and their score against the truth (docs/detectors.md).
find_library(OpenCV_video_LIBRARY opencv_video REQUIRED)
find_library(OpenCV_objdetect_LIBRARY opencv_objdetect REQUIRED)
add_library(skytrack_detect detect.cc)
target_include_directories(skytrack_detect PUBLIC ${SKYTRACK_ROOT})
target_link_libraries(skytrack_detect
  PUBLIC skytrack_core skytrack_opencv
  PRIVATE skytrack_geometry ${OpenCV_objdetect_LIBRARY} ${OpenCV_video_LIBRARY} skytrack_warnings)
