// skytrack: the front door. Parses the command line and dispatches to a subcommand.
#include <cstdio>
#include <iostream>
#include <unistd.h>

#include "app/commands.h"
#include "core/error.h"

#ifndef SKYTRACK_VERSION
#define SKYTRACK_VERSION "unknown"
#endif

namespace skytrack::app {
bool ProgressWanted() { return isatty(fileno(stderr)) != 0; }
}  // namespace skytrack::app

int main(int argc, char** argv) {
  using namespace skytrack;
  CLI::App app{"skytrack: simulation-in-the-loop test bed for multi-object tracking from a "
               "fixed-wing UAS with a gimbaled camera"};
  app.set_version_flag("--version", std::string("skytrack ") + SKYTRACK_VERSION);
  app.require_subcommand(1);
  app::AddValidateCommand(app);
  app::AddSimulateCommand(app);
  app::AddTrackCommand(app);
  app::AddEvalCommand(app);
  app::AddRunCommand(app);
  app::AddDatasetCommand(app);
  app::AddTrainCommand(app);
  app::AddEvalReidCommand(app);
  try {
    app.parse(argc, argv);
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
