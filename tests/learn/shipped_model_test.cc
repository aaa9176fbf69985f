// The shipped re-identification models (models/reid-plain.pt, models/reid-attn.pt) load and
// reproduce their cards' Rank-1 and mAP on the small fixed check dataset
// (learn::CheckDatasetOptions), which `skytrack train reid` scored them on.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "learn/deepekf_data.h"
#include "learn/deepekf_eval.h"
#include "learn/reid_dataset.h"
#include "learn/tracklets.h"
#include "learn/reid_eval.h"
#include "tests/learn/embedding_checks.h"
#include "tests/learn/test_data.h"
#include "tracker/learned/deepekf_model.h"
#include "tracker/learned/embedder.h"

namespace skytrack::learn {
namespace {

namespace fs = std::filesystem;
using testing::ExpectFastPathEqualsTraining;
using testing::QueryChips;

// The check dataset in the looks the card names (cards before the rich looks: basic).
const std::string& CheckDataset(const std::string& looks) {
  static std::map<std::string, std::string> dirs;
  auto it = dirs.find(looks);
  if (it == dirs.end()) {
    const std::string d = testing::FreshDir("check_" + looks);
    ReidDatasetOptions o = CheckDatasetOptions(d, SKYTRACK_SCENES_DIR);
    o.looks = looks;
    GenerateReidDataset(o);
    it = dirs.emplace(looks, d).first;
  }
  return it->second;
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
  const std::string looks = check.at("dataset").value("looks", std::string("basic"));
  const ReidEvaluation e = EvaluateReidModel(*embedder, CheckDataset(looks));
  // The same numbers up to BLAS and CPU differences in the last bits of a distance.
  EXPECT_NEAR(e.all.rank1, check.at("rank1").get<double>(), 0.035) << name;  // 2 of ~60 queries
  EXPECT_NEAR(e.all.mAP, check.at("mAP").get<double>(), 0.035) << name;
  // The fast inference path embeds the check chips as the arithmetic of training does.
  ExpectFastPathEqualsTraining(*embedder, QueryChips(CheckDataset(looks)), name);
  // The card's calibration is what the comparator reads: a larger distance is less likely.
  EXPECT_LT(card.at("calibration").at("llr").at("b").get<double>(), 0) << name;
}

TEST(ShippedModels, PlainReproducesItsCard) { ExpectReproducesCard("reid-plain", "plain"); }
TEST(ShippedModels, AttentionReproducesItsCard) { ExpectReproducesCard("reid-attn", "attention"); }
// The embedding DeepEKF was trained with (a copy of the attention model of before the rich looks).
TEST(ShippedModels, DeepEkfsEmbedderReproducesItsCard) {
  ExpectReproducesCard("deepekf-reid", "attention");
}

// DeepEKF: models/deepekf.pt reproduces its card's association accuracy on the small fixed
// check set (learn::DeepEkfCheckDatasetOptions, the figure `skytrack train deepekf` recorded).
const std::string& DeepEkfCheckDataset() {
  static const std::string dir = [] {
    const std::string d = testing::FreshDir("deepekf_check");
    GenerateTrackletDataset(DeepEkfCheckDatasetOptions(d, SKYTRACK_SCENES_DIR));
    return d;
  }();
  return dir;
}

const fs::path kModels = fs::path(SKYTRACK_SOURCE_DIR) / "models";

TEST(ShippedModels, DeepEkfReproducesItsCard) {
  const fs::path model = kModels / "deepekf.pt";
  ASSERT_TRUE(fs::is_regular_file(model)) << model;
  EXPECT_LE(fs::file_size(model), 10u * 1000 * 1000) << "a shipped model is at most 10 MB";
  nlohmann::json card;
  std::ifstream(kModels / "deepekf.json") >> card;
  const auto& check = card.at("check");
  const TrackletDatasetOptions o = DeepEkfCheckDatasetOptions("", "");
  EXPECT_EQ(check.at("dataset").at("sequences"), o.sequences);
  EXPECT_EQ(check.at("dataset").at("seed"), o.seed);
  const std::string reid = (kModels / card.at("reid_model").get<std::string>()).string();
  const DeepEkfEvalResult r =
      EvaluateDeepEkf(DeepEkfCheckEvalOptions(model.string(), reid, DeepEkfCheckDataset()));
  EXPECT_EQ(r.overall.at("deepekf").samples, check.at("samples").get<long>());
  EXPECT_NEAR(r.overall.at("deepekf").association_accuracy,
              check.at("association_accuracy").get<double>(), 0.02);  // 8 of 400 samples
  EXPECT_GT(card.at("calibration").at("llr").at("b").get<double>(), 0);
  // The comparator's clutter null (on by default) reads the candidates' density from the card.
  const double rho = card.at("calibration").at("llr").at("negatives_log_density").get<double>();
  EXPECT_TRUE(std::isfinite(rho));
  EXPECT_LT(rho, 0);
}

// On a constructed case (a real one-frame-ahead sample of the check set, with distractors made
// by moving the true detection 3 box heights away, same chip and context) the trained model
// scores the tracklet's own next box highest.
TEST(ShippedModels, DeepEkfScoresTheOwnNextBoxHighest) {
  nlohmann::json card;
  std::ifstream(kModels / "deepekf.json") >> card;
  const auto model = tracker::learned::DeepEkfModel::Load((kModels / "deepekf.pt").string());
  const auto embedder = tracker::learned::ChipEmbedder::Load(
      (kModels / card.at("reid_model").get<std::string>()).string());
  const TrackletDataset data(DeepEkfCheckDataset());
  const std::vector<TrackletSequence> seqs = data.Load(Split::kTest);
  const std::vector<PreparedSequence> prepared = PrepareSequences(seqs, *embedder);
  SamplerOptions so;
  so.min_input = 4;
  so.min_detections_in_input = 3;
  so.min_horizon = so.max_horizon = 1;
  const std::vector<TrackletSample> draws = DrawSamples(seqs, so, 60, 11);
  tracker::learned::FeatureTrouble trouble;
  int right = 0;
  for (const TrackletSample& d : draws) {
    const DeepEkfSample s = BuildSample(prepared, d, model->config().max_steps, 16, &trouble);
    tracker::learned::TrackletInput t{s.steps, s.embeddings};
    const auto enc = model->Encode({t});
    const auto actx = model->ContextFeatures({s.anchor_context});
    tracker::learned::ProjectionInput p;
    p.encoding = enc[0].get();
    p.anchor_context = actx[0].get();
    p.horizon = s.horizon;
    const auto proj = model->Project({p});
    const auto cctx = model->ContextFeatures({s.candidate_contexts[size_t(s.true_candidate)]});
    const PreparedSequence& ps = prepared[size_t(d.sequence)];
    const auto& view = ps.views[size_t(d.target_frame - 1)];
    std::vector<tracker::learned::CandidateInput> cands;
    std::vector<BoundingBox> boxes;
    const BoundingBox truth = s.candidate_boxes[size_t(s.true_candidate)];
    const double h = std::max(1.0, s.anchor->box.h_px);
    for (const auto& [dx, dy] : std::vector<std::pair<double, double>>{{0, 0}, {3, 0}, {-3, 0}, {0, 3}, {0, -3}}) {
      Detection det;
      det.box = truth;
      det.box.x_px += dx * h;
      det.box.y_px += dy * h;
      boxes.push_back(det.box);
      const tracker::learned::DeepEkfStep step = tracker::learned::MakeStep(det, view);
      tracker::learned::CandidateInput c;
      c.encoding = enc[0].get();
      c.step = tracker::learned::StepFeatures(*s.anchor, step, s.anchor, view, &trouble);
      c.embedding = s.candidate_embeddings[size_t(s.true_candidate)].get();
      c.context = cctx[0].get();
      c.decoder = s.candidate_decoder;
      cands.push_back(c);
    }
    const auto latent = model->EncodeCandidates(cands);
    double best = -1e300;
    size_t best_k = 0;
    for (size_t k = 0; k < latent.size(); ++k) {
      const double ll = tracker::learned::DeepEkfLogLikelihood(
          latent[k], proj[0], tracker::learned::BoxTarget(*s.anchor, boxes[k]));
      if (ll > best) best = ll, best_k = k;
    }
    right += best_k == 0 ? 1 : 0;
  }
  EXPECT_GE(right, int(0.9 * double(draws.size()))) << right << " of " << draws.size();
}

}  // namespace
}  // namespace skytrack::learn
