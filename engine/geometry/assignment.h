#pragma once
// Optimal rectangular assignment (Hungarian / Jonker-Volgenant shortest
// augmenting paths, O(n^3)) with gating and a cost for leaving a row or a
// column unassigned.
//
// Minimises
//   sum over assigned (i, j) of cost(i, j)
//   + row_unassigned_cost * (#unassigned rows)
//   + col_unassigned_cost * (#unassigned columns).
// Entries that are +inf or NaN are forbidden ("outside the gate"). An
// assignment (i, j) is therefore only made when it is cheaper than leaving
// both unassigned: cost(i, j) < row_unassigned_cost + col_unassigned_cost.
// Typical tracking use: cost = Mahalanobis distance squared, +inf beyond the
// gate, row/column costs = gate / 2.
#include <Eigen/Core>
#include <limits>
#include <vector>

namespace skywatch {

struct AssignmentResult {
  std::vector<int> row_to_col;  // size rows; -1 = unassigned
  std::vector<int> col_to_row;  // size cols; -1 = unassigned
  double total_cost = 0.0;      // the minimised objective above
  int NumAssigned() const;
};

// Throws std::invalid_argument if an unassigned cost is not finite.
AssignmentResult SolveAssignment(const Eigen::MatrixXd& cost, double row_unassigned_cost,
                                 double col_unassigned_cost);

// Classic rectangular assignment: min(rows, cols) pairs of minimal total
// cost among the allowed (finite) entries; as many pairs as the forbidden
// entries permit. total_cost is the sum of the assigned costs.
AssignmentResult SolveAssignment(const Eigen::MatrixXd& cost);

}  // namespace skywatch
