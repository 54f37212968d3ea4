#include "engine/geometry/assignment.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace skywatch {
namespace {

// Square Hungarian with potentials (shortest augmenting path form). `a` is
// n x n, all entries finite. Returns column assigned to each row.
std::vector<int> SolveSquare(const Eigen::MatrixXd& a) {
  const int n = static_cast<int>(a.rows());
  const double kInf = std::numeric_limits<double>::infinity();
  // 1-based arrays as in the textbook formulation; column 0 is the virtual
  // start of each augmenting path.
  std::vector<double> u(n + 1, 0.0), v(n + 1, 0.0), min_to(n + 1);
  std::vector<int> row_of_col(n + 1, 0), way(n + 1, 0);
  std::vector<char> used(n + 1);
  for (int i = 1; i <= n; ++i) {
    row_of_col[0] = i;
    int j0 = 0;
    std::fill(min_to.begin(), min_to.end(), kInf);
    std::fill(used.begin(), used.end(), 0);
    do {
      used[j0] = 1;
      const int i0 = row_of_col[j0];
      double delta = kInf;
      int j1 = 0;
      for (int j = 1; j <= n; ++j) {
        if (used[j]) continue;
        const double cur = a(i0 - 1, j - 1) - u[i0] - v[j];
        if (cur < min_to[j]) {
          min_to[j] = cur;
          way[j] = j0;
        }
        if (min_to[j] < delta) {
          delta = min_to[j];
          j1 = j;
        }
      }
      for (int j = 0; j <= n; ++j) {
        if (used[j]) {
          u[row_of_col[j]] += delta;
          v[j] -= delta;
        } else {
          min_to[j] -= delta;
        }
      }
      j0 = j1;
    } while (row_of_col[j0] != 0);
    do {
      const int j1 = way[j0];
      row_of_col[j0] = row_of_col[j1];
      j0 = j1;
    } while (j0 != 0);
  }
  std::vector<int> col_of_row(n, -1);
  for (int j = 1; j <= n; ++j) col_of_row[row_of_col[j] - 1] = j - 1;
  return col_of_row;
}

bool Allowed(double c) { return std::isfinite(c); }

}  // namespace

int AssignmentResult::NumAssigned() const {
  return static_cast<int>(
      std::count_if(row_to_col.begin(), row_to_col.end(), [](int c) { return c >= 0; }));
}

AssignmentResult SolveAssignment(const Eigen::MatrixXd& cost, double row_unassigned_cost,
                                 double col_unassigned_cost) {
  if (!std::isfinite(row_unassigned_cost) || !std::isfinite(col_unassigned_cost))
    throw std::invalid_argument("SolveAssignment: unassigned costs must be finite");
  const int rows = static_cast<int>(cost.rows());
  const int cols = static_cast<int>(cost.cols());
  AssignmentResult result;
  result.row_to_col.assign(rows, -1);
  result.col_to_row.assign(cols, -1);
  if (rows == 0 || cols == 0) {
    result.total_cost = rows * row_unassigned_cost + cols * col_unassigned_cost;
    return result;
  }
  // Augmented (rows + cols) square problem: [C  R; K  0] where R has the
  // row's unassigned cost on its diagonal and K the column's. Leaving
  // everything unassigned is always feasible with finite cost, so a
  // "big" finite value for forbidden entries is never chosen.
  double scale = std::abs(row_unassigned_cost) + std::abs(col_unassigned_cost);
  for (int i = 0; i < rows; ++i)
    for (int j = 0; j < cols; ++j)
      if (Allowed(cost(i, j))) scale = std::max(scale, std::abs(cost(i, j)));
  const double big = (scale + 1.0) * (rows + cols + 1) * 4.0;
  const int n = rows + cols;
  Eigen::MatrixXd a = Eigen::MatrixXd::Constant(n, n, big);
  for (int i = 0; i < rows; ++i)
    for (int j = 0; j < cols; ++j)
      if (Allowed(cost(i, j))) a(i, j) = cost(i, j);
  for (int i = 0; i < rows; ++i) a(i, cols + i) = row_unassigned_cost;
  for (int j = 0; j < cols; ++j) a(rows + j, j) = col_unassigned_cost;
  a.bottomRightCorner(cols, rows).setZero();

  const std::vector<int> col_of_row = SolveSquare(a);
  double total = 0.0;
  for (int i = 0; i < rows; ++i) {
    const int j = col_of_row[i];
    if (j < cols && Allowed(cost(i, j))) {
      result.row_to_col[i] = j;
      result.col_to_row[j] = i;
      total += cost(i, j);
    }
  }
  for (int i = 0; i < rows; ++i)
    if (result.row_to_col[i] < 0) total += row_unassigned_cost;
  for (int j = 0; j < cols; ++j)
    if (result.col_to_row[j] < 0) total += col_unassigned_cost;
  result.total_cost = total;
  return result;
}

AssignmentResult SolveAssignment(const Eigen::MatrixXd& cost) {
  // With a very large unassigned cost every feasible pair is taken first;
  // costs are shifted to be non-negative so the objective stays bounded.
  double max_abs = 0.0;
  for (int i = 0; i < cost.rows(); ++i)
    for (int j = 0; j < cost.cols(); ++j)
      if (Allowed(cost(i, j))) max_abs = std::max(max_abs, std::abs(cost(i, j)));
  const double unassigned = (max_abs + 1.0) * (cost.rows() + cost.cols() + 1);
  AssignmentResult result = SolveAssignment(cost, unassigned, unassigned);
  double total = 0.0;
  for (int i = 0; i < cost.rows(); ++i)
    if (result.row_to_col[i] >= 0) total += cost(i, result.row_to_col[i]);
  result.total_cost = total;
  return result;
}

}  // namespace skywatch
