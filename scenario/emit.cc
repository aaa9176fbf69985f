// Writing the resolved scenario: every key of schema.h in its order, numbers in the shortest form
// that reads back exactly, so that parse(emit(s)) == s and emitting again is byte-identical.
#include <yaml-cpp/yaml.h>

#include <optional>
#include <type_traits>
#include <vector>

#include "scenario/internal.h"
#include "scenario/load.h"
#include "scenario/schema.h"

namespace skytrack::scenario {
namespace {

using schema::Need;
using schema::Rule;

using internal::IsOptional;
using internal::IsStdArray;
using internal::IsVector;

// Small records written on one line ({t_s: 0, hfov_deg: 30}) to keep long lists readable.
template <class T>
constexpr bool kOneLine = std::is_same_v<T, Waypoint> || std::is_same_v<T, ZoomKeyframe> ||
                          std::is_same_v<T, GimbalKeyframe> || std::is_same_v<T, FollowSpec>;

class Writer final {
 public:
  explicit Writer(YAML::Emitter* out) : out_(*out) {}

  template <class T>
  void Field(const char* key, T& value, const Rule& = schema::Any(), Need = Need::kOptional) {
    out_ << YAML::Key << key << YAML::Value;
    Write(value);
  }

  template <class T>
  void Write(T& v) {
    if constexpr (std::is_enum_v<T>) {
      out_ << ToString(v);
    } else if constexpr (std::is_same_v<T, bool>) {
      out_ << (v ? "true" : "false");
    } else if constexpr (std::is_same_v<T, double>) {
      out_ << schema::FormatDouble(v);
    } else if constexpr (std::is_same_v<T, int> || std::is_same_v<T, uint64_t>) {
      out_ << std::to_string(v);
    } else if constexpr (std::is_same_v<T, std::string>) {
      // Quoted always, so that ids like "123" or "true" stay strings for every reader.
      out_ << YAML::DoubleQuoted << v;
    } else if constexpr (IsOptional<T>::value) {
      if (v) {
        Write(*v);
      } else {
        out_ << YAML::Null;
      }
    } else if constexpr (IsStdArray<T>::value) {
      out_ << YAML::Flow << YAML::BeginSeq;
      for (auto& x : v) Write(x);
      out_ << YAML::EndSeq;
    } else if constexpr (IsVector<T>::value) {
      using E = typename T::value_type;
      const bool flow = v.empty() || IsStdArray<E>::value || std::is_same_v<E, std::string>;
      if (flow) out_ << YAML::Flow;
      out_ << YAML::BeginSeq;
      for (auto& x : v) Write(x);
      out_ << YAML::EndSeq;
    } else {
      if (kOneLine<T>) out_ << YAML::Flow;
      out_ << YAML::BeginMap;
      schema::Serialize(*this, v);
      out_ << YAML::EndMap;
    }
  }

 private:
  YAML::Emitter& out_;
};

}  // namespace

std::string EmitScenario(const Scenario& scenario) {
  Scenario copy = scenario;  // the archive takes non-const references
  YAML::Emitter out;
  out.SetIndent(2);
  out << YAML::Comment("skytrack resolved scenario: every key with its value (docs/scenarios.md)");
  out << YAML::Newline;
  Writer w(&out);
  w.Write(copy);
  std::string text = out.c_str();
  text += '\n';
  return text;
}

}  // namespace skytrack::scenario
