#pragma once
// Tracker option files (`skytrack track --tracker-file FILE`, also `run`): the same PART.KEY =
// VALUE settings as `--set`, written as YAML and read with the strict reader of core/yaml.h, so
// every error names FILE:LINE:COL, the option, the value and the rule:
//
//   # my-mht.yaml: a longer decision window, less weight on appearance
//   mht:
//     n_scan: 5
//     max_leaves_per_tree: 40
//   fuser:
//     visual_weight: 0.3
//
// The top level maps part names to mappings of option keys to scalar values. What an option
// accepts (type, range) is checked where the setting is applied (options.h), at the value's
// place in the file. docs/trackers.md lists every part and option.
#include <string>
#include <vector>

#include "tracker/options.h"

namespace skytrack::tracker {

// The settings of the file at `path`, in file order. Throws InputError for a file that cannot be
// read, malformed YAML, a top level or part that is not a mapping, or a value that is not a
// scalar. An empty file (or only comments) holds no settings.
std::vector<OptionSetting> ReadTrackerFile(const std::string& path);

// The same from text (`source_name` stands for the file in messages).
std::vector<OptionSetting> ParseTrackerFile(const std::string& text, const std::string& source_name);

}  // namespace skytrack::tracker
