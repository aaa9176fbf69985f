// The linear assignment is exactly optimal: checked against brute force on random small matrices.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <random>
#include <set>
#include <stdexcept>

#include "core/assignment.h"

namespace skytrack {
namespace {

// Minimum total over every injective map of the smaller side into the larger one.
double BruteForceMin(const Matrix& m) {
  const bool tall = m.rows > m.cols;
  const int small = tall ? m.cols : m.rows, large = tall ? m.rows : m.cols;
  std::vector<int> perm(large);
  std::iota(perm.begin(), perm.end(), 0);
  double best = std::numeric_limits<double>::infinity();
  // Every permutation of the large side; its first `small` entries give an injective map.
  do {
    double s = 0;
    for (int i = 0; i < small; ++i) s += tall ? m(perm[i], i) : m(i, perm[i]);
    best = std::min(best, s);
  } while (std::next_permutation(perm.begin(), perm.end()));
  return best;
}

// A complete assignment: min(rows, cols) pairs, distinct columns, total matches the entries.
void ExpectValid(const Matrix& m, const Assignment& a) {
  ASSERT_EQ(static_cast<int>(a.col_of_row.size()), m.rows);
  std::set<int> cols;
  double total = 0;
  for (int r = 0; r < m.rows; ++r) {
    const int c = a.col_of_row[r];
    if (c < 0) continue;
    ASSERT_LT(c, m.cols);
    EXPECT_TRUE(cols.insert(c).second) << "column " << c << " used twice";
    total += m(r, c);
  }
  EXPECT_EQ(static_cast<int>(cols.size()), std::min(m.rows, m.cols));
  EXPECT_NEAR(total, a.total, 1e-9);
}

TEST(Assignment, MatchesBruteForceOnRandomRealMatrices) {
  std::mt19937_64 rng(20261213);
  std::uniform_int_distribution<int> dim(1, 6);
  std::uniform_real_distribution<double> val(-5.0, 10.0);
  for (int trial = 0; trial < 600; ++trial) {
    const int rows = dim(rng), cols = dim(rng);  // fixed draw order (argument order is unspecified)
    Matrix m(rows, cols);
    for (double& x : m.data) x = val(rng);
    const Assignment a = SolveMinCost(m);
    ExpectValid(m, a);
    EXPECT_NEAR(a.total, BruteForceMin(m), 1e-9) << "trial " << trial << " " << m.rows << "x" << m.cols;
  }
}

TEST(Assignment, MatchesBruteForceWithManyTies) {
  // Small integer entries make many optimal assignments; the total must still be the optimum.
  std::mt19937_64 rng(7);
  std::uniform_int_distribution<int> dim(1, 7);
  std::uniform_int_distribution<int> val(0, 2);
  for (int trial = 0; trial < 600; ++trial) {
    const int rows = dim(rng), cols = dim(rng);  // fixed draw order (argument order is unspecified)
    Matrix m(rows, cols);
    for (double& x : m.data) x = val(rng);
    const Assignment a = SolveMinCost(m);
    ExpectValid(m, a);
    EXPECT_EQ(a.total, BruteForceMin(m)) << "trial " << trial;
  }
}

TEST(Assignment, MaxWeightIsMinCostOfTheNegation) {
  std::mt19937_64 rng(11);
  std::uniform_int_distribution<int> dim(1, 6);
  std::uniform_real_distribution<double> val(0.0, 1.0);
  for (int trial = 0; trial < 300; ++trial) {
    const int rows = dim(rng), cols = dim(rng);  // fixed draw order
    Matrix m(rows, cols), neg;
    for (double& x : m.data) x = val(rng);
    neg = m;
    for (double& x : neg.data) x = -x;
    const Assignment a = SolveMaxWeight(m);
    ExpectValid(m, a);
    EXPECT_NEAR(a.total, -BruteForceMin(neg), 1e-9);
  }
}

TEST(Assignment, ConstantMatrixGivesTheIdentityLikeScipy) {
  const Matrix m(4, 4, 1.0);
  const Assignment a = SolveMinCost(m);
  EXPECT_EQ(a.col_of_row, (std::vector<int>{0, 1, 2, 3}));
}

TEST(Assignment, TallMatrixLeavesTheWorstRowsUnassigned) {
  Matrix m(3, 2);
  m.data = {5, 9,   // row 0
            1, 8,   // row 1
            7, 2};  // row 2
  const Assignment a = SolveMinCost(m);
  EXPECT_EQ(a.col_of_row, (std::vector<int>{-1, 0, 1}));
  EXPECT_EQ(a.total, 3.0);
}

TEST(Assignment, KnownThreeByThreeOptimum) {
  // Greedy on the smallest entry (1 at (0,0)) gives 1 + 5 + 3 = 9; the optimum is 2 + 2 + 3 = 7.
  Matrix m(3, 3);
  m.data = {1, 2, 9,
            2, 5, 9,
            9, 9, 3};
  const Assignment a = SolveMinCost(m);
  EXPECT_EQ(a.col_of_row, (std::vector<int>{1, 0, 2}));
  EXPECT_EQ(a.total, 7.0);
}

TEST(Assignment, EmptyMatrixHasNoPairs) {
  EXPECT_TRUE(SolveMinCost(Matrix(0, 3)).col_of_row.empty());
  EXPECT_EQ(SolveMinCost(Matrix(2, 0)).col_of_row, (std::vector<int>{-1, -1}));
}

TEST(Assignment, RejectsNonFiniteEntries) {
  Matrix m(2, 2, 1.0);
  m(1, 0) = std::nan("");
  EXPECT_THROW(SolveMinCost(m), std::invalid_argument);
  m(1, 0) = std::numeric_limits<double>::infinity();
  EXPECT_THROW(SolveMaxWeight(m), std::invalid_argument);
}

TEST(Assignment, LargeRandomMatrixBeatsEveryPairwiseSwap) {
  // No brute force at 60x80; an optimal assignment admits no improving swap of two rows' columns
  // and no improving move of a row to an unused column.
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> val(0.0, 100.0);
  Matrix m(60, 80);
  for (double& x : m.data) x = val(rng);
  const Assignment a = SolveMinCost(m);
  ExpectValid(m, a);
  std::set<int> used(a.col_of_row.begin(), a.col_of_row.end());
  for (int r = 0; r < m.rows; ++r) {
    const int cr = a.col_of_row[r];
    for (int s = r + 1; s < m.rows; ++s) {
      const int cs = a.col_of_row[s];
      EXPECT_LE(m(r, cr) + m(s, cs), m(r, cs) + m(s, cr) + 1e-9);
    }
    for (int c = 0; c < m.cols; ++c) {
      if (!used.count(c)) {
        EXPECT_LE(m(r, cr), m(r, c) + 1e-9);
      }
    }
  }
}

}  // namespace
}  // namespace skytrack
