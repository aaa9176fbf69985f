// The adaptive fuser (tracker/adaptive_fuser.h): its weights by condition, the conditions the
// fuser sees (box height, frames since update, camera turn), the weights file's strict reader.
#include "tracker/adaptive_fuser.h"

#include <filesystem>
#include <fstream>
#include <memory>

#include <gtest/gtest.h>

#include "core/error.h"
#include "tracker/configurations.h"
#include "tracker/fuser.h"
#include "tracker/options.h"

namespace skytrack::tracker {
namespace {

namespace fs = std::filesystem;

class EmptyState final : public SignatureState {
 public:
  std::unique_ptr<SignatureState> Clone() const override { return std::make_unique<EmptyState>(); }
};

// A comparator of constant scores: llr = `llr` for every pair, in the gate.
class Constant final : public SignatureComparator {
 public:
  explicit Constant(double llr) : llr_(llr) {}
  std::string name() const override { return "constant"; }
  std::unique_ptr<SignatureState> Initiate(const Observation&, const FrameContext&) const override {
    return std::make_unique<EmptyState>();
  }
  void Predict(SignatureState&, const FrameContext&) const override {}
  Score Compare(const SignatureState&, const Observation&, const FrameContext&) const override {
    return Score{llr_, 0, true};
  }
  std::unique_ptr<SignatureState> Update(const SignatureState&, const Observation&,
                                         const FrameContext&) const override {
    return std::make_unique<EmptyState>();
  }

