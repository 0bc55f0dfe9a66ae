#pragma once
// The outcome of an optimization, shared by the solvers of this room (coalition ILP, time-
// extended plan): every result says how it ended, how long it took, and how far from proven
// optimal it is, so that a report never shows an unproven number as the optimum.

#include <string>
#include <string_view>

namespace analysis::optimality {

enum class SolveStatus {
  kOptimal,     ///< Proven optimal (bound == objective within the solver's tolerance).
  kFeasible,    ///< A solution, not proven optimal (time limit): see bound and gap.
  kInfeasible,  ///< Proven to have no solution.
  kNoSolution,  ///< Stopped (time limit) before finding any solution.
  kError,       ///< The solver failed; the result's message says how.
};

std::string_view ToString(SolveStatus s);

struct SolveInfo {
  SolveStatus status = SolveStatus::kError;
  double objective = 0;  ///< Of the solution returned (minimization).
  double bound = 0;      ///< Proven lower bound on the optimum.
  /// (objective - bound) / max(|objective|, 1e-9); 0 when optimal.
  double gap = 0;
  double seconds = 0;    ///< Wall time of the solve.
  long long nodes = 0;   ///< Search / branch-and-bound nodes.
  std::string_view solver;  ///< "cbc", "enumeration", "branch-and-bound".
  std::string message;   ///< Why, for kError / kNoSolution; empty otherwise.
};

}  // namespace analysis::optimality
