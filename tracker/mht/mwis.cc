#include "tracker/mht/mwis.h"

#include <algorithm>
#include <functional>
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
  key_use_.assign(problem.num_keys, 0);
  key_stamp_.assign(problem.num_keys, 0);
  key_group_.assign(problem.num_keys, 0);
  split_best_.assign(g, -1);
  split_begin_.assign(g, 0);
  split_end_.assign(g, 0);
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

void MwisSolver::SolveLocal(const MwisProblem& original, const LocalSearchLimits& limits,
                            MwisResult* result) {
  Reduce(original);
  const MwisProblem& p = reduced_;
  Prepare(p);
  deadline_ = Clock::time_point::max();
  Greedy(p);
  improved_windows_ = 0;
  skipped_windows_ = 0;
  const int g_count = p.num_groups;
  // Current choice per group, and the keys it holds in key_use_.
  ls_choice_.assign(g_count, -1);
  for (int i : best_) {
    ls_choice_[p.group[i]] = i;
    Choose(i, +1);
  }
  // Group adjacency: groups whose items hold a key in common (each list by increasing group).
  {
    std::vector<std::vector<int>>& key_groups = red_key_items_;  // reuse: key -> groups
    for (int k = 0; k < p.num_keys; ++k) key_groups[k].clear();
    for (int i = 0; i < p.num_items(); ++i) {
      for (int k = p.key_begin[i]; k < p.key_begin[i + 1]; ++k) {
        std::vector<int>& list = key_groups[p.keys[k]];
        if (list.empty() || list.back() != p.group[i]) list.push_back(p.group[i]);
      }
    }
    // Each group's neighbours: through each distinct key of its items, the groups holding it,
    // each once (stamped), sorted.
    ls_adj_begin_.assign(g_count + 1, 0);
    ls_adj_.clear();
    ls_seen_.assign(g_count, -1);
    for (int g = 0; g < g_count; ++g) {
      ++stamp_;
      const size_t first = ls_adj_.size();
      for (int q = group_items_begin_[g]; q < group_items_begin_[g + 1]; ++q) {
        const int i = group_items_[q];
        for (int k = p.key_begin[i]; k < p.key_begin[i + 1]; ++k) {
          const int key = p.keys[k];
          if (key_stamp_[key] == stamp_) continue;
          key_stamp_[key] = stamp_;
          for (int h : key_groups[key]) {
            if (h == g || ls_seen_[h] == g) continue;
            ls_seen_[h] = g;
            ls_adj_.push_back(h);
          }
        }
      }
      std::sort(ls_adj_.begin() + static_cast<std::ptrdiff_t>(first), ls_adj_.end());
      ls_adj_begin_[g + 1] = static_cast<int>(ls_adj_.size());
    }
  }
  int64_t total_nodes = 0;
  const int64_t saved_node_limit = node_limit_;
  ls_seen_.assign(g_count, -1);
  int window_serial = 0;
  std::vector<int> window;
  // A window's re-solve reads only the choices of its groups and of their neighbours (the keys
  // its items hold). A window solved without improvement whose groups and neighbours have kept
  // their choices since would be solved the same way again: it is skipped (the same result,
  // fewer nodes; most of a pass after the first).
  int64_t step = 0;
  ls_changed_at_.assign(g_count, 0);
  ls_unimproved_at_.assign(g_count, -1);
  const auto unchanged_since = [&](const std::vector<int>& w, int64_t at) {
    for (int g : w) {
      if (ls_changed_at_[g] > at) return false;
      for (int a = ls_adj_begin_[g]; a < ls_adj_begin_[g + 1]; ++a)
        if (ls_changed_at_[ls_adj_[a]] > at) return false;
    }
    return true;
  };
  for (int pass = 0; pass < limits.max_passes; ++pass) {
    bool improved = false;
    for (int centre : group_order_) {
      if (limits.deadline != Clock::time_point::max() && Clock::now() > limits.deadline) break;
      // The window: breadth first from the centre.
      ++window_serial;
      window.assign(1, centre);
      ls_seen_[centre] = window_serial;
      for (size_t head = 0; head < window.size() && static_cast<int>(window.size()) < limits.window_groups; ++head) {
        const int g = window[head];
        for (int a = ls_adj_begin_[g]; a < ls_adj_begin_[g + 1]; ++a) {
          const int h = ls_adj_[a];
          if (ls_seen_[h] == window_serial || group_items_begin_[h + 1] == group_items_begin_[h]) continue;
          ls_seen_[h] = window_serial;
          window.push_back(h);
          if (static_cast<int>(window.size()) >= limits.window_groups) break;
        }
      }
      if (window.size() < 2) continue;
      ++step;
      if (limits.skip_unchanged_windows && ls_unimproved_at_[centre] >= 0 &&
          unchanged_since(window, ls_unimproved_at_[centre])) {
        ++skipped_windows_;
        continue;
      }
      // Release the window's choices; re-solve it against the rest.
      double current = 0;
      for (int g : window) {
        if (ls_choice_[g] >= 0) {
          current += p.weight[ls_choice_[g]];
          Choose(ls_choice_[g], -1);
        }
      }
      nodes_ = 0;
      node_limit_ = limits.window_nodes;
      timed_out_ = false;
      ls_found_.clear();
      double value = 0;
      const double eps = 1e-9 * std::max(1.0, current);
      const bool better = SolveGroups(window, current + eps, 0, &value, &ls_found_);
      total_nodes += nodes_;
      if (better && !timed_out_) {
        ls_before_.clear();
        for (int g : window) {
          ls_before_.push_back(ls_choice_[g]);
          ls_choice_[g] = -1;
        }
        for (int i : ls_found_) ls_choice_[p.group[i]] = i;
        for (size_t w = 0; w < window.size(); ++w)
          if (ls_choice_[window[w]] != ls_before_[w]) ls_changed_at_[window[w]] = step;
        ls_unimproved_at_[centre] = -1;
        ++improved_windows_;
        improved = true;
      } else {
        ls_unimproved_at_[centre] = step;
      }
      for (int g : window) {
        if (ls_choice_[g] >= 0) Choose(ls_choice_[g], +1);
      }
    }
    if (!improved) break;
  }
  timed_out_ = false;
  node_limit_ = saved_node_limit;
  best_.clear();
  best_weight_ = 0;
  for (int g = 0; g < g_count; ++g) {
    if (ls_choice_[g] >= 0) {
      best_.push_back(red_map_[ls_choice_[g]]);
      best_weight_ += p.weight[ls_choice_[g]];
    }
  }
  std::sort(best_.begin(), best_.end());
  result->chosen = best_;
  result->weight = best_weight_;
  result->exact = false;
  result->nodes = total_nodes;
}

