#pragma once
// Properties of the dynamic task-priority layer (policy/priority_layer.h), shared by the
// GoogleTest suite (tests/analysis/priority_properties_test.cpp) and the user-facing Catch2
// runner `tihdp-props` (apps/props_main.cpp).
//
// Invariants (checked after an update, against the delivery mask of that update):
//   I1 simplex    while an undelivered object exists: phi_i^l >= 0 and |sum_l phi_i^l - 1| <=
//                 kSimplexTolerance; when every object is delivered: phi_i = 0 and l*_i = -1.
//   I2 delivered  phi_i^l = 0 for every delivered object l.
//   I3 target     l*_i is undelivered whenever an undelivered object exists, and it is the argmax
//                 of phi_i over the undelivered objects with the layer's tie-breaking (lowest
//                 index; non-finite entries never win); -1 when every object is delivered.
//   I4 finite     every entry of phi' and phi is finite.
// kProjected preserves all four from valid states and restores them from any finite state;
// kPaper violates I1-I4 with concrete inputs (FindPaperCounterexample).
//
// ---- Closed-form response times of kProjected (a = k / (1 - k), k = k_phi) ----------------
//
// Commands, no communication: robot i holds cbar_i^l = +1 and cbar_i^m = -1 for all m != l.
//   raw_l = (1-k) x + k and raw_m = max(0, (1-k) phi_m - k), where x = phi_i^l.
//   Lower bound: sum_m max(0, u_m - k) <= max(0, sum_m u_m - k) for u_m >= 0, so with
//   sum_m phi_m = 1 - x the normalizer is S <= max((1-k) x + k, 1 - k), hence
//       x' = ((1-k) x + k) / S >= min(1, x + a).
//   So x_t >= min(1, x_0 + t a), and once x_t > 1/2 the other objects hold less than 1/2 in
//   total: l is the unique argmax and stays so (x only grows). That gives the bound
//       T_cmd(k, x_0) = 0 if x_0 > 1/2,   else  floor((1/2 - x_0) / a) + 1.
//   Tight: start with x_0 on l and 1 - x_0 on one competitor m (0 elsewhere). The zeros stay 0
//   (max(0, -k) = 0), and while m is unclamped S = (1-k) x + k + (1-k)(1-x) - k = 1 - k exactly,
//   so x_t = x_0 + t a and phi_m = 1 - x_t: l is the target iff x_t > 1/2 (x_t = 1/2 is a tie,
//   decided by the lower index). Clamping of m only happens once x_t > 1 - a, i.e. after the
//   switch or in the first step when a > 1, where x jumps to 1, consistent with the formula.
//   Worst case (phi_l = 0, reachable: delivered objects re-enter at 0, and a clamped object
//   stays at 0):  T_cmd(k) = floor((1 - k) / (2k)) + 1;  k = 0.1: floor(4.5) + 1 = 5 steps.
//   Uniform start phi = 1/M: by symmetry all m stay equal and raw_l > raw_m after one step:
//   T = 1 (T = 0 if l = 0, which wins the initial tie), provided k is not below the rounding
//   unit of 1/M (k >= 1e-12 is tested; for k ~ 1e-17 both raws round to the same double).
//
// Request by robot j (alpha_j = 1, l*_j = l), answered by robot i (beta_i = 1, cbar_i = 0,
// communication on, no other request): sum_j d_j = e_l, so raw_l = (1-k) x + k and
// raw_m = (1-k) phi_m, S = 1 exactly, hence 1 - x_t = (1-k)^t (1 - x_0) and
// phi_m(t) = (1-k)^t phi_m(0).
// Every competitor decays by the same factor, so the strongest one, y_0 = max_{m != l} phi_m(0),
// stays the strongest, and l wins iff (1-k)^t (1 - x_0 + y_0) < 1:
//       T_req(k, x_0, y_0) = 0 if x_0 > y_0 (or x_0 = y_0 and l has the lower index),
//                          else floor(ln(1 + y_0 - x_0) / -ln(1 - k)) + 1.
//   Exact for every start; worst case x_0 = 0, y_0 = 1: floor(ln 2 / -ln(1-k)) + 1 (k = 0.1: 7).
//
// Floating point: the formulas are exact in real arithmetic. At an exact tie (q an integer)
// the outcome hinges on rounding, so the generators keep q at least kTieMargin away from an
// integer (the accumulated rounding error is below 1e-13 for k >= 0.002, T <= 250).

