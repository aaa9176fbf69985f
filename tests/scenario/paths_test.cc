// Numeric fields by key path (scenario/paths.h): what a path names, why a bad one names nothing,
// the per-value rules, and setting/getting through the same walk the reader uses.
#include <gtest/gtest.h>

#include <string>

#include "scenario/paths.h"
#include "scenario/scenario.h"

namespace skytrack::scenario {
namespace {

Scenario Example() {
  Scenario s;
  s.origin = {51.5, -1.25, 0};
  EntitySpec a;
  a.id = "a";
  a.waypoints = {Waypoint{{0, 0}, std::nullopt, std::nullopt, 0}, Waypoint{{10, 5}, std::nullopt, 2.0, 0}};
  s.entities = {a};
  OccluderSpec wall;
  wall.id = "wall";
  wall.kind = OccluderKind::kWall;
  s.occluders = {wall, wall};
  s.occluders[1].id = "wall2";
  EventSpec gap;
  gap.first_frame = 10;
  gap.last_frame = 20;
  s.events = {gap};
  return s;
}

std::string Why(const std::string& path) {
  std::string why;
  EXPECT_FALSE(FindNumericField(Example(), path, &why).has_value()) << path;
  return why;
}

TEST(NumericFieldPaths, NameTheSchemaKindAndRangeOfTheNumber) {
  std::string why;
  auto f = FindNumericField(Example(), "detector.clutter_per_frame", &why);
  ASSERT_TRUE(f) << why;
  EXPECT_EQ(f->kind, NumberKind::kReal);
  EXPECT_TRUE(f->has_range);
  EXPECT_EQ(f->lo, 0);
  EXPECT_EQ(f->hi, 1000);

  f = FindNumericField(Example(), "events[0].last_frame", &why);
  ASSERT_TRUE(f) << why;
  EXPECT_EQ(f->kind, NumberKind::kInteger);

  f = FindNumericField(Example(), "seed", &why);
  ASSERT_TRUE(f) << why;
  EXPECT_EQ(f->kind, NumberKind::kUnsigned);

  f = FindNumericField(Example(), "occluders[1].position_m[0]", &why);
  ASSERT_TRUE(f) << why;
  EXPECT_EQ(f->path, "occluders[1].position_m[0]");

  f = FindNumericField(Example(), "entities[0].waypoints[1].speed_mps", &why);
  ASSERT_TRUE(f) << why;
  EXPECT_TRUE(f->optional);
  EXPECT_TRUE(f->lo_open);  // (0, 60]
}

TEST(NumericFieldPaths, ABadPathSaysWhatIsWrongThere) {
  EXPECT_EQ(Why("detector.clutter_rate"),
            "detector has no key clutter_rate (its keys: kind, pd_max, area_half_px2, min_visibility, "
            "jitter_fraction, clutter_per_frame, clutter_size_px, score_mean, score_sigma, "
            "clutter_score_mean, class_confusion, min_box_px)");
  EXPECT_EQ(Why("events[3].last_frame"), "events has 1 item; there is no events[3]");
  EXPECT_EQ(Why("occluders[0].size_m[3]"), "occluders[0].size_m has 3 items; there is no occluders[0].size_m[3]");
  EXPECT_EQ(Why("entities[0].target"), "entities[0].target is not a number (true or false)");
  EXPECT_EQ(Why("entities[0].kind"), "entities[0].kind is not a number (one of: walker, runner, vehicle)");
  EXPECT_EQ(Why("occluders[0].position_m"),
            "occluders[0].position_m is a list, not a number; name one of its items, e.g. "
            "occluders[0].position_m[0]");
  EXPECT_EQ(Why("detector"), "detector is a map of keys, not a number (its keys: kind, pd_max, area_half_px2, "
                             "min_visibility, jitter_fraction, clutter_per_frame, clutter_size_px, "
                             "score_mean, score_sigma, clutter_score_mean, class_confusion, min_box_px)");
  EXPECT_EQ(Why("entities.id"), "entities is a list; name one of its items by index, e.g. entities[0]");
  EXPECT_EQ(Why("entities[0].follow.offset_m[0]"),
            "entities[0].follow is not set (~), so it has no keys");
  EXPECT_NE(Why("detector..pd_max").find("is not a key path"), std::string::npos);
  EXPECT_NE(Why("").find("is not a key path"), std::string::npos);
  EXPECT_NE(Why("events[x]").find("is not a key path"), std::string::npos);
}

TEST(NumericFieldPaths, CheckNumericValueAppliesTheFieldsOwnRule) {
  std::string why;
  const auto pd = *FindNumericField(Example(), "detector.pd_max", &why);
  EXPECT_EQ(CheckNumericValue(pd, 0.5), "");
  EXPECT_EQ(CheckNumericValue(pd, 1.5), "must be in [0.0, 1.0]");
  const auto frame = *FindNumericField(Example(), "events[0].first_frame", &why);
  EXPECT_EQ(CheckNumericValue(frame, 2.5), "must be an integer");
  EXPECT_EQ(CheckNumericValue(frame, 0), "must be in [1, 1000000]");
  const auto seed = *FindNumericField(Example(), "seed", &why);
  EXPECT_EQ(CheckNumericValue(seed, -1), "must be an integer in [0, 9007199254740992]");
  EXPECT_EQ(CheckNumericValue(seed, 42), "");
  const auto rate = *FindNumericField(Example(), "frame_rate_hz", &why);
  EXPECT_EQ(CheckNumericValue(rate, 0), "must be in (0.0, 240.0]");
}

TEST(NumericFieldPaths, SetAndGetGoThroughTheSameWalk) {
  Scenario s = Example();
  SetNumericField(&s, "occluders[1].position_m[0]", -3.5);
  EXPECT_EQ(s.occluders[1].position_m[0], -3.5);
  EXPECT_EQ(s.occluders[0].position_m[0], 0);
  SetNumericField(&s, "events[0].last_frame", 42);
  EXPECT_EQ(s.events[0].last_frame, 42);
  SetNumericField(&s, "seed", 7);
  EXPECT_EQ(s.seed, 7u);
  SetNumericField(&s, "entities[0].waypoints[0].speed_mps", 3);
  EXPECT_EQ(s.entities[0].waypoints[0].speed_mps, 3.0);
  EXPECT_EQ(GetNumericField(s, "events[0].last_frame"), 42.0);
  EXPECT_EQ(GetNumericField(s, "occluders[1].position_m[0]"), -3.5);
  EXPECT_FALSE(GetNumericField(s, "entities[0].waypoints[1].t_s").has_value());  // optional, unset
  EXPECT_FALSE(GetNumericField(s, "nope").has_value());
  EXPECT_THROW(SetNumericField(&s, "events[9].last_frame", 1), std::invalid_argument);
}

}  // namespace
}  // namespace skytrack::scenario
