#include "policy/random_team.h"

#include <stdexcept>

namespace policy {

RandomTeam::RandomTeam(const model::Model&, int num_envs, std::uint64_t seed) {
  rng_.reserve(num_envs);
  for (int e = 0; e < num_envs; ++e) rng_.emplace_back(sim::DeriveSeed(seed ^ 0x52414E44ull, e));
}

void RandomTeam::Act(const model::Model&, const sim::BatchState& state, sim::Actions& actions) {
  if (state.num_envs() > static_cast<int>(rng_.size())) {
    throw std::logic_error("RandomTeam: built for fewer environments than the batch has");
  }
  for (int e = 0; e < state.num_envs(); ++e) {
    for (int i = 0; i < state.num_robots(); ++i) {
      actions.SetDiscrete(e, i, static_cast<int>(rng_[e].Below(sim::kNumDiscreteActions)));
    }
  }
}

}  // namespace policy
