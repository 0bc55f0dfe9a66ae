#include "policy/greedy_team.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace policy {

GreedyTeam::GreedyTeam(const model::Model& model, int num_envs, GreedyParams params)
    : params_(params),
      num_robots_(model.num_robots),
      target_(static_cast<std::size_t>(num_envs) * model.num_robots, -1),
      push_(target_.size()) {}

void GreedyTeam::OnEpisodeStart(const model::Model&, const sim::BatchState&,
                                std::span<const int> envs) {
  for (int e : envs) {
    for (int i = 0; i < num_robots_; ++i) {
      target_[Index(e, i)] = -1;
      push_[Index(e, i)] = {};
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
  // 1. Target: nearest undelivered object, sticky within a margin.
  int& target = target_[Index(e, i)];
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
    push_[Index(e, i)] = {};
    return {};
  }
  if (current_d < 0 || best_d + params_.switch_margin_m < current_d) {
    if (target != best) push_[Index(e, i)] = {};
    target = best;
  }
  return PushObject(m, s, e, i, target, params_.push, push_[Index(e, i)]);
}

}  // namespace policy
