#include "core/error.h"

#include <sstream>

namespace skytrack {
namespace {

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
  if (!field.empty()) os << field << ": ";
  if (!value.empty()) os << value << ": ";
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
