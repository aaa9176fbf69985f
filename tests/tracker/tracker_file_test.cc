#include "tracker/tracker_file.h"

#include <gtest/gtest.h>

#include "core/error.h"
#include "tests/common/error_of.h"
#include "tracker/configurations.h"

namespace skytrack::tracker {
namespace {

std::string ErrorOf(const std::string& text) {
  return skytrack::testing::ErrorOf([&] { ParseTrackerFile(text, "t.yaml"); });
}

TEST(TrackerFile, PartMappingsBecomeSettingsAtTheValuesPlace) {
  const auto s = ParseTrackerFile("# comment\nmht:\n  n_scan: 5\nfuser:\n  visual_weight: '0.3'\n",
                                  "t.yaml");
  ASSERT_EQ(s.size(), 2u);
  EXPECT_EQ(s[0].key, "mht.n_scan");
  EXPECT_EQ(s[0].value, "5");
  EXPECT_EQ(s[0].where.file, "t.yaml");
  EXPECT_EQ(s[0].where.line, 3);
  EXPECT_EQ(s[0].where.column, 11);
  EXPECT_EQ(s[1].key, "fuser.visual_weight");
  EXPECT_EQ(s[1].value, "0.3");
  EXPECT_EQ(s[1].where.line, 5);
}

TEST(TrackerFile, AnEmptyFileHoldsNoSettings) {
  EXPECT_TRUE(ParseTrackerFile("", "t.yaml").empty());
  EXPECT_TRUE(ParseTrackerFile("# nothing\n", "t.yaml").empty());
}

TEST(TrackerFile, BadShapesAreErrorsNamingThePlace) {
  EXPECT_EQ(ErrorOf("- mht\n"),
            "t.yaml:1:1: error: [...]: a tracker file maps part names to their options (e.g. mht: "
            "{n_scan: 5})");
  EXPECT_EQ(ErrorOf("mht: 5\n"),
            "t.yaml:1:6: error: mht: 5: must be a mapping of option keys to values (e.g. n_scan: 5)");
  EXPECT_EQ(ErrorOf("mht:\n  n_scan: [1, 2]\n"), "t.yaml:2:11: error: mht.n_scan: [...]: must be a single value");
  EXPECT_EQ(ErrorOf("mht:\n  n_scan: 1\n  n_scan: 2\n").rfind("t.yaml:3:3: error: ", 0), 0u)
      << ErrorOf("mht:\n  n_scan: 1\n  n_scan: 2\n");
  EXPECT_EQ(ErrorOf(",\n").rfind("t.yaml:1:1: error: invalid YAML", 0), 0u) << ErrorOf(",\n");
}

TEST(TrackerFile, ItsSettingsAreCheckedWhereTheyAreWritten) {
  TrackerSetup setup;
  setup.settings = ParseTrackerFile("mht:\n  n_scan: 99\n", "t.yaml");
  try {
    ResolveTracker("mht-ekf", setup);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "t.yaml:2:11: error: mht.n_scan: 99: must be in [0, 15]");
  }
  setup.settings = ParseTrackerFile("mht:\n  n_scan: 7\n", "t.yaml");
  EXPECT_EQ(ResolveTracker("mht-ekf", setup).options.at("mht").Int("n_scan"), 7);
}

TEST(TrackerFile, AMissingFileIsAnErrorNamingIt) {
  try {
    ReadTrackerFile("/does/not/exist.yaml");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(),
                 "/does/not/exist.yaml: error: cannot read the tracker file (missing, unreadable or a "
                 "directory)");
  }
}

}  // namespace
}  // namespace skytrack::tracker
