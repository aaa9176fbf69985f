#pragma once
// Chips of a dataset's query split, and the check that the embedder's fast inference path gives
// the embeddings of the arithmetic it was trained with.
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "learn/market.h"
#include "tracker/learned/embedder.h"
#include "tracker/sequence.h"

namespace skytrack::learn::testing {

// The query chips of a Market-layout folder, cut as the tracker cuts them.
inline std::vector<cv::Mat> QueryChips(const std::string& dir) {
  std::vector<cv::Mat> chips;
  for (const auto& im : ReadMarketSplit(dir, kQueryDir)) {
    const cv::Mat img = cv::imread(im.path, cv::IMREAD_COLOR);
    chips.push_back(tracker::CutChipPixels(img, {0, 0, double(img.cols), double(img.rows)}));
  }
  return chips;
}

// Embed (channels-last, the hand-written area average) and EmbedAsTrained (NCHW, torch's
// adaptive average pooling) agree on every chip within float rounding: 1e-4 of the row's norm.
inline void ExpectFastPathEqualsTraining(const tracker::learned::ChipEmbedder& embedder,
                                         const std::vector<cv::Mat>& chips, const std::string& what) {
  ASSERT_FALSE(chips.empty()) << what;
  const auto fast = embedder.Embed(chips), reference = embedder.EmbedAsTrained(chips);
  ASSERT_EQ(fast.rows, reference.rows) << what;
  ASSERT_EQ(fast.dim, reference.dim) << what;
  for (int r = 0; r < fast.rows; ++r) {
    double norm = 0, worst = 0;
    for (int d = 0; d < fast.dim; ++d) {
      norm += double(reference.row(r)[d]) * reference.row(r)[d];
      worst = std::max(worst, std::abs(double(fast.row(r)[d]) - reference.row(r)[d]));
    }
    ASSERT_LE(worst, 1e-4 * std::max(1.0, std::sqrt(norm))) << what << ": chip " << r;
  }
}

}  // namespace skytrack::learn::testing