// Exact presolve by dominance inside a tree. Item B is dropped when another item A of its group
// has keys K_A containing K_B and
//   w_A - w_B >= sum of the |F| largest M_g,  F = K_A \ K_B,
//   M_g = heaviest item of another group g that holds a key of F and none of K_B.
// Proof: in any set with B, swap B for A and drop the items that hold keys of F; they belong to
// at most |F| groups (one item per key) and each weighs at most its M_g, so the weight does not
// fall. Ties (K_A = K_B, w_A = w_B) keep the lower index; chains of drops end at kept items.
// It removes most "missed-detection" variants of strong tracks and most leaves of young trees.
void MwisSolver::Reduce(const MwisProblem& problem) {
  const int n = problem.num_items();
  red_keep_.assign(n, 1);
  red_key_items_.resize(std::max<size_t>(red_key_items_.size(), problem.num_keys));
  for (int k = 0; k < problem.num_keys; ++k) red_key_items_[k].clear();
  for (int i = 0; i < n; ++i) {
    for (int k = problem.key_begin[i]; k < problem.key_begin[i + 1]; ++k) red_key_items_[problem.keys[k]].push_back(i);
  }
  red_mark_.assign(problem.num_keys, -1);
  red_group_max_.assign(problem.num_groups, 0.0);
  // Items of each group.
  std::vector<int>& gb = red_group_begin_;
  std::vector<int>& gi = red_group_items_;
  gb.assign(problem.num_groups + 1, 0);
  for (int i = 0; i < n; ++i) ++gb[problem.group[i] + 1];
  for (int g = 0; g < problem.num_groups; ++g) gb[g + 1] += gb[g];
  gi.resize(n);
  red_cursor_.assign(gb.begin(), gb.end() - 1);
  for (int i = 0; i < n; ++i) gi[red_cursor_[problem.group[i]]++] = i;
  for (int b = 0; b < n; ++b) {
    const int g = problem.group[b];
    const int nb = problem.key_begin[b + 1] - problem.key_begin[b];
    // Mark K_B with b.
    for (int k = problem.key_begin[b]; k < problem.key_begin[b + 1]; ++k) red_mark_[problem.keys[k]] = b;
    for (int q = gb[g]; q < gb[g + 1] && red_keep_[b]; ++q) {
      const int a = gi[q];
      if (a == b || problem.weight[a] < problem.weight[b]) continue;
      // K_B subset of K_A?
      int shared = 0;
      for (int k = problem.key_begin[a]; k < problem.key_begin[a + 1]; ++k) shared += red_mark_[problem.keys[k]] == b;
      if (shared != nb) continue;
      const int nf = (problem.key_begin[a + 1] - problem.key_begin[a]) - nb;
      if (nf == 0) {
        if (problem.weight[a] > problem.weight[b] || a < b) red_keep_[b] = 0;
        continue;
      }
      // M_g for the groups that could use the freed keys F.
      red_touched_.clear();
      for (int k = problem.key_begin[a]; k < problem.key_begin[a + 1]; ++k) {
        const int f = problem.keys[k];
        if (red_mark_[f] == b) continue;  // in K_B
        for (int j : red_key_items_[f]) {
          const int h = problem.group[j];
          if (h == g || problem.weight[j] <= red_group_max_[h]) continue;
          bool clash = false;
          for (int m = problem.key_begin[j]; m < problem.key_begin[j + 1] && !clash; ++m) clash = red_mark_[problem.keys[m]] == b;
          if (clash) continue;
          if (red_group_max_[h] == 0) red_touched_.push_back(h);
          red_group_max_[h] = problem.weight[j];
        }
      }
      red_values_.clear();
      for (int h : red_touched_) {
        red_values_.push_back(red_group_max_[h]);
        red_group_max_[h] = 0;
      }
      std::sort(red_values_.begin(), red_values_.end(), std::greater<double>());
      double gain = 0;
      for (int t = 0; t < std::min<int>(nf, static_cast<int>(red_values_.size())); ++t) gain += red_values_[t];
      if (problem.weight[a] - problem.weight[b] >= gain) red_keep_[b] = 0;
    }
  }
  // The reduced problem (same groups and keys) and the map back.
  reduced_.Clear();
  red_map_.clear();
  for (int i = 0; i < n; ++i) {
    if (!red_keep_[i]) continue;
    reduced_.AddItem(problem.weight[i], problem.group[i], problem.keys.data() + problem.key_begin[i],
                     problem.key_begin[i + 1] - problem.key_begin[i]);
    red_map_.push_back(i);
  }
  reduced_.num_groups = problem.num_groups;
  reduced_.num_keys = problem.num_keys;
}

