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
  /// Sum of the matched costs (in row order); +infinity when infeasible.
  double cost = 0;
  /// Dual potentials (LP dual of the assignment LP, oriented so that rows are the side with
  /// every element matched, i.e. for rows > cols the roles are transposed internally and
  /// reported back in the caller's orientation): u_i + v_j <= C_ij for every finite C_ij,
  /// with equality on matched pairs, and the duals of the side with unmatched elements are
  /// <= 0 and zero on unmatched elements. Then sum(u) + sum(v) == cost proves optimality.
  /// When infeasible, u and v still have sizes rows and cols but hold quiet NaNs: there is
  /// no dual certificate of optimality then (CheckAssignmentCertificate instead checks the
  /// infeasibility with a maximum-cardinality matching of its own).
  std::vector<double> u;  ///< Size rows.
  std::vector<double> v;  ///< Size cols.
};

/// Solves the rectangular assignment problem for `cost` (rows x cols, rows or cols may be 0).
/// Ties are broken deterministically: the same matrix always gives the same matching (among
/// equally short augmenting paths the one ending at an unmatched column, then the lowest
/// column index; a constant square matrix gives the identity, as SciPy's does).
/// Runs in O(min(r,c)^2 max(r,c)) time in the worst case, O(r c) extra memory only when the
/// matrix has to be copied (rows <= cols: Eigen's column-major storage is transposed once).
/// @throws std::invalid_argument if an entry is NaN or -infinity (naming row, column, value).
AssignmentResult SolveLinearAssignment(const Eigen::MatrixXd& cost);

/// The same for a contiguous row-major `rows x cols` array (entry (i, j) at
/// `cost_row_major[i * cols + j]`, as a C-contiguous NumPy array): no copy when rows <= cols.
/// Gives exactly the result of the Eigen overload for the same matrix.
/// @pre cost_row_major points to rows * cols doubles (may be null when that is 0).
/// @throws std::invalid_argument if rows or cols is negative, the pointer is null for a
///   non-empty matrix, or an entry is NaN or -infinity (naming row, column, value).
AssignmentResult SolveLinearAssignment(const double* cost_row_major, int rows, int cols);

/// Checks `result` as an optimality certificate for `cost`: a valid matching of min(rows,cols)
/// pairs on finite entries, cost equal to the sum of matched entries, dual feasibility and
/// complementary slackness within `tol` (relative to the largest finite |C_ij|, at least 1;
/// the two sums, cost and sum(u) + sum(v), within that times the number of pairs). For a
/// kInfeasible result it checks instead that no row or column is reported matched, that the
/// cost is +infinity, and that a maximum-cardinality matching on the finite entries (Kuhn's
/// augmenting paths, independent of the solver) indeed has fewer than min(rows, cols) pairs.
/// @returns an empty string if the certificate holds, else what fails (first violation).
std::string CheckAssignmentCertificate(const Eigen::MatrixXd& cost, const AssignmentResult& result,
                                       double tol = 1e-9);

}  // namespace analysis::optimality
