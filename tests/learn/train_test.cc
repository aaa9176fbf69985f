// Training and inference of the re-identification networks on a tiny simulated dataset: the loss
// falls, the same seed gives the same weights, batch and one-by-one embeddings agree, the
// calibration fit, the scoring of a trained model.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <tuple>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "core/error.h"
#include "learn/calibration.h"
#include "learn/market.h"
#include "learn/reid_eval.h"
#include "learn/train.h"
#include "tests/learn/embedding_checks.h"
#include "tests/learn/test_data.h"
#include "tracker/learned/embedder.h"
#include "tracker/sequence.h"

namespace skytrack::learn {
namespace {

namespace fs = std::filesystem;
using tracker::learned::ChipEmbedder;
using testing::ExpectFastPathEqualsTraining;
using testing::QueryChips;

TrainOptions TinyTraining(const std::string& data, const std::string& out, const std::string& arch) {
  TrainOptions o;
  o.arch = arch;
  o.data_dir = data;
  o.out_path = out;
  o.p = 4;
  o.k = 3;
  o.epochs = 100;
  o.learning_rate = 1e-3;
  o.embedding_dim = 32;
  return o;
}

// A fresh folder NAME with a tiny generated dataset of 12 identities.
std::string TwelveIdentities(const std::string& name) {
  const std::string dir = testing::FreshDir(name);
  auto data = testing::TinyOptions(dir);
  data.identities = 12;
  GenerateReidDataset(data);
  return dir;
}

TEST(TrainReid, AttentionLossFallsAndTheModelEmbedsBatchAsOneByOne) {
  const std::string dir = testing::FreshDir("train");
  GenerateReidDataset(testing::TinyOptions(dir));
  auto o = TinyTraining(dir, dir + "/attn.pt", "attention");
  o.max_steps = 40;
  const TrainResult r = TrainReid(o);
  ASSERT_EQ(r.steps, 40);
  auto mean = [&](size_t from, size_t n) {
    double s = 0;
    for (size_t i = from; i < from + n; ++i) s += r.step_loss[i];
    return s / double(n);
  };
  EXPECT_LT(mean(30, 10), 0.9 * mean(0, 10)) << "first " << mean(0, 10) << " last " << mean(30, 10);
  const int steps_per_epoch = r.training_chips / (o.p * o.k);  // an epoch: the split's chips
  EXPECT_EQ(r.epoch_loss.size(), size_t((40 + steps_per_epoch - 1) / steps_per_epoch));
  EXPECT_GT(r.chips_per_s, 0);
  EXPECT_EQ(r.training_masks, r.training_chips) << "every training chip has its mask";

  const auto embedder = ChipEmbedder::Load(o.out_path, 1);
  EXPECT_EQ(embedder->arch(), "attention");
  EXPECT_EQ(embedder->dim(), 32);
  const std::vector<cv::Mat> chips = QueryChips(dir);
  ASSERT_GE(chips.size(), 4u);
  const auto batch = embedder->Embed(chips);
  ASSERT_EQ(batch.rows, int(chips.size()));
  for (size_t i = 0; i < chips.size(); ++i) {
    const auto one = embedder->Embed({chips[i]});
    for (int d = 0; d < one.dim; ++d)
      ASSERT_NEAR(one.row(0)[d], batch.row(int(i))[d], 1e-5) << "chip " << i << " dim " << d;
  }
  EXPECT_THROW(embedder->Embed({cv::Mat(10, 10, CV_8UC3)}), std::invalid_argument);

  // Scored under the Market-1501 protocol, with the look-alike subset of the manifest.
  const ReidEvaluation e = EvaluateReidModel(*embedder, dir);
  EXPECT_EQ(e.query_images, int(chips.size()));
  EXPECT_GT(e.all.queries, 0);
  EXPECT_GE(e.all.rank5, e.all.rank1);
  ASSERT_TRUE(e.lookalike.has_value());
  EXPECT_LT(e.lookalike->queries, e.all.queries);
  // And by the size its camera drew a person at: the bands split the queries.
  ASSERT_FALSE(e.by_size.empty());
  int in_bands = 0;
  for (const auto& [band, scores] : e.by_size) {
    EXPECT_GT(scores.queries, 0) << band;
    in_bands += scores.queries + scores.skipped_queries;
  }
  EXPECT_EQ(in_bands, e.all.queries + e.all.skipped_queries);
}

TEST(TrainReid, TheSameSeedAndThreadsGiveTheSameWeights) {
  const std::string dir = TwelveIdentities("seed");
  auto o = TinyTraining(dir, dir + "/a.pt", "plain");
  o.max_steps = 3;
  TrainReid(o);
  o.out_path = dir + "/b.pt";
  TrainReid(o);
  o.out_path = dir + "/c.pt";
  o.seed = 2;
  TrainReid(o);
  const std::vector<cv::Mat> chips = QueryChips(dir);
  const auto a = ChipEmbedder::Load(dir + "/a.pt")->Embed(chips);
  const auto b = ChipEmbedder::Load(dir + "/b.pt")->Embed(chips);
  const auto c = ChipEmbedder::Load(dir + "/c.pt")->Embed(chips);
  EXPECT_EQ(a.data, b.data);
  EXPECT_NE(a.data, c.data);
}

TEST(TrainReid, BadOptionsAndTooFewIdentitiesAreInputErrors) {
  const std::string dir = testing::FreshDir("few");
  auto data = testing::TinyOptions(dir);
  data.identities = 4;
  GenerateReidDataset(data);
  auto o = TinyTraining(dir, dir + "/m.pt", "plain");
  o.p = 16;
  try {
    TrainReid(o);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("fewer than P = 16"), std::string::npos) << e.what();
  }
  // The frame-grey-world input needs each chip's frame colour: without the file, the file named.
  fs::remove(fs::path(dir) / kFrameColourFile);
  o.p = 2;
  o.input_norm = "frame-grey-world";
  try {
    TrainReid(o);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("frame_colour.csv"), std::string::npos) << e.what();
  }
  o.input_norm = "fixed";
  o.p = 16;
  o.arch = "resnet";
  std::string error;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_EQ(error, "--arch: resnet: must be plain or attention");
  o.arch = "plain";
  o.input_px = 101;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_EQ(error, "--input-px: 101: must be in [32, 100]");
  o.input_px = 31;
  EXPECT_FALSE(o.IsValid(&error));
  o.input_px = 64;
  o.downscale_fraction = 1.5;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_EQ(error, "--downscale-fraction: 1.500000: must be in [0, 1]");
  o.downscale_fraction = 0.2;
  o.brightness_min = 1.5;  // above the max
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_EQ(error.rfind("--brightness-min/--brightness-max: 1.500000, 1.400000", 0), 0u) << error;
  o.brightness_min = 0.6;
  o.input_norm = "per-pixel";
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_EQ(error, "--input-norm: per-pixel: must be fixed, chip-brightness, chip-colour or frame-grey-world");
  o.input_norm = "fixed";
  o.base_channels = 4;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_EQ(error, "--base-channels: 4: must be in [8, 128]");
  o.base_channels = 32;
  o.extra_blocks = 5;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_EQ(error, "--extra-blocks: 5: must be in [0, 4]");
  o.extra_blocks = 0;
  o.label_smoothing = 0.5;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_EQ(error, "--label-smoothing: 0.500000: must be in [0, 0.5)");
  o.label_smoothing = 0.1;
  o.random_erasing = -0.1;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_EQ(error, "--random-erasing: -0.100000: must be in [0, 1]");
  o.random_erasing = 0.5;
  o.weight_decay = 1;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_EQ(error, "--weight-decay: 1.000000: must be in [0, 1)");
  o.weight_decay = 5e-4;
  o.lr_schedule = "linear";
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_EQ(error, "--lr-schedule: linear: must be step or cosine");
  o.lr_schedule = "cosine";
  EXPECT_TRUE(o.IsValid(&error)) << error;
}

