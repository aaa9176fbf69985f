// Placeholder until the capability lands: registers no subcommand (so nothing claims to work).
#include "app/commands.h"

namespace skytrack::app {
void AddSimulateCommand(CLI::App&) {}
}  // namespace skytrack::app
