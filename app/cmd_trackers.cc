// skytrack trackers: every tracker configuration and every part option (docs/trackers.md).
#include <iostream>

#include "app/commands.h"
#include "tracker/configurations.h"

namespace skytrack::app {

void AddTrackersCommand(CLI::App& app) {
  CLI::App* cmd = app.add_subcommand(
      "trackers", "List the tracker configurations (associator x kinematic x visual parts) and "
                  "every part option (type, default, range) that --set PART.KEY=VALUE accepts");
  cmd->callback([] { std::cout << tracker::TrackersMarkdown(); });
}

}  // namespace skytrack::app