// --camera-balanced: an identity's chips round-robin over its cameras, so the first K of a
// batch span as many cameras as it has; each chip once, in its shuffled order within a camera.
TEST(TrainReid, CameraBalancedPicksTakeTheCamerasInTurn) {
  //                              chip: 0  1  2  3  4  5  6
  const std::vector<int> camera_of = {1, 1, 1, 2, 2, 3, 1};
  EXPECT_EQ(RoundRobinOverCameras({6, 0, 3, 1, 5, 4, 2}, camera_of),
            (std::vector<size_t>{6, 3, 5, 0, 4, 1, 2}));
  EXPECT_EQ(RoundRobinOverCameras({4, 3, 2}, camera_of), (std::vector<size_t>{4, 2, 3}));
  EXPECT_TRUE(RoundRobinOverCameras({}, camera_of).empty());
  EXPECT_THROW(RoundRobinOverCameras({7}, camera_of), std::invalid_argument);
}

// A chip-brightness model sees a chip under dimmer light (every pixel x 0.6) as the same chip, a
// chip-colour model also one under a colour cast (each channel its own factor); a fixed model
// sees neither as the same. The choice is kept in the model file.
TEST(TrainReid, NormalisedInputsIgnoreAGlobalChangeOfLight) {
  const std::string dir = TwelveIdentities("input_norm");
  const std::vector<cv::Mat> chips = QueryChips(dir);
  std::vector<cv::Mat> dim, cast;
  for (const cv::Mat& c : chips) {
    cv::Mat d, t;
    c.convertTo(d, CV_8UC3, 0.6);
    cv::multiply(c, cv::Scalar(0.75, 0.6, 0.5), t);
    dim.push_back(d);
    cast.push_back(t);
  }
  // Mean distance of each chip to its changed self, and to the next chip.
  auto distances = [](const tracker::learned::Embeddings& a, const tracker::learned::Embeddings& b) {
    double self = 0, between = 0;
    for (int i = 0; i < a.rows; ++i) {
      self += tracker::learned::EuclideanDistance(a.row(i), b.row(i), a.dim) / a.rows;
      between += tracker::learned::EuclideanDistance(a.row(i), a.row((i + 1) % a.rows), a.dim) / a.rows;
    }
    return std::pair{self, between};
  };
  // The frames' colours (a stand-in: each chip's own mean), changed with the light.
  std::vector<cv::Scalar> frame, frame_dim, frame_cast;
  for (const cv::Mat& c : chips) {
    const cv::Scalar m = cv::mean(c);
    frame.push_back(m);
    frame_dim.push_back(m * 0.6);
    frame_cast.push_back(cv::Scalar(m[0] * 0.75, m[1] * 0.6, m[2] * 0.5));
  }
  for (const std::string norm : {"fixed", "chip-brightness", "chip-colour", "frame-grey-world"}) {
    auto o = TinyTraining(dir, dir + "/" + norm + ".pt", "attention");
    o.max_steps = 3;
    o.input_norm = norm;
    TrainReid(o);
    const auto embedder = ChipEmbedder::Load(o.out_path, 1);
    EXPECT_EQ(embedder->needs_frame_colour(), norm == "frame-grey-world");
    const auto e = embedder->Embed(chips, frame);
    ASSERT_GE(e.rows, 2);
    const auto [dim_self, between] = distances(e, embedder->Embed(dim, frame_dim));
    const double cast_self = distances(e, embedder->Embed(cast, frame_cast)).first;
    // Invariant: only the 8-bit rounding of the changed chip is left.
    if (norm == "fixed") EXPECT_GT(dim_self, 0.1 * between) << norm;
    else EXPECT_LT(dim_self, 0.05 * between) << norm;
    if (norm == "chip-colour" || norm == "frame-grey-world") EXPECT_LT(cast_self, 0.05 * between) << norm;
    else EXPECT_GT(cast_self, 0.1 * between) << norm;
    if (norm == "frame-grey-world") {
      // The frame, not the chip, is the reference: the same chips under other frames' colours
      // embed elsewhere; a wrong count of colours is refused.
      EXPECT_GT(distances(e, embedder->Embed(chips, frame_cast)).first, 0.1 * between);
      EXPECT_THROW(embedder->Embed(chips, {frame.front()}), std::invalid_argument);
      // The training identities' own figures come out (fit on the training split).
      const ReidEvaluation fit = EvaluateOnTrainingSplit(*embedder, dir);
      EXPECT_GT(fit.all.queries, 0);
      EXPECT_EQ(fit.colour_reference, "frame");
    }
  }
}

