#include "core/error.h"

#include <sstream>

namespace skytrack {
namespace {

// Control bytes of a user's text (a NUL would end the message where a C string is printed; a
// newline or an escape sequence would forge lines or colours on the terminal) written as \xHH.
// Everything else, UTF-8 included, is kept as it is.
std::string Visible(const std::string& text) {
  std::string out;
  for (const char c : text) {
    const auto u = static_cast<unsigned char>(c);
    if (u < 0x20 || u == 0x7F) {
      static const char kHex[] = "0123456789abcdef";
      out += "\\x";
      out += kHex[u >> 4];
      out += kHex[u & 15];
    } else {
      out += c;
    }
  }
  return out;
}

std::string Format(const SourceLocation& w, const std::string& field, const std::string& value,
                   const std::string& rule) {
  std::ostringstream os;
  if (!w.file.empty()) {
    os << w.file;
    if (w.line > 0) os << ':' << w.line;
    if (w.line > 0 && w.column > 0) os << ':' << w.column;
    os << ": ";
  }
  os << "error: ";
  if (!field.empty()) os << Visible(field) << ": ";
  if (!value.empty()) os << Visible(value) << ": ";
  os << rule;
  return os.str();
}

}  // namespace

InputError::InputError(SourceLocation where, std::string field, std::string value, std::string rule)
    : std::runtime_error(Format(where, field, value, rule)),
      where_(std::move(where)),
      field_(std::move(field)),
      value_(std::move(value)),
      rule_(std::move(rule)) {}

InputError::InputError(std::string file, std::string message)
    : InputError(SourceLocation{std::move(file), 0, 0}, "", "", std::move(message)) {}

}  // namespace skytrack
