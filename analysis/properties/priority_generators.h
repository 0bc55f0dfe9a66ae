#pragma once
// RapidCheck generators for the dynamic task-priority layer (policy/priority_layer.h).
//
// Two kinds of state are generated:
//   - valid ("simplex") states, which satisfy the layer's invariants as preconditions: every
//     robot's phi_i lies on the simplex over the undelivered objects of the mask it was built
//     for, delivered entries are 0, and target_i is the lowest-index argmax (or -1 if every
//     object is delivered). They are built by normalizing non-negative weights, so the
//     adversarial magnitudes of the weights (denormal, tiny, huge) show up as extreme but
//     valid priorities (a 1e-310 entry next to a 1 entry, a vertex of the simplex, ...);
//   - arbitrary states: any finite phi (negative, huge, denormal, -0.0), any target in
//     [-1, M), for the API's validation and for the paper variant.
// The step's own inputs (commands cbar, signals alpha/beta, the delivery mask) are generated
// independently of the state, so objects become delivered and undelivered between steps.
//
// Every generator shrinks: counts towards 1, commands towards 0, signals towards 0, masks
// towards "nothing delivered", k_phi towards 0.1 (the paper's Table II value), weights towards
// 1 (i.e. towards the uniform state), so a shrunk counterexample is small and readable. All
// state types print through operator<< (RapidCheck picks it up for counterexamples) with 17
// significant digits, so a printed double reads back bit-exactly.

#include <cstdint>
#include <iosfwd>
#include <span>
#include <vector>

#include <rapidcheck.h>

#include "policy/priority_layer.h"

