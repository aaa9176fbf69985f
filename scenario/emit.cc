// Writing the resolved scenario: every key of schema.h in its order, numbers in the shortest form
// that reads back exactly, so that parse(emit(s)) == s and emitting again is byte-identical.
// A small writer of its own (block maps indented by 2, lists of records as "- " items, small
// records and vectors in flow style), so the text depends on nothing but this file.
#include <cstdint>
#include <optional>
#include <string>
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

// A value that is written as a block (nested map, or list of records) rather than on the key's line.
template <class T>
constexpr bool IsBlockRecord() {
  return std::is_class_v<T> && !std::is_same_v<T, std::string> && !IsOptional<T>::value &&
         !IsVector<T>::value && !IsStdArray<T>::value && !kOneLine<T>;
}

// Decodes one UTF-8 code point at s[*i] (advancing *i); malformed input reads as U+FFFD.
uint32_t NextCodePoint(const std::string& s, size_t* i) {
  const auto byte = [&](size_t k) { return static_cast<unsigned char>(s[k]); };
  const unsigned char c = byte(*i);
  int extra = 0;
  uint32_t cp = 0;
  if (c < 0x80) {
    ++*i;
    return c;
  } else if ((c & 0xE0) == 0xC0) {
    extra = 1, cp = c & 0x1F;
  } else if ((c & 0xF0) == 0xE0) {
    extra = 2, cp = c & 0x0F;
  } else if ((c & 0xF8) == 0xF0) {
    extra = 3, cp = c & 0x07;
  } else {
    ++*i;
    return 0xFFFD;
  }
  size_t k = *i + 1;
  for (int n = 0; n < extra; ++n, ++k) {
    if (k >= s.size() || (byte(k) & 0xC0) != 0x80) {
      *i = k;
      return 0xFFFD;
    }
    cp = (cp << 6) | (byte(k) & 0x3F);
  }
  *i = k;
  return cp;
}

void AppendUtf8(uint32_t cp, std::string* out) {
  if (cp < 0x80) {
    *out += static_cast<char>(cp);
  } else if (cp < 0x800) {
    *out += static_cast<char>(0xC0 | (cp >> 6));
    *out += static_cast<char>(0x80 | (cp & 0x3F));
  } else if (cp < 0x10000) {
    *out += static_cast<char>(0xE0 | (cp >> 12));
    *out += static_cast<char>(0x80 | ((cp >> 6) & 0x3F));
    *out += static_cast<char>(0x80 | (cp & 0x3F));
  } else {
    *out += static_cast<char>(0xF0 | (cp >> 18));
    *out += static_cast<char>(0x80 | ((cp >> 12) & 0x3F));
    *out += static_cast<char>(0x80 | ((cp >> 6) & 0x3F));
    *out += static_cast<char>(0x80 | (cp & 0x3F));
  }
}

// A double-quoted YAML string: \" \\ \n \t \r \b, and as \xXX / \uXXXX every code point a YAML 1.1
// reader would not take back as written: other control characters, DEL, U+0080..U+00A0, the
// line and paragraph separators U+2028 / U+2029 (line breaks in YAML 1.1), the byte-order mark
// and U+FFFE / U+FFFF. Everything else as UTF-8.
std::string DoubleQuoted(const std::string& s) {
  static const char kHex[] = "0123456789abcdef";
  std::string out = "\"";
  for (size_t i = 0; i < s.size();) {
    const uint32_t cp = NextCodePoint(s, &i);
    switch (cp) {
      case '"': out += "\\\""; continue;
      case '\\': out += "\\\\"; continue;
      case '\n': out += "\\n"; continue;
      case '\t': out += "\\t"; continue;
      case '\r': out += "\\r"; continue;
      case '\b': out += "\\b"; continue;
      default: break;
    }
    if (cp < 0x20 || (cp >= 0x7F && cp <= 0xA0) || cp == 0x2028 || cp == 0x2029 ||
        cp == 0xFEFF || cp == 0xFFFE || cp == 0xFFFF) {
      const int digits = cp < 0xFF ? 2 : cp < 0xFFFF ? 4 : 8;
      out += digits == 2 ? "\\x" : digits == 4 ? "\\u" : "\\U";
      for (int d = digits - 1; d >= 0; --d) out += kHex[(cp >> (4 * d)) & 0xF];
    } else {
      AppendUtf8(cp, &out);
    }
  }
  return out + "\"";
}

