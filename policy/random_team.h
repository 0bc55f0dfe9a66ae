#pragma once
// Each robot draws one of the nine discrete actions uniformly at every control step, from its
// environment's own generator, seeded at each episode start from (team seed, episode seed): an
// episode acts the same whatever batch, slot or thread runs it.

#include "policy/team_policy.h"
#include "sim/rng.h"

namespace policy {

class RandomTeam final : public TeamPolicy {
 public:
  RandomTeam(const model::Model& model, int num_envs, std::uint64_t seed);
  std::string name() const override { return "random"; }
  void OnEpisodeStart(const model::Model& model, const sim::BatchState& state,
                      std::span<const int> envs) override;
  void Act(const model::Model& model, const sim::BatchState& state, sim::Actions& actions) override;
  int Target(int, int) const override { return -1; }

 private:
  std::uint64_t seed_;
  std::vector<sim::Pcg32> rng_;
};

}  // namespace policy
