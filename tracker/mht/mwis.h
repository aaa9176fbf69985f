#pragma once
// Maximum weighted independent set (MWIS) for one cluster of MHT track trees.
//
// Items are track hypotheses (leaves) with positive weights, grouped by tree: at most one item per
// group may be chosen (leaves of one tree are alternatives). Two items also conflict when they
// share a key (a detection of some frame). The solver exploits the group structure: a depth-first
// branch and bound that branches per group over "one of its compatible items, heaviest first"
// and "none", with the upper bound
//   sum over undecided groups of the heaviest item compatible with the choices so far,
// which is admissible (each undecided group adds at most one item, and an item incompatible now
// stays incompatible deeper in the search). At every node the undecided groups are split into
// connected components of the remaining conflict graph, solved independently (AND/OR search;
// their optima add up), which keeps clusters of many nearly independent targets cheap. The
// branching group is the one with the fewest compatible items (ties: heaviest item): young trees
// that link established ones are decided first, after which the rest falls apart into
// single-tree components solved by their best compatible item. The incumbent starts from the
// greedy + 1-swap solution. Exact unless the deadline stops it.
// Reference: Papageorgiou and Salpukas, "The maximum weight independent set problem for data
// association in multiple hypothesis tracking", 2009 (MWIS formulation of the global hypothesis).
#include <chrono>
#include <cstdint>
#include <utility>
#include <memory>
#include <vector>

namespace skytrack::tracker::mht {

// One cluster's problem in compact form (indices are local to the cluster).
struct MwisProblem {
  std::vector<double> weight;     // per item, > 0
  std::vector<int> group;         // per item, in [0, num_groups)
  std::vector<int> key_begin;     // per item i, its keys are keys[key_begin[i] .. key_begin[i+1])
  std::vector<int> keys;          // key ids in [0, num_keys)
  int num_groups = 0;
  int num_keys = 0;

  int num_items() const { return static_cast<int>(weight.size()); }
  void Clear();
  // Appends an item; keys must be distinct within an item.
  void AddItem(double w, int group_id, const int* item_keys, int num_item_keys);
};

struct MwisResult {
  std::vector<int> chosen;  // item indices, increasing
  double weight = 0;
  bool exact = false;       // true when the branch and bound finished (proved optimal)
  int64_t nodes = 0;        // branch-and-bound nodes visited
};

// Reusable solver (keeps its buffers between calls: no allocation in steady state).
class MwisSolver final {
 public:
  using Clock = std::chrono::steady_clock;

  // Exact branch and bound; stops at `deadline` and returns the best set found (exact = false).
  void Solve(const MwisProblem& problem, Clock::time_point deadline, MwisResult* result);
  // Greedy by decreasing weight, then 1-swap local search (insert one item, remove the chosen
  // items it conflicts with, when that gains weight) until no move improves. Never exact.
  void SolveGreedy(const MwisProblem& problem, MwisResult* result);
  // For clusters too large for the exact search: the same presolve and greedy + 1-swap start,
  // then large-neighbourhood search. Each window is a group and its neighbours in the conflict
  // graph (groups holding a key in common, breadth first, nearest first) up to
  // `window_groups` groups; with every other group held at its current choice, the window is
  // re-solved exactly by the branch and bound (at most `window_nodes` nodes; a window that
  // runs out keeps its choice) and takes the better choice. Windows are centred on every group
  // in branching order, in passes, until a pass improves nothing or `max_passes` are done.
  // Never worse than SolveGreedy; never exact. result->nodes: nodes over all windows;
  // improved_windows(): the windows that raised the weight in the last call. Deterministic.
  struct LocalSearchLimits {
    int window_groups = 8;
    int64_t window_nodes = 200;
    int max_passes = 3;
    // Skip a window solved without improvement whose groups and neighbours kept their choices
    // since (the same result, tested); false re-solves every window of every pass.
    bool skip_unchanged_windows = true;
    // Wall clock: no window starts after it (greedy + 1-swap is always done).
    Clock::time_point deadline = Clock::time_point::max();
  };
  void SolveLocal(const MwisProblem& problem, const LocalSearchLimits& limits, MwisResult* result);
  int64_t improved_windows() const { return improved_windows_; }
  // Windows of the last SolveLocal skipped as unchanged since they were solved without improvement.
  int64_t skipped_windows() const { return skipped_windows_; }
  // Work budget of the next Solve calls, in branch-and-bound nodes (a deterministic measure of
  // time: the same problem stops at the same node on every machine). Default: unlimited.
  void set_node_limit(int64_t nodes) { node_limit_ = nodes; }

