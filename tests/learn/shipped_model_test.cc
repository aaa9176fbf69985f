// The shipped re-identification models (models/reid-plain.pt, models/reid-attn.pt) load and
// reproduce their cards' Rank-1 and mAP on the small fixed check dataset
// (learn::CheckDatasetOptions), which `skytrack train reid` scored them on.
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "learn/reid_dataset.h"
#include "learn/reid_eval.h"
#include "tests/learn/test_data.h"
#include "tracker/learned/embedder.h"

namespace skytrack::learn {
namespace {

namespace fs = std::filesystem;

const std::string& CheckDataset() {
  static const std::string dir = [] {
    const std::string d = testing::FreshDir("check");
    GenerateReidDataset(CheckDatasetOptions(d, SKYTRACK_SCENES_DIR));
    return d;
  }();
  return dir;
}

void ExpectReproducesCard(const std::string& name, const std::string& arch) {
  const fs::path model = fs::path(SKYTRACK_SOURCE_DIR) / "models" / (name + ".pt");
  const fs::path card_path = fs::path(SKYTRACK_SOURCE_DIR) / "models" / (name + ".json");
  ASSERT_TRUE(fs::is_regular_file(model)) << model;
  EXPECT_LE(fs::file_size(model), 10u * 1000 * 1000) << "a shipped model is at most 10 MB";
  nlohmann::json card;
  std::ifstream(card_path) >> card;
  EXPECT_EQ(card.at("arch"), arch);
  const auto& check = card.at("check");
  const ReidDatasetOptions o = CheckDatasetOptions("", "");
  EXPECT_EQ(check.at("dataset").at("identities"), o.identities);
  EXPECT_EQ(check.at("dataset").at("seed"), o.seed);
  const auto embedder = tracker::learned::ChipEmbedder::Load(model.string());
  EXPECT_EQ(embedder->arch(), arch);
  const ReidEvaluation e = EvaluateReidModel(*embedder, CheckDataset());
  // The same numbers up to BLAS and CPU differences in the last bits of a distance.
  EXPECT_NEAR(e.all.rank1, check.at("rank1").get<double>(), 0.035) << name;  // 2 of ~60 queries
  EXPECT_NEAR(e.all.mAP, check.at("mAP").get<double>(), 0.035) << name;
  // The card's calibration is what the comparator reads: a larger distance is less likely.
  EXPECT_LT(card.at("calibration").at("llr").at("b").get<double>(), 0) << name;
}

TEST(ShippedModels, PlainReproducesItsCard) { ExpectReproducesCard("reid-plain", "plain"); }
TEST(ShippedModels, AttentionReproducesItsCard) { ExpectReproducesCard("reid-attn", "attention"); }

}  // namespace
}  // namespace skytrack::learn