void MwisSolver::Solve(const MwisProblem& original, Clock::time_point deadline, MwisResult* result) {
  Reduce(original);
  const MwisProblem& problem = reduced_;
  Prepare(problem);
  deadline_ = deadline;
  Greedy(problem);
  const std::vector<int> greedy = best_;
  const double greedy_weight = best_weight_;
  // Search for a set strictly heavier than the greedy one; keep greedy when none exists.
  std::vector<int> groups(group_order_.begin(), group_order_.end());
  std::vector<int> found;
  double value = 0;
  const double eps = 1e-9 * std::max(1.0, greedy_weight);
  if (SolveGroups(groups, greedy_weight + eps, 0, &value, &found)) {
    best_ = found;
    best_weight_ = 0;
    for (int i : best_) best_weight_ += problem.weight[i];
  } else {
    best_ = greedy;
    best_weight_ = greedy_weight;
  }
  for (int& i : best_) i = red_map_[i];
  std::sort(best_.begin(), best_.end());
  result->chosen = best_;
  result->weight = best_weight_;
  result->exact = !timed_out_;
  result->nodes = nodes_;
}


// Splits `groups` into connected components of the conflict graph restricted to the items still
// compatible (groups with none are dropped): union-find over groups through shared keys.
MwisSolver::DepthScratch& MwisSolver::Scratch(int depth) {
  while (static_cast<int>(scratch_.size()) <= depth) scratch_.push_back(std::make_unique<DepthScratch>());
  return *scratch_[static_cast<size_t>(depth)];
}

