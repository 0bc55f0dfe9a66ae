#include "sim/actions.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "sim/batch_state.h"

namespace sim {

Command DiscreteCommand(const model::Model& m, int a) {
  static constexpr float kMove[3] = {0.0f, 1.0f, -1.0f};  // none, forward, backward
  static constexpr float kTurn[3] = {0.0f, 1.0f, -1.0f};  // none, left, right
  return {kMove[a / 3] * m.max_speed_mps, kTurn[a % 3] * m.max_yaw_rate_radps};
}

Command ApplyLimits(const model::Model& m, Command c) {
  c.v_mps = std::clamp(c.v_mps, -m.max_speed_mps, m.max_speed_mps);
  c.omega_radps = std::clamp(c.omega_radps, -m.max_yaw_rate_radps, m.max_yaw_rate_radps);
  const float wheel = std::abs(c.v_mps) + m.half_track_m * std::abs(c.omega_radps);
  if (wheel > m.max_speed_mps) {
    const float scale = m.max_speed_mps / wheel;
    c.v_mps *= scale;
    c.omega_radps *= scale;
  }
  return c;
}

Actions::Actions(const BatchState& state)
    : num_robots(state.num_robots()),
      padded_envs(state.padded_envs()),
      discrete(static_cast<std::size_t>(num_robots) * padded_envs, 0),
      v_mps(discrete.size(), 0.0f),
      omega_radps(discrete.size(), 0.0f) {}

namespace {
std::size_t Index(const Actions& a, int env, int robot) {
  if (env < 0 || env >= a.padded_envs || robot < 0 || robot >= a.num_robots) {
    throw std::out_of_range("Actions: env " + std::to_string(env) + " robot " +
                            std::to_string(robot) + " out of range");
  }
  return static_cast<std::size_t>(robot) * a.padded_envs + env;
}
}  // namespace

void Actions::SetDiscrete(int env, int robot, int action) {
  if (action < 0 || action >= kNumDiscreteActions) {
    throw std::invalid_argument("Actions: discrete action " + std::to_string(action) +
                                " out of range [0, 9)");
  }
  discrete[Index(*this, env, robot)] = static_cast<std::int8_t>(action);
}

void Actions::SetContinuous(int env, int robot, float v, float omega) {
  const std::size_t k = Index(*this, env, robot);
  discrete[k] = -1;
  v_mps[k] = v;
  omega_radps[k] = omega;
}

void Actions::Clear() {
  std::fill(discrete.begin(), discrete.end(), 0);
  std::fill(v_mps.begin(), v_mps.end(), 0.0f);
  std::fill(omega_radps.begin(), omega_radps.end(), 0.0f);
}

}  // namespace sim
