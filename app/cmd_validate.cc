// skytrack validate SCENARIO.yaml: parse and check a scenario, print it resolved.
#include <iostream>
#include <memory>
#include <string>

#include "app/commands.h"
#include "scenario/load.h"

namespace skytrack::app {

void AddValidateCommand(CLI::App& app) {
  auto path = std::make_shared<std::string>();
  CLI::App* cmd = app.add_subcommand(
      "validate",
      "Parse and check a scenario file (docs/scenarios.md); print the resolved scenario, every key "
      "with its default filled in, to stdout. Bad input: FILE:LINE:COL: error: <key>: <value>: "
      "<rule> on stderr and exit code 2.");
  cmd->add_option("scenario", *path, "scenario YAML file, e.g. scenarios/three_walkers_field.yaml")
      ->required();
  cmd->callback([path] {
    const scenario::Scenario s = scenario::LoadScenario(*path);
    std::cout << scenario::EmitScenario(s);
  });
}

}  // namespace skytrack::app
