#pragma once
// The tracker options shared by `skytrack track` and `skytrack run`:
//   --tracker-file FILE    (the same settings as YAML, tracker/tracker_file.h; applied first)
//   --set PART.KEY=VALUE   (repeatable, applied after the file; docs/trackers.md lists every option)
//   --models DIR           (where relative model files of learned parts resolve)
#include <memory>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "tracker/configurations.h"

namespace skytrack::app {

struct TrackerSetupArgs {
  std::string tracker_file;
  std::vector<std::string> set;
  std::string models;
};

// Adds --set and --models to `cmd`; `what` says in the help how settings apply.
void AddTrackerSetupOptions(CLI::App* cmd, TrackerSetupArgs* args, const std::string& what);
// The setup for the tracker library: the tracker file's settings, then --set's (a later one
// wins). A bad tracker file, bad --set text or a --models that is not a directory throws
// InputError.
tracker::TrackerSetup ToTrackerSetup(const TrackerSetupArgs& args);

}  // namespace skytrack::app