namespace analysis::properties {

/// Bounds of the generated sizes (the ranges): N robots in [1, 8], M objects in [1, 12].
inline constexpr int kMaxRobots = 8;
inline constexpr int kMaxObjects = 12;

/// The priorities of every robot of one environment, and the delivery mask they were built for.
struct PriorityState {
  int num_robots = 0;
  int num_objects = 0;
  std::vector<double> phi;               ///< N x M, row-major [robot * M + object].
  std::vector<int> target;               ///< N, l*_i (-1: none).
  std::vector<unsigned char> delivered;  ///< M, the mask phi is consistent with (valid states).
};

/// The inputs of one update besides the state: what the higher layer and the task layer say.
struct StepSignals {
  std::vector<int> cbar;   ///< N x M in {-1, 0, 1}.
  std::vector<int> alpha;  ///< N in {0, 1}.
  std::vector<int> beta;   ///< N in {0, 1}.
  std::vector<unsigned char>
      delivered;  ///< M, the mask of this step (may differ from the state's).
};

/// One update: configuration, state before the update, and the step's inputs.
struct UpdateCase {
  policy::PriorityConfig config;
  PriorityState state;
  StepSignals step;
};

/// Several updates in a row from one start state; each step's target comes from the previous
/// output, as in the closed loop of the policy.
struct TrajectoryCase {
  policy::PriorityConfig config;
  PriorityState start;
  std::vector<StepSignals> steps;
};

/// An update and a renaming of the objects: new id perm[l] for old id l.
struct PermutationCase {
  UpdateCase base;
  std::vector<int> perm;
};

/// A responsiveness scenario: `held` is applied at every step; the closed form says robot
/// `robot` has `object` as its target after exactly `expected_steps` updates.
struct ResponseCase {
  policy::PriorityConfig config;
  PriorityState start;
  StepSignals held;
  int robot = 0;           ///< i
  int object = 0;          ///< l
  int expected_steps = 0;  ///< T from the closed form (see priority_properties.h).
  bool tight = true;       ///< true: l is not the target after T - 1 updates either.
};

/// An update whose `poison` entry of phi (or k_phi if poison_index is -1) is NaN or infinite.
struct PoisonedCase {
  UpdateCase base;
  int poison_index = -1;  ///< index into phi, or -1 for k_phi
  double poison = 0.0;
};

std::ostream& operator<<(std::ostream& os, const PriorityState& s);
std::ostream& operator<<(std::ostream& os, const StepSignals& s);
std::ostream& operator<<(std::ostream& os, const UpdateCase& c);
std::ostream& operator<<(std::ostream& os, const TrajectoryCase& c);
std::ostream& operator<<(std::ostream& os, const PermutationCase& c);
std::ostream& operator<<(std::ostream& os, const ResponseCase& c);
std::ostream& operator<<(std::ostream& os, const PoisonedCase& c);

/// The layer's input for `state` updated with `step`.
policy::PriorityInput ToInput(const PriorityState& state, const StepSignals& step);

/// The lowest-index maximum of the finite entries of `row` among the undelivered objects
/// (all objects if `delivered` is empty); -1 if there is none. An oracle written independently
/// of policy::ArgmaxTarget, so the I3 check does not trust the code under test.
int ReferenceArgmax(std::span<const double> row, std::span<const unsigned char> delivered);

/// A valid state from non-negative weights (N x M): each row scaled by its maximum (so sums of
/// up to 12 weights near DBL_MAX cannot overflow), then divided by its sum over the undelivered
/// objects; a row with no positive weight becomes uniform; targets by ReferenceArgmax.
PriorityState NormalizedState(int num_robots, std::vector<double> weights,
                              std::vector<unsigned char> delivered);

/// Robot counts in [1, 8] and object counts in [1, 12].
rc::Gen<int> GenNumRobots();
rc::Gen<int> GenNumObjects();

/// k_phi in the open interval (0, 1): the paper's 0.1 and other round values, values near 0
/// (1e-9, 1e-300, DBL_MIN, the smallest denormal 5e-324), values near 1 (1 - 1e-9, the largest
/// double below 1), and uniform ones.
rc::Gen<double> GenKPhi();

/// Any finite double: signed zeros, +-1, denormals, +-DBL_MIN, +-1e300, +-DBL_MAX/4, +-DBL_MAX,
/// log-uniform magnitudes over the whole exponent range, and arbitrary<double>.
rc::Gen<double> GenFiniteDouble();

/// NaN (both signs) or an infinity.
rc::Gen<double> GenNonFinite();

/// A non-negative finite weight for NormalizedState (0 is frequent, so vertices and faces of
/// the simplex are generated).
rc::Gen<double> GenWeight();

/// Delivery masks of size M: none delivered, random, all delivered, all but one delivered.
rc::Gen<std::vector<unsigned char>> GenDeliveredMask(int num_objects);

/// The step inputs for N robots and M objects (commands zero-heavy or all -1 as well as random).
rc::Gen<StepSignals> GenStepSignals(int num_robots, int num_objects);

/// A valid state for N robots and M objects (see the file comment).
rc::Gen<PriorityState> GenSimplexState(int num_robots, int num_objects);

/// A finite, unconstrained state (phi from GenFiniteDouble, any target in [-1, M), any mask).
rc::Gen<PriorityState> GenArbitraryState(int num_robots, int num_objects);

/// One update of `variant` from a valid state, sizes in [1, 8] x [1, 12].
rc::Gen<UpdateCase> GenValidUpdate(policy::PriorityVariant variant);

/// One update of `variant` from an arbitrary finite state.
rc::Gen<UpdateCase> GenArbitraryUpdate(policy::PriorityVariant variant);

/// 1 to max_steps updates from a valid state or from InitialPriorities.
rc::Gen<TrajectoryCase> GenTrajectory(policy::PriorityVariant variant, int max_steps);

/// A permutation of {0, .., n-1} (shrinks towards the identity).
rc::Gen<std::vector<int>> GenPermutation(int n);

/// A valid (or, with `arbitrary`, unconstrained finite) update plus a renaming of its objects.
rc::Gen<PermutationCase> GenPermutationCase(policy::PriorityVariant variant, bool arbitrary);

/// An arbitrary update with one phi entry or k_phi replaced by NaN or an infinity.
rc::Gen<PoisonedCase> GenPoisonedCase();

/// k_phi for the responsiveness scenarios: [0.002, 1) so that T stays below ~250 steps.
rc::Gen<double> GenResponseKPhi();

/// Commands, no communication: cbar_i = +1 for l, -1 for all others; robot i starts at
/// phi_l = x0, phi_m = 1 - x0 for one competitor m (x0 = 0 is the worst case), tight.
rc::Gen<ResponseCase> GenCommandResponseTwoSupport();

/// As above from any valid start of robot i (bound, not tight).
rc::Gen<ResponseCase> GenCommandResponseAnyStart();

/// As above from the uniform start (T = 1, or 0 if l = 0), k_phi in [1e-12, 1).
rc::Gen<ResponseCase> GenCommandResponseUniform();

/// Request by robot j (alpha_j = 1, target l) answered by robot i (beta_i = 1, cbar_i = 0,
/// communication on), any valid start of robot i, tight.
rc::Gen<ResponseCase> GenRequestResponse();

/// (ids, c) for MapCommands: K in [0, M] neighbour ids (distinct, some -1 padding), c in {-1, 1}.
struct NeighbourCommands {
  int num_objects = 0;
  std::vector<int> ids;
  std::vector<int> c;
};
std::ostream& operator<<(std::ostream& os, const NeighbourCommands& n);
rc::Gen<NeighbourCommands> GenNeighbourCommands();

}  // namespace analysis::properties
