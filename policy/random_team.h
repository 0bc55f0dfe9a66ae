#pragma once
// Each robot draws one of the nine discrete actions uniformly at every control step, from its
// environment's own generator (so results do not depend on the batch composition).

#include "policy/team_policy.h"
#include "sim/rng.h"

namespace policy {

class RandomTeam final : public TeamPolicy {
 public:
  RandomTeam(const model::Model& model, int num_envs, std::uint64_t seed);
  std::string name() const override { return "random"; }
  void OnEpisodeStart(const model::Model&, const sim::BatchState&, std::span<const int>) override {}
  void Act(const model::Model& model, const sim::BatchState& state, sim::Actions& actions) override;
  int Target(int, int) const override { return -1; }

 private:
  std::vector<sim::Pcg32> rng_;
};

}  // namespace policy
