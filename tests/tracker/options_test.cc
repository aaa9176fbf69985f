// Configurations composed from parts (tracker/configurations.h, parts.h, options.h): typed
// option tables, PART.KEY=VALUE settings and their error messages, model files resolved against
// the models directory (through a test-only learned part registered here), and settings that
// change what the tracker does.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <string>

#include <gtest/gtest.h>

#include "core/error.h"
#include "tests/common/error_of.h"
#include "tracker/configurations.h"
#include "tracker/fuser.h"
#include "tracker/gaussian.h"
#include "tracker/options.h"
#include "tracker/parts.h"
#include "test_sequence_util.h"

namespace skytrack::tracker {
namespace {

namespace fs = std::filesystem;
using testing::Det;
using testing::FreshDir;
using testing::WriteSequence;

const SourceLocation kSet{"--set", 0, 0};

TrackerSetup Settings(std::vector<std::string> texts) {
  TrackerSetup setup;
  for (const std::string& t : texts) setup.settings.push_back(ParseOptionSetting(t, kSet));
  return setup;
}

using skytrack::testing::ErrorOf;

TEST(Options, SettingsReachThePartsTypedOptions) {
  const ResolvedTracker r =
      ResolveTracker("mht-ekf-ssd", Settings({"mht.n_scan=5", "fuser.visual_weight=0.3",
                                              "ssd.gallery_size=2", "mht.n_scan=6",
                                              "pixel-ekf.gate_probability=0.999",
                                              "mht.output_missed_frames=true"}));
  const mht::MhtOptions mht = ReadMhtOptions(r.options.at("mht"));
  EXPECT_EQ(mht.n_scan, 6);  // a later setting wins
  EXPECT_TRUE(mht.output_missed_frames);
  EXPECT_EQ(mht.max_leaves_per_tree, mht::MhtOptions{}.max_leaves_per_tree);  // untouched: default
  EXPECT_EQ(ReadFuserWeights(r.options.at("fuser")).visual_weight, 0.3);
  EXPECT_EQ(ReadFuserWeights(r.options.at("fuser")).kinematic_weight, 0.5);
  EXPECT_EQ(ReadSsdOptions(r.options.at("ssd")).gallery_size, 2);
  EXPECT_EQ(ReadPixelEkfOptions(r.options.at("pixel-ekf")).gate_chi2, kChi2Dof4P999);
  // Without settings every part has its struct's defaults, the gate included.
  const ResolvedTracker d = ResolveTracker("mht-geoekf-ssd");
  EXPECT_EQ(ReadMhtOptions(d.options.at("mht")).n_scan, mht::MhtOptions{}.n_scan);
  EXPECT_EQ(ReadGeoEkfOptions(d.options.at("geo-ekf")).gate_chi2, kChi2Dof4P99);
  EXPECT_EQ(ReadGeoEkfOptions(d.options.at("geo-ekf")).accel_std_m_s2, GeoEkfOptions{}.accel_std_m_s2);
  EXPECT_EQ(ReadPixelEkfOptions(ResolveTracker("greedy-ekf").options.at("pixel-ekf")).gate_chi2,
            kChi2Dof4P99);
  EXPECT_EQ(ReadGreedyOptions(ResolveTracker("greedy-ekf").options.at("greedy")).max_misses,
            GreedyOptions{}.max_misses);
}

TEST(Options, GateProbabilityMapsToTheTableQuantiles) {
  EXPECT_EQ(GateChi2FromProbability(0.99), kChi2Dof4P99);
  EXPECT_EQ(GateChi2FromProbability(0.999), kChi2Dof4P999);
  // P(chi2_4 <= q) = 1 - exp(-q/2) (1 + q/2).
  const double q = GateChi2FromProbability(0.9);
  EXPECT_NEAR(1 - std::exp(-q / 2) * (1 + q / 2), 0.9, 1e-4);
}

TEST(Options, BadSettingsNameOptionValueAndRule) {
  const auto error = [](const std::string& name, const std::string& text) {
    return ErrorOf([&] { ResolveTracker(name, Settings({text})); });
  };
  EXPECT_EQ(error("mht-ekf", "mht.n_scan=99"), "--set: error: mht.n_scan: 99: must be in [0, 15]");
  EXPECT_EQ(error("mht-ekf", "mht.n_scan=-1"), "--set: error: mht.n_scan: -1: must be in [0, 15]");
  EXPECT_EQ(error("mht-ekf", "mht.n_scan=3.5"), "--set: error: mht.n_scan: 3.5: must be an integer");
  EXPECT_EQ(error("mht-ekf", "mht.n_scan="), "--set: error: mht.n_scan: must be an integer");
  EXPECT_EQ(error("mht-ekf", "mht.n_scan=99999999999999999999"),
            "--set: error: mht.n_scan: 99999999999999999999: must be an integer");
  EXPECT_EQ(error("mht-ekf", "mht.detection_probability=1"),
            "--set: error: mht.detection_probability: 1: must be in (0, 1)");
  EXPECT_EQ(error("mht-ekf", "mht.confirm_score=nan"),
            "--set: error: mht.confirm_score: nan: must be a finite number");
  EXPECT_EQ(error("mht-ekf", "mht.solver_budget_ms=-1"),
            "--set: error: mht.solver_budget_ms: -1: must be in [0, 1000000000]");
  EXPECT_EQ(error("mht-ekf", "pixel-ekf.meas_pos_std_frac=-0.1"),
            "--set: error: pixel-ekf.meas_pos_std_frac: -0.1: must be >= 0");
  EXPECT_EQ(error("mht-ekf", "pixel-ekf.per_axis_noise=1"),
            "--set: error: pixel-ekf.per_axis_noise: 1: must be true or false");
  EXPECT_EQ(error("mht-ekf-ssd", "fuser.visual_weight=0.3x"),
            "--set: error: fuser.visual_weight: 0.3x: must be a finite number");
  EXPECT_EQ(error("mht-ekf", "ssd.gallery_size=3"),
            "--set: error: ssd.gallery_size: 3: configuration mht-ekf has no part ssd; its parts: "
            "mht, pixel-ekf, reacquire");
  EXPECT_EQ(error("greedy-ekf", "mht.n_scan=3"),
            "--set: error: mht.n_scan: 3: configuration greedy-ekf has no part mht; its parts: "
            "greedy, pixel-ekf, reacquire");
  const std::string unknown_key = error("mht-ekf", "mht.nscan=3");
  EXPECT_EQ(unknown_key.rfind("--set: error: mht.nscan: 3: unknown option of mht; its options: n_scan, ", 0),
            0u) << unknown_key;
  const std::string unknown_part = error("mht-ekf", "mhtt.n_scan=3");
  EXPECT_EQ(unknown_part.rfind("--set: error: mhtt.n_scan: 3: unknown part mhtt; parts: greedy, mht, "
                               "pixel-ekf, geo-ekf, ssd, fuser", 0),
            0u) << unknown_part;
  EXPECT_EQ(error("mht-ekf", "n_scan=3"),
            "--set: error: n_scan: 3: an option is PART.KEY (e.g. mht.n_scan)");
  EXPECT_EQ(ErrorOf([] { ParseOptionSetting("mht.n_scan", kSet); }),
            "--set: error: mht.n_scan: must be PART.KEY=VALUE (e.g. mht.n_scan=5)");
}

TEST(Options, AFileLocationIsReportedAsFileLineColumn) {
  TrackerSetup setup;
  setup.settings.push_back({"mht.n_scan", "99", {"tracker.yaml", 3, 11}});
  EXPECT_EQ(ErrorOf([&] { ResolveTracker("mht-ekf", setup); }),
            "tracker.yaml:3:11: error: mht.n_scan: 99: must be in [0, 15]");
}

// The tables' ranges and the options structs' own checks agree: every default is in its range,
// and each finite closed bound builds every configuration that has the part.
TEST(Options, ARuleBetweenOptionsIsBadInputAtTheLastSettingOfThePart) {
  // Each value is in its own range; together they break min_detection_probability <= P_D.
  EXPECT_EQ(ErrorOf([] { ResolveTracker("mht-ekf", Settings({"mht.min_detection_probability=0.95"})); }),
            "--set: error: mht.min_detection_probability, detection_probability: 0.95, 0.9: "
            "min_detection_probability must be <= detection_probability");
  TrackerSetup setup = Settings({"mht.min_detection_probability=0.5"});
  setup.settings.push_back({"mht.detection_probability", "0.4", {"my.yaml", 3, 27}});
  EXPECT_EQ(ErrorOf([&] { ResolveTracker("mht-ekf", setup); }),
            "my.yaml:3:27: error: mht.min_detection_probability, detection_probability: 0.5, 0.4: "
            "min_detection_probability must be <= detection_probability");
  // Setting both consistently resolves, and so does a run whose other configurations lack mht.
  EXPECT_NO_THROW(ResolveTracker("mht-ekf", Settings({"mht.detection_probability=0.99",
                                                      "mht.min_detection_probability=0.95"})));
}

TEST(Options, EveryRangeBoundIsAcceptedByThePart) {
  for (const char* name : {"greedy-ekf", "mht-ekf-ssd", "mht-geoekf-ssd"}) {
    const TrackerSpec* spec = FindConfiguration(name);
    ASSERT_NE(spec, nullptr);
    for (const std::string& part : spec->Parts()) {
      for (const OptionSpec& o : FindPart(part)->options) {
        const std::string key = part + "." + o.key;
        if (o.type == OptionType::kInt || o.type == OptionType::kReal) {
          const double v = o.type == OptionType::kInt
                               ? static_cast<double>(std::get<int64_t>(o.default_value))
                               : std::get<double>(o.default_value);
          EXPECT_TRUE(o.range.Contains(v)) << key;
        }
        for (double bound : {o.range.min, o.range.max}) {
          const bool open = bound == o.range.min ? o.range.min_open : o.range.max_open;
          if (!std::isfinite(bound) || open) continue;
          const std::string text = FormatOptionValue(
              o.type == OptionType::kInt ? OptionValue{static_cast<int64_t>(bound)} : OptionValue{bound});
          SequenceInfo info;
          info.image_width_px = 640;
          info.image_height_px = 480;
          TrackerContext ctx;
          ctx.info = info;
          EXPECT_NO_THROW(MakeTracker(name, ctx, Settings({key + "=" + text}))) << key << "=" << text;
        }
      }
    }
  }
}

TEST(Options, EveryConfigurationResolvesWithItsDefaults) {
  for (const std::string& name : ListConfigurations()) {
    if (name.rfind("test-", 0) == 0) continue;  // this file's own
    const ResolvedTracker r = ResolveTracker(name);
    EXPECT_EQ(r.options.size(), FindConfiguration(name)->Parts().size()) << name;
  }
}

// Two targets moving apart for 40 frames.
fs::path TwoTargets(const fs::path& dir) {
  std::vector<Detection> d;
  for (int f = 1; f <= 40; ++f) {
    d.push_back(Det(f, 100 + 2.0 * f, 100));
    d.push_back(Det(f, 400 - 2.0 * f, 300));
  }
  return WriteSequence(dir, 40, d);
}

size_t Ids(const TrackerRun& run) {
  std::set<int> ids;
  for (const TrackBox& t : run.tracks) ids.insert(t.id);
  return ids.size();
}

TEST(Options, SettingsChangeTheTracksAsExpected) {
  const fs::path dir = TwoTargets(FreshDir());
  EXPECT_EQ(Ids(RunTracker("greedy-ekf", dir.string())), 2u);
  // A track needs more detections than the sequence has frames: none is output.
  EXPECT_TRUE(RunTracker("greedy-ekf", dir.string(), nullptr, Settings({"greedy.min_hits=41"})).tracks.empty());
  EXPECT_EQ(Ids(RunTracker("greedy-ekf", dir.string(), nullptr, Settings({"greedy.min_hits=40"}))), 2u);
  EXPECT_TRUE(RunTracker("mht-ekf", dir.string(), nullptr, Settings({"mht.confirm_hits=41"})).tracks.empty());
  // Setting a default changes nothing.
  const TrackerRun plain = RunTracker("mht-ekf-ssd", dir.string());
  const TrackerRun same = RunTracker("mht-ekf-ssd", dir.string(), nullptr,
                                     Settings({"mht.n_scan=3", "fuser.visual_weight=0.5"}));
  ASSERT_EQ(plain.tracks.size(), same.tracks.size());
  for (size_t i = 0; i < plain.tracks.size(); ++i) {
    EXPECT_EQ(plain.tracks[i].id, same.tracks[i].id);
    EXPECT_EQ(plain.tracks[i].box.x_px, same.tracks[i].box.x_px);
  }
  // N-scan 0 decides every frame at once: the tracks' decisions are still the two targets.
  EXPECT_EQ(Ids(RunTracker("mht-ekf", dir.string(), nullptr, Settings({"mht.n_scan=0"}))), 2u);
}

TEST(Options, BadSettingsAreFoundBeforeTheSequenceIsRead) {
  EXPECT_EQ(ErrorOf([] { RunTracker("mht-ekf", "/does/not/exist", nullptr, Settings({"mht.n_scan=99"})); }),
            "--set: error: mht.n_scan: 99: must be in [0, 15]");
}

TEST(Options, ARunChecksThatEverySettingHasAPartInSomeConfiguration) {
  TrackerSetup setup = Settings({"mht.n_scan=5"});
  setup.skip_absent_parts = true;
  EXPECT_NO_THROW(CheckTrackerSetup({"greedy-ekf", "mht-ekf"}, setup));
  // greedy-ekf has no mht part: skipped for it.
  EXPECT_EQ(ReadGreedyOptions(ResolveTracker("greedy-ekf", setup).options.at("greedy")).max_misses,
            GreedyOptions{}.max_misses);
  EXPECT_EQ(ErrorOf([&] { CheckTrackerSetup({"greedy-ekf"}, setup); }),
            "--set: error: mht.n_scan: 5: no configuration of this run has part mht; their parts: "
            "greedy, pixel-ekf, reacquire");
  // Range errors are found for the configurations that have the part.
  TrackerSetup bad = Settings({"mht.n_scan=16"});
  bad.skip_absent_parts = true;
  EXPECT_EQ(ErrorOf([&] { CheckTrackerSetup({"greedy-ekf", "mht-ekf"}, bad); }),
            "--set: error: mht.n_scan: 16: must be in [0, 15]");
}

TEST(Options, RegistriesRefuseDuplicatesAndPartsWithoutAFactory) {
  EXPECT_THROW(RegisterPart({"mht", PartRole::kAssociator, "", {}, nullptr,
                             [](const OptionValues&, std::unique_ptr<SignatureComparator> c) {
                               return mht::MakeMhtAssociator({}, std::move(c));
                             },
                             nullptr}),
               std::invalid_argument);
  EXPECT_THROW(RegisterPart({"no-factory", PartRole::kVisual, "", {}, nullptr, nullptr, nullptr}),
               std::invalid_argument);
  EXPECT_THROW(RegisterPart({"a.b", PartRole::kVisual, "", {}, nullptr, nullptr, nullptr}), std::invalid_argument);
  EXPECT_THROW(RegisterConfiguration({"mht-ekf", "", "mht", "pixel-ekf", "", {}}), std::invalid_argument);
  EXPECT_THROW(RegisterConfiguration({"test-no-kinematic", "", "mht", "", "", {}}), std::invalid_argument);
  EXPECT_THROW(RegisterPart({"test-fuser-no-factory", PartRole::kFuser, "", {}, nullptr, nullptr, nullptr}),
               std::invalid_argument);
  EXPECT_THROW(RegisterConfiguration({"test-no-fuser", "", "mht", "pixel-ekf", "ssd", {}, ""}),
               std::invalid_argument);
}

// ---- A registered fuser part (the adaptive fuser's slot): built by its own factory ----
struct TestFuserOptions {
  double visual_weight = 0.25;
};

const OptionTable<TestFuserOptions>& TestFuserTable() {
  static const auto t = OptionTable<TestFuserOptions>().Real(
      "visual_weight", &TestFuserOptions::visual_weight, OptionRange::Closed(0, 1), "visual weight");
  return t;
}

int* FuserBuilds() {
  static int builds = 0;
  return &builds;
}

TEST(FuserPart, ARegisteredFuserJoinsTheKinematicAndVisualPartsWithItsOwnOptions) {
  static const bool once = [] {
    PartDefinition p{"test-fuser", PartRole::kFuser, "test-only fuser", TestFuserTable().specs(),
                     nullptr, nullptr, nullptr};
    p.make_fuser = [](const OptionValues& v, std::unique_ptr<SignatureComparator> kinematic,
                      std::unique_ptr<SignatureComparator> visual, const PartContext&) {
      ++*FuserBuilds();
      const double w = TestFuserTable().Read(v).visual_weight;
      return MakeKinematicVisualFuser(std::move(kinematic), std::move(visual), 1 - w, w);
    };
    RegisterPart(std::move(p));
    TrackerSpec spec{"test-mht-ekf-ssd-fuser", "test", "mht", "pixel-ekf", "ssd", {}};
    spec.fuser = "test-fuser";
    RegisterConfiguration(spec);
    return true;
  }();
  (void)once;
  const TrackerSpec* spec = FindConfiguration("test-mht-ekf-ssd-fuser");
  ASSERT_NE(spec, nullptr);
  const std::vector<std::string> parts = spec->Parts();
  EXPECT_NE(std::find(parts.begin(), parts.end(), "test-fuser"), parts.end());
  EXPECT_EQ(std::find(parts.begin(), parts.end(), "fuser"), parts.end());
  // Its options are set like any part's; the built-in fuser's are not this configuration's.
  const ResolvedTracker r = ResolveTracker("test-mht-ekf-ssd-fuser", Settings({"test-fuser.visual_weight=0.75"}));
  EXPECT_EQ(TestFuserTable().Read(r.options.at("test-fuser")).visual_weight, 0.75);
  EXPECT_NE(ErrorOf([] { ResolveTracker("test-mht-ekf-ssd-fuser", Settings({"fuser.visual_weight=0.5"})); }), "");
  const int before = *FuserBuilds();
  const fs::path seq = TwoTargets(FreshDir("_fuser_seq"));
  const TrackerRun run = RunTracker("test-mht-ekf-ssd-fuser", seq.string(), nullptr, Settings({}));
  EXPECT_EQ(*FuserBuilds(), before + 1);
  EXPECT_FALSE(run.tracks.empty());
  EXPECT_NE(TrackersMarkdown().find("| `test-mht-ekf-ssd-fuser` | mht | pixel-ekf | ssd | test-fuser |"),
            std::string::npos);
}

// ---- A test-only learned part: a visual comparator whose weights are a model file ----
// The model file holds one line "llr VALUE": the comparator scores every pair with that llr.
struct TestModelOptions {
  std::string model = "test-default.model";  // relative: resolved against the models directory
};

class ConstantComparator final : public SignatureComparator {
 public:
  explicit ConstantComparator(double llr) : llr_(llr) {}
  std::string name() const override { return "test-model"; }
  std::unique_ptr<SignatureState> Initiate(const Observation&, const FrameContext&) const override {
    return std::make_unique<Empty>();
  }
  void Predict(SignatureState&, const FrameContext&) const override {}
  Score Compare(const SignatureState&, const Observation&, const FrameContext&) const override {
    return {llr_, 0, true};
  }
  std::unique_ptr<SignatureState> Update(const SignatureState&, const Observation&,
                                         const FrameContext&) const override {
    return std::make_unique<Empty>();
  }
  double llr() const { return llr_; }