 private:
  double llr_;
};

Observation Obs(double h) {
  Observation o;
  o.detection.box = {100, 100, 0.5 * h, h};
  return o;
}

std::unique_ptr<SimilarityFuser> Adaptive(const AdaptiveFusionWeights& w, double llr_k, double llr_v) {
  std::vector<SimilarityFuser::Child> c;
  c.push_back({std::make_unique<Constant>(llr_k), 0.5, true});
  c.push_back({std::make_unique<Constant>(llr_v), 0.5, false});
  return std::make_unique<SimilarityFuser>(std::move(c), std::make_shared<AdaptiveFusionWeights>(w));
}

TEST(AdaptiveFuser, WeightsSumToOneAtTheReferenceAndFollowTheConditions) {
  // Visual trusted more for larger boxes, kinematics less after misses.
  const AdaptiveFusionWeights w({0.6, 0.0, -0.5, 0.0}, {0.4, 0.2, 0.0, -0.4});
  double k = 0, v = 0;
  w.Weights({32, 0, 0}, &k, &v);
  EXPECT_NEAR(k, 0.6, 1e-12);
  EXPECT_NEAR(v, 0.4, 1e-12);
  w.Weights({128, 0, 0}, &k, &v);  // log2(128/32) = 2
  EXPECT_NEAR(v, 0.8, 1e-12);
  w.Weights({32, 10, 0}, &k, &v);  // 10 misses: phi_2 = 1
  EXPECT_NEAR(k, 0.1, 1e-12);
  w.Weights({32, 50, 0}, &k, &v);  // clamped at 10
  EXPECT_NEAR(k, 0.1, 1e-12);
  w.Weights({32, 0, 20}, &k, &v);  // turn clamped at 5 deg: phi_3 = 1
  EXPECT_NEAR(v, 0.0, 1e-12);
  w.Weights({4, 0, 0}, &k, &v);  // log2(4/32) = -3, clamped at -2
  EXPECT_NEAR(v, 0.0, 1e-12);   // 0.4 - 0.4, never negative
  const auto phi = FusionFeatures({1e9, -3, -1});
  EXPECT_DOUBLE_EQ(phi[1], 3.0);
  EXPECT_DOUBLE_EQ(phi[2], 0.0);
  EXPECT_DOUBLE_EQ(phi[3], 0.0);
}

TEST(AdaptiveFuser, EachPairIsWeighedByItsBoxHeightAndItsHypothesisMisses) {
  const AdaptiveFusionWeights w({0.6, 0.0, -0.5, 0.0}, {0.4, 0.2, 0.0, 0.0});
  auto f = Adaptive(w, 10.0, -4.0);
  FrameContext ctx;
  ctx.frame = 1;
  auto s = f->Initiate(Obs(32), ctx);
  EXPECT_NEAR(f->Compare(*s, Obs(32), ctx).llr(), 0.6 * 10 + 0.4 * -4, 1e-12);
  EXPECT_NEAR(f->Compare(*s, Obs(128), ctx).llr(), 0.6 * 10 + 0.8 * -4, 1e-12);
  // Misses count on the state, a clone keeps them, an update clears them.
  for (int i = 0; i < 5; ++i) f->Miss(*s, ctx);
  EXPECT_EQ(static_cast<const FusedState&>(*s).frames_since_update, 5);
  EXPECT_NEAR(f->Compare(*s, Obs(32), ctx).llr(), (0.6 - 0.25) * 10 + 0.4 * -4, 1e-12);
  EXPECT_EQ(static_cast<const FusedState&>(*s->Clone()).frames_since_update, 5);
  auto u = f->Update(*s, Obs(32), ctx);
  EXPECT_EQ(static_cast<const FusedState&>(*u).frames_since_update, 0);
  // The frame's batch scores as pair by pair.
  std::vector<const SignatureState*> states = {s.get(), u.get()};
  const std::vector<Observation> obs = {Obs(32), Obs(128)};
  std::vector<ComparePair> pairs = {{0, 0}, {0, 1}, {1, 0}, {1, 1}};
  std::vector<Score> batch;
  f->CompareBatch(states, obs, pairs, ctx, &batch);
  for (size_t k = 0; k < pairs.size(); ++k)
    EXPECT_NEAR(batch[k].llr(), f->Compare(*states[size_t(pairs[k].state)], obs[size_t(pairs[k].observation)], ctx).llr(), 1e-12) << k;
  // A model needs a gating child then a visual one.
  std::vector<SimilarityFuser::Child> one;
  one.push_back({std::make_unique<Constant>(1.0), 1.0, true});
  EXPECT_THROW(SimilarityFuser(std::move(one), std::make_shared<AdaptiveFusionWeights>(w)),
               std::invalid_argument);
}

TEST(AdaptiveFuser, TheCameraTurnIsTheAnglesBetweenOpticalAxes) {
  FrameMetadata a;
  a.frame = 1;
  a.sensor_latitude_deg = 51.0;
  a.sensor_longitude_deg = -1.8;
  a.sensor_true_altitude_m = 400;
  a.platform_heading_deg = 90;
  a.sensor_relative_elevation_deg = -30;
  a.sensor_hfov_deg = 10;
  a.sensor_vfov_deg = 7.5;
  FrameMetadata b = a;
  b.frame = 2;
  EXPECT_NEAR(CameraTurnDeg(&a, &b), 0.0, 1e-6);
  b.sensor_relative_elevation_deg = -33;  // the gimbal tilts 3 degrees
  EXPECT_NEAR(CameraTurnDeg(&a, &b), 3.0, 1e-6);
  EXPECT_EQ(CameraTurnDeg(nullptr, &b), 0.0);
  EXPECT_EQ(CameraTurnDeg(&a, nullptr), 0.0);
}

std::string Write(const std::string& name, const std::string& text) {
  const fs::path p = fs::temp_directory_path() / ("skytrack_adaptive_fuser_" + name + ".json");
  std::ofstream(p) << text;
  return p.string();
}

TEST(AdaptiveFuser, TheWeightsFileIsReadStrictlyNamingTheField) {
  const std::string good = Write("good", R"({"format": "skytrack-fuser-weights", "weights":
      {"kinematic": [0.6, 0, -0.5, 0], "visual": [0.4, 0.2, 0, 0]}, "card": {}})");
  const AdaptiveFusionWeights w = ReadAdaptiveFusionWeights(good);
  EXPECT_DOUBLE_EQ(w.kinematic()[2], -0.5);
  EXPECT_DOUBLE_EQ(w.visual()[1], 0.2);
  const std::pair<std::string, std::string> bad[] = {
      {"not JSON", "{"},
      {"format", R"({"format": "other", "weights": {}})"},
      {"weights", R"({"format": "skytrack-fuser-weights"})"},
      {"weights.visual", R"({"format": "skytrack-fuser-weights", "weights": {"kinematic": [1, 0, 0, 0], "visual": [1, 0]}})"},
      {"weights.kinematic[1]", R"({"format": "skytrack-fuser-weights", "weights": {"kinematic": [1, "x", 0, 0], "visual": [1, 0, 0, 0]}})"},
      {"must be > 0", R"({"format": "skytrack-fuser-weights", "weights": {"kinematic": [0, 0, 0, 0], "visual": [0, 0, 0, 0]}})"},
  };
  int i = 0;
  for (const auto& [expect, text] : bad) {
    const std::string path = Write("bad" + std::to_string(i++), text);
    try {
      ReadAdaptiveFusionWeights(path);
      ADD_FAILURE() << "accepted: " << text;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(expect), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
    }
  }
}

// The configuration's weights file is a model file: a missing one is bad input naming the
// option and the file, before anything runs.
TEST(AdaptiveFuser, AMissingWeightsFileIsAnInputErrorNamingTheOption) {
  TrackerSetup setup;
  setup.settings.push_back(ParseOptionSetting("adaptive-fuser.weights=/nonexistent/w.json", {"--set", 0, 0}));
  try {
    ResolveTracker("mht-geoekf-ssd-adaptive", setup);
    ADD_FAILURE() << "accepted a missing weights file";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("adaptive-fuser.weights"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("/nonexistent/w.json"), std::string::npos) << e.what();
  }
  // The shipped weights load.
  SequenceInfo info;
  info.image_width_px = 640;
  info.image_height_px = 480;
  EXPECT_NE(MakeTracker("mht-geoekf-ssd-adaptive", info, true), nullptr);
}

}  // namespace
}  // namespace skytrack::tracker
