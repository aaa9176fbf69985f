// Writing files whole or not at all, checked streams, and inputs that are folders.
#include "core/file_io.h"

#include <filesystem>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>

#include "core/error.h"
#include "tests/common/error_of.h"

namespace skytrack {
namespace {
namespace fs = std::filesystem;

fs::path Fresh(const std::string& name) {
  const fs::path p = fs::path(::testing::TempDir()) / ("skytrack_core_file_io_" + name);
  fs::remove_all(p);
  fs::create_directories(p);
  return p;
}

std::string Slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

using skytrack::testing::ErrorOf;

TEST(WriteFileAtomically, WritesAndReplacesTheWholeFileLeavingNoTemporary) {
  const fs::path dir = Fresh("replace");
  const fs::path f = dir / "gt.txt";
  WriteFileAtomically(f.string(), "old\n");
  WriteFileAtomically(f.string(), "new content\n");
  EXPECT_EQ(Slurp(f), "new content\n");
  int entries = 0;
  for (const auto& e : fs::directory_iterator(dir)) {
    ++entries;
    EXPECT_EQ(e.path().filename(), "gt.txt");
  }
  EXPECT_EQ(entries, 1);
}

TEST(WriteFileAtomically, AFullDeviceIsAnErrorNamingTheFile) {
  if (!fs::exists("/dev/full")) GTEST_SKIP() << "no /dev/full";
  EXPECT_EQ(ErrorOf([] { WriteFileAtomically("/dev/full", "rows\n"); }),
            "/dev/full: error: cannot write: No space left on device");
  EXPECT_TRUE(fs::is_character_file("/dev/full")) << "a device is written in place, never replaced";
}

TEST(WriteFileAtomically, AFolderOrAMissingParentIsAnErrorAndTheOldFileStays) {
  const fs::path dir = Fresh("errors");
  fs::create_directories(dir / "sub");
  EXPECT_EQ(ErrorOf([&] { WriteFileAtomically((dir / "sub").string(), "x"); }),
            (dir / "sub").string() + ": error: cannot write: is a directory");
  const std::string missing = (dir / "nope" / "f.txt").string();
  EXPECT_NE(ErrorOf([&] { WriteFileAtomically(missing, "x"); }).find("does not exist"),
            std::string::npos);
  EXPECT_FALSE(fs::exists(dir / "nope"));
}

TEST(CheckStreamWritten, AFailedStreamIsAnErrorNamingIt) {
  std::ostringstream ok;
  ok << "fine";
  EXPECT_EQ(ErrorOf([&] { CheckStreamWritten(ok, "stdout"); }), "");
  std::ostringstream bad;
  bad.setstate(std::ios::badbit);
  EXPECT_NE(ErrorOf([&] { CheckStreamWritten(bad, "stdout"); }).find("stdout: error: cannot write"),
            std::string::npos);
}

TEST(CheckReadableFile, AFolderIsRefusedByName) {
  const fs::path dir = Fresh("readable");
  EXPECT_EQ(ErrorOf([&] { CheckReadableFile(dir.string()); }),
            dir.string() + ": error: cannot read: is a directory (expected a file)");
  EXPECT_EQ(ErrorOf([&] { CheckReadableFile((dir / "none").string()); }),
            (dir / "none").string() + ": error: cannot open file for reading");
}

}  // namespace
}  // namespace skytrack
