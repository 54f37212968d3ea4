#include "engine/geometry/assignment.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>
#include <random>

namespace skywatch {
namespace {

const double kInf = std::numeric_limits<double>::infinity();

// Exhaustive optimum of the gated objective (rows, cols <= 5).
double BruteForce(const Eigen::MatrixXd& c, double row_cost, double col_cost) {
  const int rows = static_cast<int>(c.rows()), cols = static_cast<int>(c.cols());
  std::vector<char> col_used(cols, 0);
  double best = kInf;
  std::function<void(int, double, int)> recurse = [&](int i, double acc, int matched) {
    if (i == rows) {
      best = std::min(best, acc + (cols - matched) * col_cost);
      return;
    }
    recurse(i + 1, acc + row_cost, matched);
    for (int j = 0; j < cols; ++j) {
      if (col_used[j] || !std::isfinite(c(i, j))) continue;
      col_used[j] = 1;
      recurse(i + 1, acc + c(i, j), matched + 1);
      col_used[j] = 0;
    }
  };
  recurse(0, 0.0, 0);
  return best;
}

TEST(Assignment, MatchesBruteForceOnRandomGatedProblems) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(0.0, 10.0);
  for (int trial = 0; trial < 300; ++trial) {
    const int rows = 1 + trial % 5, cols = 1 + (trial / 5) % 5;
    Eigen::MatrixXd c(rows, cols);
    for (int i = 0; i < rows; ++i)
      for (int j = 0; j < cols; ++j) c(i, j) = u(rng) < 2.0 ? kInf : u(rng);
    const double row_cost = u(rng) * 0.5, col_cost = u(rng) * 0.5;
    const AssignmentResult r = SolveAssignment(c, row_cost, col_cost);
    EXPECT_NEAR(r.total_cost, BruteForce(c, row_cost, col_cost), 1e-9) << "trial " << trial;
    // Consistency of the two maps and of the objective.
    double recomputed = 0.0;
    for (int i = 0; i < rows; ++i) {
      const int j = r.row_to_col[i];
      if (j < 0) {
        recomputed += row_cost;
        continue;
      }
      ASSERT_TRUE(std::isfinite(c(i, j)));
      EXPECT_EQ(r.col_to_row[j], i);
      recomputed += c(i, j);
    }
    for (int j = 0; j < cols; ++j)
      if (r.col_to_row[j] < 0) recomputed += col_cost;
    EXPECT_NEAR(recomputed, r.total_cost, 1e-9);
  }
}

TEST(Assignment, PairsCostlierThanLeavingBothUnassignedAreNotMade) {
  Eigen::MatrixXd c(2, 2);
  c << 1.0, 9.0, 9.0, 5.0;
  const AssignmentResult r = SolveAssignment(c, 2.0, 2.0);  // pair allowed if < 4
  EXPECT_EQ(r.row_to_col[0], 0);
  EXPECT_EQ(r.row_to_col[1], -1);
  EXPECT_EQ(r.col_to_row[1], -1);
  EXPECT_DOUBLE_EQ(r.total_cost, 1.0 + 2.0 + 2.0);
  EXPECT_EQ(r.NumAssigned(), 1);
}

TEST(Assignment, ClassicRectangularTakesMaximumCardinality) {
  Eigen::MatrixXd c(3, 4);
  c << 4, 1, 3, kInf,  //
      2, 0, 5, kInf,   //
      3, 2, 2, kInf;
  const AssignmentResult r = SolveAssignment(c);
  EXPECT_EQ(r.NumAssigned(), 3);
  EXPECT_DOUBLE_EQ(r.total_cost, 1 + 2 + 2);  // (0,1) (1,0) (2,2)
  EXPECT_EQ(r.row_to_col[0], 1);
  EXPECT_EQ(r.row_to_col[1], 0);
  EXPECT_EQ(r.row_to_col[2], 2);
  EXPECT_EQ(r.col_to_row[3], -1);
}

TEST(Assignment, EmptyAndAllForbidden) {
  EXPECT_EQ(SolveAssignment(Eigen::MatrixXd(0, 3), 1, 1).col_to_row.size(), 3u);
  const Eigen::MatrixXd forbidden = Eigen::MatrixXd::Constant(2, 2, kInf);
  EXPECT_EQ(SolveAssignment(forbidden, 1, 1).NumAssigned(), 0);
  EXPECT_EQ(SolveAssignment(forbidden).NumAssigned(), 0);
  EXPECT_THROW(SolveAssignment(forbidden, kInf, 1), std::invalid_argument);
}

}  // namespace
}  // namespace skywatch