 private:
  struct Empty final : SignatureState {
    std::unique_ptr<SignatureState> Clone() const override { return std::make_unique<Empty>(); }
  };
  double llr_;
};

const OptionTable<TestModelOptions>& TestModelTable() {
  static const auto t = OptionTable<TestModelOptions>().File(
      "model", &TestModelOptions::model, "weights: a text file 'llr VALUE'");
  return t;
}

double* LastLlr() {
  static double llr = 0;
  return &llr;
}

void RegisterTestModelPart() {
  static const bool once = [] {
    RegisterPart({"test-model", PartRole::kVisual, "test-only learned comparator",
                  TestModelTable().specs(),
                  [](const OptionValues& v, const PartContext&) -> std::unique_ptr<SignatureComparator> {
                    const std::string path = TestModelTable().Read(v).model;
                    std::ifstream in(path);
                    std::string word;
                    double llr = 0;
                    if (!(in >> word >> llr) || word != "llr")
                      throw InputError(path, "corrupt model file: expected 'llr VALUE'");
                    *LastLlr() = llr;
                    return std::make_unique<ConstantComparator>(llr);
                  },
                  nullptr, nullptr});
    RegisterConfiguration({"test-mht-ekf-model", "test", "mht", "pixel-ekf", "test-model", {}});
    return true;
  }();
  (void)once;
}

TEST(ModelFiles, ARelativeModelFileResolvesAgainstTheModelsDirectory) {
  RegisterTestModelPart();
  const fs::path models = FreshDir();
  std::ofstream(models / "tiny.model") << "llr 2.5\n";
  TrackerSetup setup = Settings({"test-model.model=tiny.model"});
  setup.models_dir = models.string();
  const ResolvedTracker r = ResolveTracker("test-mht-ekf-model", setup);
  EXPECT_EQ(r.options.at("test-model").File("model"), (models / "tiny.model").string());
  const fs::path seq = TwoTargets(FreshDir("_seq"));
  const TrackerRun run = RunTracker("test-mht-ekf-model", seq.string(), nullptr, setup);
  EXPECT_EQ(*LastLlr(), 2.5);
  EXPECT_EQ(Ids(run), 2u);
  // An absolute path is taken as it is.
  TrackerSetup absolute = Settings({"test-model.model=" + (models / "tiny.model").string()});
  absolute.models_dir = "/nowhere";
  EXPECT_NO_THROW(ResolveTracker("test-mht-ekf-model", absolute));
}

TEST(ModelFiles, AMissingModelFileIsAnInputErrorNamingTheFile) {
  RegisterTestModelPart();
  const fs::path models = FreshDir();
  TrackerSetup setup = Settings({"test-model.model=missing.model"});
  setup.models_dir = models.string();
  EXPECT_EQ(ErrorOf([&] { ResolveTracker("test-mht-ekf-model", setup); }),
            "--set: error: test-model.model: missing.model: model file not found: " +
                (models / "missing.model").string());
  // The part's default model file, looked up in the models directory.
  TrackerSetup defaults;
  defaults.models_dir = models.string();
  EXPECT_EQ(ErrorOf([&] { ResolveTracker("test-mht-ekf-model", defaults); }),
            "error: test-model.model: test-default.model: model file not found: " +
                (models / "test-default.model").string());
  std::ofstream(models / "test-default.model") << "llr 1\n";
  EXPECT_NO_THROW(ResolveTracker("test-mht-ekf-model", defaults));
}

TEST(ModelFiles, ACorruptModelFileIsAnInputErrorNamingTheFile) {
  RegisterTestModelPart();
  const fs::path models = FreshDir();
  std::ofstream(models / "bad.model") << "weights 0x00\n";
  TrackerSetup setup = Settings({"test-model.model=bad.model"});
  setup.models_dir = models.string();
  TrackerContext ctx;
  EXPECT_EQ(ErrorOf([&] { MakeTracker("test-mht-ekf-model", ctx, setup); }),
            (models / "bad.model").string() + ": error: corrupt model file: expected 'llr VALUE'");
}

}  // namespace
}  // namespace skytrack::tracker
