#pragma once
// The random draws of a learned team, torch-free: its robot-control (lower) layer samples its
// discrete command from the actor's probabilities, as in training, from one stream per
// environment that is seeded when the environment's episode starts, from (the team's seed, the
// episode's seed). So an episode acts the same in any batch, at any position in it and on any
// thread, as the random team's do (policy/team_policy.h).
#include <cstdint>
#include <span>
#include <vector>

#include "sim/rng.h"

namespace policy {

/// The index that inverse-CDF sampling of `probabilities` gives for u in [0, 1): the first k
/// with p_0 + ... + p_k > u * (p_0 + ... + p_n). An entry with probability 0 is never returned.
/// @throws std::invalid_argument if an entry is negative or not finite, or all are 0.
int InverseCdf(std::span<const float> probabilities, double u);

class ActionStreams {
 public:
  ActionStreams(int num_envs, std::uint64_t team_seed);

  /// Seeds env's stream for the episode with this seed (BatchState::episode_seed).
  /// @throws std::logic_error for an env beyond num_envs.
  void Reset(int env, std::uint64_t episode_seed);

  /// Draws an index from `probabilities` (InverseCdf) with env's next uniform number.
  int Draw(int env, std::span<const float> probabilities);

  int num_envs() const { return static_cast<int>(rng_.size()); }

 private:
  void CheckEnv(int env) const;

  std::uint64_t seed_;
  std::vector<sim::Pcg32> rng_;
};

}  // namespace policy
