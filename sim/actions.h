#pragma once
// Commands for every robot of every environment.
//
// The paper's command space is u = [u_move, u_turn], u_move in {forward, backward, none},
// u_turn in {left, right, none}: nine discrete actions, indexed
//     a = 3 * move + turn,  move: 0 none, 1 forward, 2 backward;  turn: 0 none, 1 left, 2 right
// so a = 0 is "stop". A discrete action maps to (v, omega) = (move * v_max, turn * omega_max)
// with forward/left positive. Continuous (v, omega) commands are accepted too (scripted
// controllers). Either way the simulator then applies the robot's limits (see ApplyLimits).

#include <cstdint>
#include <vector>

#include "model/model.h"

namespace sim {

class BatchState;

inline constexpr int kNumDiscreteActions = 9;

struct Command {
  float v_mps = 0;
  float omega_radps = 0;
};

/// (v, omega) of discrete action `a` before limits. @pre 0 <= a < 9.
Command DiscreteCommand(const model::Model& m, int a);

/// The command the robot executes: v and omega clamped to their limits, then both scaled by
/// one factor so neither wheel exceeds max_speed_mps (this keeps the path's curvature; e.g.
/// forward+left runs at half speed and half yaw rate on a TurtleBot3). Non-finite input is a
/// programming error upstream and is rejected by Step before it gets here.
Command ApplyLimits(const model::Model& m, Command c);

/// Layout: [robot * padded_envs + env], like the state.
struct Actions {
  explicit Actions(const BatchState& state);

  void SetDiscrete(int env, int robot, int action);
  void SetContinuous(int env, int robot, float v_mps, float omega_radps);
  /// Sets every robot of every environment to "stop".
  void Clear();

  int num_robots;
  int padded_envs;
  std::vector<std::int8_t> discrete;   ///< -1: use v / omega.
  std::vector<float> v_mps;
  std::vector<float> omega_radps;
};

}  // namespace sim
