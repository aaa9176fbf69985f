// The Siamese comparators (tracker/learned/siamese.h) on a tiny trained model: the comparator
// contract (branch clones, per-frame batch = one by one, no-chip case), the model card's
// calibration, bad model files, and the configurations built through the registry.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "core/error.h"
#include "learn/market.h"
#include "learn/train.h"
#include "tests/learn/test_data.h"
#include "tests/tracker/option_rules.h"
#include "tracker/configurations.h"
#include "tracker/learned/learned_parts.h"
#include "tracker/learned/deepekf.h"
#include "tracker/learned/siamese.h"
#include "tracker/sequence.h"

namespace skytrack::tracker::learned {
namespace {

namespace fs = std::filesystem;

// One tiny model for every test of this file: 3 steps on the tiny dataset, and its card.
struct TinyModel {
  std::string dir, model, card;
  std::vector<cv::Mat> chips;  // query chips of the tiny dataset (8-bit)
  std::vector<int> identity;
};

const TinyModel& Model() {
  static const TinyModel m = [] {
    TinyModel t;
    t.dir = learn::testing::FreshDir("siamese");
    learn::GenerateReidDataset(learn::testing::TinyOptions(t.dir));
    learn::TrainOptions o;
    o.data_dir = t.dir;
    o.out_path = t.dir + "/tiny.pt";
    o.p = 4;
    o.k = 2;
    o.embedding_dim = 16;
    o.max_steps = 3;
    learn::TrainReid(o);
    t.model = o.out_path;
    t.card = t.dir + "/tiny.json";
    std::ofstream(t.card) << R"({"calibration": {"llr": {"a": 4.0, "b": -10.0}}})";
    for (const auto& im : learn::ReadMarketSplit(t.dir, learn::kQueryDir)) {
      const cv::Mat img = cv::imread(im.path, cv::IMREAD_COLOR);
      t.chips.push_back(CutChipPixels(img, {0, 0, double(img.cols), double(img.rows)}));
      t.identity.push_back(im.name.identity);
    }
    return t;
  }();
  return m;
}

Observation Obs(const cv::Mat& chip, int index) {
  Observation o;
  o.detection.box = {10, 10, 10, 20};
  o.chip_pixels = chip;
  if (!chip.empty()) o.chip = NormalizeChip(chip);
  o.index = index;
  return o;
}

SiameseOptions Options(const std::string& model) {
  SiameseOptions o;
  o.model = model;
  o.gallery_size = 2;
  return o;
}

TEST(SiameseComparator, LoadsTheModelAndItsCardsCalibration) {
  const SiameseComparator c("siamese", Options(Model().model));
  EXPECT_DOUBLE_EQ(c.llr_map().a, 4.0);
  EXPECT_DOUBLE_EQ(c.llr_map().b, -10.0);
  EXPECT_DOUBLE_EQ(c.Llr(0.1), 3.0);
  EXPECT_DOUBLE_EQ(c.Llr(100), -10.0);  // clamped at max_abs_llr
  EXPECT_EQ(CardPathOf("/a/b/reid-plain.pt"), "/a/b/reid-plain.json");
  EXPECT_EQ(CardPathOf("a.b/model"), "a.b/model.json");  // what train reid writes, one rule
}

TEST(SiameseComparator, SameChipScoresItsCalibratedMaximumAndNeverGates) {
  const SiameseComparator c("siamese", Options(Model().model));
  FrameContext f;
  f.frame = 1;
  const auto s = c.Initiate(Obs(Model().chips[0], -1), f);
  const Score same = c.Compare(*s, Obs(Model().chips[0], -1), f);
  EXPECT_TRUE(same.in_gate);
  EXPECT_NEAR(same.llr(), 4.0, 1e-4);  // distance 0
  const Score other = c.Compare(*s, Obs(Model().chips[1], -1), f);
  EXPECT_TRUE(other.in_gate);
  EXPECT_LT(other.llr(), same.llr());
}

TEST(SiameseComparator, BranchClonesAreIndependent) {
  const SiameseComparator c("siamese", Options(Model().model));
  FrameContext f;
  f.frame = 1;
  const auto root = c.Initiate(Obs(Model().chips[0], -1), f);
  auto clone = root->Clone();
  const auto child = c.Update(*clone, Obs(Model().chips[1], -1), f);
  const auto grandchild = c.Update(*child, Obs(Model().chips[2], -1), f);
  EXPECT_EQ(static_cast<const SiameseState&>(*root).gallery.size(), 1u);
  EXPECT_EQ(static_cast<const SiameseState&>(*clone).gallery.size(), 1u);
  EXPECT_EQ(static_cast<const SiameseState&>(*child).gallery.size(), 2u);
  EXPECT_EQ(static_cast<const SiameseState&>(*grandchild).gallery.size(), 2u);  // gallery_size
  // The root still scores chip 0 as itself; the grandchild has forgotten it.
  EXPECT_NEAR(c.Compare(*root, Obs(Model().chips[0], -1), f).llr(), 4.0, 1e-4);
}

TEST(SiameseComparator, FrameBatchGivesTheScoresOfOneByOneAndEmbedsEachDetectionOnce) {
  SiameseComparator batched("siamese", Options(Model().model));
  const SiameseComparator single("siamese", Options(Model().model));
  FrameContext f1, f2;
  f1.frame = 1;
  f2.frame = 2;
  const auto s_b = batched.Initiate(Obs(Model().chips[0], -1), f1);
  const auto s_s = single.Initiate(Obs(Model().chips[0], -1), f1);
  FrameInput frame;
  frame.context = f2;
  const size_t n = std::min<size_t>(6, Model().chips.size());
  for (size_t i = 0; i < n; ++i) frame.observations.push_back(Obs(Model().chips[i], int(i)));
  frame.observations.push_back(Obs(cv::Mat(), int(n)));  // no image
  batched.BeginFrame(frame);
  for (int pass = 0; pass < 3; ++pass)  // several hypotheses see the same detections
    for (const Observation& o : frame.observations)
      EXPECT_NEAR(batched.Compare(*s_b, o, f2).llr(), single.Compare(*s_s, o, f2).llr(), 1e-4);
  const auto cb = batched.Counters();
  EXPECT_EQ(cb.at("siamese_embedded"), double(n) + 1);  // the frame's chips once + the initiation
  EXPECT_EQ(cb.at("siamese_embedded_outside_frame"), 1);
  EXPECT_EQ(cb.at("siamese_no_chip"), 3);  // the chip-less detection, once per pass
  EXPECT_EQ(single.Counters().at("siamese_embedded"), 1 + 3.0 * double(n));
}

TEST(SiameseComparator, ComparatorsOfOneModelShareItsEmbedderAndRunAFramesChipsOnce) {
  SiameseComparator a("siamese", Options(Model().model));
  SiameseComparator b("siamese-attn", Options(Model().model));
  const std::shared_ptr<const ChipEmbedder> shared = ChipEmbedder::Shared(Model().model);
  EXPECT_EQ(shared, ChipEmbedder::Shared(Model().model));  // one per model file and threads
  FrameInput frame;
  frame.context.frame = 2;
  const size_t n = std::min<size_t>(5, Model().chips.size());
  ASSERT_GE(n, 2u);
  for (size_t i = 0; i < n; ++i) frame.observations.push_back(Obs(Model().chips[i], int(i)));
  const long before = shared->reused_batches();
  a.BeginFrame(frame);
  b.BeginFrame(frame);  // the same chips: the network runs once
  EXPECT_EQ(shared->reused_batches(), before + 1);
  // The reused rows are what a model of its own computes.
  std::vector<cv::Mat> chips;
  for (const Observation& o : frame.observations) chips.push_back(o.chip_pixels);
  const Embeddings own = ChipEmbedder::Load(Model().model)->Embed(chips);
  const Embeddings reused = shared->Embed(chips);
  EXPECT_EQ(shared->reused_batches(), before + 2);
  EXPECT_EQ(reused.data, own.data);
  // One pixel changed: embedded anew, not reused.
  chips[1] = chips[1].clone();
  chips[1].at<cv::Vec3b>(50, 50)[0] ^= 0xff;
  shared->Embed(chips);
  EXPECT_EQ(shared->reused_batches(), before + 2);
}

// The background cohort: a hypothesis scores a detection only by what it matches better than the
// frame's ground (the local background of the lowest-scored detections) does.
TEST(SiameseComparator, TheFramesGroundLowersWhatItMatchesAsWellAsTheDetection) {
  ASSERT_GE(Model().chips.size(), 4u);
  // A chip of bare ground: a flat colour with a little texture.
  cv::Mat ground(kChipSizePx, kChipSizePx, CV_8UC3, cv::Scalar(60, 110, 80));
  cv::Mat noise(ground.size(), CV_8UC3);
  cv::randu(noise, 0, 12);
  ground += noise;
  const SiameseComparator single("siamese", Options(Model().model));  // no frame: no cohort
  SiameseComparator cohort("siamese", Options(Model().model));
  FrameContext f1, f2;
  f1.frame = 1;
  f2.frame = 2;
  const auto on_ground = single.Initiate(Obs(ground, -1), f1);   // a track that began on clutter
  const auto on_person = single.Initiate(Obs(Model().chips[0], -1), f1);
  FrameInput frame;
  frame.context = f2;
  for (int i = 0; i < 3; ++i) {
    Observation o = Obs(i == 0 ? ground : Model().chips[size_t(i)], i);
    o.detection.score = 0.9 - 0.1 * i;
    o.background_pixels = i == 2 ? ground : Model().chips[3];  // the lowest-scored: ground
    frame.observations.push_back(o);
  }
  SiameseOptions one = Options(Model().model);
  one.background_patches = 1;
  SiameseComparator lowest("siamese", one);
  cohort.BeginFrame(frame);
  lowest.BeginFrame(frame);
  EXPECT_EQ(lowest.Counters().at("siamese_background_embedded"), 1);
  EXPECT_EQ(cohort.Counters().at("siamese_background_embedded"), 3);
  for (const auto* track : {on_ground.get(), on_person.get()}) {
    // What each background chip scores against this track, one by one.
    double ground_llr = 0;
    for (const Observation& o : frame.observations)
      ground_llr = std::max(ground_llr, single.Compare(*track, Obs(o.background_pixels, -1), f2).llr());
    const double lowest_llr =
        std::max(0.0, single.Compare(*track, Obs(frame.observations[2].background_pixels, -1), f2).llr());
    // Predict works the hypothesis's ground term out once for the frame: the same scores.
    auto predicted = track->Clone();
    cohort.Predict(*predicted, f2);
    EXPECT_EQ(static_cast<const SiameseState&>(*predicted).ground_frame, 2);
    for (const Observation& o : frame.observations) {
      const double plain = single.Compare(*track, o, f2).llr();
      EXPECT_NEAR(cohort.Compare(*track, o, f2).llr(), plain - ground_llr, 1e-4);
      EXPECT_NEAR(cohort.Compare(*predicted, o, f2).llr(), plain - ground_llr, 1e-4);
      EXPECT_NEAR(lowest.Compare(*track, o, f2).llr(), plain - lowest_llr, 1e-4);
    }
  }
  // The clutter track: the same ground again scored the calibrated maximum alone (distance 0);
  // with the frame's ground beside it, nothing.
  EXPECT_NEAR(single.Compare(*on_ground, frame.observations[0], f2).llr(), 4.0, 1e-4);
  EXPECT_NEAR(cohort.Compare(*on_ground, frame.observations[0], f2).llr(), 0.0, 1e-4);
  EXPECT_GT(cohort.Counters().at("siamese_background_lowered"), 0);
  // Off (0 patches): the scores of before.
  SiameseOptions off = Options(Model().model);
  off.background_patches = 0;
  SiameseComparator none("siamese", off);
  none.BeginFrame(frame);
  for (const Observation& o : frame.observations)
    EXPECT_NEAR(none.Compare(*on_ground, o, f2).llr(), single.Compare(*on_ground, o, f2).llr(), 1e-4);
  EXPECT_EQ(none.Counters().at("siamese_background_embedded"), 0);
  SiameseOptions bad = Options(Model().model);
  bad.background_patches = 101;
  EXPECT_THROW(SiameseComparator("siamese", bad), std::invalid_argument);
}

TEST(SiameseComparator, NoChipIsNeutralAndCounted) {
  const SiameseComparator c("siamese", Options(Model().model));
  FrameContext f;
  f.frame = 1;
  const auto empty = c.Initiate(Obs(cv::Mat(), -1), f);
  EXPECT_TRUE(static_cast<const SiameseState&>(*empty).gallery.empty());
  const Score a = c.Compare(*empty, Obs(Model().chips[0], -1), f);
  EXPECT_EQ(a.llr(), 0.0);
  const auto s = c.Initiate(Obs(Model().chips[0], -1), f);
  const Score b = c.Compare(*s, Obs(cv::Mat(), -1), f);
  EXPECT_EQ(b.llr(), 0.0);
  EXPECT_TRUE(b.in_gate);
  EXPECT_EQ(c.Counters().at("siamese_no_chip"), 2);
  // A missed detection's update keeps the gallery.
  const auto u = c.Update(*s, Obs(cv::Mat(), -1), f);
  EXPECT_EQ(static_cast<const SiameseState&>(*u).gallery.size(), 1u);
}

TEST(SiameseComparator, BadModelOrCardIsInputErrorNamingTheFile) {
  const std::string dir = learn::testing::FreshDir("siamese_bad");
  const std::string corrupt = dir + "/corrupt.pt";
  std::ofstream(corrupt) << "not a model";
  std::ofstream(dir + "/corrupt.json") << R"({"calibration": {"llr": {"a": 1, "b": -1}}})";
  try {
    SiameseComparator("siamese", Options(corrupt));
    FAIL() << "a corrupt model loaded";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(corrupt), std::string::npos) << e.what();
  }
  // A good model without its card, and with a card without a calibration.
  const std::string nocard = dir + "/nocard.pt";
  fs::copy_file(Model().model, nocard);
  try {
    SiameseComparator("siamese", Options(nocard));
    FAIL() << "a model without a card loaded";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(dir + "/nocard.json"), std::string::npos) << e.what();
  }
  std::ofstream(dir + "/nocard.json") << R"({"calibration": {"llr": {"a": 1, "b": 2}}})";
  EXPECT_THROW(SiameseComparator("siamese", Options(nocard)), InputError);  // b must be < 0
}