int MwisSolver::Split(const std::vector<int>& groups, std::vector<std::vector<int>>* components,
                      std::vector<int>* compatible) {
  const MwisProblem& p = *p_;
  ++stamp_;
  int count = 0;
  const int n = static_cast<int>(groups.size());
  uf_.resize(n);
  for (int a = 0; a < n; ++a) uf_[a] = a;
  const auto find = [&](int a) {
    while (uf_[a] != a) a = uf_[a] = uf_[uf_[a]];
    return a;
  };
  live_.assign(n, 0);
  compatible->clear();
  for (int a = 0; a < n; ++a) {
    const int g = groups[a];
    split_best_[g] = -1;
    split_begin_[g] = static_cast<int>(compatible->size());
    for (int q = group_items_begin_[g]; q < group_items_begin_[g + 1]; ++q) {
      const int item = group_items_[q];
      if (!Compatible(item)) continue;
      if (!live_[a]) split_best_[g] = item;  // items are heaviest first
      live_[a] = 1;
      compatible->push_back(item);
      for (int k = p.key_begin[item]; k < p.key_begin[item + 1]; ++k) {
        const int key = p.keys[k];
        if (key_stamp_[key] != stamp_) {
          key_stamp_[key] = stamp_;
          key_group_[key] = a;
        } else {
          const int ra = find(a), rb = find(key_group_[key]);
          if (ra != rb) uf_[std::max(ra, rb)] = std::min(ra, rb);
        }
      }
    }
    split_end_[g] = static_cast<int>(compatible->size());
  }
  comp_index_.assign(n, -1);
  for (int a = 0; a < n; ++a) {
    if (!live_[a]) continue;
    const int r = find(a);
    if (comp_index_[r] < 0) {
      comp_index_[r] = count++;
      if (static_cast<int>(components->size()) < count) components->emplace_back();
      (*components)[static_cast<size_t>(count - 1)].clear();
    }
    (*components)[static_cast<size_t>(comp_index_[r])].push_back(groups[a]);
  }
  return count;
}

// AND/OR branch and bound. Finds the heaviest independent choice (at most one compatible item
// per group of `groups`) when it weighs more than `floor`: returns true with its weight and items
// (appended to *items). Returns false when no choice beats `floor` (or time ran out).
// Independent components are solved separately (their optima add up); each component is
// branched on one group ("each compatible item, heaviest first" then "none"), pruned by the
// bound  sum over its groups of the heaviest compatible item.
bool MwisSolver::SolveGroups(const std::vector<int>& groups, double floor, int depth,
                             double* value, std::vector<int>* items) {
  if (timed_out_) return false;
  if (++nodes_ > node_limit_ || ((nodes_ & 255) == 0 && Clock::now() > deadline_)) {
    timed_out_ = true;
    return false;
  }
  DepthScratch& sc = Scratch(depth);
  std::vector<std::vector<int>>& components = sc.components;
  const int n_components = Split(groups, &components, &sc.compatible);
  if (n_components == 0) {
    *value = 0;
    return 0 > floor;
  }
  if (n_components > 1) {
    // Upper bounds of every component, so each can be given the floor it must beat.
    std::vector<double>& ub = sc.ub;
    ub.assign(static_cast<size_t>(n_components), 0.0);
    double ub_total = 0;
    for (int c = 0; c < n_components; ++c) {
      for (int g : components[static_cast<size_t>(c)]) ub[static_cast<size_t>(c)] += p_->weight[split_best_[g]];
      ub_total += ub[static_cast<size_t>(c)];
    }
    if (ub_total <= floor) return false;
    // Largest bound first: the others' bounds then tighten its floor the most.
    std::vector<int>& order = sc.order;
    order.resize(static_cast<size_t>(n_components));
    std::iota(order.begin(), order.end(), 0);
    std::sort(order.begin(), order.end(), [&](int a, int b) { return ub[a] > ub[b] || (ub[a] == ub[b] && a < b); });
    const size_t mark = items->size();
    double total = 0, rest = ub_total;
    for (int c : order) {
      rest -= ub[static_cast<size_t>(c)];
      double v = 0;
      // The component's optimum is needed exactly unless even it cannot lift the sum over floor.
      const double need = floor - total - rest;
      if (!SolveComponent(components[static_cast<size_t>(c)], need, depth, &v, items)) {
        items->resize(mark);
        return false;
      }
      total += v;
    }
    if (total <= floor) {
      items->resize(mark);
      return false;
    }
    *value = total;
    return true;
  }
  return SolveComponent(components[0], floor, depth, value, items);
}

