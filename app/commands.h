#pragma once
// Each subcommand of the skytrack command lives in its own file (cmd_<name>.cc) and registers
// itself here. A command's callback returns normally on success and throws InputError on bad
// input (main turns that into exit code 2) or any other exception for internal failure (exit 1).
#include <string>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

namespace skytrack::app {

void AddValidateCommand(CLI::App& app);   // cmd_validate.cc (scenario)
void AddSimulateCommand(CLI::App& app);   // cmd_simulate.cc (sim)
void AddTrackCommand(CLI::App& app);      // cmd_track.cc    (tracker)
void AddTrackersCommand(CLI::App& app);   // cmd_trackers.cc (tracker configurations, options)
void AddEvalCommand(CLI::App& app);       // cmd_eval.cc     (eval)
void AddRunCommand(CLI::App& app);        // cmd_run.cc      (end to end)
void AddSweepCommand(CLI::App& app);      // cmd_sweep.cc    (families: sweep, sweep-task, sweep-merge)
void AddDatasetCommand(CLI::App& app);    // cmd_dataset.cc  (learn: training data)
void AddTrainCommand(CLI::App& app);      // cmd_train.cc    (learn: training)
void AddEvalReidCommand(CLI::App& app);   // cmd_eval_reid.cc (learn: re-identification scores)
void AddTrainDeepEkfSubcommand(CLI::App& train);  // cmd_deepekf.cc (learn: train deepekf)
void AddEvalDeepEkfCommand(CLI::App& app);         // cmd_deepekf.cc (learn: eval-deepekf)
void AddReportCommand(CLI::App& app);     // cmd_report.cc   (report: the HTML page)
void AddCalibrateReacquireCommand(CLI::App& app);
void AddCalibrateFuserCommand(CLI::App& app);
void AddMediaCommands(CLI::App& app);
void AddDetectCommand(CLI::App& app);      // cmd_detect.cc   (detect: detectors that read the pixels)      // cmd_media.cc    (media: export, import; STANAG 4609)  // cmd_calibrate_reacquire.cc (learn: re-acquisition)

// A dataset's DIR/manifest.json as a model card records it: its path and its format, options and
// summary (null without a manifest; InputError when it is not JSON). cmd_train.cc.
nlohmann::json ReadDatasetManifest(const std::string& data_dir);
// The `skytrack dataset tracklets` command that remakes a tracklet dataset, from the options
// its manifest (as ReadDatasetManifest gives it) records; "" without them. cmd_train.cc.
std::string TrackletDatasetCommand(const std::string& data_dir, const nlohmann::json& manifest);

// True when standard error is a terminal: long work shows progress only then.
bool ProgressWanted();

// Validators for numeric options with a readable rule; CLI11 then prints
//   --frames: 0: must be an integer in [1, 1000000]
// and the command exits 2. IntegerIn accepts decimal integers only (no "1e3", no "5.0").
CLI::Validator IntegerIn(long long lo, long long hi);
CLI::Validator NumberIn(double lo, double hi);

}  // namespace skytrack::app
