// Reading scenario YAML into the typed structs: keys, types and presence (ranges and consistency
// are validate.cc's). Strict: unknown and duplicate keys, wrong types and missing required keys
// are errors that name the file, line, column and key path.
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cerrno>
#include <climits>
#include <cstdlib>
#include <deque>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <type_traits>
#include <vector>

#include "core/error.h"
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

// How a node shows in a message: scalars as written (quoted ones in quotes), others by shape.
std::string Shown(const YAML::Node& n) {
  switch (n.Type()) {
    case YAML::NodeType::Scalar: {
      // Long or multi-line text is cut so that the message stays one readable line.
      std::string text = n.Scalar();
      const size_t cut = std::min(text.find('\n'), size_t{60});
      if (cut < text.size()) text = text.substr(0, cut) + "...";
      return n.Tag() == "!" ? "\"" + text + "\"" : text;
    }
    case YAML::NodeType::Sequence:
      return "[...]";
    case YAML::NodeType::Map:
      return "{...}";
    case YAML::NodeType::Null:
      return "null";
    case YAML::NodeType::Undefined:
      break;
  }
  return "";
}

bool IsPlainScalar(const YAML::Node& n) { return n.IsScalar() && n.Tag() != "!"; }

using internal::IsOptional;
using internal::IsStdArray;
using internal::IsVector;

// Walks schema::Serialize over YAML maps, filling the struct and recording where each value was.
class Reader final {
 public:
  Reader(std::string file, internal::MarkMap* marks) : file_(std::move(file)), marks_(marks) {}

  void ReadTop(const YAML::Node& root, Scenario* s) {
    if (!root.IsMap())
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
    for (size_t i = 0; i < f.entries.size(); ++i) {
      if (f.entries[i].first.Scalar() != key) continue;
      f.used[i] = true;
      const YAML::Node child = f.entries[i].second;
      ReadValue(child, path, value);
      return;
    }
    if (need == Need::kRequired) Fail(f.node, path, "", "missing required key");
  }

 private:
  struct Frame {
    std::string path;
    YAML::Node node;
    std::vector<std::pair<YAML::Node, YAML::Node>> entries;
    std::vector<bool> used;
    std::vector<std::string> known;
  };

  [[noreturn]] void Fail(const YAML::Node& at, const std::string& path, const std::string& value,
                         const std::string& rule) const {
    const YAML::Mark m = at.Mark();
    SourceLocation where{file_, m.is_null() ? 0 : m.line + 1, m.is_null() ? 0 : m.column + 1};
    throw InputError(where, path, value, rule);
  }

  void Note(const YAML::Node& n, const std::string& path) {
    const YAML::Mark m = n.Mark();
    if (!m.is_null()) (*marks_)[path] = {m.line + 1, m.column + 1};
  }

  // A map: check keys are scalars and unique, read the known ones, reject the rest.
  template <class T>
  void ReadStruct(const YAML::Node& n, const std::string& path, T& value) {
    if (!n.IsMap()) Fail(n, path, Shown(n), "must be a map of keys");
    Frame f;
    f.path = path;
    f.node = n;
    for (auto it = n.begin(); it != n.end(); ++it) {
      const YAML::Node k = it->first;
      if (!k.IsScalar()) Fail(k, path, Shown(k), "keys must be plain names");
      for (const auto& e : f.entries)
        if (e.first.Scalar() == k.Scalar())
          Fail(k, schema::Child(path, k.Scalar().c_str()), Shown(it->second),
               "duplicate key (first given on line " + std::to_string(e.first.Mark().line + 1) +
                   ")");
      f.entries.emplace_back(k, it->second);
    }
    f.used.assign(f.entries.size(), false);
    frames_.push_back(std::move(f));
    schema::Serialize(*this, value);
    Frame done = std::move(frames_.back());
    frames_.pop_back();
    for (size_t i = 0; i < done.entries.size(); ++i) {
      if (done.used[i]) continue;
      std::string known;
      for (const auto& k : done.known) known += (known.empty() ? "" : ", ") + k;
      Fail(done.entries[i].first, schema::Child(path, done.entries[i].first.Scalar().c_str()),
           Shown(done.entries[i].second), "unknown key (known keys here: " + known + ")");
    }
  }

  void Read(const YAML::Node& n, const std::string& path, double& v) {
    if (!IsPlainScalar(n) || !LooksLikeNumber(n.Scalar()))
      Fail(n, path, Shown(n), "must be a number");
    errno = 0;
    v = std::strtod(n.Scalar().c_str(), nullptr);
    if (errno == ERANGE && std::abs(v) > 1) Fail(n, path, Shown(n), "must be a finite number");
  }

  void Read(const YAML::Node& n, const std::string& path, int& v) {
    if (!IsPlainScalar(n) || !LooksLikeInteger(n.Scalar()))
      Fail(n, path, Shown(n), "must be an integer");
    errno = 0;
    const long long x = std::strtoll(n.Scalar().c_str(), nullptr, 10);
    if (errno == ERANGE || x < INT_MIN || x > INT_MAX)
      Fail(n, path, Shown(n), "must be an integer in [-2147483648, 2147483647]");
    v = static_cast<int>(x);
  }