// Tighter admissible bound: keep only the conflicts along a spanning forest of the groups and
// solve that relaxation exactly by dynamic programming. Groups are taken by decreasing heaviest
// compatible item; each joins, as a child, the earlier group with which it shares most distinct
// keys, or becomes a root. Dropping the other conflicts only
// enlarges the feasible set, so the optimum of the forest problem bounds the true one:
//   f(i) = w_i + sum over children c of max( none(c), max over items j of c sharing no key
//          with i of f(j) ),   none(v) = sum over children c of best(c),
//   best(v) = max(none(v), max over items i of v of f(i)),   bound = sum over roots of best.
// Young trees that hold detections of an established tree's good leaves add nothing under them.
double MwisSolver::ForestBound(const std::vector<int>& groups, const std::vector<int>& compatible) {
  const MwisProblem& p = *p_;
  const int n = static_cast<int>(groups.size());
  // Compatible items of each group (heaviest first), as the Split before found them.
  fb_items_begin_.assign(n + 1, 0);
  fb_items_.clear();
  fb_best_.assign(n, 0.0);
  for (int a = 0; a < n; ++a) {
    const int g = groups[a];
    fb_items_.insert(fb_items_.end(), compatible.begin() + split_begin_[g], compatible.begin() + split_end_[g]);
    fb_items_begin_[a + 1] = static_cast<int>(fb_items_.size());
    if (fb_items_begin_[a + 1] > fb_items_begin_[a]) fb_best_[a] = p.weight[fb_items_[fb_items_begin_[a]]];
  }
  fb_order_.resize(n);
  std::iota(fb_order_.begin(), fb_order_.end(), 0);
  std::sort(fb_order_.begin(), fb_order_.end(), [&](int a, int b) {
    return fb_best_[a] > fb_best_[b] || (fb_best_[a] == fb_best_[b] && a < b);
  });
  // Parents: the earlier group sharing most distinct keys with this one (ties: the earlier).
  fb_parent_.assign(n, -1);
  fb_count_.assign(n, 0);
  fb_key_groups_.resize(std::max<size_t>(fb_key_groups_.size(), p.num_keys));
  fb_used_keys_.clear();
  for (int a : fb_order_) {
    ++stamp_;
    fb_touched_.clear();
    fb_keys_.clear();
    for (int q = fb_items_begin_[a]; q < fb_items_begin_[a + 1]; ++q) {
      const int item = fb_items_[q];
      for (int k = p.key_begin[item]; k < p.key_begin[item + 1]; ++k) {
        const int key = p.keys[k];
        if (key_stamp_[key] == stamp_) continue;
        key_stamp_[key] = stamp_;
        fb_keys_.push_back(key);
        for (int b : fb_key_groups_[key]) {
          if (fb_count_[b]++ == 0) fb_touched_.push_back(b);
        }
      }
    }
    int parent = -1;
    for (int b : fb_touched_) {
      if (parent < 0 || fb_count_[b] > fb_count_[parent] ||
          (fb_count_[b] == fb_count_[parent] && fb_best_[b] > fb_best_[parent])) {
        parent = b;
      }
    }
    for (int b : fb_touched_) fb_count_[b] = 0;
    fb_parent_[a] = parent;
    for (int key : fb_keys_) {
      if (fb_key_groups_[key].empty()) fb_used_keys_.push_back(key);
      fb_key_groups_[key].push_back(a);
    }
  }
  for (int key : fb_used_keys_) fb_key_groups_[key].clear();
  // Children lists (in placement order).
  fb_child_begin_.assign(n + 1, 0);
  for (int a = 0; a < n; ++a) {
    if (fb_parent_[a] >= 0) ++fb_child_begin_[fb_parent_[a] + 1];
  }
  for (int a = 0; a < n; ++a) fb_child_begin_[a + 1] += fb_child_begin_[a];
  fb_children_.resize(fb_child_begin_[n]);
  fb_cursor_.assign(fb_child_begin_.begin(), fb_child_begin_.end() - 1);
  for (int a : fb_order_) {
    if (fb_parent_[a] >= 0) fb_children_[fb_cursor_[fb_parent_[a]]++] = a;
  }
  // Dynamic programming, children (placed later) before parents. The children of a group are
  // combined jointly (their mutual conflicts kept) by a small search, JointChildren.
  fb_value_.assign(fb_items_.size(), 0.0);
  fb_none_.assign(n, 0.0);
  fb_subtree_.assign(n, 0.0);
  double bound = 0;
  for (int o = n - 1; o >= 0; --o) {
    const int v = fb_order_[o];
    SortChildCandidates(v);
    fb_none_[v] = JointChildren(v, -1);
    double best = fb_none_[v];
    for (int q = fb_items_begin_[v]; q < fb_items_begin_[v + 1]; ++q) {
      fb_value_[q] = p.weight[fb_items_[q]] + JointChildren(v, fb_items_[q]);
      best = std::max(best, fb_value_[q]);
    }
    fb_subtree_[v] = best;
    if (fb_parent_[v] < 0) bound += best;
  }
  return bound;
}

