// tihdp-props: the property suite of the dynamic task-priority layer, for users.
//
// A Catch2 runner over the RapidCheck properties in analysis/properties/ (the GoogleTest suite
// runs the same bodies). Tags pick the checks:
//   [I1] [I2] [I3] [I4]   one invariant (both variants)
//   [projected] [paper]   one variant of the layer
//   [equivariance]        object renaming
//   [responsiveness]      closed-form step counts
//   [validation]          NaN/inf and bad input rejected at the API boundary
// Examples:
//   tihdp-props --list-tests
//   tihdp-props "[projected]" -r junit -o props.xml
//   tihdp-props "[paper][I3]"          # prints the counterexamples the paper's equations admit
//   RC_PARAMS="seed=123 max_success=1000" tihdp-props "[I1]"
// RapidCheck reads RC_PARAMS (seed, max_success, max_size, ...). A failing [projected] property
// prints the shrunk input and the seed to rerun it with. The [paper] cases pass when they find
// a counterexample: their search uses its own fixed seed, so it does not depend on RC_PARAMS.
// Exit code: 0 if every selected case passed (or for a listing), non-zero otherwise.

#define CATCH_CONFIG_RUNNER
#include <catch2/catch.hpp>
#include <rapidcheck/catch.h>

#include <iostream>

#include "analysis/properties/priority_properties.h"

namespace {

using analysis::properties::CounterexampleReport;
using analysis::properties::FindPaperCounterexample;
using analysis::properties::Invariant;
using analysis::properties::PaperFlaw;
using policy::PriorityVariant;
namespace props = analysis::properties;

// INFO is scoped to the enclosing block, so it is a macro: every failure inside the test case
// then shows the seed next to RapidCheck's shrunk counterexample.
#define TIHDP_SEED_INFO()                                                \
  INFO("RapidCheck seed " << rc::detail::configuration().testParams.seed \
                          << "; rerun with RC_PARAMS=\"seed="            \
                          << rc::detail::configuration().testParams.seed << "\"")

void ProjectedInvariant(Invariant inv) {
  rc::prop("one update from a valid state, any commands, signals and delivery mask",
           [inv] { props::ProjectedUpdatePreserves(inv); });
  rc::prop("every update of a trajectory (masks change between steps, targets fed back)",
           [inv] { props::ProjectedTrajectoryPreserves(inv); });
}

// Asserts that the paper's equations violate `inv` in the shape `flaw`, and prints the
// shrunk counterexample.
void PaperViolates(Invariant inv, PaperFlaw flaw) {
  const CounterexampleReport r = FindPaperCounterexample(inv, flaw);
  std::cout << r << "\n\n";
  INFO(r);
  CHECK(r.found);
}

}  // namespace

TEST_CASE("projected: I1 phi stays on the simplex over the undelivered objects",
          "[projected][I1]") {
  TIHDP_SEED_INFO();
  ProjectedInvariant(Invariant::kI1Simplex);
}

TEST_CASE("projected: I2 delivered objects have priority 0", "[projected][I2]") {
  TIHDP_SEED_INFO();
  ProjectedInvariant(Invariant::kI2Delivered);
}

TEST_CASE("projected: I3 the target is the undelivered argmax", "[projected][I3]") {
  TIHDP_SEED_INFO();
  ProjectedInvariant(Invariant::kI3Target);
}

TEST_CASE("projected: I4 every priority is finite", "[projected][I4]") {
  TIHDP_SEED_INFO();
  ProjectedInvariant(Invariant::kI4Finite);
}

TEST_CASE("projected: one update restores I1-I4 from any finite state",
          "[projected][I1][I2][I3][I4]") {
  TIHDP_SEED_INFO();
  rc::prop("arbitrary finite state", [] { props::ProjectedRestoresInvariants(); });
}

TEST_CASE("projected: renaming objects permutes phi', phi, requests and targets",
          "[projected][equivariance]") {
  TIHDP_SEED_INFO();
  rc::prop("object permutation",
           [] { props::PermutationEquivariance(PriorityVariant::kProjected); });
}

TEST_CASE("paper: renaming objects permutes phi' and requests", "[paper][equivariance]") {
  TIHDP_SEED_INFO();
  rc::prop("object permutation", [] { props::PermutationEquivariance(PriorityVariant::kPaper); });
}

// T_cmd = floor((1/2 - phi_l) (1 - k) / k) + 1, see analysis/properties/priority_properties.h.
TEST_CASE("projected: held commands make l the target after exactly T_cmd steps",
          "[projected][responsiveness]") {
  TIHDP_SEED_INFO();
  rc::prop("exact (tight) from the two-support start, worst case phi_l = 0",
           [] { props::CommandResponsivenessTight(); });
  rc::prop("upper bound from any valid start", [] { props::CommandResponsivenessBound(); });
  rc::prop("one step from the uniform start", [] { props::CommandResponsivenessUniform(); });
}

// T_req = floor(ln(1 + y0 - x0) / -ln(1 - k)) + 1, see analysis/properties/priority_properties.h.
TEST_CASE("projected: an answered request makes l the target after exactly T_req steps",
          "[projected][responsiveness]") {
  TIHDP_SEED_INFO();
  rc::prop("exact from any valid start", [] { props::RequestResponsiveness(); });
}

TEST_CASE("layer: NaN and infinities are rejected with a message naming the field",
          "[validation][projected][paper]") {
  TIHDP_SEED_INFO();
  rc::prop("phi entry or k_phi poisoned", [] { props::RejectsNonFinite(); });
}

TEST_CASE("layer: MapCommands puts the K neighbour commands at their object ids", "[validation]") {
  TIHDP_SEED_INFO();
  rc::prop("random neighbour lists", [] { props::MapCommandsMatchesDefinition(); });
}

TEST_CASE("paper: I1 is violated (negative priorities, negative and zero normalizers)",
          "[paper][I1]") {
  PaperViolates(Invariant::kI1Simplex, PaperFlaw::kAny);
  PaperViolates(Invariant::kI1Simplex, PaperFlaw::kNegativePriority);
  PaperViolates(Invariant::kI1Simplex, PaperFlaw::kNegativeNormalizer);
}

TEST_CASE("paper: I2 is violated (0/0 on a delivered object)", "[paper][I2]") {
  PaperViolates(Invariant::kI2Delivered, PaperFlaw::kAny);
}

TEST_CASE("paper: I3 is violated (no target, delivered target)", "[paper][I3]") {
  PaperViolates(Invariant::kI3Target, PaperFlaw::kAny);
  PaperViolates(Invariant::kI3Target, PaperFlaw::kDeliveredTarget);
}

TEST_CASE("paper: I4 is violated (normalization by zero)", "[paper][I4]") {
  PaperViolates(Invariant::kI4Finite, PaperFlaw::kAny);
  PaperViolates(Invariant::kI4Finite, PaperFlaw::kZeroNormalizer);
}

int main(int argc, char* argv[]) {
  Catch::Session session;
  if (const int bad = session.applyCommandLine(argc, argv); bad != 0) return bad;
  const Catch::ConfigData& cfg = session.configData();
  const bool listing = cfg.listTests || cfg.listTestNamesOnly || cfg.listTags || cfg.listReporters;
  const int failures = session.run();
  // Catch2 2.x returns the number of listed items for --list-*; a listing is not a failure.
  return listing ? 0 : failures;
}
