// Placeholder until the capability lands: registers no subcommand (so nothing claims to work).
#include "app/commands.h"

namespace skytrack::app {
void AddEvalCommand(CLI::App&) {}
}  // namespace skytrack::app
