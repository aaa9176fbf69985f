// libFuzzer target: the scenario reader (core/yaml + scenario/parse + validate) on any bytes.
// Any input must end in a Scenario or an InputError, quickly; a Scenario that reads must print
// (EmitScenario) and read back to itself with the same text (the round trip the tests claim).
#include <cstdint>
#include <cstdlib>
#include <string>

#include "core/error.h"
#include "scenario/load.h"
#include "scenario/scenario.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace skytrack;
  const std::string text(reinterpret_cast<const char*>(data), size);
  // The repository's scenarios/ folder: "../scenes" finds the real meshes.
  const std::string base = SKYTRACK_SCENARIOS_DIR;
  try {
    const scenario::Scenario s = scenario::ParseScenario(text, "fuzz.yaml", base);
    const std::string out = scenario::EmitScenario(s);
    const scenario::Scenario again = scenario::ParseScenario(out, "fuzz.yaml", base);
    if (!(again == s) || scenario::EmitScenario(again) != out) std::abort();
  } catch (const InputError&) {
  }
  return 0;
}