#include <cstdint>
#include <iosfwd>
#include <optional>
#include <span>
#include <string>
#include <string_view>

#include "analysis/properties/priority_generators.h"
#include "policy/priority_layer.h"

namespace analysis::properties {

/// |sum_l phi_i^l - 1| allowed by I1. The projected update computes phi_l = raw_l / S with S a
/// sequential sum of M <= 12 non-negative terms: the relative error of S is at most (M - 1) u
/// (u = 2^-53; additions with subnormal results are exact, so this holds for denormal terms too),
/// each quotient adds u relative (or 2^-1075 absolute if it underflows), and the check's own sum
/// adds (M - 1) u: |sum - 1| <= (2M - 1) u + M 2^-1075 ~ 2.6e-15 for M = 12 (one more u per term
/// on the overflow path, which divides by the row maximum first). 1e-12 leaves a factor ~400 of
/// margin and is still far below what a real defect produces (errors of order k or 1/M).
inline constexpr double kSimplexTolerance = 1e-12;

/// Relative tolerance on phi under object renaming: the permuted update sums the same M terms in
/// another order (a difference of at most 2 (M - 1) u relative), see kSimplexTolerance.
inline constexpr double kEquivarianceTolerance = 1e-12;

/// Minimum distance of the closed-form quotient q to an integer in the responsiveness cases.
inline constexpr double kTieMargin = 1e-6;

/// The default seed of the paper counterexample search (any seed works, see the .cpp).
inline constexpr std::uint64_t kPaperSearchSeed = 20240603;

enum class Invariant { kI1Simplex, kI2Delivered, kI3Target, kI4Finite };
inline constexpr Invariant kAllInvariants[] = {Invariant::kI1Simplex, Invariant::kI2Delivered,
                                               Invariant::kI3Target, Invariant::kI4Finite};

/// "I1 simplex", "I2 delivered", "I3 target", "I4 finite".
std::string_view ToString(Invariant inv);

/// Checks one invariant on `out` (sizes N x M) against the mask of that update.
/// @return std::nullopt if it holds, else what is violated: robot, object, values.
std::optional<std::string> CheckInvariant(Invariant inv, const policy::PriorityOutput& out,
                                          int num_robots, int num_objects,
                                          std::span<const unsigned char> delivered);

/// The state `s` viewed as an output (phi_raw = phi), for checking start states.
policy::PriorityOutput AsOutput(const PriorityState& s);

/// One update of the case through policy::UpdatePriorities.
policy::PriorityOutput Run(const UpdateCase& c);

/// The state after `out`, with `delivered` as its mask.
PriorityState NextState(const PriorityState& before, const policy::PriorityOutput& out,
                        const std::vector<unsigned char>& delivered);

/// T_cmd(k, x0) above; requires 0 < k < 1 and 0 <= x0 <= 1.
int CommandResponseSteps(double k_phi, double x0);
/// Distance of (1/2 - x0) / a to the nearest integer (+inf if x0 > 1/2: no tie possible).
double CommandTieDistance(double k_phi, double x0);
/// T_req(k, x0, y0) above; `object_wins_ties`: l has a lower index than the strongest competitor.
int RequestResponseSteps(double k_phi, double x0, double y0, bool object_wins_ties);
/// Distance of ln(1 + y0 - x0) / -ln(1 - k) to the nearest integer (+inf if x0 >= y0).
double RequestTieDistance(double k_phi, double x0, double y0);

// ---- Property bodies --------------------------------------------------------------------
// Call these inside a RapidCheck property (RC_GTEST_PROP, rc::prop, rc::check): they draw their
// inputs with *gen (so RapidCheck prints the shrunk input) and fail with RC_ASSERT / RC_FAIL.

/// `inv` holds after one kProjected update from a valid state, for any step inputs.
void ProjectedUpdatePreserves(Invariant inv);
/// `inv` holds at the start and after every update of a kProjected trajectory (up to 30 steps,
/// masks changing between steps, targets fed back).
void ProjectedTrajectoryPreserves(Invariant inv);
/// One kProjected update from any finite state (huge, negative, denormal phi; any target)
/// satisfies I1-I4. With phi near DBL_MAX the normalizer overflows: this property found that
/// bug (now fixed, regression test PriorityLayerBugTest in tests/policy/priority_layer_test.cpp).
void ProjectedRestoresInvariants();
/// NaN/inf in phi or k_phi is rejected with std::invalid_argument naming the field and index.
void RejectsNonFinite();
/// Renaming objects permutes phi', requests (exactly), phi (to kEquivarianceTolerance) and the
/// targets: exactly when the argmax is unique beyond the tolerance, otherwise the new target is
/// one of the (near-)maximal objects and the renamed old target is near-maximal too (the
/// lowest-index rule is not invariant under renaming). kPaper: phi' and requests only (its
/// normalization by near-zero sums amplifies the summation-order difference without bound).
void PermutationEquivariance(policy::PriorityVariant variant);
/// Command responsiveness from the two-support start: target at T_cmd, not at T_cmd - 1.
void CommandResponsivenessTight();
/// Command responsiveness from any valid start: l is the target at T_cmd(k, phi_l) and after.
void CommandResponsivenessBound();
/// Command responsiveness from the uniform start: T = 1 (0 if l = 0).
void CommandResponsivenessUniform();
/// Request responsiveness: robot i's target is l at T_req and not at T_req - 1.
void RequestResponsiveness();
/// MapCommands puts c[k] at ids[k], skips padding and leaves every other object at 0.
void MapCommandsMatchesDefinition();
/// Simulates a responsiveness case: std::nullopt if robot `robot`'s target is `object` at step
/// expected_steps and the 3 steps after (and, if tight, not at expected_steps - 1), else why not,
/// with the robot's targets and priorities step by step.
std::optional<std::string> ResponseFailure(const ResponseCase& c);
/// ResponseFailure as a RapidCheck assertion.
void CheckResponse(const ResponseCase& c);

// ---- kPaper counterexamples ---------------------------------------------------------------

/// Which shape of violation a kPaper search looks for, beyond violating the invariant.
enum class PaperFlaw {
  kAny,                 ///< any violation of the invariant
  kNegativePriority,    ///< finite output with phi_i^l < 0 (cbar = -1 drives phi' below 0)
  kNegativeNormalizer,  ///< finite output, sum_l phi' < 0: every sign flips, ranks invert
  kZeroNormalizer,      ///< sum_l phi' = 0: 0/0 = NaN or x/0 = inf, no target
  kDeliveredTarget,     ///< the target is a delivered object (needs a normalizer overflow)
};
std::string_view ToString(PaperFlaw flaw);

/// The result of a search for a kPaper update that violates an invariant.
struct CounterexampleReport {
  Invariant invariant = Invariant::kI1Simplex;
  PaperFlaw flaw = PaperFlaw::kAny;
  bool found = false;
  std::uint64_t seed = 0;
  int tests = 0;                  ///< cases generated until the first violation
  int shrinks = 0;                ///< successful shrink steps
  UpdateCase input;               ///< the shrunk input
  policy::PriorityOutput output;  ///< what the layer returns for it
  std::string violation;          ///< CheckInvariant's description
};
std::ostream& operator<<(std::ostream& os, const CounterexampleReport& r);

/// Searches kPaper updates with a fixed seed for a violation of `inv` of the shape `flaw`, then
/// shrinks it greedily through RapidCheck's shrink trees (the strategy of rc::check).
/// Deterministic: same arguments, same counterexample, whatever RC_PARAMS says. The inputs are
/// valid states (GenValidUpdate) except for kDeliveredTarget: from a valid state a delivered
/// object cannot win (if the normalizer S is finite and non-zero, an undelivered phi' has the
/// sign of S and gets a positive phi, above the delivered +-0; if S = 0 the delivered entry is
/// NaN), so that search uses finite out-of-simplex states (GenArbitraryUpdate), such as paper
/// trajectories reach once their priorities have left the simplex.
CounterexampleReport FindPaperCounterexample(Invariant inv, PaperFlaw flaw = PaperFlaw::kAny,
                                             std::uint64_t seed = kPaperSearchSeed,
                                             int max_tests = 5000);

}  // namespace analysis::properties
