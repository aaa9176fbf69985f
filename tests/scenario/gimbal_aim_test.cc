// Gimbal aim keyframes (gimbal.script[k].aim_m): strict reading (each error by its exact
// message), the angle defaults an angle keyframe gets and an aim keyframe does not, and the
// round trip emit -> parse of both forms.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <string>

#include "core/error.h"
#include "scenario/load.h"
#include "scenario/paths.h"
#include "scenario/scenario.h"
#include "tests/common/error_of.h"

namespace skytrack::scenario {
namespace {

namespace fs = std::filesystem;
using skytrack::testing::ErrorOf;

// Lines 1-5; a test appends its keyframes from line 6 on. No ../scenes next to the file: the
// project's own scenes folder supplies the meshes.
const char* const kScripted =
    "origin: {latitude_deg: 51.5, longitude_deg: -1.25}\n"
    "entities: [{id: a, waypoints: [{position_m: [0, 0]}]}]\n"
    "terrain: {size_m: [400, 300]}\n"
    "gimbal:\n"
    "  mode: scripted\n";

std::string Dir() { return fs::temp_directory_path().string(); }

Scenario Parse(const std::string& script) {
  return ParseScenario(std::string(kScripted) + "  script:\n" + script, "x.yaml", Dir());
}

std::string ParseError(const std::string& script) {
  return ErrorOf([&] { Parse(script); });
}

TEST(GimbalAim, BothFormsParseAndOnlyAngleKeyframesGetDefaultAngles) {
  const Scenario s = Parse(
      "    - {t_s: 0, tilt_deg: -40}\n"
      "    - {t_s: 2, aim_m: [10, -20]}\n"
      "    - {t_s: 4, aim_m: [10, -20, 3.5], roll_deg: 5}\n");
  const auto& k = s.gimbal.script;
  ASSERT_EQ(k.size(), 3u);
  EXPECT_EQ(k[0].pan_deg, kKeyframePanDeg);
  EXPECT_EQ(k[0].tilt_deg, -40);
  EXPECT_FALSE(k[0].aim_m.has_value());
  EXPECT_FALSE(k[1].pan_deg.has_value());
  EXPECT_FALSE(k[1].tilt_deg.has_value());
  EXPECT_EQ(*k[1].aim_m, (std::vector<double>{10, -20}));
  EXPECT_EQ(*k[2].aim_m, (std::vector<double>{10, -20, 3.5}));
  EXPECT_EQ(k[2].roll_deg, 5);
}

TEST(GimbalAim, ResolvedScenarioWritesBothFormsAndReadsBackExactly) {
  const Scenario s = Parse(
      "    - {t_s: 0, pan_deg: -12.5}\n"
      "    - {t_s: 2.25, aim_m: [10.125, -20]}\n"
      "    - {t_s: 4, aim_m: [-199.5, 149.75, 0.1], roll_deg: -3}\n");
  const std::string text = EmitScenario(s);
  for (const char* row : {"- {t_s: 0, pan_deg: -12.5, tilt_deg: -45, roll_deg: 0, aim_m: ~}",
                          "- {t_s: 2.25, pan_deg: ~, tilt_deg: ~, roll_deg: 0, aim_m: [10.125, -20]}",
                          "- {t_s: 4, pan_deg: ~, tilt_deg: ~, roll_deg: -3, aim_m: [-199.5, 149.75, "
                          "0.1]}"})
    EXPECT_NE(text.find(row), std::string::npos) << row << "\n" << text;
  const Scenario back = ParseScenario(text, "resolved.yaml", Dir());
  EXPECT_EQ(back, s) << text;
  EXPECT_EQ(EmitScenario(back), text);
}

TEST(GimbalAim, AKeyframeGivesEitherAnglesOrAnAimPoint) {
  EXPECT_EQ(ParseError("    - {t_s: 0, pan_deg: 10, aim_m: [0, 0]}\n"),
            "x.yaml:7:25: error: gimbal.script[0].pan_deg: 10: a keyframe gives either "
            "pan_deg/tilt_deg or aim_m, not both");
  EXPECT_EQ(ParseError("    - {t_s: 0, aim_m: [0, 0], tilt_deg: -30}\n"),
            "x.yaml:7:41: error: gimbal.script[0].tilt_deg: -30: a keyframe gives either "
            "pan_deg/tilt_deg or aim_m, not both");
}

TEST(GimbalAim, AimPointIsTwoOrThreeFiniteNumbers) {
  EXPECT_EQ(ParseError("    - {t_s: 0, aim_m: [1]}\n"),
            "x.yaml:7:23: error: gimbal.script[0].aim_m: [1]: must be a list of 2 numbers "
            "[e, n] or 3 [e, n, up]");
  EXPECT_EQ(ParseError("    - {t_s: 0, aim_m: [1, 2, 3, 4]}\n"),
            "x.yaml:7:23: error: gimbal.script[0].aim_m: [1, 2, 3, 4]: must be a list of 2 "
            "numbers [e, n] or 3 [e, n, up]");
  EXPECT_EQ(ParseError("    - {t_s: 0, aim_m: []}\n"),
            "x.yaml:7:23: error: gimbal.script[0].aim_m: []: must be a list of 2 numbers "
            "[e, n] or 3 [e, n, up]");
  EXPECT_EQ(ParseError("    - {t_s: 0, aim_m: 5}\n"),
            "x.yaml:7:23: error: gimbal.script[0].aim_m: 5: must be a list");
  EXPECT_EQ(ParseError("    - {t_s: 0, aim_m: [1, east]}\n"),
            "x.yaml:7:27: error: gimbal.script[0].aim_m[1]: east: must be a number");
  EXPECT_EQ(ParseError("    - {t_s: 0, aim_m: [1, .nan]}\n"),
            "x.yaml:7:27: error: gimbal.script[0].aim_m[1]: .nan: must be a number");
  EXPECT_EQ(ParseError("    - {t_s: 0, aim_m: [1e999, 0]}\n"),
            "x.yaml:7:24: error: gimbal.script[0].aim_m[0]: 1e999: must be a finite number");
  EXPECT_EQ(ParseError("    - {t_s: 0, aim_m: [0, 0, -2e6]}\n"),
            "x.yaml:7:30: error: gimbal.script[0].aim_m[2]: -2000000: must be in "
            "[-1000000.0, 1000000.0]");
}

// terrain.size_m [400, 300] is centred on the origin: east in [-200, 200], north in [-150, 150].
TEST(GimbalAim, AimPointLiesInsideTheTerrainExtent) {
  EXPECT_NO_THROW(Parse("    - {t_s: 0, aim_m: [200, -150]}\n"));
  EXPECT_EQ(ParseError("    - {t_s: 0, aim_m: [200.5, 0]}\n"),
            "x.yaml:7:23: error: gimbal.script[0].aim_m: [200.5, 0]: must be inside the terrain "
            "extent: east in [-200, 200], north in [-150, 150] (terrain.size_m [400, 300])");
  EXPECT_EQ(ParseError("    - {t_s: 0, aim_m: [0, 0]}\n    - {t_s: 1, aim_m: [0, -151, 2]}\n"),
            "x.yaml:8:23: error: gimbal.script[1].aim_m: [0, -151, 2]: must be inside the terrain "
            "extent: east in [-200, 200], north in [-150, 150] (terrain.size_m [400, 300])");
}

// A scenario built in code is checked by the same rules (no marks: no line and column).
TEST(GimbalAim, ValidateScenarioChecksAKeyframeBuiltInCode) {
  Scenario s = Parse("    - {t_s: 0, aim_m: [0, 0]}\n");
  s.gimbal.script[0].tilt_deg = -20;
  EXPECT_EQ(ErrorOf([&] { ValidateScenario(s); }),
            "x.yaml: error: gimbal.script[0].tilt_deg: -20: a keyframe gives either "
            "pan_deg/tilt_deg or aim_m, not both");
}

// A sweep can vary an aim point's coordinates by key path (docs/sweeps.md); an angle keyframe
// has no aim point to vary.
TEST(GimbalAim, AimCoordinatesAreNumericFieldsOfASweep) {
  Scenario s = Parse("    - {t_s: 0, pan_deg: 5}\n    - {t_s: 1, aim_m: [10, -20]}\n");
  std::string why;
  const std::optional<NumericFieldInfo> f = FindNumericField(s, "gimbal.script[1].aim_m[1]", &why);
  ASSERT_TRUE(f.has_value()) << why;
  EXPECT_TRUE(f->has_range);
  EXPECT_EQ(f->lo, -1e6);
  EXPECT_EQ(f->hi, 1e6);
  SetNumericField(&s, "gimbal.script[1].aim_m[1]", 35);
  EXPECT_EQ(*s.gimbal.script[1].aim_m, (std::vector<double>{10, 35}));
  EXPECT_FALSE(FindNumericField(s, "gimbal.script[0].aim_m[0]", &why).has_value());
  EXPECT_EQ(why, "gimbal.script[0].aim_m is not set (~), so it has no items");
}

}  // namespace
}  // namespace skytrack::scenario
