#pragma once
// A scripted greedy pusher: each robot picks its nearest undelivered object, drives to the
// point behind it on the object-goal line (detouring around the object if it starts on the
// wrong side), then pushes it along the line, steering to keep the object on the line.
// It does not know weights: it keeps pushing whatever it chose, a heavy object included,
// which is exactly the failure a weight-aware allocation avoids.

#include <vector>

#include "policy/push_controller.h"
#include "policy/team_policy.h"

namespace policy {

struct GreedyParams {
  float switch_margin_m = 0.1f;  ///< Change target only if another is this much nearer.
  PushParams push;               ///< The lower layer.
};

class GreedyTeam final : public TeamPolicy {
 public:
  GreedyTeam(const model::Model& model, int num_envs, GreedyParams params = {});
  std::string name() const override { return "greedy"; }
  void OnEpisodeStart(const model::Model& model, const sim::BatchState& state,
                      std::span<const int> envs) override;
  void Act(const model::Model& model, const sim::BatchState& state, sim::Actions& actions) override;
  int Target(int env, int robot) const override { return target_[Index(env, robot)]; }

 private:
  std::size_t Index(int env, int robot) const {
    return static_cast<std::size_t>(env) * num_robots_ + robot;
  }
  sim::Command Control(const model::Model& m, const sim::BatchState& s, int env, int robot);

  GreedyParams params_;
  int num_robots_;
  std::vector<int> target_;
  std::vector<PushState> push_;
};

}  // namespace policy
