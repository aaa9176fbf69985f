#pragma once
// Running the skytrack command from a test: the binary is SKYTRACK_BINARY (set for every test
// by skytrack_add_test), stdout and stderr are captured through files in a scratch folder.
// Header-only; shared by the command tests of every component.
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace skytrack::testing {

struct CommandResult {
  int exit_code = -1;  // -1 when the command did not exit normally (a signal)
  std::string out, err;
};

// The whole file ("" when it cannot be read).
inline std::string Slurp(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// Runs `PREFIX'SKYTRACK_BINARY' ARGS` through the shell (ARGS are shell words, quoted by the
// caller where needed; PREFIX e.g. "ulimit -t 20; "), output into scratch_dir/stdout.txt and
// scratch_dir/stderr.txt.
inline CommandResult RunSkytrack(const std::string& args, const std::filesystem::path& scratch_dir,
                                 const std::string& prefix = "") {
  const std::filesystem::path out = scratch_dir / "stdout.txt", err = scratch_dir / "stderr.txt";
  const std::string cmd = prefix + "'" + SKYTRACK_BINARY + "' " + args + " >'" + out.string() +
                          "' 2>'" + err.string() + "'";
  const int status = std::system(cmd.c_str());
  CommandResult r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = Slurp(out);
  r.err = Slurp(err);
  return r;
}

}  // namespace skytrack::testing
