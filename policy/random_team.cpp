#include "policy/random_team.h"

#include <stdexcept>

namespace policy {

// "RAND": keeps the team's streams apart from the layout streams derived from the same seeds.
constexpr std::uint64_t kSalt = 0x52414E44ull;

RandomTeam::RandomTeam(const model::Model&, int num_envs, std::uint64_t seed) : seed_(seed) {
  rng_.reserve(num_envs);
  for (int e = 0; e < num_envs; ++e) rng_.emplace_back(sim::DeriveSeed(seed ^ kSalt, e));
}

void RandomTeam::OnEpisodeStart(const model::Model&, const sim::BatchState& state,
                                std::span<const int> envs) {
  for (int e : envs) {
    if (e < 0 || e >= static_cast<int>(rng_.size())) {
      throw std::logic_error("RandomTeam: env index beyond the environments it was built for");
    }
    rng_[e] = sim::Pcg32(sim::DeriveSeed(seed_ ^ kSalt, state.episode_seed(e)));
  }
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
