#pragma once
// Sorted-run text of a list of integers: "1-5,9" for {1, 2, 3, 4, 5, 9}, each maximal run of
// consecutive values (each one more than the last) as A-B, others alone, in the list's order.
// The form of a Slurm array (cluster/slurm.h, ArraySpec) and of a seed list
// (experiment/seeds.h, SeedsToString). Header-only.
#include <string>
#include <vector>

namespace skytrack {

template <typename T>
std::string FormatRuns(const std::vector<T>& values) {
  std::string out;
  for (size_t i = 0; i < values.size();) {
    size_t j = i;
    while (j + 1 < values.size() && values[j + 1] == values[j] + 1) ++j;
    if (!out.empty()) out += ',';
    out += std::to_string(values[i]);
    if (j > i) out += '-' + std::to_string(values[j]);
    i = j + 1;
  }
  return out;
}

}  // namespace skytrack
