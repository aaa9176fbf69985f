// Reading scenario YAML into the typed structs: keys, types and presence (ranges and consistency
// are validate.cc's). Strict: unknown and duplicate keys, wrong types and missing required keys
// are errors that name the file, line, column and key path.
#include <algorithm>
#include <cerrno>
#include <climits>
#include <cmath>
#include <cstdlib>
#include <deque>
#include <filesystem>
#include <optional>
#include <string>
#include <type_traits>
#include <vector>

#include "core/error.h"
#include "core/yaml.h"
#include "scenario/internal.h"
#include "scenario/load.h"
#include "scenario/schema.h"

namespace skytrack::scenario {
namespace {

using schema::Need;
using schema::Rule;

// A plain (unquoted) scalar that reads as a decimal number: [+-]digits[.digits][e[+-]digits].
bool LooksLikeNumber(const std::string& s) {
  size_t i = 0, n = s.size();
  if (i < n && (s[i] == '+' || s[i] == '-')) ++i;
  size_t digits = 0;
  while (i < n && std::isdigit(static_cast<unsigned char>(s[i]))) ++i, ++digits;
  if (i < n && s[i] == '.') {
    ++i;
    while (i < n && std::isdigit(static_cast<unsigned char>(s[i]))) ++i, ++digits;
  }
  if (digits == 0) return false;
  if (i < n && (s[i] == 'e' || s[i] == 'E')) {
    ++i;
    if (i < n && (s[i] == '+' || s[i] == '-')) ++i;
    size_t exp_digits = 0;
    while (i < n && std::isdigit(static_cast<unsigned char>(s[i]))) ++i, ++exp_digits;
    if (exp_digits == 0) return false;
  }
  return i == n;
}

bool LooksLikeInteger(const std::string& s) {
  size_t i = (!s.empty() && (s[0] == '+' || s[0] == '-')) ? 1 : 0;
  if (i == s.size()) return false;
  for (; i < s.size(); ++i)
    if (!std::isdigit(static_cast<unsigned char>(s[i]))) return false;
  return true;
}

using yaml::Node;
using yaml::Shown;

using internal::IsOptional;
using internal::IsStdArray;
using internal::IsVector;

// Walks schema::Serialize over YAML maps, filling the struct and recording where each value was.
class Reader final {
 public:
  Reader(std::string file, internal::MarkMap* marks) : file_(std::move(file)), marks_(marks) {}

  void ReadTop(const Node& root, Scenario* s) {
    if (!root.IsMapping())
      Fail(root, "", Shown(root), "the top level of a scenario must be a map of keys");
    Note(root, "");
    ReadStruct(root, "", *s);
  }

  // Called by schema::Serialize for each key of the map being read.
  template <class T>
  void Field(const char* key, T& value, const Rule& = schema::Any(),
             Need need = Need::kOptional) {
    Frame& f = frames_.back();
    f.known.push_back(key);
    const std::string path = schema::Child(f.path, key);
    for (size_t i = 0; i < f.node->entries.size(); ++i) {
      if (f.node->entries[i].key.scalar != key) continue;
      f.used[i] = true;
      ReadValue(f.node->entries[i].value, path, value);
      return;
    }
    if (need == Need::kRequired) Fail(*f.node, path, "", "missing required key");
  }

 private:
  struct Frame {
    std::string path;
    const Node* node = nullptr;  // a mapping; its keys are scalars and distinct (core/yaml.h)
    std::vector<bool> used;
    std::vector<std::string> known;
  };

  [[noreturn]] void Fail(const Node& at, const std::string& path, const std::string& value,
                         const std::string& rule) const {
    throw InputError(SourceLocation{file_, at.mark.line, at.mark.column}, path, value, rule);
  }

  void Note(const Node& n, const std::string& path) {
    if (n.mark.line > 0) (*marks_)[path] = {n.mark.line, n.mark.column};
  }

  // A map: read the known keys, reject the rest (the YAML reader already refused non-scalar and
  // duplicate keys).
  template <class T>
  void ReadStruct(const Node& n, const std::string& path, T& value) {
    if (!n.IsMapping()) Fail(n, path, Shown(n), "must be a map of keys");
    Frame f;
    f.path = path;
    f.node = &n;
    f.used.assign(n.entries.size(), false);
    frames_.push_back(std::move(f));
    schema::Serialize(*this, value);
    Frame done = std::move(frames_.back());
    frames_.pop_back();
    for (size_t i = 0; i < n.entries.size(); ++i) {
      if (done.used[i]) continue;
      std::string known;
      for (const auto& k : done.known) known += (known.empty() ? "" : ", ") + k;
      const yaml::Entry& e = n.entries[i];
      Fail(e.key, schema::Child(path, e.key.scalar.c_str()), Shown(e.value),
           "unknown key (known keys here: " + known + ")");
    }
  }

