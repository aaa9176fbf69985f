// MWIS solver: the branch and bound is exact (equal to brute force) and always independent.
#include "tracker/mht/mwis.h"

#include <random>
#include <vector>

#include <gtest/gtest.h>

namespace skytrack::tracker::mht {
namespace {

using Clock = MwisSolver::Clock;

Clock::time_point Far() { return Clock::now() + std::chrono::hours(1); }

// A random cluster shaped like MHT: items in groups (trees), keys (detections) shared between
// items of different groups, plus some items of one group sharing keys (common ancestors).
MwisProblem RandomProblem(std::mt19937_64& rng, int max_items) {
  std::uniform_int_distribution<int> n_items_d(1, max_items);
  const int n = n_items_d(rng);
  std::uniform_int_distribution<int> n_groups_d(1, std::max(1, n / 2 + 1));
  const int g = n_groups_d(rng);
  std::uniform_int_distribution<int> n_keys_d(1, 2 * n);
  const int k = n_keys_d(rng);
  std::uniform_int_distribution<int> group_d(0, g - 1), key_d(0, k - 1), keys_per_item_d(0, 4);
  std::uniform_real_distribution<double> w_d(0.01, 10.0);
  MwisProblem p;
  p.Clear();
  for (int i = 0; i < n; ++i) {
    std::vector<int> keys;
    const int m = keys_per_item_d(rng);
    for (int q = 0; q < m; ++q) {
      const int key = key_d(rng);
      if (std::find(keys.begin(), keys.end(), key) == keys.end()) keys.push_back(key);
    }
    // Integer weights sometimes, so that ties between different optimal sets occur.
    const double w = (i % 3 == 0) ? static_cast<double>(1 + key_d(rng) % 4) : w_d(rng);
    p.AddItem(w, group_d(rng), keys.data(), static_cast<int>(keys.size()));
  }
  return p;
}

double WeightOf(const MwisProblem& p, const std::vector<int>& chosen) {
  double w = 0;
  for (int i : chosen) w += p.weight[i];
  return w;
}

TEST(MwisSolver, BranchAndBoundEqualsBruteForceOnRandomTreeStructuredGraphs) {
  std::mt19937_64 rng(20240601);
  MwisSolver solver;
  MwisResult result;
  for (int trial = 0; trial < 600; ++trial) {
    const MwisProblem p = RandomProblem(rng, 16);
    const MwisResult brute = SolveMwisBruteForce(p);
    solver.Solve(p, Far(), &result);
    ASSERT_TRUE(result.exact) << "trial " << trial;
    ASSERT_TRUE(IsIndependent(p, result.chosen)) << "trial " << trial;
    ASSERT_NEAR(result.weight, WeightOf(p, result.chosen), 1e-9) << "trial " << trial;
    ASSERT_NEAR(result.weight, brute.weight, 1e-9)
        << "trial " << trial << " items " << p.num_items() << " groups " << p.num_groups;
  }
}

TEST(MwisSolver, GreedyIsIndependentAndNeverBetterThanExact) {
  std::mt19937_64 rng(7);
  MwisSolver solver;
  MwisResult exact, greedy;
  int strictly_worse = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const MwisProblem p = RandomProblem(rng, 16);
    solver.Solve(p, Far(), &exact);
    solver.SolveGreedy(p, &greedy);
    ASSERT_FALSE(greedy.exact);
    ASSERT_TRUE(IsIndependent(p, greedy.chosen));
    ASSERT_LE(greedy.weight, exact.weight + 1e-9);
    if (greedy.weight < exact.weight - 1e-9) ++strictly_worse;
  }
  // The random set is hard enough that the approximation is sometimes beaten.
  EXPECT_GT(strictly_worse, 0);
}

TEST(MwisSolver, LocalSearchIsIndependentBetweenGreedyAndExact) {
  std::mt19937_64 rng(11);
  MwisSolver solver;
  MwisResult exact, greedy, local;
  int beats_greedy = 0, reaches_exact = 0, greedy_short = 0;
  const MwisSolver::LocalSearchLimits limits;
  for (int trial = 0; trial < 300; ++trial) {
    const MwisProblem p = RandomProblem(rng, 16);
    solver.Solve(p, Far(), &exact);
    solver.SolveGreedy(p, &greedy);
    solver.SolveLocal(p, limits, &local);
    ASSERT_FALSE(local.exact);
    ASSERT_TRUE(IsIndependent(p, local.chosen)) << "trial " << trial;
    ASSERT_NEAR(local.weight, WeightOf(p, local.chosen), 1e-9) << "trial " << trial;
    ASSERT_GE(local.weight, greedy.weight - 1e-9) << "trial " << trial;
    ASSERT_LE(local.weight, exact.weight + 1e-9) << "trial " << trial;
    if (greedy.weight < exact.weight - 1e-9) {
      ++greedy_short;
      beats_greedy += local.weight > greedy.weight + 1e-9;
      reaches_exact += local.weight > exact.weight - 1e-9;
    }
  }
  // Where greedy + 1-swap falls short, windows of 8 groups recover most of the optimum.
  ASSERT_GT(greedy_short, 0);
  EXPECT_GT(beats_greedy, greedy_short / 2) << beats_greedy << " of " << greedy_short;
  EXPECT_GT(reaches_exact, greedy_short / 2) << reaches_exact << " of " << greedy_short;
}

// Many trees in a chain of shared detections: tree t's heavy leaf takes detections t and t + 1,
// its light leaf detection t alone. Greedy takes every other heavy leaf; the optimum (all light
// leaves plus the last heavy one) needs the whole chain changed. Local search, window by window,
// climbs to it; the same problem and limits give the same set every time.
TEST(MwisSolver, LocalSearchImprovesALongChainDeterministically) {
  MwisProblem p;
  p.Clear();
  const int trees = 60;
  for (int t = 0; t < trees; ++t) {
    const int both[2] = {t, t + 1};
    p.AddItem(3.0, t, both, 2);
    p.AddItem(2.0, t, both, 1);
  }
  MwisSolver solver;
  MwisResult greedy, local, again;
  solver.SolveGreedy(p, &greedy);
  solver.SolveLocal(p, {}, &local);
  solver.SolveLocal(p, {}, &again);
  ASSERT_TRUE(IsIndependent(p, local.chosen));
  EXPECT_EQ(local.chosen, again.chosen);
  EXPECT_GT(solver.improved_windows(), 0);
  EXPECT_DOUBLE_EQ(local.weight, 2.0 * (trees - 1) + 3.0);  // the optimum
  EXPECT_LT(greedy.weight, local.weight);
}

// Skipping the windows whose groups and neighbours kept their choices since they were solved
// without improvement changes nothing but the work: the same sets as re-solving every window, on
// random problems of many trees with small windows and node budgets (so that passes repeat and
// some windows run out of nodes), and on the chain.
TEST(MwisSolver, SkippingUnchangedWindowsGivesTheSameSets) {
  std::mt19937_64 rng(23);
  MwisSolver solver;
  MwisResult skip, full;
  int64_t skipped = 0;
  for (int trial = 0; trial < 200; ++trial) {
    const MwisProblem p = RandomProblem(rng, 80);
    MwisSolver::LocalSearchLimits limits;
    limits.window_groups = 3 + trial % 4;
    limits.window_nodes = trial % 2 ? 20 : 200;
    solver.SolveLocal(p, limits, &skip);
    skipped += solver.skipped_windows();
    limits.skip_unchanged_windows = false;
    solver.SolveLocal(p, limits, &full);
    EXPECT_EQ(solver.skipped_windows(), 0);
    ASSERT_EQ(skip.chosen, full.chosen) << "trial " << trial;
    ASSERT_EQ(skip.weight, full.weight) << "trial " << trial;
    ASSERT_LE(skip.nodes, full.nodes) << "trial " << trial;
  }
  EXPECT_GT(skipped, 0);
}

TEST(MwisSolver, OneItemPerGroupEvenWithoutSharedKeys) {
  // Two trees, no shared detections: the best leaf of each.
  MwisProblem p;
  p.Clear();
  p.AddItem(3.0, 0, nullptr, 0);
  p.AddItem(5.0, 0, nullptr, 0);
  p.AddItem(2.0, 1, nullptr, 0);
  MwisSolver solver;
  MwisResult r;
  solver.Solve(p, Far(), &r);
  EXPECT_EQ(r.chosen, (std::vector<int>{1, 2}));
  EXPECT_DOUBLE_EQ(r.weight, 7.0);
}

TEST(MwisSolver, PrefersTwoCompatibleTracksOverOneHeavyConflictingTrack) {
  // Tree 0 leaf a takes detections {0,1} (w 6); tree 1 leaf b takes {0} (w 4), tree 2 leaf c
  // takes {1} (w 4): b + c = 8 beats a, which greedy-by-weight alone would pick first.
  MwisProblem p;
  p.Clear();
  const int k01[] = {0, 1}, k0[] = {0}, k1[] = {1};
  p.AddItem(6.0, 0, k01, 2);
  p.AddItem(4.0, 1, k0, 1);
  p.AddItem(4.0, 2, k1, 1);
  MwisSolver solver;
  MwisResult r;
  solver.Solve(p, Far(), &r);
  EXPECT_TRUE(r.exact);
  EXPECT_EQ(r.chosen, (std::vector<int>{1, 2}));
}

TEST(MwisSolver, ExpiredDeadlineStillReturnsAnIndependentSetFlaggedInexact) {
  std::mt19937_64 rng(99);
  // A large dense cluster: 60 trees x 6 leaves over 40 detections.
  MwisProblem p;
  p.Clear();
  std::uniform_int_distribution<int> key_d(0, 39);
  std::uniform_real_distribution<double> w_d(0.5, 5.0);
  for (int g = 0; g < 60; ++g) {
    for (int l = 0; l < 6; ++l) {
      int keys[3] = {key_d(rng), key_d(rng), key_d(rng)};
      int n = 1;
      if (keys[1] != keys[0]) keys[n++] = keys[1];
      if (keys[2] != keys[0] && keys[2] != keys[1]) keys[n++] = keys[2];
      p.AddItem(w_d(rng), g, keys, n);
    }
  }
  MwisSolver solver;
  MwisResult r, greedy;
  solver.Solve(p, Clock::now() - std::chrono::seconds(1), &r);
  solver.SolveGreedy(p, &greedy);
  EXPECT_FALSE(r.exact);
  EXPECT_TRUE(IsIndependent(p, r.chosen));
  EXPECT_GE(r.weight, greedy.weight - 1e-9);
}

}  // namespace
}  // namespace skytrack::tracker::mht
