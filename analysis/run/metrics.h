#pragma once
// Transport metrics of the paper (Section V-D) with 95 % confidence intervals.
//
// COR (Completed Object Ratio): per episode, the fraction of the transportable objects that
// are delivered at the episode's end; reported as the mean over episodes, with a Student-t
// interval on that mean. TOCR (Total Object Completion Ratio): the fraction of episodes in
// which every transportable object is delivered at the end; a binomial proportion, with a
// Wilson score interval (well-behaved at 0 and 1, unlike the normal approximation).
// "Transportable" is derived from physics (model::Model::class_transportable): a class whose
// stiction the whole team can overcome; heavy objects are not, as in the paper.

#include <limits>
#include <span>
#include <vector>

namespace analysis {

struct Interval {
  double value = 0;  ///< Point estimate.
  double lo = 0;     ///< Lower end of the 95 % interval.
  double hi = 0;     ///< Upper end.
};

/// Mean of `samples` with a two-sided 95 % Student-t interval (n - 1 degrees of freedom).
/// One sample gives a degenerate interval at the value. @throws std::invalid_argument if empty.
Interval MeanWithCI95(std::span<const double> samples);

/// The mean and its 95 % Student-t interval of a stream of samples, without keeping them
/// (Welford's update for the spread; the mean is the plain sum over the count, as
/// MeanWithCI95 computes it). For analyses whose memory must stay flat in the episodes.
class RunningMean {
 public:
  void Add(double x);
  long long count() const { return n_; }
  /// As MeanWithCI95 on the samples added (up to rounding in the spread); all NaN if none.
  Interval CI95() const;

 private:
  long long n_ = 0;
  double sum_ = 0, welford_mean_ = 0, m2_ = 0;
};

/// Proportion successes / n with the 95 % Wilson score interval. @pre 0 <= successes <= n, n > 0.
Interval WilsonCI95(int successes, int n);

/// Two-sided 97.5 % quantile of Student's t with `df` >= 1 degrees of freedom.
double StudentT975(int df);

struct EpisodeOutcome {
  int delivered_transportable = 0;  ///< Transportable objects delivered at the end.
  int transportable = 0;            ///< Transportable objects in the episode.
  int delivered_any = 0;            ///< All delivered objects (a heavy one too, if ever).
  double team_return = 0;           ///< Sum over steps of sum_l r_l (the higher layer's reward).
  /// Time (s) from the start to the first state in which every transportable object was
  /// delivered; NaN if that never happened.
  double completion_s = std::numeric_limits<double>::quiet_NaN();
};

struct TransportMetrics {
  int episodes = 0;
  Interval cor;
  Interval tocr;
  double mean_return = 0;
  /// Completion time over the episodes that reached a complete delivery (Student-t interval;
  /// all NaN if none did), and how many did.
  Interval completion_s;
  int completed = 0;
};

/// @throws std::invalid_argument if `outcomes` is empty or an episode has no transportable
///         object (COR would be undefined; such a scenario is rejected rather than scored 0/0).
TransportMetrics ComputeMetrics(std::span<const EpisodeOutcome> outcomes);

}  // namespace analysis
