#include "policy/learned/rewards.h"

#include <cmath>
#include <stdexcept>
#include <string>

#include "policy/learned/detail/checks.h"

namespace policy {

using detail::CheckCommon;
using detail::CheckIndex;

float HigherReward(const sim::BatchState& state, int env) {
  CheckIndex("HigherReward", "env", env, state.num_envs());
  float sum = 0.0f;
  for (int l = 0; l < state.num_objects(); ++l) sum += state.reward(env, l);
  return sum;
}

float LowerReward(const sim::BatchState& state, const ObsConfig& config, int env, int robot,
                  int target) {
  static constexpr const char* kFn = "LowerReward";
  CheckIndex(kFn, "env", env, state.num_envs());
  CheckIndex(kFn, "robot", robot, state.num_robots());
  if (target != -1) CheckIndex(kFn, "target", target, state.num_objects());

  float r = 0.0f;
  if (target < 0) {
    r += config.approach_bonus;
  } else {
    r += state.reward(env, target);
    const float dx = state.object_x(env, target) - state.robot_x(env, robot);
    const float dy = state.object_y(env, target) - state.robot_y(env, robot);
    const float toward = state.robot_vx(env, robot) * dx + state.robot_vy(env, robot) * dy;
    const bool near = dx * dx + dy * dy < config.near_m * config.near_m;
    if (toward > 0.0f || near) r += config.approach_bonus;
  }
  const int other = NearestObjectExcept(state, env, robot, target);
  if (other >= 0) r += std::fmin(0.0f, state.reward(env, other));
  return r;
}

float PushPointDistance(const model::Model& model, const sim::BatchState& state, int env,
                        int robot, int target) {
  static constexpr const char* kFn = "PushPointDistance";
  CheckCommon(kFn, model, state, env);
  CheckIndex(kFn, "robot", robot, state.num_robots());
  if (target != -1) CheckIndex(kFn, "target", target, state.num_objects());
  if (target < 0 || state.delivered(env, target)) return 0.0f;
  const float zx = state.object_x(env, target), zy = state.object_y(env, target);
  const float gx = state.goal_x(env, target) - zx, gy = state.goal_y(env, target) - zy;
  const float g = std::sqrt(gx * gx + gy * gy);
  if (g < 1e-3f) return 0.0f;
  const float contact = model.robot_radius_m + model.object_radius_m;
  const float dx = zx - contact * gx / g - state.robot_x(env, robot);
  const float dy = zy - contact * gy / g - state.robot_y(env, robot);
  return std::sqrt(dx * dx + dy * dy);
}

float PushShaping(const ObsConfig& config, float distance_before, float distance_after,
                  float dt_s, float gamma) {
  // NaN fails both comparisons, so it is caught too.
  if (!(gamma >= 0.0f && gamma <= 1.0f)) {
    throw std::invalid_argument("PushShaping: gamma = " + std::to_string(gamma) +
                                ": must lie in [0, 1]");
  }
  if (!(dt_s > 0.0f) || !std::isfinite(dt_s)) {
    throw std::invalid_argument("PushShaping: dt_s = " + std::to_string(dt_s) +
                                ": must be positive and finite");
  }
  return config.push_shaping * (distance_before - gamma * distance_after) / dt_s;
}

FirstDeliveries::FirstDeliveries(int num_envs, int num_objects)
    : num_envs_(num_envs),
      num_objects_(num_objects),
      ever_(static_cast<std::size_t>(num_envs) * num_objects, 0),
      first_(ever_.size(), 0) {
  if (num_envs < 1 || num_objects < 1) {
    throw std::invalid_argument("FirstDeliveries: num_envs and num_objects must be >= 1");
  }
}

std::size_t FirstDeliveries::Index(int env, int l) const {
  CheckIndex("FirstDeliveries", "env", env, num_envs_);
  CheckIndex("FirstDeliveries", "object", l, num_objects_);
  return static_cast<std::size_t>(env) * num_objects_ + l;
}

void FirstDeliveries::CheckState(const char* fn, const sim::BatchState& state, int env) const {
  CheckIndex(fn, "env", env, std::min(num_envs_, state.num_envs()));
  if (state.num_objects() != num_objects_) {
    throw std::invalid_argument(std::string(fn) + ": the state has " +
                                std::to_string(state.num_objects()) + " objects, not " +
                                std::to_string(num_objects_));
  }
}

void FirstDeliveries::Reset(const sim::BatchState& state, int env) {
  CheckState("FirstDeliveries::Reset", state, env);
  for (int l = 0; l < num_objects_; ++l) {
    ever_[Index(env, l)] = state.delivered(env, l) ? 1 : 0;
    first_[Index(env, l)] = 0;
  }
}

void FirstDeliveries::Update(const sim::BatchState& state, int env) {
  CheckState("FirstDeliveries::Update", state, env);
  for (int l = 0; l < num_objects_; ++l) {
    const std::size_t k = Index(env, l);
    const bool now = state.delivered(env, l);
    first_[k] = now && !ever_[k] ? 1 : 0;
    ever_[k] = ever_[k] || now ? 1 : 0;
  }
}

float LowerStepReward(const sim::BatchState& state, const ObsConfig& config, int env, int robot,
                      int target, bool first_delivery) {
  return LowerReward(state, config, env, robot, target) +
         (first_delivery ? config.delivery_bonus : 0.0f);
}

}  // namespace policy
