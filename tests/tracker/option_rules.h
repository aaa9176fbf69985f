#pragma once
// One rule set per part (issue 23 point 3): what --set and a tracker file accept
// (ParseOptionValue on the part's registered specs) and what the code accepts (IsValid of the
// part's options struct, which the part's constructor calls) must agree, so the two cannot
// drift apart again. ExpectOneRuleSet checks it for one part at the boundaries of every numeric
// option.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "tests/common/error_of.h"
#include "tracker/options.h"
#include "tracker/parts.h"

namespace skytrack::tracker::option_rules {

// Values at and around the finite ends of the spec's range, and the non-finite reals. An int
// steps by 1; a real is tested at the end itself, just inside it (the next double, for an open
// end) and 1e-4 (relative) outside it: an option set through a function (RealVia, e.g. the EKFs'
// gate_probability, rounded to a 4-decimal gate) maps the next double outside an end to the same
// struct as the end itself.
inline std::vector<OptionValue> BoundaryValues(const OptionSpec& spec) {
  std::vector<OptionValue> out;
  const OptionRange& r = spec.range;
  const double inf = std::numeric_limits<double>::infinity();
  if (spec.type == OptionType::kInt) {
    for (const double end : {r.min, r.max}) {
      if (!std::isfinite(end)) continue;
      const auto e = static_cast<int64_t>(end);
      for (const int64_t v : {e - 1, e, e + 1}) out.push_back(v);
    }
    if (out.empty()) out.push_back(std::get<int64_t>(spec.default_value));
    return out;
  }
  if (spec.type != OptionType::kReal) return out;
  const auto outward = [](double end, double sign) {
    return end + sign * 1e-4 * std::max(1.0, std::abs(end));
  };
  if (std::isfinite(r.min)) {
    out.push_back(r.min);
    out.push_back(std::nextafter(r.min, inf));
    out.push_back(outward(r.min, -1));
  }
  if (std::isfinite(r.max)) {
    out.push_back(r.max);
    out.push_back(std::nextafter(r.max, -inf));
    out.push_back(outward(r.max, +1));
  }
  out.push_back(std::get<double>(spec.default_value));
  out.push_back(std::numeric_limits<double>::quiet_NaN());
  out.push_back(inf);
  out.push_back(-inf);
  return out;
}

// For the registered part `part` whose options struct is T with the table `table`:
//  - the part's registered options are the table's (same keys, types, ranges, in order);
//  - T{} is valid;
//  - for every boundary value of every numeric option (the others at their defaults): --set
//    refuses it exactly when IsValid of the struct with that value refuses it, with the same
//    rule ("must be in [0, 15]"); IsValid may refuse a value --set accepts only by a rule between
//    options, whose message names two keys ("min_detection_probability, detection_probability:
//    ..."), never by a rule of the option alone.
template <class T>
void ExpectOneRuleSet(const std::string& part, const OptionTable<T>& table,
                      const std::function<bool(const T&, std::string*)>& is_valid) {
  SCOPED_TRACE("part " + part);
  const PartDefinition* def = FindPart(part);
  ASSERT_NE(def, nullptr);
  const std::vector<OptionSpec>& specs = table.specs();
  ASSERT_EQ(def->options.size(), specs.size());
  for (size_t i = 0; i < specs.size(); ++i) {
    EXPECT_EQ(def->options[i].key, specs[i].key);
    EXPECT_EQ(def->options[i].type, specs[i].type) << specs[i].key;
    EXPECT_EQ(def->options[i].range.Text(), specs[i].range.Text()) << specs[i].key;
  }
  std::string error;
  EXPECT_TRUE(is_valid(T{}, &error)) << error;
  int refused = 0;
  for (const OptionSpec& spec : specs) {
    const std::string full = part + "." + spec.key;
    for (const OptionValue& v : BoundaryValues(spec)) {
      const std::string text = FormatOptionValue(v);
      SCOPED_TRACE(full + "=" + text);
      const std::string parse_error = skytrack::testing::ErrorOf(
          [&] { ParseOptionValue(spec, full, text, {"--set", 0, 0}, ""); });
      OptionValues values;
      for (const OptionSpec& o : specs) values.Set(o.key, o.default_value);
      values.Set(spec.key, v);
      bool code_ok = false, by_setter = false;
      std::string code_error;
      try {
        code_ok = is_valid(table.Read(values), &code_error);
      } catch (const std::invalid_argument&) {
        by_setter = true;  // the value cannot even be set (e.g. a gate probability of 1)
      }
      if (!parse_error.empty()) {
        ++refused;
        EXPECT_FALSE(code_ok) << "--set refuses (" << parse_error << "), IsValid accepts";
        if (by_setter) continue;
        // "--set: error: PART.KEY: TEXT: RULE" and "KEY: VALUE: RULE": the same rule.
        const std::string head = "--set: error: " + full + ": " + text + ": ";
        ASSERT_EQ(parse_error.rfind(head, 0), 0u) << parse_error;
        const std::string rule = parse_error.substr(head.size());
        EXPECT_EQ(code_error.rfind(spec.key + ": ", 0), 0u) << code_error;
        EXPECT_EQ(code_error.substr(code_error.size() - std::min(code_error.size(), rule.size())),
                  rule)
            << code_error;
      } else {
        EXPECT_FALSE(by_setter);
        if (!code_ok) {
          EXPECT_NE(code_error.rfind(spec.key + ": ", 0), 0u)
              << "--set accepts, IsValid refuses by a rule of the option alone: " << code_error;
        }
      }
    }
  }
  // Every bounded option had values outside its range.
  EXPECT_GT(refused, 0);
}

}  // namespace skytrack::tracker::option_rules
