#include "policy/learned/gae.h"

#include <stdexcept>
#include <string>

namespace policy {

GaeResult ComputeGae(std::span<const float> rewards, std::span<const float> values,
                     std::span<const float> dones, int batch, double gamma, double lambda) {
  if (batch < 1 || rewards.size() % batch != 0) {
    throw std::invalid_argument("ComputeGae: rewards (" + std::to_string(rewards.size()) +
                                ") is not a multiple of the batch (" + std::to_string(batch) + ")");
  }
  const std::size_t B = batch, T = rewards.size() / B;
  if (dones.size() != T * B || values.size() != (T + 1) * B) {
    throw std::invalid_argument("ComputeGae: sizes do not match: rewards " +
                                std::to_string(rewards.size()) + ", dones " +
                                std::to_string(dones.size()) + ", values " +
                                std::to_string(values.size()) + " (want T*B, T*B, (T+1)*B)");
  }
  if (!(gamma >= 0 && gamma <= 1) || !(lambda >= 0 && lambda <= 1)) {
    throw std::invalid_argument("ComputeGae: gamma and lambda must lie in [0, 1]");
  }
  GaeResult out;
  out.advantages.assign(T * B, 0.0f);
  out.returns.assign(T * B, 0.0f);
  for (std::size_t b = 0; b < B; ++b) {
    double next_adv = 0;
    for (std::size_t t = T; t-- > 0;) {
      const std::size_t k = t * B + b;
      const double live = 1.0 - dones[k];
      const double delta = rewards[k] + gamma * values[k + B] * live - values[k];
      next_adv = delta + gamma * lambda * live * next_adv;
      out.advantages[k] = static_cast<float>(next_adv);
      out.returns[k] = static_cast<float>(next_adv + values[k]);
    }
  }
  return out;
}

}  // namespace policy
