#pragma once
// Optimal rectangular linear assignment (minimum or maximum total weight).
#include <cstddef>
#include <vector>

namespace skytrack {

// A rows x cols matrix of finite doubles, row-major. Value type; cheap to move.
struct Matrix {
  int rows = 0, cols = 0;
  std::vector<double> data;

  Matrix() = default;
  Matrix(int r, int c, double fill = 0.0) : rows(r), cols(c), data(static_cast<std::size_t>(r) * c, fill) {}
  double& operator()(int r, int c) { return data[static_cast<std::size_t>(r) * cols + c]; }
  double operator()(int r, int c) const { return data[static_cast<std::size_t>(r) * cols + c]; }
};

// The result of an assignment: min(rows, cols) pairs, listed in increasing row order.
// col_of_row[r] is the column given to row r, or -1 when r is unassigned (only when rows > cols).
struct Assignment {
  std::vector<int> col_of_row;
  double total = 0;  // sum of the matrix entries over the assigned pairs
};

// Minimum-cost complete assignment of a rectangular matrix: every row (if rows <= cols) or every
// column (if cols < rows) is assigned exactly once and the sum of the chosen entries is minimal.
//
// Shortest augmenting path method of Jonker and Volgenant for rectangular problems, in the form of
// D. F. Crouse, "On implementing 2D rectangular assignment algorithms", IEEE Trans. Aerospace and
// Electronic Systems 52(4), 2016, Algorithm 1 (the method behind scipy.optimize.
// linear_sum_assignment). One Dijkstra search over reduced costs per row, dual variables u, v kept
// feasible (u_i + v_j <= c_ij), so the result is exactly optimal. O(n^2 m) for n = min(rows, cols).
// Ties are broken as scipy does (columns scanned from the last; free columns preferred among
// equal-cost ones), so scores built on it reproduce TrackEval's choices.
// Throws std::invalid_argument on NaN or infinite entries or a data size that does not match.
Assignment SolveMinCost(const Matrix& cost);

// Maximum-weight complete assignment (SolveMinCost on the negated matrix); total is the weight.
Assignment SolveMaxWeight(const Matrix& weight);

}  // namespace skytrack
