#include "policy/shielded_team.h"

#include <stdexcept>

namespace policy {

ShieldedTeam::ShieldedTeam(const model::Model& model, ShieldConfig config,
                           std::unique_ptr<TeamPolicy> inner)
    : shield_(model, config), inner_(std::move(inner)), num_robots_(model.num_robots) {
  if (!inner_) throw std::invalid_argument("ShieldedTeam: no team to shield");
}

void ShieldedTeam::OnEpisodeStart(const model::Model& model, const sim::BatchState& state,
                                  std::span<const int> envs) {
  inner_->OnEpisodeStart(model, state, envs);
  for (const int env : envs) memory_.ResetEnv(env);
}

void ShieldedTeam::Act(const model::Model& model, const sim::BatchState& state,
                       sim::Actions& actions) {
  inner_->Act(model, state, actions);
  const int E = state.num_envs();
  targets_.resize(static_cast<std::size_t>(E) * num_robots_);
  for (int env = 0; env < E; ++env) {
    for (int i = 0; i < num_robots_; ++i) {
      targets_[static_cast<std::size_t>(env) * num_robots_ + i] = inner_->Target(env, i);
    }
  }
  shield_.Filter(state, targets_, actions, &decisions_, memory_);
  for (const ShieldDecision& d : decisions_) {
    ++counts_.robot_steps;
    counts_.replaced += d.action == ShieldAction::kReplaced;
    counts_.fallback += d.action == ShieldAction::kFallback;
    if (d.action != ShieldAction::kPassed) ++counts_.by_condition[static_cast<int>(d.condition)];
  }
}

void ShieldedTeam::GetInternals(int env, int robot, RobotInternals& out) const {
  inner_->GetInternals(env, robot, out);
  const std::size_t k = static_cast<std::size_t>(env) * num_robots_ + robot;
  if (k < decisions_.size()) {
    out.shield = decisions_[k];
  } else {
    out.shield.reset();  // before the first Act
  }
}

}  // namespace policy
