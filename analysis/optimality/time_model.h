#pragma once
// How long robots take to get somewhere and to push an object home: the time model behind the
// time-extended plan (plan.h), calibrated against the simulator with the scripted push
// controller (policy/push_controller.h), which the oracle team drives.
//
//   travel time  = path length to the pushing position / travel speed + approach overhead
//   push time    = (distance to goal - goal radius) / push speed of class c with k_c robots
//
// The constants and how they were measured are documented at CalibratedTimeModel; tests in
// tests/analysis/optimality/time_model_test.cpp compare predictions with simulated times.

#include <array>
#include <vector>

#include "analysis/optimality/plan.h"
#include "model/model.h"
#include "sim/batch_state.h"

namespace analysis::optimality {

struct TimeModel {
  double travel_speed_mps = 0;     ///< Effective speed to the pushing position.
  double approach_overhead_s = 0;  ///< Turning and lining up behind the object.
  /// Distance behind the object centre of the pushing position (m).
  double pushing_distance_m = 0;
  /// Effective push speed of each weight class with its coalition (m/s); 0 if immovable.
  std::array<double, model::kNumWeightClasses> push_speed_mps{};
  double goal_radius_m = 0;
};

/// The calibrated model for `m`'s robots, objects and task.
TimeModel CalibratedTimeModel(const model::Model& m);

/// The plan problem of environment `env` of `state` from its current state: undelivered
/// objects get k = robots_needed[class] (the true class: the oracle knows weights), delivered
/// ones k = 0 (not planned).
/// @pre 0 <= env < state.num_envs().
PlanProblem BuildPlanProblem(const TimeModel& tm, const model::Model& m, const sim::BatchState& state,
                             int env, const std::array<int, model::kNumWeightClasses>& robots_needed);

}  // namespace analysis::optimality
