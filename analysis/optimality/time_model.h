#pragma once
// How long robots take to get somewhere and to push an object home: the time model behind the
// time-extended plan (plan.h), calibrated against the simulator with the scripted push
// controller (policy/push_controller.h), which the oracle team drives.
//
//   travel time  = path length to the pushing position / travel speed + approach overhead
//                  (+ total turning angle along the path / turn speed)
//   push time    = (distance to goal - goal radius) / push speed of class c with k_c robots
//
// The path is the one the controller drives: straight to the pushing position behind the
// object on the object-goal line, or, if the robot is not yet behind the object, first to a
// detour point beside it (PushObject's waypoints). The turning term counts the heading changes
// at the start, at the detour point and at the pushing position (where the robot lines up with
// the push direction): the robot turns at most at max_yaw_rate_radps and barely drives while
// its heading error is large, so turning is a cost of its own (without it the calibration's
// residuals grow with the start heading error, see CalibratedTimeModel).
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
  double travel_speed_mps = 0;     ///< Effective speed to the pushing position, > 0.
  double approach_overhead_s = 0;  ///< Turning and lining up behind the object, >= 0.
  /// Distance behind the object centre of the pushing position (m) of a robot pushing alone.
  double pushing_distance_m = 0;
  /// Effective push speed of each weight class with its coalition (m/s); 0 if immovable or
  /// not calibrated (such objects are not planned: BuildPlanProblem gives them k = 0).
  std::array<double, model::kNumWeightClasses> push_speed_mps{};
  double goal_radius_m = 0;
  // Added fields (the controller's geometry and the turning cost):
  /// Effective turning speed (rad/s), > 0: turning time = total turning angle / this.
  double turn_speed_radps = 1;
  /// Distance behind the object centre of the centre between two robots pushing side by side
  /// (lateral offsets +-1.025 R, policy/prioritized_team.cpp): sqrt(c^2 - o^2) + standoff.
  double pair_pushing_distance_m = 0;
  /// Centre distance robot-object at contact, R_robot + R_object (m).
  double contact_distance_m = 0;
  /// The robot counts as behind the object (no detour) when its offset along the push
  /// direction is below -behind_threshold_m (PushObject: 0.8 * reach).
  double behind_threshold_m = 0;
  /// Detour point: this far beside the object centre (m) ...
  double detour_lateral_m = 0;
  /// ... and this far behind it along the push direction (m).
  double detour_back_m = 0;
};

/// The calibrated model for `m`'s robots, objects and task, with push speeds for coalitions of
/// `robots_needed[c]` robots per class (the sizes the plan uses, e.g. DeriveTeamSizes); a class
/// whose coalition is not 1 or 2 robots (the measured ones) gets push speed 0 and is not planned.
TimeModel CalibratedTimeModel(const model::Model& m,
                              const std::array<int, model::kNumWeightClasses>& robots_needed);
/// The same with the model's ceil(mu m g / F) sizes (model::Model::class_robots_needed).
TimeModel CalibratedTimeModel(const model::Model& m);

/// A planar robot pose (world frame).
struct Pose2 {
  double x = 0, y = 0, theta = 0;
};

/// The path a robot at `X_WR` drives (per the model) to the pushing position of an object at
/// (zx, zy) whose goal is (gx, gy), pushed by `coalition` robots (1: alone; >= 2: the centre
/// of the side-by-side pair).
struct ApproachPath {
  double length_m = 0;  ///< Polyline length through the detour point, if any.
  double turn_rad = 0;  ///< Sum of absolute heading changes, incl. lining up at the end.
  bool detour = false;  ///< The robot started beside or in front of the object.
};
ApproachPath ApproachPathOf(const TimeModel& tm, const Pose2& X_WR, double zx, double zy, double gx,
                            double gy, int coalition);

/// Travel time of a path: length / travel speed + turn / turn speed + approach overhead.
double TravelTime(const TimeModel& tm, const ApproachPath& path);

/// The plan problem of environment `env` of `state` from its current state: undelivered
/// objects get k = robots_needed[class] (the true class: the oracle knows weights), delivered
/// ones and those of a class with push speed 0 get k = 0 (not planned; push_s = 0).
/// start_travel_s(i, l) is robot i's travel time from its current pose; between_travel_s(a, b)
/// starts from the pose a robot has when a is delivered: behind a's delivery point (goal - D u)
/// by the contact reach, heading along a's push direction u (a robot "ends at the goal").
/// @pre 0 <= env < state.num_envs().
/// @throws std::invalid_argument if env is out of range, a speed of `tm` is not positive
/// (push speeds: negative or NaN), or the state does not belong to `m` (std::logic_error).
PlanProblem BuildPlanProblem(const TimeModel& tm, const model::Model& m,
                             const sim::BatchState& state, int env,
                             const std::array<int, model::kNumWeightClasses>& robots_needed);

}  // namespace analysis::optimality
