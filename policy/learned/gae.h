#pragma once
// Generalized advantage estimation (Schulman et al. 2016) as a pure function over a rollout
// buffer of shape [T, B] (time-major; B = environments x robots), torch-free.
//
//   delta_t = r_t + gamma * V_{t+1} * (1 - done_t) - V_t
//   A_t     = delta_t + gamma * lambda * (1 - done_t) * A_{t+1},   A_T = 0
//   R_t     = A_t + V_t   (the value target)
// done_t = 1 when the episode ended with step t (then V_{t+1} belongs to the next episode and
// is not used). values has T + 1 rows: row T is the bootstrap value after the last step.
#include <span>
#include <vector>

namespace policy {

struct GaeResult {
  std::vector<float> advantages;  ///< [T, B]
  std::vector<float> returns;     ///< [T, B]
};

/// @pre rewards.size() == dones.size() == T * B, values.size() == (T + 1) * B, B >= 1.
/// @throws std::invalid_argument if the sizes do not match or gamma/lambda lie outside [0, 1].
GaeResult ComputeGae(std::span<const float> rewards, std::span<const float> values,
                     std::span<const float> dones, int batch, double gamma, double lambda);

}  // namespace policy