  void Read(const Node& n, const std::string& path, double& v) {
    if (!n.IsPlainScalar() || !LooksLikeNumber(n.scalar))
      Fail(n, path, Shown(n), "must be a number");
    errno = 0;
    v = std::strtod(n.scalar.c_str(), nullptr);
    if (errno == ERANGE && std::abs(v) > 1) Fail(n, path, Shown(n), "must be a finite number");
  }

  void Read(const Node& n, const std::string& path, int& v) {
    if (!n.IsPlainScalar() || !LooksLikeInteger(n.scalar))
      Fail(n, path, Shown(n), "must be an integer");
    errno = 0;
    const long long x = std::strtoll(n.scalar.c_str(), nullptr, 10);
    if (errno == ERANGE || x < INT_MIN || x > INT_MAX)
      Fail(n, path, Shown(n), "must be an integer in [-2147483648, 2147483647]");
    v = static_cast<int>(x);
  }

  void Read(const Node& n, const std::string& path, uint64_t& v) {
    if (!n.IsPlainScalar() || !LooksLikeInteger(n.scalar) || n.scalar[0] == '-')
      Fail(n, path, Shown(n), "must be a non-negative integer");
    errno = 0;
    const unsigned long long x = std::strtoull(n.scalar.c_str(), nullptr, 10);
    if (errno == ERANGE) Fail(n, path, Shown(n), "must be an integer in [0, 18446744073709551615]");
    v = static_cast<uint64_t>(x);
  }

  void Read(const Node& n, const std::string& path, bool& v) {
    const std::string s = n.IsPlainScalar() ? n.scalar : "";
    if (s == "true" || s == "True" || s == "TRUE") {
      v = true;
    } else if (s == "false" || s == "False" || s == "FALSE") {
      v = false;
    } else {
      Fail(n, path, Shown(n), "must be true or false");
    }
  }

  void Read(const Node& n, const std::string& path, std::string& v) {
    if (!n.IsScalar()) Fail(n, path, Shown(n), "must be a string");
    v = n.scalar;
  }

  // Dispatch on the value's type: enums, optionals, lists, fixed-size vectors, nested maps,
  // scalars.
  template <class T>
  void ReadValue(const Node& n, const std::string& path, T& v) {
    Note(n, path);
    if constexpr (std::is_enum_v<T>) {
      ReadEnum(n, path, v);
    } else if constexpr (IsOptional<T>::value) {
      if (n.IsNull()) {
        v.reset();
        return;
      }
      typename T::value_type x{};
      ReadValue(n, path, x);
      v = std::move(x);
    } else if constexpr (IsVector<T>::value) {
      if (!n.IsSequence()) Fail(n, path, Shown(n), "must be a list");
      v.clear();
      for (size_t i = 0; i < n.items.size(); ++i) {
        typename T::value_type x{};
        ReadValue(n.items[i], schema::Index(path, i), x);
        v.push_back(std::move(x));
      }
    } else if constexpr (IsStdArray<T>::value) {
      const size_t count = std::tuple_size<T>::value;
      if (!n.IsSequence() || n.items.size() != count)
        Fail(n, path, Shown(n), "must be a list of " + std::to_string(count) + " numbers");
      for (size_t i = 0; i < count; ++i) ReadValue(n.items[i], schema::Index(path, i), v[i]);
    } else if constexpr (std::is_class_v<T> && !std::is_same_v<T, std::string>) {
      ReadStruct(n, path, v);
    } else {
      Read(n, path, v);
    }
  }

  template <class E>
  void ReadEnum(const Node& n, const std::string& path, E& v) {
    if (n.IsScalar()) {
      for (const auto& [value, name] : schema::EnumTable<E>()) {
        if (n.scalar == name) {
          v = value;
          return;
        }
      }
    }
    Fail(n, path, Shown(n), "must be one of: " + schema::EnumNameList<E>());
  }

