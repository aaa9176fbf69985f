#include "tracker/tracker_file.h"

#include "core/error.h"
#include "core/yaml.h"

namespace skytrack::tracker {
namespace {

SourceLocation At(const std::string& file, const yaml::Node& node) {
  return {file, node.mark.line, node.mark.column};
}

}  // namespace

std::vector<OptionSetting> ParseTrackerFile(const std::string& text,
                                            const std::string& source_name) {
  yaml::ParseLimits limits;
  limits.file_kind = "tracker file";
  const std::optional<yaml::Node> doc = yaml::Parse(text, source_name, limits);
  std::vector<OptionSetting> settings;
  if (!doc || doc->IsNull()) return settings;
  if (!doc->IsMapping()) {
    throw InputError(At(source_name, *doc), "", yaml::Shown(*doc),
                     "a tracker file maps part names to their options (e.g. mht: {n_scan: 5})");
  }
  for (const yaml::Entry& part : doc->entries) {
    const std::string& part_name = part.key.scalar;
    if (!part.value.IsMapping()) {
      throw InputError(At(source_name, part.value), part_name, yaml::Shown(part.value),
                       "must be a mapping of option keys to values (e.g. n_scan: 5)");
    }
    for (const yaml::Entry& option : part.value.entries) {
      const std::string key = part_name + "." + option.key.scalar;
      if (!option.value.IsScalar()) {
        throw InputError(At(source_name, option.value), key, yaml::Shown(option.value),
                         "must be a single value");
      }
      settings.push_back({key, option.value.scalar, At(source_name, option.value)});
    }
  }
  return settings;
}

std::vector<OptionSetting> ReadTrackerFile(const std::string& path) {
  yaml::ParseLimits limits;
  std::string text;
  if (!yaml::ReadFileBounded(path, limits.max_bytes, &text))
    throw InputError(path, "cannot read the tracker file (missing, unreadable or a directory)");
  return ParseTrackerFile(text, path);
}

}  // namespace skytrack::tracker
