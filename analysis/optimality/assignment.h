#pragma once
// Rectangular linear assignment (the "Hungarian" problem) by shortest augmenting paths with
// dual potentials (Crouse 2016, "On implementing 2D rectangular assignment algorithms", the
// algorithm behind SciPy's linear_sum_assignment).
//
// Given a rows x cols cost matrix C, find a matching of min(rows, cols) pairs (every row
// matched when rows <= cols, every column otherwise) of minimum total cost. Forbidden pairs
// are +infinity; if no complete matching avoids them the result is kInfeasible (not a throw:
// a crowded state is a legitimate answer). The duals (u, v) are returned as a certificate of
// optimality that CheckAssignmentCertificate verifies independently of the solver.

#include <string>
#include <vector>

#include <Eigen/Core>

namespace analysis::optimality {

enum class AssignmentStatus { kOptimal, kInfeasible };

struct AssignmentResult {
  AssignmentStatus status = AssignmentStatus::kInfeasible;
  /// Column of each row, -1 if the row is unmatched (rows > cols) or the problem infeasible.
  std::vector<int> row_to_col;
  /// Row of each column, -1 if unmatched.
  std::vector<int> col_to_row;
  /// Sum of the matched costs; +infinity when infeasible.
  double cost = 0;
  /// Dual potentials (LP dual of the assignment LP, oriented so that rows are the side with
  /// every element matched, i.e. for rows > cols the roles are transposed internally and
  /// reported back in the caller's orientation): u_i + v_j <= C_ij for every finite C_ij,
  /// with equality on matched pairs, and the duals of the side with unmatched elements are
  /// <= 0 and zero on unmatched elements. Then sum(u) + sum(v) == cost proves optimality.
  std::vector<double> u;  ///< Size rows.
  std::vector<double> v;  ///< Size cols.
};

/// Solves the rectangular assignment problem for `cost` (rows x cols, rows or cols may be 0).
/// Ties are broken deterministically: the same matrix always gives the same matching.
/// @throws std::invalid_argument if an entry is NaN or -infinity (naming row, column, value).
AssignmentResult SolveLinearAssignment(const Eigen::MatrixXd& cost);

/// Checks `result` as an optimality certificate for `cost`: a valid matching of min(rows,cols)
/// pairs on finite entries, cost equal to the sum of matched entries, dual feasibility and
/// complementary slackness within `tol` (relative to the largest finite |C_ij|, at least 1).
/// @returns an empty string if the certificate holds, else what fails (first violation).
std::string CheckAssignmentCertificate(const Eigen::MatrixXd& cost, const AssignmentResult& result,
                                       double tol = 1e-9);

}  // namespace analysis::optimality
