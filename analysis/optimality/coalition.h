#pragma once
// Coalition assignment when weights are known: object l needs exactly k_l robots (all or
// nothing: fewer do not move it, more are wasted), a robot serves at most one object. The
// objective is lexicographic: first the number of objects served, then the total approach
// distance of the robots that serve them. Solved as an integer program with COIN-OR Cbc:
//
//   x_il in {0,1} (robot i serves l), y_l in {0,1} (l is served)
//   sum_l x_il <= 1            for every robot i
//   sum_i x_il  = k_l y_l      for every object l
//   min  sum_il d_il x_il - W sum_l y_l,  W > the largest possible total distance
//
// (W makes one more served object worth more than any distance saving, so the single
// objective is exactly the lexicographic one). Objects with k_l > N, k_l < 1 or no feasible
// coalition are never served. Cross-checked by exhaustive enumeration on small cases.

#include <vector>

#include <Eigen/Core>

#include "analysis/optimality/solve_status.h"

namespace analysis::optimality {

struct CoalitionProblem {
  /// d_il >= 0: approach distance (m) of robot i to object l (N x M); +infinity forbids the
  /// pair.
  Eigen::MatrixXd distance;
  /// k_l per object (size M); objects with k_l <= 0 or k_l > N are not served (e.g. heavy).
  std::vector<int> robots_needed;
};

struct CoalitionResult {
  SolveInfo info;
  std::vector<int> robot_object;  ///< Object of each robot (size N), -1 if idle.
  std::vector<bool> served;       ///< Size M: exactly k_l robots have this object.
  int num_served = 0;
  double total_distance = 0;      ///< Sum of d_il over the robots that serve.
};

struct CoalitionOptions {
  double time_limit_s = 1.0;  ///< Cbc's limit; hitting it gives kFeasible / kNoSolution.
};

/// @throws std::invalid_argument if sizes disagree, or a distance is NaN or negative (naming
/// the robot, the object and the value).
CoalitionResult SolveCoalitionIlp(const CoalitionProblem& problem, const CoalitionOptions& options = {});

/// The same problem by enumerating every robot -> {none, object} map ((M+1)^N of them), for
/// cross-checks and tiny instances.
/// @throws std::invalid_argument as SolveCoalitionIlp, or if (M+1)^N exceeds 2e7.
CoalitionResult SolveCoalitionExhaustive(const CoalitionProblem& problem);

/// Validates `problem` (used by both solvers). @throws std::invalid_argument as above.
void ValidateCoalitionProblem(const CoalitionProblem& problem);

}  // namespace analysis::optimality
