#pragma once
// Z3 proofs of the safety shield's invariance argument (policy/shield.h), over the reals.
//
// The shield's condition bounds each robot's approach: robot i's displacement d_i over a step
// moves it towards robot j (unit u = p / |p|, p = x_j - x_i) by at most a_i, and robot j's
// moves it towards i by at most a_j. The lemma: the distance after the step is at least
// |p| - a_i - a_j, for any displacements that keep those bounds (Cauchy-Schwarz). With
// a_i, a_j <= (gamma / 2) h and h = |p| - r_i - r_j - c, the barrier then satisfies
// h' >= (1 - gamma) h: the safe set h >= 0 is forward invariant. For a wall (a static body) the
// robot takes the whole budget, a_i <= gamma h, and the same lemma with a_j = 0 applies.
//
// Each property is proved by asking Z3 for a counterexample to it and getting unsat; a sat
// answer is a counterexample, which these functions return (a seeded fault: each robot taking
// the whole budget gamma h breaks the pair's invariance, and Z3 finds the counterexample).

#include <string>

namespace analysis {

enum class ShieldProperty {
  kDistanceLemma,      ///< |p - d_i + d_j| >= |p| - a_i - a_j (both approaches bounded).
  kPairInvariance,     ///< a_i, a_j <= (gamma / 2) h  =>  h' >= (1 - gamma) h, gamma in (0, 1].
  kWallInvariance,     ///< a_i <= gamma h towards a wall  =>  h' >= (1 - gamma) h.
  kFullBudgetPairs,    ///< The seeded fault: a_i, a_j <= gamma h (each takes all): refuted.
};
const char* ToString(ShieldProperty p);

struct ShieldProofResult {
  ShieldProperty property = ShieldProperty::kDistanceLemma;
  bool proved = false;        ///< Z3 said unsat to the negation.
  bool counterexample = false;  ///< Z3 found one (sat).
  std::string model;          ///< The counterexample, when found.
  double seconds = 0;
};

/// Asks Z3 (nonlinear real arithmetic) about `property`, with a timeout of `timeout_ms`.
ShieldProofResult ProveShieldProperty(ShieldProperty property, unsigned timeout_ms = 20000);

}  // namespace analysis
