#pragma once
// Writes small MOTChallenge sequence directories for the tracker tests.
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "core/mot_io.h"
#include "core/types.h"

namespace skytrack::tracker::testing {

// A fresh, empty folder under the test temp dir, named after the running test.
inline std::filesystem::path FreshDir(const std::string& tag = "") {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  std::filesystem::path dir = std::filesystem::path(::testing::TempDir()) /
                              (std::string("skytrack_tracker_") + info->test_suite_name() + "_" +
                               info->name() + tag);
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

inline void WriteText(const std::filesystem::path& p, const std::string& text) {
  std::filesystem::create_directories(p.parent_path());
  std::ofstream(p) << text;
}

// seqinfo.ini + det/det.txt from detections.
inline std::filesystem::path WriteSequence(const std::filesystem::path& dir, int length,
                                           const std::vector<Detection>& dets, int w = 640,
                                           int h = 480, double fps = 30) {
  std::filesystem::create_directories(dir);
  SequenceInfo info;
  info.name = "test";
  info.frame_rate_hz = fps;
  info.length_frames = length;
  info.image_width_px = w;
  info.image_height_px = h;
  info.image_ext = ".png";
  WriteSequenceInfo((dir / "seqinfo.ini").string(), info);
  std::filesystem::create_directories(dir / "det");
  WriteDetections((dir / "det" / "det.txt").string(), dets);
  return dir;
}

inline Detection Det(int frame, double x, double y, double w = 20, double h = 40) {
  Detection d;
  d.frame = frame;
  d.box = {x, y, w, h};
  d.score = 0.9;
  d.class_id = 1;
  return d;
}

}  // namespace skytrack::tracker::testing