// Flow (one-line) text of a value: scalars, vectors, one-line records, empty lists.
class FlowWriter final {
 public:
  explicit FlowWriter(std::string* out) : out_(*out) {}

  template <class T>
  void Field(const char* key, T& value, const Rule& = schema::Any(), Need = Need::kOptional) {
    if (!first_) out_ += ", ";
    first_ = false;
    out_ += key;
    out_ += ": ";
    Write(value);
  }

  template <class T>
  void Write(T& v) {
    if constexpr (std::is_enum_v<T>) {
      out_ += ToString(v);
    } else if constexpr (std::is_same_v<T, bool>) {
      out_ += v ? "true" : "false";
    } else if constexpr (std::is_same_v<T, double>) {
      out_ += schema::FormatDouble(v);
    } else if constexpr (std::is_same_v<T, int> || std::is_same_v<T, uint64_t>) {
      out_ += std::to_string(v);
    } else if constexpr (std::is_same_v<T, std::string>) {
      // Quoted always, so that ids like "123" or "true" stay strings for every reader.
      out_ += DoubleQuoted(v);
    } else if constexpr (IsOptional<T>::value) {
      if (v) {
        Write(*v);
      } else {
        out_ += "~";
      }
    } else if constexpr (IsStdArray<T>::value || IsVector<T>::value) {
      out_ += "[";
      for (size_t i = 0; i < v.size(); ++i) {
        if (i > 0) out_ += ", ";
        Write(v[i]);
      }
      out_ += "]";
    } else {
      out_ += "{";
      const bool outer = first_;
      first_ = true;
      schema::Serialize(*this, v);
      first_ = outer;
      out_ += "}";
    }
  }

 private:
  std::string& out_;
  bool first_ = true;
};

// Block text: one key per line at `indent` spaces; nested records one level deeper; lists of
// records as "- " items whose first key shares the dash's line.
class BlockWriter final {
 public:
  explicit BlockWriter(std::string* out) : out_(*out) {}

  template <class T>
  void Field(const char* key, T& value, const Rule& = schema::Any(), Need = Need::kOptional) {
    if (pending_dash_) {
      pending_dash_ = false;  // the first key of a list item goes after its "- "
    } else {
      out_.append(static_cast<size_t>(indent_), ' ');
    }
    out_ += key;
    out_ += ":";
    WriteValue(value);
  }

  // The top level: a block map at column 0.
  template <class T>
  void WriteRecord(T& v) {
    schema::Serialize(*this, v);
  }

 private:
  template <class T>
  void WriteValue(T& v) {
    if constexpr (IsBlockRecord<T>()) {
      out_ += "\n";
      indent_ += 2;
      schema::Serialize(*this, v);
      indent_ -= 2;
    } else if constexpr (IsVector<T>::value) {
      using E = typename T::value_type;
      if (v.empty() || IsStdArray<E>::value || std::is_same_v<E, std::string>) {
        WriteFlow(v);
      } else {
        out_ += "\n";
        indent_ += 2;
        for (auto& x : v) {
          out_.append(static_cast<size_t>(indent_), ' ');
          out_ += "- ";
          if constexpr (IsBlockRecord<E>()) {
            indent_ += 2;
            pending_dash_ = true;
            schema::Serialize(*this, x);
            indent_ -= 2;
          } else {
            FlowWriter(&out_).Write(x);
            out_ += "\n";
          }
        }
        indent_ -= 2;
      }
    } else {
      WriteFlow(v);
    }
  }

  template <class T>
  void WriteFlow(T& v) {
    out_ += " ";
    FlowWriter(&out_).Write(v);
    out_ += "\n";
  }

  std::string& out_;
  int indent_ = 0;
  bool pending_dash_ = false;
};

}  // namespace

std::string EmitScenario(const Scenario& scenario) {
  Scenario copy = scenario;  // the archive takes non-const references
  std::string text =
      "# skytrack resolved scenario: every key with its value (docs/scenarios.md)\n\n";
  BlockWriter(&text).WriteRecord(copy);
  return text;
}

}  // namespace skytrack::scenario
