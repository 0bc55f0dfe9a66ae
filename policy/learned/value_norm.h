#pragma once
// Running normalization of value targets (MAPPO's ValueNorm, Yu et al. 2022): debiased
// exponential moving averages of the mean and the mean square of the targets. The critic
// learns normalized targets; its outputs are denormalized for GAE. Torch-free.
#include <array>
#include <span>

namespace policy {

class ValueNorm {
 public:
  /// @param beta EMA factor per update (MAPPO: 0.99999); @param epsilon variance floor.
  explicit ValueNorm(double beta = 0.99999, double epsilon = 1e-5);

  /// Folds a batch of targets into the statistics. Non-finite values throw
  /// std::invalid_argument (a NaN return must not poison the statistics silently).
  void Update(std::span<const float> targets);
  double mean() const;      ///< Debiased running mean (0 before any update).
  double variance() const;  ///< Debiased running variance, at least 1e-2 (MAPPO clamps it so).
  float Normalize(float v) const;
  float Denormalize(float v) const;

  /// The raw state, for checkpoints: {running mean, running mean square, debias term}.
  std::array<double, 3> state() const { return {mean_, mean_sq_, debias_}; }
  void set_state(const std::array<double, 3>& s);

 private:
  double beta_, epsilon_;
  double mean_ = 0, mean_sq_ = 0, debias_ = 0;
};

}  // namespace policy
