#pragma once
// Formal proofs (Z3) about one step of the dynamic task-priority layer (policy/priority_layer.h).
//
// What is proved: the invariants I1-I3 are inductive for PriorityVariant::kProjected. For
// every number of objects M and robots N in the requested ranges, Z3 shows that no input
// exists that satisfies the invariants before an update and violates one of them after it,
// for every k_phi in (0, 1), every cbar in {-1,0,1}^(N x M), every alpha, beta in {0,1}^N,
// with communication on, and every pair of delivery masks (the mask after the step may differ
// arbitrarily from the one before: objects may be delivered, or knocked out of their goal).
//   I1  phi_i^l >= 0 and sum_l phi_i^l = 1 when some object is undelivered;
//       phi_i = 0 and target -1 when every object is delivered.
//   I2  phi_i^l = 0 for every delivered object l.
//   I3  when some object is undelivered, the target is an undelivered object and it is the
//       argmax with ArgmaxTarget's tie-break: phi_t >= phi_m for every undelivered m and
//       phi_t > phi_m for every undelivered m < t; -1 when every object is delivered.
// ("Before the step" uses the mask before; "after" the mask after.) For kPaper the same
// queries are satisfiable: Z3's model is replayed through policy::UpdatePriorities and the
// violation is shown on the C++ output.
//
// The encoding (priority_proofs.cpp explains it in full) is exact and linear: k_phi is free
// through the substitution psi = ((1 - k) / k) * phi, and the normalized output is kept as a
// numerator vector over one common denominator, so neither k * phi nor the division appears.
// Proofs are over exact real arithmetic; counterexamples are confirmed in IEEE doubles by the
// replay.
//
// Z3 and JSON types stay in the .cpp files: this header is included by the command line.

#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "policy/priority_layer.h"

namespace analysis {

/// The checked properties. kControlFalse is deliberately false ("every normalized priority is
/// at most 1/2"); it exists to show that the harness can fail and is not run by default.
enum class ProofProperty { kI1Simplex, kI2Delivered, kI3Target, kControlFalse };

std::string_view ToString(ProofProperty p);
/// One line of the property's statement, for reports.
std::string_view Describe(ProofProperty p);

enum class ProofOutcome { kProved, kCounterexample, kUnknown };

std::string_view ToString(ProofOutcome o);

/// A progress event: one (variant, M, N) size has been completed.
struct ProofProgress {
  policy::PriorityVariant variant = policy::PriorityVariant::kProjected;
  int num_objects = 0;
  int num_robots = 0;
  int done = 0;       ///< Sizes completed so far (this one included).
  int total = 0;      ///< Sizes to run.
  double size_ms = 0; ///< Solver time of this size (every property, retries included).
};

struct ProofOptions {
  int max_objects = 8;  ///< Every M in [1, max_objects] is checked.
  int max_robots = 6;   ///< Every N in [1, max_robots] is checked.
  std::vector<policy::PriorityVariant> variants = {policy::PriorityVariant::kProjected,
                                                   policy::PriorityVariant::kPaper};
  unsigned timeout_ms = 30000;  ///< Z3 timeout per query (a timeout gives kUnknown).
  bool include_control = false; ///< Also run kControlFalse (expected: a counterexample).
  /// Called after each (variant, M, N); may be empty. Runs on the caller's thread.
  std::function<void(const ProofProgress&)> progress;
};

/// A concrete counterexample: Z3's model turned into doubles and replayed in C++.
struct ProofCounterexample {
  double k_phi = 0;                             ///< k = 1 / (1 + lambda) from the model.
  std::vector<unsigned char> delivered_before;  ///< M, the mask the pre-state refers to.
  /// The pre-state (phi, target), the commands and the mask after the step (`delivered`).
  policy::PriorityInput input;
  policy::PriorityOutput output;      ///< policy::UpdatePriorities on `input` (the replay).
  std::vector<std::string> phi_exact; ///< N x M, Z3's exact rationals for input.phi ("p/q").
  std::string k_exact;                ///< Z3's exact rational for k_phi.
  /// How the witness was obtained: "solver model", or the dyadic k and grid that were asked for.
  std::string witness;
  bool pre_state_valid = false;  ///< The doubles satisfy I1-I3 w.r.t. the mask before.
  bool confirmed = false;        ///< pre_state_valid and the C++ output violates the property.
  std::string violation;         ///< What the C++ output violates (empty if not confirmed).
};

struct ProofResult {
  ProofProperty property = ProofProperty::kI1Simplex;
  policy::PriorityVariant variant = policy::PriorityVariant::kProjected;
  int num_objects = 0;
  int num_robots = 0;
  ProofOutcome outcome = ProofOutcome::kUnknown;
  double solver_ms = 0;   ///< Time of the main query (the negated property; not the vacuity check).
  double witness_ms = 0;  ///< Time of the witness search and replay (counterexamples only).
  std::string note;       ///< E.g. the reason for kUnknown, or which search found the model.
  std::optional<ProofCounterexample> counterexample;
};

struct ProofReport {
  std::string z3_version;
  ProofOptions options;  ///< As run (`progress` is not reported).
  std::vector<ProofResult> results;
  double total_ms = 0;
};

/// Checks one property for one variant and size.
/// @pre num_objects >= 1, num_robots >= 1 (std::invalid_argument otherwise).
ProofResult ProvePriorityProperty(ProofProperty property, policy::PriorityVariant variant,
                                  int num_objects, int num_robots, unsigned timeout_ms);

/// Runs I1-I3 (and kControlFalse if asked) for every variant in `options` and every
/// 1 <= M <= max_objects, 1 <= N <= max_robots.
/// @throws std::invalid_argument if a maximum is below 1 or `variants` is empty.
ProofReport ProvePriorityInvariants(const ProofOptions& options);

/// The expected state of a report: every kProjected I1-I3 result is proved; every kPaper
/// result is a confirmed counterexample or proved (should a property hold at some size), and
/// each paper size has at least one confirmed counterexample; every control result is a
/// confirmed counterexample. Unknown anywhere is not the expected state.
/// `problems` (if given) receives one line per deviation.
bool IsExpectedState(const ProofReport& report, std::vector<std::string>* problems = nullptr);

/// Checks the invariants on concrete doubles. Returns an empty string if `property` holds for
/// (`phi`, `target`) w.r.t. `delivered`, otherwise what is violated (robot, object, values).
/// I1 allows a tolerance of 1e-9 on the sum; the other checks are exact.
std::string CheckPriorityProperty(ProofProperty property, int num_robots, int num_objects,
                                  const std::vector<double>& phi, const std::vector<int>& target,
                                  const std::vector<unsigned char>& delivered);

/// Checks the encoding against the code on one concrete input: every Z3 variable is fixed to
/// the input's values, and the encoded output (phi = num / den, the unrolled argmax) is compared
/// with policy::UpdatePriorities (phi within 1e-12 relative, targets exactly; a zero den must be
/// a non-finite C++ row). Returns "" if they agree, else the first difference. Used by tests.
/// @pre config.communication; the pre-state (in.phi, in.target) satisfies I1-I3 w.r.t.
///   `delivered_before` in exact arithmetic (e.g. dyadic phi), else "no model" is returned.
/// @throws std::invalid_argument for invalid input (as UpdatePriorities) or mismatched sizes.
std::string CompareEncodingWithLayer(const policy::PriorityConfig& config,
                                     const policy::PriorityInput& in,
                                     const std::vector<unsigned char>& delivered_before);

// Text and JSON forms of a ProofReport: reports/proof_report.h.

}  // namespace analysis
