// The built-in parts: one rule set each, what --set, a tracker file and the code check
// (option_rules.h).
#include "tests/tracker/option_rules.h"

#include <limits>
#include <memory>
#include <set>

#include <gtest/gtest.h>

#include "tests/common/error_of.h"
#include "tracker/adaptive_fuser.h"
#include "tracker/configurations.h"
#include "tracker/geo_ekf.h"
#include "tracker/greedy.h"
#include "tracker/mht/mht.h"
#include "tracker/parts.h"
#include "tracker/pixel_ekf.h"
#include "tracker/ssd.h"

namespace skytrack::tracker {
namespace {

using option_rules::ExpectOneRuleSet;

template <class T>
std::function<bool(const T&, std::string*)> IsValidOf() {
  return [](const T& t, std::string* error) { return t.IsValid(error); };
}

TEST(OptionRules, SetAndIsValidAgreeForEveryBuiltInPart) {
  ExpectOneRuleSet<GreedyOptions>("greedy", GreedyOptionTable(), IsValidOf<GreedyOptions>());
  ExpectOneRuleSet<mht::MhtOptions>("mht", mht::MhtOptionTable(), IsValidOf<mht::MhtOptions>());
  ExpectOneRuleSet<PixelEkfOptions>("pixel-ekf", PixelEkfOptionTable(), IsValidOf<PixelEkfOptions>());
  ExpectOneRuleSet<GeoEkfOptions>("geo-ekf", GeoEkfOptionTable(), IsValidOf<GeoEkfOptions>());
  ExpectOneRuleSet<SsdOptions>("ssd", SsdOptionTable(), IsValidOf<SsdOptions>());
  ExpectOneRuleSet<FuserWeights>("fuser", FuserOptionTable(), IsValidOf<FuserWeights>());
  ExpectOneRuleSet<ReacquireOptions>("reacquire", ReacquireOptionTable(), IsValidOf<ReacquireOptions>());
  // adaptive-fuser has one option, a file: no range to refuse (a missing file is refused where
  // it is set, tests/tracker/adaptive_fuser_test.cc).
  EXPECT_EQ(AdaptiveFuserOptionTable().specs().size(), 1u);
  EXPECT_EQ(AdaptiveFuserOptionTable().specs()[0].type, OptionType::kFile);
  // A part added to the registry gets its line above (parts this test binary registers itself
  // are named test-*; the learned parts are checked in tests/learn).
  const std::set<std::string> covered = {"greedy", "mht", "pixel-ekf", "geo-ekf", "ssd", "fuser",
                                         "reacquire", "adaptive-fuser"};
  for (const PartDefinition* p : ListParts()) {
    if (p->name.rfind("test-", 0) == 0) continue;
    EXPECT_TRUE(covered.count(p->name)) << p->name << ": no rule-set check";
  }
}

TEST(OptionRules, TheCodeSaysWhatSetSays) {
  mht::MhtOptions m;
  m.n_scan = 99;
  std::string error;
  EXPECT_FALSE(m.IsValid(&error));
  EXPECT_EQ(error, "n_scan: 99: must be in [0, 15]");
  TrackerSetup setup;
  setup.settings = {ParseOptionSetting("mht.n_scan=99", {"--set", 0, 0})};
  EXPECT_EQ(skytrack::testing::ErrorOf([&] { ResolveTracker("mht-ekf", setup); }),
            "--set: error: mht." + error);
  // The ranges the code used to check apart from the table: now the table's.
  m = {};
  m.max_leaves_per_tree = 10001;
  EXPECT_FALSE(m.IsValid(&error));
  EXPECT_EQ(error, "max_leaves_per_tree: 10001: must be in [1, 10000]");
  GreedyOptions g;
  g.max_misses = -1;
  EXPECT_FALSE(g.IsValid(&error));
  EXPECT_EQ(error, "max_misses: -1: must be in [0, 1000]");
  SsdOptions s;
  s.gallery_size = 101;
  EXPECT_FALSE(s.IsValid(&error));
  EXPECT_EQ(error, "gallery_size: 101: must be in [1, 100]");
  PixelEkfOptions p;
  p.meas_pos_std_frac = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(p.IsValid(&error));
  EXPECT_EQ(error, "meas_pos_std_frac: nan: must be a finite number");
  // A gate is checked as the probability it is the quantile of.
  p = {};
  p.gate_chi2 = 1e9;
  EXPECT_FALSE(p.IsValid(&error));
  EXPECT_EQ(error, "gate_probability: 1: must be in [0.5, 0.999999]");
  p.gate_chi2 = GateChi2FromProbability(0.5);
  EXPECT_TRUE(p.IsValid(&error)) << error;
  p.gate_chi2 = GateChi2FromProbability(0.999999);
  EXPECT_TRUE(p.IsValid(&error)) << error;
  FuserWeights w;
  w.visual_weight = 1.5;
  EXPECT_FALSE(w.IsValid(&error));
  EXPECT_EQ(error, "visual_weight: 1.5: must be in [0, 1]");
}

TEST(OptionRules, TheRuleBetweenOptionsNamesBoth) {
  mht::MhtOptions m;
  m.min_detection_probability = 0.95;  // above detection_probability 0.9
  std::string error;
  EXPECT_FALSE(m.IsValid(&error));
  EXPECT_EQ(error, "min_detection_probability, detection_probability: 0.95, 0.9: "
                   "min_detection_probability must be <= detection_probability");
  m.min_detection_probability = 0.9;
  EXPECT_TRUE(m.IsValid(&error)) << error;
  // What the constructor checks.
  m.n_scan = 16;
  EXPECT_THROW(mht::MakeMhtAssociator(m, std::make_unique<PixelEkfComparator>()), std::invalid_argument);
}

}  // namespace
}  // namespace skytrack::tracker
