#include "app/tracker_setup.h"

#include <filesystem>

#include "core/error.h"
#include "tracker/tracker_file.h"

namespace skytrack::app {

void AddTrackerSetupOptions(CLI::App* cmd, TrackerSetupArgs* args, const std::string& what) {
  cmd->add_option("--tracker-file", args->tracker_file,
                  "YAML file of part options (PART: {KEY: VALUE}), applied before --set; " + what);
  cmd->add_option("--set", args->set,
                  "PART.KEY=VALUE: set a part's option, e.g. mht.n_scan=5 or "
                  "fuser.visual_weight=0.3 (repeatable; a later one wins; " + what +
                  "; every part and option: docs/trackers.md)")
      ->allow_extra_args(false);
  cmd->add_option("--models", args->models,
                  "models directory: relative model files of learned parts resolve here "
                  "(default " + tracker::DefaultModelsDir() + ")");
}

tracker::TrackerSetup ToTrackerSetup(const TrackerSetupArgs& args) {
  tracker::TrackerSetup setup;
  if (!args.tracker_file.empty()) setup.settings = tracker::ReadTrackerFile(args.tracker_file);
  for (const std::string& text : args.set)
    setup.settings.push_back(tracker::ParseOptionSetting(text, SourceLocation{"--set", 0, 0}));
  if (!args.models.empty()) {
    std::error_code ec;
    if (!std::filesystem::is_directory(args.models, ec))
      throw InputError(SourceLocation{"--models", 0, 0}, "", args.models, "not a directory");
    setup.models_dir = args.models;
  }
  return setup;
}

}  // namespace skytrack::app
