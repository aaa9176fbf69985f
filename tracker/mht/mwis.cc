#include "tracker/mht/mwis.h"

#include <algorithm>
#include <numeric>
#include <stdexcept>

namespace skytrack::tracker::mht {

void MwisProblem::Clear() {
  weight.clear();
  group.clear();
  key_begin.assign(1, 0);
  keys.clear();
  num_groups = 0;
  num_keys = 0;
}

void MwisProblem::AddItem(double w, int group_id, const int* item_keys, int num_item_keys) {
  if (key_begin.empty()) key_begin.push_back(0);
  weight.push_back(w);
  group.push_back(group_id);
  num_groups = std::max(num_groups, group_id + 1);
  for (int k = 0; k < num_item_keys; ++k) {
    keys.push_back(item_keys[k]);
    num_keys = std::max(num_keys, item_keys[k] + 1);
  }
  key_begin.push_back(static_cast<int>(keys.size()));
}

bool IsIndependent(const MwisProblem& problem, const std::vector<int>& chosen) {
  std::vector<char> group_used(problem.num_groups, 0), key_used(problem.num_keys, 0);
  for (int i : chosen) {
    if (i < 0 || i >= problem.num_items()) return false;
    if (group_used[problem.group[i]]) return false;
    group_used[problem.group[i]] = 1;
    for (int k = problem.key_begin[i]; k < problem.key_begin[i + 1]; ++k) {
      if (key_used[problem.keys[k]]) return false;
      key_used[problem.keys[k]] = 1;
    }
  }
  return true;
}

MwisResult SolveMwisBruteForce(const MwisProblem& problem) {
  const int n = problem.num_items();
  if (n > 24) throw std::invalid_argument("SolveMwisBruteForce: more than 24 items");
  MwisResult best;
  best.exact = true;
  std::vector<int> set;
  for (uint32_t mask = 0; mask < (1u << n); ++mask) {
    set.clear();
    double w = 0;
    for (int i = 0; i < n; ++i) {
      if (mask & (1u << i)) {
        set.push_back(i);
        w += problem.weight[i];
      }
    }
    if (w > best.weight && IsIndependent(problem, set)) {
      best.weight = w;
      best.chosen = set;
    }
  }
  return best;
}

// Sort groups and their items, size the buffers.
void MwisSolver::Prepare(const MwisProblem& problem) {
  p_ = &problem;
  const int n = problem.num_items(), g = problem.num_groups;
  // Items of each group, by decreasing weight (ties: lower index first, for determinism).
  group_items_begin_.assign(g + 1, 0);
  for (int i = 0; i < n; ++i) ++group_items_begin_[problem.group[i] + 1];
  for (int j = 0; j < g; ++j) group_items_begin_[j + 1] += group_items_begin_[j];
  group_items_.resize(n);
  {
    std::vector<int>& fill = stack_;  // reuse as a cursor buffer
    fill.assign(group_items_begin_.begin(), group_items_begin_.end() - 1);
    for (int i = 0; i < n; ++i) group_items_[fill[problem.group[i]]++] = i;
  }
  const auto heavier = [&](int a, int b) {
    return problem.weight[a] > problem.weight[b] || (problem.weight[a] == problem.weight[b] && a < b);
  };
  for (int j = 0; j < g; ++j) {
    std::sort(group_items_.begin() + group_items_begin_[j],
              group_items_.begin() + group_items_begin_[j + 1], heavier);
  }
  // Branch first on the groups with the heaviest items: good incumbents early, tight bounds.
  group_order_.clear();
  for (int j = 0; j < g; ++j) {
    if (group_items_begin_[j + 1] > group_items_begin_[j]) group_order_.push_back(j);
  }
  const auto max_w = [&](int j) { return problem.weight[group_items_[group_items_begin_[j]]]; };
  std::sort(group_order_.begin(), group_order_.end(), [&](int a, int b) {
    return max_w(a) > max_w(b) || (max_w(a) == max_w(b) && a < b);
  });
  const int depth = static_cast<int>(group_order_.size());
  suffix_max_.assign(depth + 1, 0.0);
  for (int d = depth - 1; d >= 0; --d) suffix_max_[d] = suffix_max_[d + 1] + max_w(group_order_[d]);
  key_use_.assign(problem.num_keys, 0);
  stack_.clear();
  best_.clear();
  best_weight_ = 0;
  nodes_ = 0;
  timed_out_ = false;
}

bool MwisSolver::Compatible(int item) const {
  const MwisProblem& p = *p_;
  for (int k = p.key_begin[item]; k < p.key_begin[item + 1]; ++k) {
    if (key_use_[p.keys[k]] != 0) return false;
  }
  return true;
}

void MwisSolver::Choose(int item, int delta) {
  const MwisProblem& p = *p_;
  for (int k = p.key_begin[item]; k < p.key_begin[item + 1]; ++k) key_use_[p.keys[k]] += delta;
}

// Greedy by weight then 1-swap local search; leaves the result in best_ / best_weight_.
void MwisSolver::Greedy(const MwisProblem& problem) {
  const int n = problem.num_items();
  by_weight_.resize(n);
  std::iota(by_weight_.begin(), by_weight_.end(), 0);
  std::sort(by_weight_.begin(), by_weight_.end(), [&](int a, int b) {
    return problem.weight[a] > problem.weight[b] || (problem.weight[a] == problem.weight[b] && a < b);
  });
  key_owner_.assign(problem.num_keys, -1);
  group_owner_.assign(problem.num_groups, -1);
  std::vector<char> chosen(n, 0);
  const auto insert = [&](int i) {
    chosen[i] = 1;
    group_owner_[problem.group[i]] = i;
    for (int k = problem.key_begin[i]; k < problem.key_begin[i + 1]; ++k) key_owner_[problem.keys[k]] = i;
  };
  const auto remove = [&](int i) {
    chosen[i] = 0;
    group_owner_[problem.group[i]] = -1;
    for (int k = problem.key_begin[i]; k < problem.key_begin[i + 1]; ++k) key_owner_[problem.keys[k]] = -1;
  };
  // Chosen items conflicting with i (distinct), into conflicts_; returns their weight.
  const auto conflicts_of = [&](int i) {
    conflicts_.clear();
    double w = 0;
    const auto add = [&](int j) {
      if (j >= 0 && std::find(conflicts_.begin(), conflicts_.end(), j) == conflicts_.end()) {
        conflicts_.push_back(j);
        w += problem.weight[j];
      }
    };
    add(group_owner_[problem.group[i]]);
    for (int k = problem.key_begin[i]; k < problem.key_begin[i + 1]; ++k) add(key_owner_[problem.keys[k]]);
    return w;
  };
  for (int i : by_weight_) {
    if (conflicts_of(i) == 0 && conflicts_.empty()) insert(i);
  }
  // 1-swap: each pass tries every unchosen item; a bounded number of passes (each strictly gains).
  const double eps = 1e-12;
  for (int pass = 0; pass < 64; ++pass) {
    bool improved = false;
    for (int i : by_weight_) {
      if (chosen[i]) continue;
      const double lost = conflicts_of(i);
      if (problem.weight[i] > lost + eps) {
        for (int j : conflicts_) remove(j);
        insert(i);
        improved = true;
      }
    }
    if (!improved) break;
  }
  best_.clear();
  best_weight_ = 0;
  for (int i = 0; i < n; ++i) {
    if (chosen[i]) {
      best_.push_back(i);
      best_weight_ += problem.weight[i];
    }
  }
}

void MwisSolver::SolveGreedy(const MwisProblem& problem, MwisResult* result) {
  Prepare(problem);
  Greedy(problem);
  result->chosen = best_;
  result->weight = best_weight_;
  result->exact = false;
  result->nodes = 0;
}

void MwisSolver::Solve(const MwisProblem& problem, Clock::time_point deadline, MwisResult* result) {
  Prepare(problem);
  deadline_ = deadline;
  Greedy(problem);
  Search(0, 0.0);
  std::sort(best_.begin(), best_.end());
  result->chosen = best_;
  result->weight = best_weight_;
  result->exact = !timed_out_;
  result->nodes = nodes_;
}

// Depth-first branch and bound over groups in group_order_ (see the header for the bound).
void MwisSolver::Search(int depth, double current) {
  if (timed_out_) return;
  if ((++nodes_ & 255) == 0 && Clock::now() > deadline_) {
    timed_out_ = true;
    return;
  }
  const double eps = 1e-12;
  const int end = static_cast<int>(group_order_.size());
  if (current > best_weight_ + eps) {
    best_weight_ = current;
    best_ = stack_;
  }
  if (depth == end) return;
  // Cheap static bound first, then the compatibility-aware bound.
  if (current + suffix_max_[depth] <= best_weight_ + eps) return;
  double bound = current;
  for (int d = depth; d < end; ++d) {
    const int g = group_order_[d];
    for (int q = group_items_begin_[g]; q < group_items_begin_[g + 1]; ++q) {
      if (Compatible(group_items_[q])) {
        bound += p_->weight[group_items_[q]];
        break;
      }
    }
  }
  if (bound <= best_weight_ + eps) return;
  // Branch: each compatible item of this group, heaviest first, then "none".
  const int g = group_order_[depth];
  for (int q = group_items_begin_[g]; q < group_items_begin_[g + 1]; ++q) {
    const int item = group_items_[q];
    if (!Compatible(item)) continue;
    Choose(item, +1);
    stack_.push_back(item);
    Search(depth + 1, current + p_->weight[item]);
    stack_.pop_back();
    Choose(item, -1);
    if (timed_out_) return;
  }
  Search(depth + 1, current);
}

}  // namespace skytrack::tracker::mht
