// The commands end to end: dataset reid, train reid (a few steps), eval-reid, and bad input.
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "tests/common/command.h"
#include "tests/learn/test_data.h"
#include "tracker/adaptive_fuser.h"
#include "tracker/reacquire_stage.h"

namespace skytrack::learn {
namespace {

namespace fs = std::filesystem;

using RunResult = skytrack::testing::CommandResult;
using skytrack::testing::Slurp;

RunResult RunSkytrack(const std::string& dir, const std::string& args) {
  return skytrack::testing::RunSkytrack(args, dir);
}

TEST(LearnCommands, DatasetTrainAndEvalReidWriteTheModelTheCardAndTheScores) {
  const std::string dir = testing::FreshDir("cmd");
  const std::string data = dir + "/data";
  RunResult r = RunSkytrack(dir, "dataset reid --out '" + data +
                             "' --identities 16 --group-size 4 --cameras 2 --frames 6 "
                             "--chips-per-camera 3 --width 320 --height 240");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("train identities"), std::string::npos) << r.out;
  ASSERT_TRUE(fs::is_directory(data + "/bounding_box_train"));

  r = RunSkytrack(dir, "train reid --arch plain --data '" + data + "' --out '" + dir +
                   "/m.pt' --epochs 2 --p 2 --k 2 --seed 3");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  // Off a terminal: one progress line per epoch (for logs), nothing else.
  EXPECT_NE(r.err.find("train: epoch 1/2 loss "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("train: epoch 2/2 loss "), std::string::npos) << r.err;
  size_t lines = 0;  // (a sanitizer build adds its own report at exit: count ours only)
  for (size_t at = r.err.find("train: "); at != std::string::npos; at = r.err.find("train: ", at + 1)) ++lines;
  EXPECT_EQ(lines, 2u) << r.err;
  const auto card = nlohmann::json::parse(Slurp(dir + "/m.json"));
  EXPECT_EQ(card["arch"], "plain");
  EXPECT_EQ(card["epochs"], 2);
  EXPECT_EQ(card["seed"], 3);
  EXPECT_EQ(card["threads"], 1);
  EXPECT_TRUE(card["blas"].is_string());
  EXPECT_EQ(card["loss"]["epoch_mean"].size(), 2u);
  EXPECT_EQ(card["data"]["manifest"]["options"]["identities"], 16);
  for (const char* key : {"rank1", "rank5", "rank10", "mAP"}) EXPECT_TRUE(card["eval"][key].is_number()) << key;
  // The exact commands that made the data and the model, and the fixed check dataset's scores.
  EXPECT_NE(card["commands"]["dataset"].get<std::string>().find("--identities 16 --seed 1 --cameras 2"),
            std::string::npos) << card["commands"];
  EXPECT_NE(card["commands"]["train"].get<std::string>().find("--arch plain"), std::string::npos);
  EXPECT_NE(card["commands"]["train"].get<std::string>().find("--seed 3"), std::string::npos);
  EXPECT_TRUE(card["check"]["rank1"].is_number());
  EXPECT_EQ(card["check"]["dataset"]["identities"], 40);
  EXPECT_FALSE(fs::exists(dir + "/m.pt.check")) << "the check dataset is removed";

  // --json and --ranked are written whole through a rename (core/file_io.h), not in place: a
  // file hard-linked to the old ones keeps its bytes, and no temporary file is left.
  std::ofstream(dir + "/old.txt") << "old\n";
  fs::create_hard_link(dir + "/old.txt", dir + "/s.json");
  fs::create_hard_link(dir + "/old.txt", dir + "/ranked.csv");
  r = RunSkytrack(dir, "eval-reid --model '" + dir + "/m.pt' --data '" + data + "' --json '" + dir +
                           "/s.json' --ranked '" + dir + "/ranked.csv'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(Slurp(dir + "/old.txt"), "old\n");
  for (const auto& e : fs::directory_iterator(dir))
    EXPECT_EQ(e.path().filename().string().find(".tmp-"), std::string::npos) << e.path();
  EXPECT_NE(r.out.find("rank1"), std::string::npos);
  const auto scores = nlohmann::json::parse(Slurp(dir + "/s.json"));
  for (const char* key : {"rank1", "rank5", "rank10", "mAP"}) {
    ASSERT_TRUE(scores[key].is_number()) << key;
    EXPECT_GE(scores[key].get<double>(), 0.0);
    EXPECT_LE(scores[key].get<double>(), 1.0);
    ASSERT_TRUE(scores["lookalike"][key].is_number()) << key;
  }
  EXPECT_EQ(scores["rank1"], card["eval"]["rank1"]);  // the card's score is reproduced

  // --ranked: a row per query, and its Rank-1 hits are the queries whose nearest entry is theirs.
  std::istringstream csv(Slurp(dir + "/ranked.csv"));
  std::string line;
  std::getline(csv, line);
  EXPECT_EQ(line.rfind("query,first_good_rank,average_precision,top1,distance1,", 0), 0u) << line;
  int rows = 0, hits = 0;
  while (std::getline(csv, line)) {
    std::vector<std::string> f;
    std::istringstream ls(line);
    for (std::string x; std::getline(ls, x, ',');) f.push_back(x);
    ASSERT_GE(f.size(), 5u) << line;
    ++rows;
    const bool hit = f[1] == "1";
    hits += hit;
    EXPECT_EQ(hit, f[3].substr(0, 4) == f[0].substr(0, 4)) << line;  // same identity digits
  }
  EXPECT_EQ(rows, scores["query_images"].get<int>());
  EXPECT_NEAR(double(hits) / scores["queries"].get<int>(), scores["rank1"].get<double>(), 1e-9);
}

// calibrate-reacquire on a small tracklet dataset: the file the reacquire part reads (every map
// with finite numbers, b <= 0, thresholds >= 0), its card (the commands that remake it, held-out
// figures), the same file the stage accepts; a dataset without images is exit 2 naming it.
TEST(LearnCommands, CalibrateReacquireWritesTheCalibrationTheStageReads) {
  const std::string dir = testing::FreshDir("calibrate");
  const std::string data = dir + "/data";
  RunResult r = RunSkytrack(dir, "dataset tracklets --out '" + data +
                             "' --sequences 4 --frames 60 --width 320 --height 240 --seed 7 "
                             "--test-fraction 0.25 --validation-fraction 0 --images --quiet");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = RunSkytrack(dir, "calibrate-reacquire --data '" + data + "' --out '" + dir +
                   "/cal.json' --appearance ssd --min-gap 1 --max-gap 4 --seed 3");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto cal = nlohmann::json::parse(Slurp(dir + "/cal.json"));
  EXPECT_EQ(cal["format"], "skytrack-reacquire-calibration");
  for (const char* name : {"none", "ssd"}) {
    const auto& m = cal["maps"][name];
    for (const char* key : {"a", "b", "max_abs_llr", "threshold_llr", "margin_llr"})
      EXPECT_TRUE(m[key].is_number()) << name << " " << key;
    EXPECT_LE(m["b"].get<double>(), 0) << name;
    EXPECT_GE(m["threshold_llr"].get<double>(), 0) << name;
  }
  EXPECT_NE(cal["card"]["dataset_command"].get<std::string>().find("--sequences 4 --seed 7"),
            std::string::npos) << cal["card"];
  EXPECT_NE(cal["card"]["calibrate_command"].get<std::string>().find("--seed 3"), std::string::npos);
  EXPECT_TRUE(cal["card"]["held_out_figures"]["ssd"]["precision"].is_number());
  EXPECT_NO_THROW(tracker::ReadReacquireCalibration(dir + "/cal.json"));
  // Without images: exit 2, naming the sequence.
  r = RunSkytrack(dir, "dataset tracklets --out '" + dir + "/noimg' --sequences 3 --frames 16 "
                   "--width 160 --height 120 --quiet");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = RunSkytrack(dir, "calibrate-reacquire --data '" + dir + "/noimg' --out '" + dir + "/x.json'");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("--images"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir + "/x.json"));
}

// calibrate-fuser on a small tracklet dataset: the weights file the adaptive-fuser part reads, its
// card (the commands that remake it, held-out pairs and AUCs); a configuration without a visual
// part and a dataset without images are exit 2 naming them.
TEST(LearnCommands, CalibrateFuserWritesTheWeightsTheAdaptiveFuserReads) {
  const std::string dir = testing::FreshDir("calibrate_fuser");
  const std::string data = dir + "/data";
  RunResult r = RunSkytrack(dir, "dataset tracklets --out '" + data +
                             "' --sequences 4 --frames 40 --width 320 --height 240 --seed 7 "
                             "--test-fraction 0.25 --validation-fraction 0 --images --quiet");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = RunSkytrack(dir, "calibrate-fuser --data '" + data + "' --out '" + dir +
                   "/w.json' --configuration mht-geoekf-ssd --seed 3");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto w = nlohmann::json::parse(Slurp(dir + "/w.json"));
  EXPECT_EQ(w["format"], "skytrack-fuser-weights");
  EXPECT_EQ(w["weights"]["kinematic"].size(), 4u);
  EXPECT_EQ(w["card"]["configuration"], "mht-geoekf-ssd");
  EXPECT_NE(w["card"]["dataset_command"].get<std::string>().find("--sequences 4 --seed 7"),
            std::string::npos) << w["card"];
  EXPECT_NE(w["card"]["calibrate_command"].get<std::string>().find("--seed 3"), std::string::npos);
  EXPECT_GT(w["card"]["fit_figures"]["pairs_same"].get<int>(), 0);
  EXPECT_TRUE(w["card"]["held_out_figures"]["auc_adaptive"].is_number());
  EXPECT_NO_THROW(tracker::ReadAdaptiveFusionWeights(dir + "/w.json"));
  // The file drives the adaptive fuser of a run.
  r = RunSkytrack(dir, "track '" + data + "/seq00001' --tracker mht-geoekf-ssd-adaptive --set "
                   "adaptive-fuser.weights='" + dir + "/w.json' --out '" + dir + "/t.txt'");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  r = RunSkytrack(dir, "calibrate-fuser --data '" + data + "' --out '" + dir + "/x.json' --configuration mht-ekf");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("mht-ekf"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir + "/x.json"));
}

TEST(LearnCommands, AMissingOrCorruptModelExitsTwoNamingTheFile) {
  const std::string dir = testing::FreshDir("cmdbad");
  const std::string corrupt = dir + "/corrupt.pt";
  std::ofstream(corrupt) << "PK\x03\x04 truncated";
  for (const std::string& model : {dir + "/missing.pt", corrupt}) {
    const RunResult r = RunSkytrack(dir, "eval-reid --model '" + model + "' --data '" + dir + "'");
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_EQ(r.err.rfind(model, 0), 0u) << r.err;
  }
  const RunResult r = RunSkytrack(dir, "train reid --arch nope --data '" + dir + "' --out '" + dir + "/x.pt'");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--arch: nope: must be plain or attention"), std::string::npos) << r.err;
}

// A model file in a folder that does not exist is refused before any training (it was written
// only after the first epoch, as an internal error).
TEST(LearnCommands, TrainReidRefusesAnOutFolderThatDoesNotExist) {
  const std::string dir = testing::FreshDir("cmdnoout");
  const RunResult missing = RunSkytrack(dir, "train reid --data '" + dir + "' --out '" + dir + "/missing/x.pt'");
  EXPECT_EQ(missing.exit_code, 2) << missing.err;
  EXPECT_NE(missing.err.find("--out: " + dir + "/missing/x.pt: its folder " + dir + "/missing must exist"),
            std::string::npos)
      << missing.err;
}

}  // namespace
}  // namespace skytrack::learn
