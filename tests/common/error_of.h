#pragma once
// The message of the InputError a call throws: the one helper every test that checks an error
// message uses (the message names file, line, field, value and rule; core/error.h).
// Header-only; shared by the tests of every component.
#include <string>

#include "core/error.h"

namespace skytrack::testing {

// The what() of the InputError `fn` throws; "" when it throws none (any other exception passes).
template <typename Fn>
std::string ErrorOf(Fn&& fn) {
  try {
    fn();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

}  // namespace skytrack::testing
