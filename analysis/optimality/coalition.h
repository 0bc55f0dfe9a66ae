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
//
// W and precision: W exceeds sum_i max_l d_il over usable pairs (robot i's largest finite
// distance to a servable object), which bounds the total distance of any assignment since a
// robot serves at most one object; the proof and the choice of W (a power of two, at least
// twice that sum plus one, on distances scaled by a power of two so the solver sees
// coefficients of order 1) are in coalition.cpp. The number served is therefore exact; the
// total distance is optimal up to the solver's tolerances: alternatives closer than about
// 1e-7 of the largest usable distance may be decided either way (measured on random small
// instances: none missed at perturbations of 3e-7 of it, 1 % at 3e-8). num_served and
// total_distance are always recomputed from the returned assignment, never from the objective.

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
  /// How the solve ended. objective = total_distance - W num_served (m, W as above, the same
  /// in both solvers); bound <= objective; for kNoSolution and kError no solution is returned:
  /// every robot is idle and objective and gap are +infinity. (objective is -infinity if W
  /// overflows, which needs distances near DBL_MAX; the assignment is unaffected.)
  SolveInfo info;
  std::vector<int> robot_object;  ///< Object of each robot (size N), -1 if idle.
  std::vector<bool> served;       ///< Size M: exactly k_l robots have this object.
  int num_served = 0;
  double total_distance = 0;      ///< Sum of d_il over the robots that serve.
};

struct CoalitionOptions {
  /// Cbc's limit on wall time (s), > 0 (may be +inf); hitting it gives kFeasible /
  /// kNoSolution. Cbc checks it between nodes, so the root LP is always solved (about 20 ms
  /// for N = 60, M = 80 on the project machine): a tiny limit is not an exact deadline.
  double time_limit_s = 1.0;
  /// Cbc's limit on branch-and-bound nodes, in [0, INT_MAX]. Unlike the time limit it stops
  /// at the same point on every machine (reproducible reports); hitting it gives kFeasible /
  /// kNoSolution as well.
  long long max_nodes = 2147483647;
};

/// Solves the coalition program with Cbc (CbcModel over OsiClpSolverInterface, all solver
/// output silenced). Forbidden pairs and unservable objects get no column. If no object can
/// be served (including N = 0 or M = 0) the result is kOptimal with every robot idle. A time
/// limit is a result (kFeasible with bound and gap, or kNoSolution), never an exception; so is
/// a solver failure (kError with a message). info.nodes is Cbc's node count.
/// @throws std::invalid_argument if sizes disagree, or a distance is NaN or negative (naming
/// the robot, the object and the value), or options.time_limit_s is not > 0, or
/// options.max_nodes is outside [0, INT_MAX].
CoalitionResult SolveCoalitionIlp(const CoalitionProblem& problem, const CoalitionOptions& options = {});

/// The same problem by enumerating every robot -> {none, object} map ((M+1)^N of them), for
/// cross-checks and tiny instances. Always kOptimal, solver "enumeration", info.nodes = the
/// complete maps evaluated (choices of a forbidden pair or a full object are pruned). Ties
/// (same number served, bit-equal total distance, summed over robots in index order) go to
/// the first map in lexicographic order of (robot_object[0], robot_object[1], ...) with idle
/// before object 0: low-index robots prefer idling, then low-index objects.
/// @throws std::invalid_argument as SolveCoalitionIlp, or if (M+1)^N exceeds 2e7.
CoalitionResult SolveCoalitionExhaustive(const CoalitionProblem& problem);

/// Validates `problem` (used by both solvers). @throws std::invalid_argument as above.
void ValidateCoalitionProblem(const CoalitionProblem& problem);

}  // namespace analysis::optimality