// The candidates of each child of v, (subtree value, item) best first, those above the child's
// "none" value only: fb_sorted_[fb_sorted_begin_[c - cb] ..) for child position c. Once per v;
// JointChildren filters them per item of v (the order kept).
void MwisSolver::SortChildCandidates(int v) {
  const int cb = fb_child_begin_[v], ce = fb_child_begin_[v + 1];
  fb_sorted_begin_.assign(ce - cb + 1, 0);
  fb_sorted_.clear();
  for (int c = cb; c < ce; ++c) {
    const int ch = fb_children_[c];
    for (int r = fb_items_begin_[ch]; r < fb_items_begin_[ch + 1]; ++r) {
      if (fb_value_[r] > fb_none_[ch]) fb_sorted_.push_back({fb_value_[r], fb_items_[r]});
    }
    std::sort(fb_sorted_.begin() + fb_sorted_begin_[c - cb], fb_sorted_.end(),
              [](const std::pair<double, int>& a, const std::pair<double, int>& b) {
                return a.first > b.first || (a.first == b.first && a.second < b.second);
              });
    fb_sorted_begin_[c - cb + 1] = static_cast<int>(fb_sorted_.size());
  }
}

// Best total of the children of group v (positions in the forest) when v takes `item` (-1:
// none): each child takes nothing (its subtree's "none" value) or one of its items disjoint
// from `item` (its subtree value), the children's chosen items pairwise disjoint. Depth-first
// over the children with a sum-of-maxima bound; past a node limit the children are summed
// independently, which is still an upper bound.
double MwisSolver::JointChildren(int v, int item) {
  const int cb = fb_child_begin_[v], ce = fb_child_begin_[v + 1];
  if (cb == ce) return 0;
  // Candidates per child: (value, item), best first; "none" is the fallback value.
  fb_cand_begin_.assign(ce - cb + 1, 0);
  fb_cand_.clear();
  fb_child_max_.assign(ce - cb, 0.0);
  // The keys of `item`, marked so that each candidate is checked in one pass over its keys.
  const MwisProblem& p = *p_;
  if (item >= 0) {
    ++stamp_;
    for (int k = p.key_begin[item]; k < p.key_begin[item + 1]; ++k) key_stamp_[p.keys[k]] = stamp_;
  }
  const auto clashes_with_item = [&](int x) {
    for (int k = p.key_begin[x]; k < p.key_begin[x + 1]; ++k)
      if (key_stamp_[p.keys[k]] == stamp_) return true;
    return false;
  };
  double independent = 0;
  for (int c = cb; c < ce; ++c) {
    const int ch = fb_children_[c];
    double mx = fb_none_[ch];
    for (int r = fb_sorted_begin_[c - cb]; r < fb_sorted_begin_[c - cb + 1]; ++r) {
      if (item >= 0 && clashes_with_item(fb_sorted_[r].second)) continue;
      fb_cand_.push_back(fb_sorted_[r]);
      mx = std::max(mx, fb_sorted_[r].first);
    }
    fb_cand_begin_[c - cb + 1] = static_cast<int>(fb_cand_.size());
    fb_child_max_[c - cb] = mx;
    independent += mx;
  }
  const int m = ce - cb;
  // Children with no candidate contribute their "none" value; nothing to combine.
  bool any_conflict_possible = false;
  for (int c = 0; c < m && !any_conflict_possible; ++c) {
    if (fb_cand_begin_[c + 1] > fb_cand_begin_[c]) {
      for (int d = c + 1; d < m && !any_conflict_possible; ++d) {
        if (fb_cand_begin_[d + 1] > fb_cand_begin_[d]) any_conflict_possible = true;
      }
    }
  }
  if (!any_conflict_possible) return independent;
  fb_suffix_.assign(m + 1, 0.0);
  for (int c = m - 1; c >= 0; --c) fb_suffix_[c] = fb_suffix_[c + 1] + fb_child_max_[c];
  fb_key_use_.resize(static_cast<size_t>(p.num_keys));  // all zero between calls
  double best = -1;
  long budget = 4000;
  // Recursive lambda over children 0..m-1.
  struct Frame {
    MwisSolver* self;
    int v, cb, m;
    double* best;
    long* budget;
    void Go(int c, double sum) {
      if (--*budget < 0) return;
      if (c == m) {
        *best = std::max(*best, sum);
        return;
      }
      if (sum + self->fb_suffix_[c] <= *best) return;
      const int ch = self->fb_children_[cb + c];
      for (int r = self->fb_cand_begin_[c]; r < self->fb_cand_begin_[c + 1]; ++r) {
        const auto& cand = self->fb_cand_[r];
        const MwisProblem& p = *self->p_;
        const int x = cand.second;
        bool ok = true;
        for (int k = p.key_begin[x]; k < p.key_begin[x + 1] && ok; ++k) ok = self->fb_key_use_[p.keys[k]] == 0;
        if (!ok) continue;
        for (int k = p.key_begin[x]; k < p.key_begin[x + 1]; ++k) ++self->fb_key_use_[p.keys[k]];
        Go(c + 1, sum + cand.first);
        for (int k = p.key_begin[x]; k < p.key_begin[x + 1]; ++k) --self->fb_key_use_[p.keys[k]];
      }
      Go(c + 1, sum + self->fb_none_[ch]);
    }
  };
  Frame f{this, v, cb, m, &best, &budget};
  f.Go(0, 0.0);
  if (budget < 0) return independent;
  return best;
}

