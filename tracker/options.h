#pragma once
// Typed options of tracker parts (configurations.h): one table per part, each option with a type,
// a range and a default, set from text as "PART.KEY" = VALUE with the place the text came from,
// so every error is generated in one form:
//   --set: error: mht.n_scan: 99: must be in [0, 15]                  (command line, --set)
//   FILE:LINE:COL: error: mht.n_scan: 99: must be in [0, 15]          (a tracker file)
// Defaults come from the options structs (GreedyOptions{}, MhtOptions{}, ...), never repeated.
// The same table checks a struct the code built (OptionTable::Check, what each options struct's
// IsValid calls before its rules between options), with the same rule text:
//   n_scan: 99: must be in [0, 15]
// Each part's table lives beside its options struct (e.g. MhtOptionTable() in tracker/mht/mht.h);
// tracker/parts.cc registers the parts with them.
#include <cstdint>
#include <functional>
#include <limits>
#include <map>
#include <string>
#include <variant>
#include <vector>

#include "core/error.h"

namespace skytrack::tracker {

// One option value as written: key "PART.KEY" (e.g. "mht.n_scan"), the value's text ("5") and
// where it came from ({"--set", 0, 0} on the command line, {FILE, LINE, COL} in a file).
struct OptionSetting {
  std::string key;
  std::string value;
  SourceLocation where;
};

// "PART.KEY=VALUE" (a --set argument) as a setting at `where`; text without '=' or with an empty
// key throws InputError.
OptionSetting ParseOptionSetting(const std::string& text, const SourceLocation& where);

enum class OptionType { kInt, kReal, kBool, kFile };
// "integer", "number", "boolean", "file".
std::string OptionTypeName(OptionType type);

// Allowed values of a numeric option: an interval, each end closed or open or absent (infinite).
// Real values must also be finite.
struct OptionRange {
  double min = -std::numeric_limits<double>::infinity();
  double max = std::numeric_limits<double>::infinity();
  bool min_open = false, max_open = false;

  static OptionRange Any() { return {}; }
  static OptionRange Closed(double lo, double hi) { return {lo, hi, false, false}; }
  static OptionRange Open(double lo, double hi) { return {lo, hi, true, true}; }
  static OptionRange LeftOpen(double lo, double hi) { return {lo, hi, true, false}; }
  static OptionRange AtLeast(double lo) { return {lo, std::numeric_limits<double>::infinity(), false, false}; }
  static OptionRange Above(double lo) { return {lo, std::numeric_limits<double>::infinity(), true, false}; }

  bool Contains(double v) const;
  // "[0, 15]", "(0, 1)", ">= 1", "> 0", "any finite number".
  std::string Text() const;
};

using OptionValue = std::variant<int64_t, double, bool, std::string>;

// Text of a value as the docs and messages print it (shortest round-trip for reals).
std::string FormatOptionValue(const OptionValue& value);

struct OptionSpec {
  std::string key;  // within the part, e.g. "n_scan"
  OptionType type = OptionType::kReal;
  OptionRange range;  // kInt and kReal
  OptionValue default_value;
  std::string doc;
};

// Resolved options of one part: a value for every key of its table. File options hold the
// resolved path ("" when not set).
class OptionValues {
 public:
  int64_t Int(const std::string& key) const;
  double Real(const std::string& key) const;
  bool Bool(const std::string& key) const;
  const std::string& File(const std::string& key) const;
  void Set(const std::string& key, OptionValue value) { values_[key] = std::move(value); }
  bool Has(const std::string& key) const { return values_.count(key) > 0; }
  const std::map<std::string, OptionValue>& all() const { return values_; }

