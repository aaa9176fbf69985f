# media/: STANAG 4609 transport streams (H.264 video + synchronous MISB ST 0601 KLV) written
# from and read into sequence directories, through the FFmpeg libraries (docs/stanag4609.md).
add_library(skytrack_media stanag4609.cc)
target_include_directories(skytrack_media PUBLIC ${SKYTRACK_ROOT})
target_link_libraries(skytrack_media
  PUBLIC skytrack_core
  PRIVATE skytrack_geometry skytrack_opencv PkgConfig::FFMPEG skytrack_warnings)