bool MwisSolver::SolveComponent(const std::vector<int>& groups, double floor, int depth,
                                double* value, std::vector<int>* items) {
  // Bound, and the group to branch on: the one with the heaviest compatible item (good sets
  // early; deciding heavy trees first makes the small trees around them fall into components).
  double bound = 0, branch_w = -1;
  int branch = -1;
  for (int g : groups) {
    const double w = p_->weight[split_best_[g]];
    bound += w;
    if (branch < 0 || w > branch_w) {
      branch = g;
      branch_w = w;
    }
  }
  if (bound <= floor) return false;
  if (groups.size() > 1 && ForestBound(groups, Scratch(depth).compatible) <= floor) return false;
  if (groups.size() == 1) {
    items->push_back(split_best_[branch]);
    *value = branch_w;
    return true;
  }
  DepthScratch& sc = Scratch(depth);
  std::vector<int>& rest = sc.rest;
  rest.clear();
  for (int g : groups) {
    if (g != branch) rest.push_back(g);
  }
  double best = floor;
  bool found = false;
  std::vector<int>& best_items = sc.best_items;
  std::vector<int>& sub_items = sc.sub_items;
  best_items.clear();
  for (int q = group_items_begin_[branch]; q < group_items_begin_[branch + 1]; ++q) {
    const int item = group_items_[q];
    if (!Compatible(item)) continue;
    const double w = p_->weight[item];
    Choose(item, +1);
    sub_items.clear();
    double sub = 0;
    const bool ok = SolveGroups(rest, best - w, depth + 1, &sub, &sub_items);
    Choose(item, -1);
    if (timed_out_) break;
    if (ok && w + sub > best) {
      best = w + sub;
      found = true;
      best_items.assign(1, item);
      best_items.insert(best_items.end(), sub_items.begin(), sub_items.end());
    }
  }
  if (!timed_out_) {
    sub_items.clear();
    double sub = 0;
    if (SolveGroups(rest, best, depth + 1, &sub, &sub_items) && sub > best) {
      best = sub;
      found = true;
      best_items = sub_items;
    }
  }
  if (!found || timed_out_) return false;
  items->insert(items->end(), best_items.begin(), best_items.end());
  *value = best;
  return true;
}

}  // namespace skytrack::tracker::mht
