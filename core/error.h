#pragma once
// Errors at the boundary of the program: bad user input (exit 2) with the place it came from.
#include <stdexcept>
#include <string>

namespace skytrack {

// Where a bad value was found. line/column are 1-based; 0 means "not known".
struct SourceLocation {
  std::string file;
  int line = 0;
  int column = 0;
};

// Bad input from a user's file or command line. what() is the full message:
//   FILE:LINE:COL: error: FIELD: VALUE: RULE
// (parts that are unknown are left out; control bytes of FIELD and VALUE, a NUL or a newline of
// the user's file, show as \xHH). Commands catch it and exit with code 2.
class InputError : public std::runtime_error {
 public:
  InputError(SourceLocation where, std::string field, std::string value, std::string rule);
  // An error that only has a file (e.g. it cannot be opened) and a message.
  InputError(std::string file, std::string message);

  const SourceLocation& where() const { return where_; }
  const std::string& field() const { return field_; }
  const std::string& value() const { return value_; }
  const std::string& rule() const { return rule_; }

 private:
  SourceLocation where_;
  std::string field_, value_, rule_;
};

// Exit codes of the skytrack command (docs/cli.md "Exit codes").
enum ExitCode : int { kExitOk = 0, kExitInternal = 1, kExitBadInput = 2 };

}  // namespace skytrack