// The input side and the backbone's width and depth are kept in the model file: a model loads
// with the network it was trained with (a wrong one would not take its weights).
TEST(TrainReid, TheInputSideAndTheBackboneAreKeptInTheModelFile) {
  const std::string dir = TwelveIdentities("input_px");
  const std::vector<cv::Mat> chips = QueryChips(dir);
  for (const char* arch : {"plain", "attention"}) {
    std::map<std::pair<int, int>, int> parameters;  // (base channels, extra blocks) -> weights
    for (const auto& [side, base, extra] : {std::tuple{100, 32, 0}, {48, 32, 0}, {48, 16, 0}, {48, 16, 1}}) {
      const std::string what = std::string(arch) + " " + std::to_string(side) + " " +
                               std::to_string(base) + "/" + std::to_string(extra);
      auto o = TinyTraining(dir, dir + "/" + arch + std::to_string(side) + "_" + std::to_string(base) +
                                     "_" + std::to_string(extra) + ".pt", arch);
      o.max_steps = 1;
      o.input_px = side;
      o.base_channels = base;
      o.extra_blocks = extra;
      TrainReid(o);
      const auto embedder = ChipEmbedder::Load(o.out_path, 1);
      EXPECT_EQ(embedder->input_px(), side) << what;
      if (side == 48) parameters[{base, extra}] = embedder->parameters();
      const auto e = embedder->Embed(chips);  // 100x100 chips in, whatever the side inside
      EXPECT_EQ(e.rows, int(chips.size()));
      ExpectFastPathEqualsTraining(*embedder, chips, what);
    }
    const int narrow = parameters[{16, 0}], deeper = parameters[{16, 1}], wide = parameters[{32, 0}];
    EXPECT_LT(narrow, wide) << arch;
    EXPECT_LT(narrow, deeper) << arch;
  }
}

