#pragma once
// A team under the safety shield (policy/shield.h): the inner team decides, the shield filters
// its commands. Targets and internals are the inner team's; each robot's internals add the
// shield's decision (chosen and sent command, what it did, the binding condition).

#include <memory>
#include <vector>

#include "policy/shield.h"
#include "policy/team_policy.h"

namespace policy {

class ShieldedTeam final : public TeamPolicy {
 public:
  ShieldedTeam(const model::Model& model, ShieldConfig config, std::unique_ptr<TeamPolicy> inner);

  std::string name() const override { return inner_->name(); }
  void OnEpisodeStart(const model::Model& model, const sim::BatchState& state,
                      std::span<const int> envs) override;
  void Act(const model::Model& model, const sim::BatchState& state,
           sim::Actions& actions) override;
  int Target(int env, int robot) const override { return inner_->Target(env, robot); }
  bool HasInternals() const override { return true; }
  void GetInternals(int env, int robot, RobotInternals& out) const override;

  std::optional<ShieldCounts> Shielded() const override { return counts_; }

  /// The decisions of the last Act, [env * N + robot].
  const std::vector<ShieldDecision>& decisions() const { return decisions_; }

 private:
  Shield shield_;
  ShieldMemory memory_;
  std::unique_ptr<TeamPolicy> inner_;
  int num_robots_;
  std::vector<int> targets_;
  std::vector<ShieldDecision> decisions_;
  ShieldCounts counts_;
};

}  // namespace policy
