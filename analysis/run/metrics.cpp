#include "analysis/run/metrics.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "sim/transport.h"

namespace analysis {

double StudentT975(int df) {
  if (df < 1) throw std::invalid_argument("StudentT975: df must be >= 1");
  // Exact table for small df; beyond it the Cornish-Fisher expansion around z (error < 1e-5
  // for df > 30).
  static constexpr double kTable[30] = {
      12.7062, 4.30265, 3.18245, 2.77645, 2.57058, 2.44691, 2.36462, 2.30600, 2.26216, 2.22814,
      2.20099, 2.17881, 2.16037, 2.14479, 2.13145, 2.11991, 2.10982, 2.10092, 2.09302, 2.08596,
      2.07961, 2.07387, 2.06866, 2.06390, 2.05954, 2.05553, 2.05183, 2.04841, 2.04523, 2.04227};
  if (df <= 30) return kTable[df - 1];
  const double z = 1.959963984540054, n = df;
  const double z3 = z * z * z, z5 = z3 * z * z, z7 = z5 * z * z;
  return z + (z3 + z) / (4 * n) + (5 * z5 + 16 * z3 + 3 * z) / (96 * n * n) +
         (3 * z7 + 19 * z5 + 17 * z3 - 15 * z) / (384 * n * n * n);
}

Interval MeanWithCI95(std::span<const double> x) {
  if (x.empty()) throw std::invalid_argument("MeanWithCI95: no samples");
  const double n = static_cast<double>(x.size());
  double mean = 0;
  for (double v : x) mean += v;
  mean /= n;
  if (x.size() == 1) return {mean, mean, mean};
  double ss = 0;
  for (double v : x) ss += (v - mean) * (v - mean);
  const double sd = std::sqrt(ss / (n - 1));
  const double half = StudentT975(static_cast<int>(x.size()) - 1) * sd / std::sqrt(n);
  return {mean, mean - half, mean + half};
}

void RunningMean::Add(double x) {
  ++n_;
  sum_ += x;
  const double delta = x - welford_mean_;
  welford_mean_ += delta / static_cast<double>(n_);
  m2_ += delta * (x - welford_mean_);
}

Interval RunningMean::CI95() const {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  if (n_ == 0) return {nan, nan, nan};
  const double n = static_cast<double>(n_);
  const double mean = sum_ / n;
  if (n_ == 1) return {mean, mean, mean};
  const double sd = std::sqrt(std::max(0.0, m2_) / (n - 1));
  const double half = StudentT975(static_cast<int>(std::min<long long>(n_ - 1, 1 << 30))) * sd /
                      std::sqrt(n);
  return {mean, mean - half, mean + half};
}

Interval WilsonCI95(int k, int n) {
  if (n <= 0 || k < 0 || k > n) {
    throw std::invalid_argument("WilsonCI95: need 0 <= successes <= n and n > 0 (got " +
                                std::to_string(k) + " of " + std::to_string(n) + ")");
  }
  const double z = 1.959963984540054, p = static_cast<double>(k) / n, nn = n;
  const double denom = 1 + z * z / nn;
  const double centre = (p + z * z / (2 * nn)) / denom;
  const double half = z * std::sqrt(p * (1 - p) / nn + z * z / (4 * nn * nn)) / denom;
  return {p, std::max(0.0, centre - half), std::min(1.0, centre + half)};
}

TransportMetrics ComputeMetrics(std::span<const EpisodeOutcome> outcomes) {
  if (outcomes.empty()) throw std::invalid_argument("ComputeMetrics: no episodes");
  std::vector<double> ratios;
  ratios.reserve(outcomes.size());
  int complete = 0;
  double ret = 0;
  std::vector<double> completion;
  for (std::size_t i = 0; i < outcomes.size(); ++i) {
    const EpisodeOutcome& o = outcomes[i];
    const sim::TransportCount count{o.transportable, o.delivered_transportable};
    try {
      ratios.push_back(sim::EpisodeCor(count));  // the one definition (sim/transport.h)
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument("ComputeMetrics: episode " + std::to_string(i) + ": " + e.what());
    }
    if (count.complete()) ++complete;
    ret += o.team_return;
    if (std::isfinite(o.completion_s)) completion.push_back(o.completion_s);
  }
  TransportMetrics m;
  m.episodes = static_cast<int>(outcomes.size());
  m.cor = MeanWithCI95(ratios);
  m.cor.lo = std::max(0.0, m.cor.lo);  // a ratio's mean lies in [0, 1]
  m.cor.hi = std::min(1.0, m.cor.hi);
  m.tocr = WilsonCI95(complete, m.episodes);
  m.mean_return = ret / m.episodes;
  m.completed = static_cast<int>(completion.size());
  const double nan = std::numeric_limits<double>::quiet_NaN();
  m.completion_s = completion.empty() ? Interval{nan, nan, nan} : MeanWithCI95(completion);
  return m;
}

}  // namespace analysis
