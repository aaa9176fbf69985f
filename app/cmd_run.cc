// Placeholder until the capability lands: registers no subcommand (so nothing claims to work).
#include "app/commands.h"

namespace skytrack::app {
void AddRunCommand(CLI::App&) {}
}  // namespace skytrack::app
