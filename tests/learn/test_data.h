#pragma once
// A tiny simulated re-identification dataset for the learn tests (a few seconds to make).
#include <filesystem>
#include <string>
#include <unistd.h>

#include <gtest/gtest.h>

#include "learn/reid_dataset.h"

namespace skytrack::learn::testing {

inline ReidDatasetOptions TinyOptions(const std::string& out_dir) {
  ReidDatasetOptions o;
  o.out_dir = out_dir;
  o.assets_dir = SKYTRACK_SCENES_DIR;
  o.identities = 16;
  o.group_size = 4;
  o.cameras = 2;
  o.frames = 6;
  o.chips_per_camera = 3;
  o.width_px = 320;
  o.height_px = 240;
  o.lookalike_fraction = 0.25;
  return o;
}

// A fresh folder under the test temp dir, unique per process and name.
inline std::string FreshDir(const std::string& name) {
  const std::filesystem::path p = std::filesystem::path(::testing::TempDir()) /
                                  ("skytrack_learn_" + name + "_" + std::to_string(getpid()));
  std::filesystem::remove_all(p);
  std::filesystem::create_directories(p);
  return p.string();
}

}  // namespace skytrack::learn::testing
