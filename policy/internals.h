#pragma once
// What a team may report about one robot's decision besides its command (TeamPolicy::
// GetInternals): TIHDP's priority layer and signals, and the safety shield's decision when the
// team runs under one (policy/shield.h), recorded in rollouts and read by the monitors. Plain
// data, no torch.

#include <array>
#include <cstdint>
#include <optional>
#include <vector>

#include "sim/actions.h"

namespace policy {

/// What the shield did to one robot's command in one step.
enum class ShieldAction : std::int8_t {
  kPassed = 0,    ///< The team's command was feasible and sent.
  kReplaced = 1,  ///< Replaced by the closest feasible command.
  kFallback = 2,  ///< No candidate was feasible: the least violating one was sent.
};

/// Which condition binds a command (its smallest slack).
enum class ShieldCondition : std::int8_t {
  kNone = 0,      ///< Nothing near: every condition holds with room.
  kRobot,         ///< Clearance to another robot.
  kObject,        ///< Clearance to an object that is not the robot's target.
  kWall,          ///< The robot's clearance to a wall.
  kImpact,        ///< Speed relative to a body it may touch at the step's end.
  kPushedObject,  ///< The pushed object's clearance to another body.
  kPushedWall,    ///< The pushed object's clearance to a wall.
};
inline constexpr int kNumShieldConditions = 7;
const char* ToString(ShieldCondition c);
const char* ToString(ShieldAction a);

/// The shield's decision for one robot and step.
struct ShieldDecision {
  sim::Command chosen;     ///< The team's command, after sim::ApplyLimits.
  int chosen_discrete = -1;  ///< The team's discrete action, or -1.
  sim::Command sent;       ///< What the shield sent (== chosen when passed).
  ShieldAction action = ShieldAction::kPassed;
  /// The condition that bound the team's command (kNone when it passed).
  ShieldCondition condition = ShieldCondition::kNone;
};

/// How often a team's shield acted, over the robot-steps it filtered.
struct ShieldCounts {
  long long robot_steps = 0;  ///< Commands filtered (robots x control steps).
  long long replaced = 0;     ///< Replaced by the closest feasible command.
  long long fallback = 0;     ///< No feasible command: the least violating one was sent.
  /// Where it acted: the interventions (replaced or fallback) per binding condition.
  std::array<long long, kNumShieldConditions> by_condition{};
  /// Replaced or fallback, per robot-step (0 when none were filtered).
  double rate() const {
    return robot_steps > 0 ? static_cast<double>(replaced + fallback) / robot_steps : 0.0;
  }
  ShieldCounts operator-(const ShieldCounts& o) const {
    ShieldCounts d{robot_steps - o.robot_steps, replaced - o.replaced, fallback - o.fallback, {}};
    for (int k = 0; k < kNumShieldConditions; ++k) d.by_condition[k] = by_condition[k] - o.by_condition[k];
    return d;
  }
  ShieldCounts& operator+=(const ShieldCounts& o) {
    robot_steps += o.robot_steps;
    replaced += o.replaced;
    fallback += o.fallback;
    for (int k = 0; k < kNumShieldConditions; ++k) by_condition[k] += o.by_condition[k];
    return *this;
  }
};

/// Per-robot policy internals; an empty vector or -1 means "the policy does not have it".
struct RobotInternals {
  std::vector<double> priority;  ///< phi_i, size M, or empty.
  int target = -1;               ///< l*_i, the object the robot works on; -1 = none.
  int alpha = -1;                ///< Request signal alpha_i in {0,1}; -1 = n/a.
  int beta = -1;                 ///< Response signal beta_i in {0,1}; -1 = n/a.
  std::vector<int> c;            ///< Priority commands c_i in {-1,1}^K, or empty.
  /// The safety shield's decision (policy/shield.h) when the team runs under one.
  std::optional<ShieldDecision> shield;
};

}  // namespace policy
