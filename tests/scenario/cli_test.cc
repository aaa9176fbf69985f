// skytrack validate: the resolved scenario on stdout and exit 0; bad input exit 2 with the
// FILE:LINE:COL message on stderr.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace {

namespace fs = std::filesystem;

struct Result {
  int exit_code = -1;
  std::string out, err;
};

std::string Slurp(const fs::path& p) {
  std::ifstream in(p);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

Result RunSkytrack(const std::string& args, const fs::path& dir) {
  const fs::path out = dir / "stdout.txt", err = dir / "stderr.txt";
  const std::string cmd = std::string("'") + SKYTRACK_BINARY + "' " + args + " >'" +
                          out.string() + "' 2>'" + err.string() + "'";
  const int status = std::system(cmd.c_str());
  Result r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = Slurp(out);
  r.err = Slurp(err);
  return r;
}

class ValidateCommand : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string tmpl = (fs::temp_directory_path() / "skytrack_validate_XXXXXX").string();
    dir_ = mkdtemp(tmpl.data());
    fs::create_directories(dir_ / "scenes");
    std::ofstream(dir_ / "scenes" / "person.gltf") << "{}";
    fs::create_directories(dir_ / "scenarios");
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path Write(const std::string& name, const std::string& text) {
    const fs::path p = dir_ / "scenarios" / name;
    std::ofstream(p) << text;
    return p;
  }
  fs::path dir_;
};

TEST_F(ValidateCommand, PrintsTheResolvedScenarioWhichValidatesToItself) {
  const fs::path in = Write("walk.yaml",
                            "origin: {latitude_deg: 51.5, longitude_deg: -1.25}\n"
                            "entities: [{id: a, waypoints: [{position_m: [0, 0]}]}]\n");
  const Result first = RunSkytrack("validate '" + in.string() + "'", dir_);
  ASSERT_EQ(first.exit_code, 0) << first.err;
  EXPECT_NE(first.out.find("name: \"walk\""), std::string::npos) << first.out;
  EXPECT_NE(first.out.find("assets_dir: \"" + (dir_ / "scenes").string() + "\""),
            std::string::npos)
      << first.out;
  // The printed scenario, saved anywhere, validates again to the same text.
  const fs::path again = dir_ / "walk.yaml";
  std::ofstream(again) << first.out;
  const Result second = RunSkytrack("validate '" + again.string() + "'", dir_);
  ASSERT_EQ(second.exit_code, 0) << second.err;
  EXPECT_EQ(second.out, first.out);
}

TEST_F(ValidateCommand, BadInputExitsTwoWithTheMessageOnStderr) {
  const fs::path in = Write("bad.yaml",
                            "origin: {latitude_deg: 51.5, longitude_deg: -1.25}\n"
                            "entities:\n"
                            "  - id: a\n"
                            "    appearance: {height_m: 3.5}\n"
                            "    waypoints: [{position_m: [0, 0]}]\n");
  const Result r = RunSkytrack("validate '" + in.string() + "'", dir_);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.out, "");
  EXPECT_EQ(r.err, in.string() +
                       ":4:28: error: entities[0].appearance.height_m: 3.5: must be in [1.0, 2.3]\n");
}

TEST_F(ValidateCommand, MissingFileExitsTwo) {
  const Result r = RunSkytrack("validate '" + (dir_ / "none.yaml").string() + "'", dir_);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.err, (dir_ / "none.yaml").string() + ": error: cannot open the scenario file\n");
}

TEST_F(ValidateCommand, HelpDescribesTheCommand) {
  const Result r = RunSkytrack("validate --help", dir_);
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_NE(r.out.find("resolved scenario"), std::string::npos) << r.out;
}

TEST_F(ValidateCommand, CommittedDefaultScenarioValidates) {
  const Result r =
      RunSkytrack(std::string("validate '") + SKYTRACK_SCENARIOS_DIR + "/three_walkers_field.yaml'", dir_);
  EXPECT_EQ(r.exit_code, 0) << r.err;
}

}  // namespace
