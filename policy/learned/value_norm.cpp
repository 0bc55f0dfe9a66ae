#include "policy/learned/value_norm.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace policy {

ValueNorm::ValueNorm(double beta, double epsilon) : beta_(beta), epsilon_(epsilon) {
  if (!(beta > 0 && beta < 1) || !(epsilon > 0)) {
    throw std::invalid_argument("ValueNorm: beta must lie in (0, 1) and epsilon be > 0");
  }
}

void ValueNorm::Update(std::span<const float> targets) {
  if (targets.empty()) return;
  double sum = 0, sum_sq = 0;
  for (float v : targets) {
    if (!std::isfinite(v)) throw std::invalid_argument("ValueNorm::Update: non-finite target");
    sum += v;
    sum_sq += static_cast<double>(v) * v;
  }
  const double n = static_cast<double>(targets.size());
  // One EMA step per batch (as MAPPO does), weight beta on the history.
  mean_ = beta_ * mean_ + (1 - beta_) * (sum / n);
  mean_sq_ = beta_ * mean_sq_ + (1 - beta_) * (sum_sq / n);
  debias_ = beta_ * debias_ + (1 - beta_);
}

double ValueNorm::mean() const { return debias_ > 0 ? mean_ / std::max(debias_, epsilon_) : 0.0; }

double ValueNorm::variance() const {
  if (debias_ <= 0) return 1.0;
  const double m = mean();
  const double m2 = mean_sq_ / std::max(debias_, epsilon_);
  return std::max(m2 - m * m, 1e-2);
}

float ValueNorm::Normalize(float v) const {
  return static_cast<float>((v - mean()) / std::sqrt(variance()));
}

float ValueNorm::Denormalize(float v) const {
  return static_cast<float>(v * std::sqrt(variance()) + mean());
}

void ValueNorm::set_state(const std::array<double, 3>& s) {
  for (double v : s) {
    if (!std::isfinite(v)) throw std::invalid_argument("ValueNorm::set_state: non-finite value");
  }
  mean_ = s[0];
  mean_sq_ = s[1];
  debias_ = s[2];
}

}  // namespace policy