  void Read(const YAML::Node& n, const std::string& path, uint64_t& v) {
    if (!IsPlainScalar(n) || !LooksLikeInteger(n.Scalar()) || n.Scalar()[0] == '-')
      Fail(n, path, Shown(n), "must be a non-negative integer");
    errno = 0;
    const unsigned long long x = std::strtoull(n.Scalar().c_str(), nullptr, 10);
    if (errno == ERANGE) Fail(n, path, Shown(n), "must be an integer in [0, 18446744073709551615]");
    v = static_cast<uint64_t>(x);
  }

  void Read(const YAML::Node& n, const std::string& path, bool& v) {
    const std::string s = IsPlainScalar(n) ? n.Scalar() : "";
    if (s == "true" || s == "True" || s == "TRUE") {
      v = true;
    } else if (s == "false" || s == "False" || s == "FALSE") {
      v = false;
    } else {
      Fail(n, path, Shown(n), "must be true or false");
    }
  }

  void Read(const YAML::Node& n, const std::string& path, std::string& v) {
    if (!n.IsScalar()) Fail(n, path, Shown(n), "must be a string");
    v = n.Scalar();
  }

  // Dispatch on the value's type: enums, optionals, lists, fixed-size vectors, nested maps,
  // scalars.
  template <class T>
  void ReadValue(const YAML::Node& n, const std::string& path, T& v) {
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
      for (size_t i = 0; i < n.size(); ++i) {
        typename T::value_type x{};
        ReadValue(n[i], schema::Index(path, i), x);
        v.push_back(std::move(x));
      }
    } else if constexpr (IsStdArray<T>::value) {
      const size_t count = std::tuple_size<T>::value;
      if (!n.IsSequence() || n.size() != count)
        Fail(n, path, Shown(n), "must be a list of " + std::to_string(count) + " numbers");
      for (size_t i = 0; i < count; ++i) ReadValue(n[i], schema::Index(path, i), v[i]);
    } else if constexpr (std::is_class_v<T> && !std::is_same_v<T, std::string>) {
      ReadStruct(n, path, v);
    } else {
      Read(n, path, v);
    }
  }

  template <class E>
  void ReadEnum(const YAML::Node& n, const std::string& path, E& v) {
    if (n.IsScalar()) {
      for (const auto& [value, name] : schema::EnumTable<E>()) {
        if (n.Scalar() == name) {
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

void Resolve(Scenario* s, const std::string& source_name, const std::string& base_dir) {
  if (s->name.empty()) s->name = Stem(source_name);
  for (EntitySpec& e : s->entities) {
    if (e.speed_mps == 0) e.speed_mps = DefaultSpeed(e.kind);
    if (e.mesh.empty()) e.mesh = DefaultMesh(e.kind);
  }
  for (OccluderSpec& o : s->occluders)
    if (o.mesh.empty()) o.mesh = DefaultMesh(o.kind);
  // assets_dir becomes absolute so the resolved scenario works from any folder.
  namespace fs = std::filesystem;
  fs::path dir(s->assets_dir.empty() ? "." : s->assets_dir);
  if (dir.is_relative()) dir = fs::absolute(fs::path(base_dir.empty() ? "." : base_dir)) / dir;
  std::string normal = dir.lexically_normal().string();
  while (normal.size() > 1 && normal.back() == '/') normal.pop_back();
  s->assets_dir = normal;
}

}  // namespace internal

Scenario ParseScenario(const std::string& yaml_text, const std::string& source_name,
                       const std::string& base_dir) {
  std::vector<YAML::Node> docs;
  try {
    docs = YAML::LoadAll(yaml_text);
  } catch (const YAML::Exception& e) {
    const YAML::Mark& m = e.mark;
    SourceLocation where{source_name, m.is_null() ? 0 : m.line + 1,
                         m.is_null() ? 0 : m.column + 1};
    throw InputError(where, "", "", "invalid YAML: " + e.msg);
  }
  if (docs.empty())
    throw InputError(SourceLocation{source_name, 1, 1}, "", "",
                     "the file is empty; a scenario needs at least origin and entities");
  if (docs.size() > 1) {
    const YAML::Mark m = docs[1].Mark();
    throw InputError(SourceLocation{source_name, m.is_null() ? 0 : m.line + 1,
                                    m.is_null() ? 0 : m.column + 1},
                     "", "", "a scenario file holds exactly one YAML document");
  }
  Scenario s;
  internal::MarkMap marks;
  Reader reader(source_name, &marks);
  reader.ReadTop(docs[0], &s);
  s.source_file = source_name;
  internal::Resolve(&s, source_name, base_dir);
  internal::Validate(s, source_name, marks);
  return s;
}

Scenario LoadScenario(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in || std::filesystem::is_directory(path))
    throw InputError(path, "cannot open the scenario file");
  std::ostringstream text;
  text << in.rdbuf();
  const std::filesystem::path parent = std::filesystem::path(path).parent_path();
  return ParseScenario(text.str(), path, parent.empty() ? "." : parent.string());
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