TEST(SiameseConfigurations, AreRegisteredAndBuildFromAModelsFolder) {
  RegisterLearnedParts();
  RegisterLearnedParts();  // idempotent
  for (const char* name : {"mht-ekf-siamese", "mht-ekf-siamese-attn"}) {
    const TrackerSpec* spec = FindConfiguration(name);
    ASSERT_NE(spec, nullptr) << name;
    EXPECT_EQ(spec->associator, "mht");
    EXPECT_EQ(spec->kinematic, "pixel-ekf");
  }
  EXPECT_EQ(FindConfiguration("mht-ekf-siamese")->visual, "siamese");
  EXPECT_EQ(FindConfiguration("mht-ekf-siamese-attn")->visual, "siamese-attn");
  // A models folder holding the tiny model under the shipped name.
  const std::string models = learn::testing::FreshDir("siamese_models");
  fs::copy_file(Model().model, models + "/reid-plain.pt");
  fs::copy_file(Model().card, models + "/reid-plain.json");
  TrackerSetup setup;
  setup.models_dir = models;
  SequenceInfo info;
  info.image_width_px = 320;
  info.image_height_px = 240;
  TrackerContext ctx;
  ctx.info = info;
  auto tracker = MakeTracker("mht-ekf-siamese", ctx, setup);
  ASSERT_NE(tracker, nullptr);
  EXPECT_EQ(tracker->name(), "mht-ekf-siamese");
  // Without the attention model in that folder: InputError naming the missing file.
  try {
    MakeTracker("mht-ekf-siamese-attn", ctx, setup);
    FAIL() << "built without its model";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("reid-attn.pt"), std::string::npos) << e.what();
  }
}

// One rule set per learned part too (issue 23 point 3): --set and the comparators' IsValid accept
// and refuse the same values with the same text, at every bound (tests/tracker/option_rules.h).
TEST(LearnedOptionRules, SetAndIsValidAgreeForTheLearnedParts) {
  RegisterLearnedParts();
  const auto siamese_valid = [](const SiameseOptions& o, std::string* e) { return o.IsValid(e); };
  const auto deepekf_valid = [](const DeepEkfOptions& o, std::string* e) { return o.IsValid(e); };
  option_rules::ExpectOneRuleSet<SiameseOptions>("siamese", SiameseOptionTable(), siamese_valid);
  option_rules::ExpectOneRuleSet<SiameseOptions>("siamese-attn", SiameseOptionTable(), siamese_valid);
  option_rules::ExpectOneRuleSet<DeepEkfOptions>("deepekf", DeepEkfOptionTable(), deepekf_valid);
  SiameseOptions bad;
  bad.background_patches = 101;
  std::string error;
  EXPECT_FALSE(bad.IsValid(&error));
  EXPECT_EQ(error, "background_patches: 101: must be in [0, 100]");
}

}  // namespace
}  // namespace skytrack::tracker::learned