  std::string file_;
  internal::MarkMap* marks_;
  std::deque<Frame> frames_;  // a deque: references to frames stay valid while nested maps push
};

std::string Stem(const std::string& source_name) {
  return std::filesystem::path(source_name).stem().string();
}

}  // namespace

namespace internal {

void Resolve(Scenario* s, const std::string& source_name, const std::string& base_dir,
             bool assets_dir_given) {
  if (s->name.empty()) s->name = Stem(source_name);
  for (EntitySpec& e : s->entities) {
    if (e.speed_mps == 0) e.speed_mps = DefaultSpeed(e.kind);
    if (e.mesh.empty()) e.mesh = DefaultMesh(e.kind);
  }
  for (OccluderSpec& o : s->occluders)
    if (o.mesh.empty()) o.mesh = DefaultMesh(o.kind);
  // An angle keyframe's missing angles; an aim keyframe stays without (validate.cc refuses both).
  for (GimbalKeyframe& k : s->gimbal.script) {
    if (k.aim_m) continue;
    if (!k.pan_deg) k.pan_deg = kKeyframePanDeg;
    if (!k.tilt_deg) k.tilt_deg = kKeyframeTiltDeg;
  }
  // assets_dir becomes absolute so the resolved scenario works from any folder.
  namespace fs = std::filesystem;
  fs::path dir(s->assets_dir.empty() ? "." : s->assets_dir);
  if (dir.is_relative()) dir = fs::absolute(fs::path(base_dir.empty() ? "." : base_dir)) / dir;
  if (!assets_dir_given) {
    std::error_code ec;
    if (!fs::is_directory(dir, ec))
      if (const std::optional<std::string> project = ProjectScenesDir()) dir = *project;
  }
  std::string normal = dir.lexically_normal().string();
  while (normal.size() > 1 && normal.back() == '/') normal.pop_back();
  s->assets_dir = normal;
}

std::optional<std::string> ProjectScenesDir() {
  std::vector<std::string> candidates;
  if (const char* env = std::getenv("SKYTRACK_SCENES_DIR"); env && *env) candidates.push_back(env);
#ifdef SKYTRACK_SOURCE_SCENES_DIR
  candidates.push_back(SKYTRACK_SOURCE_SCENES_DIR);
#endif
#ifdef SKYTRACK_INSTALLED_SCENES_DIR
  candidates.push_back(SKYTRACK_INSTALLED_SCENES_DIR);
#endif
  for (const std::string& c : candidates) {
    std::error_code ec;
    const std::filesystem::path p = std::filesystem::absolute(c, ec);
    if (!ec && std::filesystem::is_directory(p, ec)) return p.string();
  }
  return std::nullopt;
}

}  // namespace internal

namespace {

// The reader's limits: 1 MiB of text, 64 levels (a scenario needs 5).
yaml::ParseLimits ScenarioLimits() {
  yaml::ParseLimits limits;
  limits.file_kind = "scenario file";
  return limits;
}

}  // namespace

Scenario ParseScenario(const std::string& yaml_text, const std::string& source_name,
                       const std::string& base_dir) {
  const std::optional<Node> root = yaml::Parse(yaml_text, source_name, ScenarioLimits());
  if (!root)
    throw InputError(SourceLocation{source_name, 1, 1}, "", "",
                     "the file is empty; a scenario needs at least origin and entities");
  Scenario s;
  internal::MarkMap marks;
  Reader reader(source_name, &marks);
  reader.ReadTop(*root, &s);
  s.source_file = source_name;
  internal::Resolve(&s, source_name, base_dir, marks.count("assets_dir") > 0);
  internal::Validate(s, source_name, marks);
  return s;
}

Scenario LoadScenario(const std::string& path) {
  std::string text;
  if (!yaml::ReadFileBounded(path, ScenarioLimits().max_bytes, &text))
    throw InputError(path, "cannot open the scenario file");
  const std::filesystem::path parent = std::filesystem::path(path).parent_path();
  return ParseScenario(text, path, parent.empty() ? "." : parent.string());
}

void ValidateScenario(const Scenario& scenario) {
  internal::Validate(scenario, scenario.source_file, internal::MarkMap{});
}

std::string ResolveAssetPath(const Scenario& s, const std::string& mesh) {
  namespace fs = std::filesystem;
  fs::path m(mesh);
  if (m.is_absolute()) return m.lexically_normal().string();
  fs::path dir(s.assets_dir.empty() ? "." : s.assets_dir);
  if (dir.is_relative()) {
    fs::path base = fs::path(s.source_file).parent_path();
    dir = fs::absolute(base.empty() ? fs::path(".") : base) / dir;
  }
  return (dir / m).lexically_normal().string();
}

}  // namespace skytrack::scenario
