#include "policy/greedy_team.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

namespace policy {
namespace {

float Wrap(float a) {
  constexpr float kPi = std::numbers::pi_v<float>;
  while (a > kPi) a -= 2 * kPi;
  while (a < -kPi) a += 2 * kPi;
  return a;
}

}  // namespace

GreedyTeam::GreedyTeam(const model::Model& model, int num_envs, GreedyParams params)
    : params_(params),
      num_robots_(model.num_robots),
      target_(static_cast<std::size_t>(num_envs) * model.num_robots, -1),
      pushing_(target_.size(), 0) {}

void GreedyTeam::OnEpisodeStart(const model::Model&, const sim::BatchState&,
                                std::span<const int> envs) {
  for (int e : envs) {
    for (int i = 0; i < num_robots_; ++i) {
      target_[Index(e, i)] = -1;
      pushing_[Index(e, i)] = 0;
    }
  }
}

void GreedyTeam::Act(const model::Model& m, const sim::BatchState& s, sim::Actions& actions) {
  if (static_cast<std::size_t>(s.num_envs()) * num_robots_ > target_.size()) {
    throw std::logic_error("GreedyTeam: built for fewer environments than the batch has");
  }
  for (int e = 0; e < s.num_envs(); ++e) {
    for (int i = 0; i < num_robots_; ++i) {
      const sim::Command c = Control(m, s, e, i);
      actions.SetContinuous(e, i, c.v_mps, c.omega_radps);
    }
  }
}

sim::Command GreedyTeam::Control(const model::Model& m, const sim::BatchState& s, int e, int i) {
  const float x = s.robot_x(e, i), y = s.robot_y(e, i);
  const float heading = static_cast<float>(s.robot_theta(e, i));
  // 1. Target: nearest undelivered object, sticky within a margin.
  int& target = target_[Index(e, i)];
  unsigned char& pushing = pushing_[Index(e, i)];
  int best = -1;
  float best_d = 0;
  float current_d = -1;
  for (int l = 0; l < m.num_objects; ++l) {
    if (s.delivered(e, l)) continue;
    const float d = std::hypot(s.object_x(e, l) - x, s.object_y(e, l) - y);
    if (l == target) current_d = d;
    if (best < 0 || d < best_d) {
      best = l;
      best_d = d;
    }
  }
  if (best < 0) {
    target = -1;
    pushing = 0;
    return {};
  }
  if (current_d < 0 || best_d + params_.switch_margin_m < current_d) {
    if (target != best) pushing = 0;
    target = best;
  }
  const float zx = s.object_x(e, target), zy = s.object_y(e, target);
  float ux = s.goal_x(e, target) - zx, uy = s.goal_y(e, target) - zy;
  const float to_goal = std::hypot(ux, uy);
  if (to_goal < 1e-6f) return {};
  ux /= to_goal;
  uy /= to_goal;
  const float contact = m.object_radius_m + m.robot_radius_m;
  const float rx = x - zx, ry = y - zy;
  const float along = rx * ux + ry * uy;       // < 0: behind the object
  const float lateral = -rx * uy + ry * ux;    // signed offset from the line
  const float dist = std::hypot(rx, ry);

  // 2. Mode switching with hysteresis.
  if (pushing) {
    if (dist > contact + 0.25f || along > -0.5f * contact ||
        std::abs(lateral) > 0.7f * m.object_radius_m) {
      pushing = 0;
    }
  } else if (along < -0.8f * contact && std::abs(lateral) < 0.35f * m.object_radius_m &&
             dist < contact + params_.standoff_m + 0.06f) {
    const float line_heading = std::atan2(uy, ux);
    if (std::abs(Wrap(line_heading - heading)) < 0.35f) pushing = 1;
  }

  float desired;
  float speed = m.max_speed_mps;
  if (pushing) {
    // Aim through the object centre, over-correcting the angle between robot->object and the
    // object->goal line, so the contact point moves the object back onto the line.
    const float to_obj = std::atan2(zy - y, zx - x);
    const float line = std::atan2(uy, ux);
    desired = Wrap(to_obj + params_.push_overcorrect * Wrap(to_obj - line));
  } else {
    // Approach: the standoff point behind the object; detour sideways if not yet behind.
    const float back = contact + params_.standoff_m;
    float wx = zx - ux * back, wy = zy - uy * back;
    if (along > -0.8f * contact) {
      const float side = lateral >= 0 ? 1.0f : -1.0f;
      const float clear = contact + 0.15f;
      // Beside and slightly behind the object, so that from there it is "behind".
      wx = zx - uy * side * clear - ux * contact;
      wy = zy + ux * side * clear - uy * contact;
    }
    const float dwx = wx - x, dwy = wy - y;
    const float dw = std::hypot(dwx, dwy);
    if (dw < 0.04f) {
      desired = std::atan2(uy, ux);  // at the standoff point: face along the line
      speed = 0.0f;
    } else {
      desired = std::atan2(dwy, dwx);
      speed = std::min(m.max_speed_mps, 1.5f * dw);
    }
  }
  const float err = Wrap(desired - heading);
  const float omega = std::clamp(params_.heading_gain * err, -m.max_yaw_rate_radps,
                                 m.max_yaw_rate_radps);
  const float c = std::cos(err);
  const float v = std::abs(err) < 1.2f ? speed * c * c : 0.0f;
  return {v, omega};
}

}  // namespace policy
