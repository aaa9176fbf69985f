// skytrack: the front door. Parses the command line and dispatches to a subcommand.
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <sstream>
#include <unistd.h>

#include "app/commands.h"
#include "core/error.h"
#include "core/file_io.h"
#include "tracker/learned/learned_parts.h"

#ifndef SKYTRACK_VERSION
#define SKYTRACK_VERSION "unknown"
#endif

namespace skytrack::app {
bool ProgressWanted() { return isatty(fileno(stderr)) != 0; }

CLI::Validator IntegerIn(long long lo, long long hi) {
  const std::string rule = "must be an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
  return CLI::Validator(
      [lo, hi, rule](std::string& in) -> std::string {
        errno = 0;
        char* end = nullptr;
        const long long v = std::strtoll(in.c_str(), &end, 10);
        if (in.empty() || end != in.c_str() + in.size() || errno == ERANGE || v < lo || v > hi)
          return in + ": " + rule;
        return "";
      },
      "INT in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
}

CLI::Validator NumberIn(double lo, double hi) {
  std::ostringstream r;
  r << "[" << lo << ", " << hi << "]";
  const std::string range = r.str();
  return CLI::Validator(
      [lo, hi, range](std::string& in) -> std::string {
        char* end = nullptr;
        const double v = std::strtod(in.c_str(), &end);
        if (in.empty() || end != in.c_str() + in.size() || !std::isfinite(v) || v < lo || v > hi)
          return in + ": must be a number in " + range;
        return "";
      },
      "NUMBER in " + range);
}
}  // namespace skytrack::app

int main(int argc, char** argv) {
  using namespace skytrack;
  tracker::learned::RegisterLearnedParts();  // the learned parts and their configurations
  CLI::App app{"skytrack: simulation-in-the-loop test bed for multi-object tracking from a "
               "fixed-wing UAS with a gimbaled camera"};
  app.set_version_flag("--version", std::string("skytrack ") + SKYTRACK_VERSION);
  app.require_subcommand(1);
  app::AddValidateCommand(app);
  app::AddSimulateCommand(app);
  app::AddTrackCommand(app);
  app::AddTrackersCommand(app);
  app::AddEvalCommand(app);
  app::AddRunCommand(app);
  app::AddSweepCommand(app);
  app::AddDatasetCommand(app);
  app::AddTrainCommand(app);
  app::AddEvalReidCommand(app);
  app::AddCalibrateReacquireCommand(app);
  app::AddCalibrateFuserCommand(app);
  app::AddEvalDeepEkfCommand(app);
  app::AddReportCommand(app);
  app::AddMediaCommands(app);
  app::AddDetectCommand(app);
  try {
    app.parse(argc, argv);
    // A command's table or rows on stdout that could not be written are lost output.
    CheckStreamWritten(std::cout, "stdout");  // the one name, as `track -` says it
  } catch (const CLI::RuntimeError& e) {
    // A command's own failure with a chosen exit code (e.g. a scenario regression).
    std::cerr << e.what() << '\n';
    return e.get_exit_code();
  } catch (const CLI::ParseError& e) {
    int rc = app.exit(e);
    return rc == 0 ? kExitOk : kExitBadInput;
  } catch (const InputError& e) {
    std::cerr << e.what() << '\n';
    return kExitBadInput;
  } catch (const std::exception& e) {
    std::cerr << "skytrack: internal error: " << e.what() << '\n';
    return kExitInternal;
  }
  return kExitOk;
}