 private:
  const OptionValue& Get(const std::string& key) const;
  std::map<std::string, OptionValue> values_;
};

// The rule `value` (of the spec's type) breaks: "must be a finite number" (kReal), "must be in
// [0, 15]" or "must be >= 1" (kInt, kReal: its range); "" when it keeps them. kBool and kFile
// values keep every rule here (a model file is checked where it is opened).
std::string OptionRule(const OptionSpec& spec, const OptionValue& value);

// Parses `text` as a value of `spec`. Errors throw InputError(where, full_key, text, rule), rule
// e.g. "must be an integer", "must be in [0, 15]", "must be true or false". A kFile value that is
// a relative path is resolved against `models_dir`; the file must exist ("model file not found:
// PATH").
OptionValue ParseOptionValue(const OptionSpec& spec, const std::string& full_key,
                             const std::string& text, const SourceLocation& where,
                             const std::string& models_dir);

// The table of a part whose options are the struct T: each option bound to a member (or set
// and read back through functions), its default read from T{}. Read() gives T with every value
// applied; Check() tells whether a T keeps every option's rule.
template <class T>
class OptionTable {
 public:
  OptionTable& Int(std::string key, int T::*member, OptionRange range, std::string doc) {
    return Add({std::move(key), OptionType::kInt, range, int64_t{T{}.*member}, std::move(doc)},
               [member](T* t, const OptionValue& v) { t->*member = static_cast<int>(std::get<int64_t>(v)); },
               [member](const T& t) { return OptionValue(int64_t{t.*member}); });
  }
  OptionTable& Int64(std::string key, int64_t T::*member, OptionRange range, std::string doc) {
    return Add({std::move(key), OptionType::kInt, range, int64_t{T{}.*member}, std::move(doc)},
               [member](T* t, const OptionValue& v) { t->*member = std::get<int64_t>(v); },
               [member](const T& t) { return OptionValue(int64_t{t.*member}); });
  }
  OptionTable& Real(std::string key, double T::*member, OptionRange range, std::string doc) {
    return Add({std::move(key), OptionType::kReal, range, double{T{}.*member}, std::move(doc)},
               [member](T* t, const OptionValue& v) { t->*member = std::get<double>(v); },
               [member](const T& t) { return OptionValue(double{t.*member}); });
  }
  OptionTable& Bool(std::string key, bool T::*member, std::string doc) {
    return Add({std::move(key), OptionType::kBool, {}, bool{T{}.*member}, std::move(doc)},
               [member](T* t, const OptionValue& v) { t->*member = std::get<bool>(v); },
               [member](const T& t) { return OptionValue(bool{t.*member}); });
  }
  OptionTable& File(std::string key, std::string T::*member, std::string doc) {
    return Add({std::move(key), OptionType::kFile, {}, std::string(T{}.*member), std::move(doc)},
               [member](T* t, const OptionValue& v) { t->*member = std::get<std::string>(v); },
               [member](const T& t) { return OptionValue(std::string(t.*member)); });
  }
  // A real option that is not a member: its default is given, `set` writes it into T and `get`
  // reads it back from T (what Check checks).
  OptionTable& RealVia(std::string key, double default_value, OptionRange range, std::string doc,
                       std::function<void(T*, double)> set, std::function<double(const T&)> get) {
    return Add({std::move(key), OptionType::kReal, range, default_value, std::move(doc)},
               [set](T* t, const OptionValue& v) { set(t, std::get<double>(v)); },
               [get](const T& t) { return OptionValue(get(t)); });
  }

  const std::vector<OptionSpec>& specs() const { return specs_; }
  T Read(const OptionValues& values) const {
    T t{};
    for (size_t i = 0; i < specs_.size(); ++i) {
      if (values.Has(specs_[i].key)) set_[i](&t, values.all().at(specs_[i].key));
    }
    return t;
  }
  // Whether every option of `t` keeps its rule (OptionRule), in table order; otherwise false and
  // *error (when not null) is "KEY: VALUE: RULE" of the first that does not, e.g.
  // "n_scan: 99: must be in [0, 15]" (the text of a --set error after its "PART.").
  bool Check(const T& t, std::string* error) const {
    for (size_t i = 0; i < specs_.size(); ++i) {
      const OptionValue v = get_[i](t);
      const std::string rule = OptionRule(specs_[i], v);
      if (rule.empty()) continue;
      if (error) *error = specs_[i].key + ": " + FormatOptionValue(v) + ": " + rule;
      return false;
    }
    return true;
  }

 private:
  OptionTable& Add(OptionSpec spec, std::function<void(T*, const OptionValue&)> set,
                   std::function<OptionValue(const T&)> get) {
    specs_.push_back(std::move(spec));
    set_.push_back(std::move(set));
    get_.push_back(std::move(get));
    return *this;
  }
  std::vector<OptionSpec> specs_;
  std::vector<std::function<void(T*, const OptionValue&)>> set_;
  std::vector<std::function<OptionValue(const T&)>> get_;
};

}  // namespace skytrack::tracker