 private:
  void Reduce(const MwisProblem& problem);
  void Prepare(const MwisProblem& problem);
  void Greedy(const MwisProblem& problem);
  bool SolveGroups(const std::vector<int>& groups, double floor, int depth, double* value,
                   std::vector<int>* items);
  bool SolveComponent(const std::vector<int>& groups, double floor, int depth, double* value,
                      std::vector<int>* items);
  // Fills (*components)[0 .. count) (the vectors beyond are kept for their capacity) and
  // (*compatible) with the groups' compatible items, each group's at [split_begin_, split_end_).
  int Split(const std::vector<int>& groups, std::vector<std::vector<int>>* components,
            std::vector<int>* compatible);
  // `compatible`: the items the Split of these groups found (Split's third argument).
  double ForestBound(const std::vector<int>& groups, const std::vector<int>& compatible);
  void SortChildCandidates(int v);
  double JointChildren(int v, int item);
  bool Compatible(int item) const;
  void Choose(int item, int delta);

  const MwisProblem* p_ = nullptr;
  // Groups ordered for branching; items of each group sorted by decreasing weight.
  std::vector<int> group_order_, group_items_begin_, group_items_;
  std::vector<int> key_use_;         // number of chosen items holding each key
  std::vector<int> stack_, best_;
  // Component splitting (Split).
  std::vector<int64_t> key_stamp_;
  std::vector<int> key_group_, uf_, comp_index_;
  // Per group, from the last Split that held it: its heaviest item compatible with the choices
  // then (-1: none) and where its compatible items lie in that Split's list. SolveGroups' and
  // SolveComponent's bounds and the forest bound read them: a component's groups are split again
  // only below it.
  std::vector<int> split_best_, split_begin_, split_end_;
  // Presolve (Reduce): the reduced problem and its items' indices in the original.
  MwisProblem reduced_;
  std::vector<int> red_map_, red_group_begin_, red_group_items_, red_cursor_, red_mark_, red_touched_;
  std::vector<char> red_keep_;
  std::vector<double> red_group_max_, red_values_;
  std::vector<std::vector<int>> red_key_items_;
  // Forest bound (ForestBound), indexed by position in the component's group list.
  std::vector<int> fb_items_begin_, fb_items_, fb_order_, fb_parent_, fb_count_, fb_touched_,
      fb_keys_, fb_used_keys_;
  std::vector<std::vector<int>> fb_key_groups_;  // per key: groups already placed that hold it
  std::vector<double> fb_best_, fb_value_, fb_none_, fb_subtree_, fb_child_max_, fb_suffix_;
  std::vector<int> fb_child_begin_, fb_children_, fb_cursor_, fb_cand_begin_;
  std::vector<int> fb_key_use_;  // JointChildren's search: chosen candidates holding each key (zero outside)
  std::vector<std::pair<double, int>> fb_cand_, fb_sorted_;
  std::vector<int> fb_sorted_begin_;
  std::vector<char> live_;
  int64_t stamp_ = 0;
  std::vector<int> key_owner_, group_owner_;  // greedy / local search
  std::vector<int> by_weight_, conflicts_;
  double best_weight_ = 0;
  int64_t nodes_ = 0;
  int64_t node_limit_ = INT64_MAX;
  bool timed_out_ = false;
  Clock::time_point deadline_;
  // Local search (SolveLocal): each group's current item, the groups of each key, adjacency.
  std::vector<int> ls_choice_, ls_adj_begin_, ls_adj_, ls_window_, ls_found_, ls_seen_, ls_before_;
  std::vector<int64_t> ls_changed_at_, ls_unimproved_at_;
  int64_t improved_windows_ = 0, skipped_windows_ = 0;
  // The branch and bound's working vectors, one set per recursion depth (SolveGroups at depth d
  // and the SolveComponent calls it makes use set d; deeper calls use deeper sets), kept between
  // nodes and calls so that a node allocates nothing.
  struct DepthScratch {
    std::vector<std::vector<int>> components;
    std::vector<double> ub;
    std::vector<int> order, rest, best_items, sub_items, compatible;
  };
  DepthScratch& Scratch(int depth);
  std::vector<std::unique_ptr<DepthScratch>> scratch_;
};

// Exhaustive search over all subsets, for tests (num_items <= 24).
MwisResult SolveMwisBruteForce(const MwisProblem& problem);

// True when `chosen` picks at most one item per group and no two chosen items share a key.
bool IsIndependent(const MwisProblem& problem, const std::vector<int>& chosen);

}  // namespace skytrack::tracker::mht