TEST(ChipEmbedderLoad, MissingAndCorruptFilesAreInputErrorsNamingThem) {
  const std::string dir = testing::FreshDir("corrupt");
  const std::string missing = dir + "/none.pt", corrupt = dir + "/corrupt.pt";
  std::ofstream(corrupt) << "not a model";
  for (const std::string& path : {missing, corrupt}) {
    try {
      ChipEmbedder::Load(path);
      FAIL() << "expected InputError for " << path;
    } catch (const InputError& e) {
      EXPECT_EQ(std::string(e.what()).rfind(path, 0), 0u) << e.what();
    }
  }
}

// Quantile k / n of the standard normal (bisection on erf).
double NormalQuantile(double u) {
  double lo = -10, hi = 10;
  for (int it = 0; it < 80; ++it) {
    const double mid = 0.5 * (lo + hi);
    (0.5 * (1 + std::erf(mid / std::sqrt(2.0))) < u ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

TEST(OffsetLogistic, RecoversTheScaleOfOneTermGivenTheOther) {
  // Two independent features. x: same ~ N(2, 1), other ~ N(0, 1), llr_x = 2 x - 2. y: same ~
  // N(1, 1), other ~ N(-1, 1), llr_y = 2 y, given as the offset. The fit gives a = -2, b = 2.
  std::vector<double> sx, so, ox, oo;
  const int n = 120;
  for (int i = 1; i < n; ++i) {
    for (int j = 1; j < n; ++j) {
      const double qx = NormalQuantile(double(i) / n), qy = NormalQuantile(double(j) / n);
      sx.push_back(2 + qx);
      so.push_back(2 * (1 + qy));
      ox.push_back(qx);
      oo.push_back(2 * (-1 + qy));
    }
  }
  const OffsetLogisticFit f = FitLogisticWithOffset(sx, so, ox, oo);
  EXPECT_NEAR(f.b, 2.0, 0.15);  // the quantile grid's cut tails steepen the fit a little
  EXPECT_NEAR(f.a + f.b * 1.0, 0.0, 0.02);  // llr_x = 0 at x = 1, midway
  EXPECT_THROW(FitLogisticWithOffset(sx, {}, ox, oo), std::invalid_argument);
}

TEST(DistanceCalibration, RecoversTheLogLikelihoodRatioOfTwoGaussians) {
  // Same ~ N(1, 0.5), different ~ N(3, 0.5): llr(d) = ((d-3)^2 - (d-1)^2) / (2 * 0.25) = 16 - 8 d.
  std::vector<double> same, different;
  // Deterministic quantiles of the normal instead of random draws.
  for (int i = 1; i < 2000; ++i) {
    const double u = i / 2000.0;
    // Inverse normal CDF by bisection on erf.
    double lo = -10, hi = 10;
    for (int it = 0; it < 80; ++it) {
      const double mid = 0.5 * (lo + hi);
      (0.5 * (1 + std::erf(mid / std::sqrt(2.0))) < u ? lo : hi) = mid;
    }
    same.push_back(1 + 0.5 * lo);
    different.push_back(3 + 0.5 * lo);
  }
  const DistanceCalibration c = FitDistanceCalibration(same, different);
  EXPECT_NEAR(c.b, -8.0, 0.25);  // the quantile grid's tails bend the fit a little
  EXPECT_NEAR(c.a, 16.0, 0.5);
  EXPECT_NEAR(c.Llr(2.0), 0.0, 0.05);
  EXPECT_NEAR(c.same_mean, 1.0, 1e-3);
  EXPECT_EQ(c.same_histogram.size(), 20u);
  int total = 0;
  for (int n : c.different_histogram) total += n;
  EXPECT_EQ(total, int(different.size()));
  EXPECT_THROW(FitDistanceCalibration({}, {1.0}), std::invalid_argument);
}

}  // namespace
}  // namespace skytrack::learn
