#include "policy/learned/sampling.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace policy {
namespace {

// "LRND": keeps the learned team's streams apart from the layout streams and the random team's.
constexpr std::uint64_t kSalt = 0x4C524E44ull;

}  // namespace

int InverseCdf(std::span<const float> probabilities, double u) {
  double total = 0;
  for (std::size_t k = 0; k < probabilities.size(); ++k) {
    const float p = probabilities[k];
    if (!std::isfinite(p) || p < 0) {
      throw std::invalid_argument("InverseCdf: probability " + std::to_string(k) + " is " +
                                  std::to_string(p) + ": must be finite and >= 0");
    }
    total += p;
  }
  if (total <= 0) throw std::invalid_argument("InverseCdf: all probabilities are 0");
  const double threshold = u * total;
  double cumulative = 0;
  int last_positive = -1;
  for (std::size_t k = 0; k < probabilities.size(); ++k) {
    if (probabilities[k] <= 0) continue;
    cumulative += probabilities[k];
    last_positive = static_cast<int>(k);
    if (cumulative > threshold) return last_positive;
  }
  return last_positive;  // u * total rounded up to the sum
}

ActionStreams::ActionStreams(int num_envs, std::uint64_t team_seed) : seed_(team_seed) {
  if (num_envs < 1) throw std::invalid_argument("ActionStreams: num_envs must be >= 1");
  rng_.reserve(num_envs);
  for (int e = 0; e < num_envs; ++e) rng_.emplace_back(sim::DeriveSeed(seed_ ^ kSalt, e));
}

void ActionStreams::CheckEnv(int env) const {
  if (env < 0 || env >= num_envs()) {
    throw std::logic_error("ActionStreams: env " + std::to_string(env) + " beyond the " +
                           std::to_string(num_envs()) + " it was built for");
  }
}

void ActionStreams::Reset(int env, std::uint64_t episode_seed) {
  CheckEnv(env);
  rng_[env] = sim::Pcg32(sim::DeriveSeed(seed_ ^ kSalt, episode_seed));
}

int ActionStreams::Draw(int env, std::span<const float> probabilities) {
  CheckEnv(env);
  return InverseCdf(probabilities, rng_[env].Uniform());
}

}  // namespace policy
