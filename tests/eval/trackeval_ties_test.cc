// Agreement with TrackEval on random sequences with integer boxes, where exact ties in the
// per-frame assignments are common (fixture and provenance: tests/eval/data/trackeval_ties/).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/mot_io.h"
#include "eval/evaluate.h"

namespace skytrack::eval {
namespace {

const std::string kDir = std::string(SKYTRACK_SOURCE_DIR) + "/tests/eval/data/trackeval_ties";

void ExpectAgrees(const nlohmann::json& mine, const nlohmann::json& ref, const std::string& seq) {
  for (const auto& [key, value] : ref.items()) {
    SCOPED_TRACE(seq + " " + key);
    ASSERT_TRUE(mine.contains(key));
    if (value.is_number_integer()) {
      EXPECT_EQ(mine[key].get<long>(), value.get<long>());
    } else {
      const double v = value.get<double>();
      EXPECT_NEAR(mine[key].get<double>(), v, 1e-12 * std::max(1.0, std::fabs(v)));
    }
  }
}

TEST(TrackEvalTies, RandomIntegerBoxSequencesMatchTrackEval) {
  std::ifstream in(kDir + "/expected.json");
  ASSERT_TRUE(in) << "missing fixture " << kDir;
  const nlohmann::json expected = nlohmann::json::parse(in);
  std::vector<SequenceMetrics> all;
  for (const std::string seq : {"seq1", "seq2", "seq3"}) {
    SequenceInput s;
    s.name = seq;
    s.gt_source = kDir + "/" + seq + "_gt.txt";
    s.tracks_source = kDir + "/" + seq + "_tracks.txt";
    s.gt = ReadGroundTruth(s.gt_source);
    s.tracks = ReadTracks(s.tracks_source);
    all.push_back(EvaluateSequence(s));
    ExpectAgrees(MetricsToJson(all.back()), expected.at(seq), seq);
  }
  ExpectAgrees(MetricsToJson(CombineSequences(all)), expected.at("OVERALL"), "OVERALL");
}

}  // namespace
}  // namespace skytrack::eval
