#pragma once
// Each subcommand of the skytrack command lives in its own file (cmd_<name>.cc) and registers
// itself here. A command's callback returns normally on success and throws InputError on bad
// input (main turns that into exit code 2) or any other exception for internal failure (exit 1).
#include <CLI/CLI.hpp>

namespace skytrack::app {

void AddValidateCommand(CLI::App& app);   // cmd_validate.cc (scenario)
void AddSimulateCommand(CLI::App& app);   // cmd_simulate.cc (sim)
void AddTrackCommand(CLI::App& app);      // cmd_track.cc    (tracker)
void AddEvalCommand(CLI::App& app);       // cmd_eval.cc     (eval)
void AddRunCommand(CLI::App& app);        // cmd_run.cc      (end to end)
void AddDatasetCommand(CLI::App& app);    // cmd_dataset.cc  (learn: training data)
void AddTrainCommand(CLI::App& app);      // cmd_train.cc    (learn: training)
void AddEvalReidCommand(CLI::App& app);   // cmd_eval_reid.cc (learn: re-identification scores)

// True when standard error is a terminal: long work shows progress only then.
bool ProgressWanted();

}  // namespace skytrack::app
