// The Market-1501 protocol on hand-computed examples: junk removal, CMC ranks, AP.
#include <gtest/gtest.h>

#include <stdexcept>

#include "eval/reid.h"

namespace skytrack::eval {
namespace {

// Gallery: g0 id1/c1 (junk for a c1 query of id 1), g1 id2/c2, g2 id1/c2, g3 id-1 (junk),
// g4 id0 (distractor), g5 id1/c3.
const std::vector<ReidEntry> kGallery = {{1, 1}, {2, 2}, {1, 2}, {-1, 3}, {0, 2}, {1, 3}};

TEST(ReidQuery, SameIdentitySameCameraAndJunkIdentityAreLeftOut) {
  const float d[] = {0.1f, 0.2f, 0.3f, 0.05f, 0.4f, 0.5f};
  // Ranked without junk: g1 (miss), g2 (good, rank 2), g4 (distractor miss), g5 (good, rank 4).
  const QueryResult r = EvaluateQuery({1, 1}, kGallery, d);
  EXPECT_EQ(r.first_good_rank, 2);
  EXPECT_EQ(r.good, 2);
  EXPECT_DOUBLE_EQ(r.average_precision, (1.0 / 2 + 2.0 / 4) / 2);
  EXPECT_TRUE(r.nearest.empty());  // not asked for
  // The three nearest ranked entries, junk left out as in the ranking.
  EXPECT_EQ(EvaluateQuery({1, 1}, kGallery, d, 3).nearest, (std::vector<int>{1, 2, 4}));
  EXPECT_EQ(EvaluateQuery({1, 1}, kGallery, d, 10).nearest, (std::vector<int>{1, 2, 4, 5}));
}

TEST(ReidQuery, AQueryFromAnotherCameraCountsTheSameCameraEntriesAsGood) {
  const float d[] = {0.1f, 0.2f, 0.3f, 0.05f, 0.4f, 0.5f};
  // Query id 1 seen by camera 4: g0, g2, g5 are all good; ranks 1, 3, 5 (g3 junk).
  const QueryResult r = EvaluateQuery({1, 4}, kGallery, d);
  EXPECT_EQ(r.first_good_rank, 1);
  EXPECT_EQ(r.good, 3);
  EXPECT_DOUBLE_EQ(r.average_precision, (1.0 + 2.0 / 3 + 3.0 / 5) / 3);
}

TEST(ReidQuery, TiesRankTheLowerGalleryIndexFirst) {
  const float d[] = {1, 1, 1, 1, 1, 1};
  // All equal: gallery order g1 (miss), g2 (good), g4, g5 (good).
  const QueryResult r = EvaluateQuery({1, 1}, kGallery, d);
  EXPECT_EQ(r.first_good_rank, 2);
}

TEST(Reid, CmcAndMapOverQueriesSkipThoseWithoutAGoodEntry) {
  const std::vector<ReidEntry> query = {{1, 1}, {2, 1}, {3, 1}};
  const std::vector<float> d = {
      0.1f, 0.2f, 0.3f, 0.05f, 0.4f, 0.5f,   // id 1: first good at rank 2, AP 0.5
      0.9f, 0.1f, 0.2f, 0.3f, 0.4f, 0.5f,    // id 2: g1 (c2) good at rank 1, AP 1
      0.1f, 0.2f, 0.3f, 0.4f, 0.5f, 0.6f};   // id 3: not in the gallery -> skipped
  const ReidScores s = EvaluateReid(query, kGallery, d);
  EXPECT_EQ(s.queries, 2);
  EXPECT_EQ(s.skipped_queries, 1);
  EXPECT_DOUBLE_EQ(s.rank1, 0.5);
  EXPECT_DOUBLE_EQ(s.rank5, 1.0);
  EXPECT_DOUBLE_EQ(s.rank10, 1.0);
  EXPECT_DOUBLE_EQ(s.mAP, 0.75);
  // Restricted to the first query (e.g. the look-alike subset).
  const ReidScores one = EvaluateReid(query, kGallery, d, {true, false, false});
  EXPECT_EQ(one.queries, 1);
  EXPECT_DOUBLE_EQ(one.rank1, 0.0);
  EXPECT_DOUBLE_EQ(one.rank5, 1.0);
  EXPECT_DOUBLE_EQ(one.mAP, 0.5);
}

TEST(Reid, MismatchedSizesAreRefused) {
  EXPECT_THROW(EvaluateReid({{1, 1}}, kGallery, {0.1f}), std::invalid_argument);
  EXPECT_THROW(EvaluateReid({{1, 1}}, kGallery, std::vector<float>(6, 0.f), {true, true}),
               std::invalid_argument);
}

}  // namespace
}  // namespace skytrack::eval
