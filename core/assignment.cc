#include "core/assignment.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <utility>

namespace skytrack {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// Workspace of the shortest augmenting path search for a rows <= cols problem.
struct Solver {
  int nr, nc;
  const double* c;  // nr x nc, row-major
  std::vector<double> u, v, shortest;
  std::vector<int> path, col4row, row4col, remaining;
  std::vector<char> in_sr, in_sc;

  Solver(int rows, int cols, const double* cost)
      : nr(rows), nc(cols), c(cost), u(rows, 0.0), v(cols, 0.0), shortest(cols), path(cols, -1),
        col4row(rows, -1), row4col(cols, -1), remaining(cols), in_sr(rows), in_sc(cols) {}

  // Dijkstra over reduced costs from free row `i` until a free column (the sink) is reached.
  // Returns the sink and the length of the shortest path in *min_val.
  int AugmentingPath(int i, double* min_val) {
    double mv = 0;
    int num_remaining = nc;
    // Scanning columns from the last makes a constant matrix give the identity (scipy #11602).
    for (int it = 0; it < nc; ++it) remaining[it] = nc - it - 1;
    std::fill(in_sr.begin(), in_sr.end(), 0);
    std::fill(in_sc.begin(), in_sc.end(), 0);
    std::fill(shortest.begin(), shortest.end(), kInf);
    int sink = -1;
    while (sink == -1) {
      int index = -1;
      double lowest = kInf;
      in_sr[i] = 1;
      const double* ci = c + static_cast<size_t>(i) * nc;
      for (int it = 0; it < num_remaining; ++it) {
        const int j = remaining[it];
        const double r = mv + ci[j] - u[i] - v[j];
        if (r < shortest[j]) {
          path[j] = i;
          shortest[j] = r;
        }
        // Among equal lowest costs prefer a free column: it ends the search sooner.
        if (shortest[j] < lowest || (shortest[j] == lowest && row4col[j] == -1)) {
          lowest = shortest[j];
          index = it;
        }
      }
      mv = lowest;
      if (index < 0 || mv == kInf) throw std::logic_error("assignment: no augmenting path");
      const int j = remaining[index];
      if (row4col[j] == -1) {
        sink = j;
      } else {
        i = row4col[j];
      }
      in_sc[j] = 1;
      remaining[index] = remaining[--num_remaining];
    }
    *min_val = mv;
    return sink;
  }

  void Solve() {
    for (int cur = 0; cur < nr; ++cur) {
      double mv = 0;
      const int sink = AugmentingPath(cur, &mv);
      // Dual update keeps u_i + v_j <= c_ij with equality on the assigned and path edges.
      u[cur] += mv;
      for (int i = 0; i < nr; ++i)
        if (in_sr[i] && i != cur) u[i] += mv - shortest[col4row[i]];
      for (int j = 0; j < nc; ++j)
        if (in_sc[j]) v[j] -= mv - shortest[j];
      // Flip the alternating path ending at the sink.
      int j = sink;
      while (true) {
        const int i = path[j];
        row4col[j] = i;
        std::swap(col4row[i], j);
        if (i == cur) break;
      }
    }
  }
};

void Check(const Matrix& m) {
  if (m.rows < 0 || m.cols < 0 || m.data.size() != static_cast<size_t>(m.rows) * m.cols)
    throw std::invalid_argument("assignment: matrix data size does not match rows x cols");
  for (double x : m.data)
    if (!std::isfinite(x)) throw std::invalid_argument("assignment: matrix entries must be finite");
}

Assignment SolveChecked(const Matrix& cost, bool negate) {
  Assignment out;
  out.col_of_row.assign(cost.rows, -1);
  if (cost.rows == 0 || cost.cols == 0) return out;
  // The search assigns every row, so a tall matrix is solved transposed.
  const bool transpose = cost.cols < cost.rows;
  const int nr = transpose ? cost.cols : cost.rows;
  const int nc = transpose ? cost.rows : cost.cols;
  std::vector<double> work(static_cast<size_t>(nr) * nc);
  for (int i = 0; i < nr; ++i)
    for (int j = 0; j < nc; ++j) {
      const double x = transpose ? cost(j, i) : cost(i, j);
      work[static_cast<size_t>(i) * nc + j] = negate ? -x : x;
    }
  Solver s(nr, nc, work.data());
  s.Solve();
  for (int i = 0; i < nr; ++i) {
    const int j = s.col4row[i];
    if (transpose) {
      out.col_of_row[j] = i;
    } else {
      out.col_of_row[i] = j;
    }
  }
  for (int r = 0; r < cost.rows; ++r)
    if (out.col_of_row[r] >= 0) out.total += cost(r, out.col_of_row[r]);
  return out;
}

}  // namespace

Assignment SolveMinCost(const Matrix& cost) {
  Check(cost);
  return SolveChecked(cost, false);
}

Assignment SolveMaxWeight(const Matrix& weight) {
  Check(weight);
  return SolveChecked(weight, true);
}

}  // namespace skytrack
