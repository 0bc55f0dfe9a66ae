#include "analysis/optimality/solve_status.h"

namespace analysis::optimality {

std::string_view ToString(SolveStatus s) {
  switch (s) {
    case SolveStatus::kOptimal: return "optimal";
    case SolveStatus::kFeasible: return "feasible";
    case SolveStatus::kInfeasible: return "infeasible";
    case SolveStatus::kNoSolution: return "no solution";
    case SolveStatus::kError: return "error";
  }
  return "unknown";
}

}  // namespace analysis::optimality
