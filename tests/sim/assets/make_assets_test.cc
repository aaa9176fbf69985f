// tools/make-assets is deterministic and the committed scenes/ files are its output.
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <sys/wait.h>

#include <gtest/gtest.h>

namespace {

std::string Slurp(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::ostringstream s;
  s << f.rdbuf();
  return s.str();
}

TEST(MakeAssets, CommittedScenesAreExactlyTheToolsOutput) {
  const std::string out = ::testing::TempDir() + "/make_assets_out";
  std::filesystem::create_directories(out);
  const std::string cmd = std::string(MAKE_ASSETS_BINARY) + " --out " + out + " > /dev/null";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  for (const char* name : {"person.gltf", "car.gltf", "truck.gltf", "tree.gltf", "building.gltf", "wall.gltf"}) {
    const std::string made = Slurp(out + "/" + name);
    ASSERT_FALSE(made.empty()) << name;
    EXPECT_TRUE(made == Slurp(std::string(SKYTRACK_SCENES_DIR) + "/" + name))
        << name << " differs from scenes/: run make-assets --out scenes and commit";
  }
  std::filesystem::remove_all(out);
}

TEST(MakeAssets, BadArgumentsExitWithCode2) {
  const std::string cmd = std::string(MAKE_ASSETS_BINARY) + " --bogus 2> /dev/null";
  const int status = std::system(cmd.c_str());
  EXPECT_EQ(WEXITSTATUS(status), 2);
}

}  // namespace
