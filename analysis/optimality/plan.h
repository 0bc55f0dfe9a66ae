#pragma once
// Time-extended plan: every robot gets an ordered list of objects; a coalition of k_l robots
// starts pushing object l only when all its members have arrived (early members wait), pushes
// it to its goal, and its members leave from there for their next object. The objective is
// the makespan: the time at which the last planned object is delivered. Every object with
// 1 <= k_l <= N is planned (all of them must be delivered); the others are left out.
//
// Exact by branch and bound over "next object and its coalition" decisions with earliest
// starts (every schedule with given per-robot orders is dominated by the one that starts each
// coalition as early as its members allow, and those schedules are exactly what the search
// enumerates), with a lower bound from the remaining objects (plan.cpp describes the search,
// its pruning and bounds). Proven optimal for the paper's sizes (N <= 4, M <= 6) well within
// the default 2 s (measured, Release, 2 shared cores: 60 random N = 4, M = 6 instances,
// median 1.2 to 1.5 ms, max 4.4 to 5.7 ms over runs; all of 10 random N = 5, M = 8 within
// 1.1 s). Larger instances stop at the time limit with the incumbent, its bound and gap
// (SolveInfo; e.g. N = 6, M = 10: gaps up to 0.29 after 2 s, from both the bound, which stays
// near the root's, and the incumbent).
//
// Times come from a PlanProblem, which analysis/optimality/time_model.h builds from a state.

#include <vector>

#include <Eigen/Core>

#include "analysis/optimality/solve_status.h"

namespace analysis::optimality {

struct PlanProblem {
  /// N x M: time (s) robot i needs from its current pose to the pushing position of object l.
  Eigen::MatrixXd start_travel_s;
  /// M x M: time (s) from the goal of object a (where a robot is after delivering a) to the
  /// pushing position of object b.
  Eigen::MatrixXd between_travel_s;
  /// Size M: time (s) a coalition of k_l robots needs to push object l from its position to
  /// its goal.
  std::vector<double> push_s;
  /// Size M: k_l. Objects with k_l < 1 or k_l > N are not planned.
  std::vector<int> robots_needed;
};

struct PlannedTask {
  int object = -1;
  std::vector<int> robots;  ///< The coalition, ascending.
  double start_s = 0;       ///< When the last member has arrived and pushing starts.
  double finish_s = 0;      ///< Delivery.
};

struct Plan {
  SolveInfo info;                                ///< objective = makespan (s).
  std::vector<PlannedTask> tasks;                ///< Ordered by start time.
  std::vector<std::vector<int>> robot_sequence;  ///< Size N: each robot's objects in order.
  double makespan_s = 0;                         ///< 0 when nothing is planned.
  int num_planned = 0;                           ///< Objects in the plan.
};

/// The most robots a time-extended plan takes (its search keeps robot sets as 32-bit masks);
/// scenarios allow up to 64, so the oracle is not applicable to those.
inline constexpr int kMaxPlanRobots = 30;

struct PlanOptions {
  /// Wall-time limit of the search (s), >= 0 (infinity: none). At the limit the result is the
  /// incumbent with status kFeasible, its bound and gap (kOptimal if the bound meets it).
  double time_limit_s = 2.0;
  /// Search nodes after which the search stops as at the time limit; 0: no limit. A
  /// deterministic limit (same result on any machine), e.g. for tests.
  long long node_limit = 0;
};

/// Tie-break among equal makespans (within 1e-9 relative): the smaller sum of finish times,
/// then the first plan in the search's deterministic order (plan.cpp). Tasks are ordered by
/// start time; a robot ends each task at the object's goal.
/// @throws std::invalid_argument if sizes disagree, a time is NaN, infinite or negative
/// (naming the field, the index and the value), N > kMaxPlanRobots, or an option is out of range.
Plan SolveTimeExtendedPlan(const PlanProblem& problem, const PlanOptions& options = {});

/// Makespan of a given schedule: per-robot object orders executed with earliest starts (the
/// coalition of an object is the set of robots that list it). For tests and for evaluating a
/// team's implied plan. @throws std::invalid_argument if the orders deadlock, an object has
/// a coalition of the wrong size, or sizes disagree.
double EvaluateSchedule(const PlanProblem& problem,
                        const std::vector<std::vector<int>>& robot_sequence);

}  // namespace analysis::optimality
