#include "tracker/options.h"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <sstream>
#include <stdexcept>

namespace skytrack::tracker {
namespace {

std::string FormatReal(double v) {
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  char buf[64];
  // Whole numbers as integers (5000, not 5e+03); else the shortest text that reads back as the
  // same double.
  if (std::abs(v) < 1e15 && v == std::floor(v)) {
    std::snprintf(buf, sizeof buf, "%.0f", v);
    return buf;
  }
  for (int precision = 1; precision <= 17; ++precision) {
    std::snprintf(buf, sizeof buf, "%.*g", precision, v);
    if (std::strtod(buf, nullptr) == v) break;
  }
  return buf;
}

}  // namespace

OptionSetting ParseOptionSetting(const std::string& text, const SourceLocation& where) {
  const size_t eq = text.find('=');
  if (eq == std::string::npos || eq == 0)
    throw InputError(where, "", text, "must be PART.KEY=VALUE (e.g. mht.n_scan=5)");
  return {text.substr(0, eq), text.substr(eq + 1), where};
}

std::string OptionTypeName(OptionType type) {
  switch (type) {
    case OptionType::kInt: return "integer";
    case OptionType::kReal: return "number";
    case OptionType::kBool: return "boolean";
    case OptionType::kFile: return "file";
  }
  return "?";
}

bool OptionRange::Contains(double v) const {
  if (std::isnan(v)) return false;
  if (min_open ? !(v > min) : !(v >= min)) return false;
  if (max_open ? !(v < max) : !(v <= max)) return false;
  return true;
}

std::string OptionRange::Text() const {
  const bool has_min = std::isfinite(min), has_max = std::isfinite(max);
  if (has_min && has_max) {
    return std::string(min_open ? "(" : "[") + FormatReal(min) + ", " + FormatReal(max) +
           (max_open ? ")" : "]");
  }
  if (has_min) return std::string(min_open ? "> " : ">= ") + FormatReal(min);
  if (has_max) return std::string(max_open ? "< " : "<= ") + FormatReal(max);
  return "any finite number";
}

std::string FormatOptionValue(const OptionValue& value) {
  if (const auto* i = std::get_if<int64_t>(&value)) return std::to_string(*i);
  if (const auto* d = std::get_if<double>(&value)) return FormatReal(*d);
  if (const auto* b = std::get_if<bool>(&value)) return *b ? "true" : "false";
  return std::get<std::string>(value);
}

const OptionValue& OptionValues::Get(const std::string& key) const {
  const auto it = values_.find(key);
  if (it == values_.end()) throw std::logic_error("OptionValues: no option " + key);
  return it->second;
}
int64_t OptionValues::Int(const std::string& key) const { return std::get<int64_t>(Get(key)); }
double OptionValues::Real(const std::string& key) const { return std::get<double>(Get(key)); }
bool OptionValues::Bool(const std::string& key) const { return std::get<bool>(Get(key)); }
const std::string& OptionValues::File(const std::string& key) const {
  return std::get<std::string>(Get(key));
}

std::string OptionRule(const OptionSpec& spec, const OptionValue& value) {
  const auto range_rule = [&] {
    const OptionRange& r = spec.range;
    const bool interval = std::isfinite(r.min) && std::isfinite(r.max);
    return std::string(interval ? "must be in " : "must be ") + r.Text();
  };
  switch (spec.type) {
    case OptionType::kInt: {
      const int64_t v = std::get<int64_t>(value);
      return spec.range.Contains(static_cast<double>(v)) ? "" : range_rule();
    }
    case OptionType::kReal: {
      const double v = std::get<double>(value);
      if (!std::isfinite(v)) return "must be a finite number";
      return spec.range.Contains(v) ? "" : range_rule();
    }
    case OptionType::kBool:
    case OptionType::kFile:
      return "";
  }
  throw std::logic_error("OptionRule: unknown type");
}

OptionValue ParseOptionValue(const OptionSpec& spec, const std::string& full_key,
                             const std::string& text, const SourceLocation& where,
                             const std::string& models_dir) {
  const auto fail = [&](const std::string& rule) { return InputError(where, full_key, text, rule); };
  const auto checked = [&](OptionValue v) {
    const std::string rule = OptionRule(spec, v);
    if (!rule.empty()) throw fail(rule);
    return v;
  };
  switch (spec.type) {
    case OptionType::kInt: {
      int64_t v = 0;
      const char* begin = text.data();
      const char* end = text.data() + text.size();
      if (!text.empty() && text[0] == '+') ++begin;
      if (begin != text.data() && begin != end && *begin == '-') throw fail("must be an integer");
      const auto [ptr, ec] = std::from_chars(begin, end, v);
      if (text.empty() || ec != std::errc() || ptr != end) throw fail("must be an integer");
      return checked(v);
    }
    case OptionType::kReal: {
      if (text.empty() || std::isspace(static_cast<unsigned char>(text[0])))
        throw fail("must be a finite number");
      char* end = nullptr;
      const double v = std::strtod(text.c_str(), &end);
      if (end != text.c_str() + text.size()) throw fail("must be a finite number");
      return checked(v);
    }
    case OptionType::kBool:
      if (text == "true") return true;
      if (text == "false") return false;
      throw fail("must be true or false");
    case OptionType::kFile: {
      namespace fs = std::filesystem;
      if (text.empty()) throw fail("must be a file name");
      fs::path p(text);
      if (p.is_relative() && !models_dir.empty()) p = fs::path(models_dir) / p;
      std::error_code ec;
      if (!fs::is_regular_file(p, ec)) throw fail("model file not found: " + p.string());
      return p.string();
    }
  }
  throw std::logic_error("ParseOptionValue: unknown type");
}

}  // namespace skytrack::tracker
