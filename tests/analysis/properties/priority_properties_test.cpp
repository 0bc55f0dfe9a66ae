// RapidCheck properties of the dynamic task-priority layer (analysis/properties/), run through
// GoogleTest. The same property bodies run in the user-facing Catch2 suite `tihdp-props`.
// A failing property prints the shrunk input and, at the top of the run, RapidCheck's
// "Using configuration: seed=..."; rerun with RC_PARAMS="seed=..." to reproduce it.

#include "analysis/properties/priority_properties.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

#include <cfloat>
#include <cmath>
#include <iostream>
#include <sstream>

namespace analysis::properties {
namespace {

using policy::PriorityConfig;
using policy::PriorityInput;
using policy::PriorityOutput;
using policy::PriorityVariant;
using ::testing::HasSubstr;

// ---- kProjected keeps I1-I4 ---------------------------------------------------------------

RC_GTEST_PROP(ProjectedInvariants, I1SimplexOneStep, ()) {
  ProjectedUpdatePreserves(Invariant::kI1Simplex);
}
RC_GTEST_PROP(ProjectedInvariants, I2DeliveredOneStep, ()) {
  ProjectedUpdatePreserves(Invariant::kI2Delivered);
}
RC_GTEST_PROP(ProjectedInvariants, I3TargetOneStep, ()) {
  ProjectedUpdatePreserves(Invariant::kI3Target);
}
RC_GTEST_PROP(ProjectedInvariants, I4FiniteOneStep, ()) {
  ProjectedUpdatePreserves(Invariant::kI4Finite);
}
RC_GTEST_PROP(ProjectedInvariants, I1SimplexTrajectory, ()) {
  ProjectedTrajectoryPreserves(Invariant::kI1Simplex);
}
RC_GTEST_PROP(ProjectedInvariants, I2DeliveredTrajectory, ()) {
  ProjectedTrajectoryPreserves(Invariant::kI2Delivered);
}
RC_GTEST_PROP(ProjectedInvariants, I3TargetTrajectory, ()) {
  ProjectedTrajectoryPreserves(Invariant::kI3Target);
}
RC_GTEST_PROP(ProjectedInvariants, I4FiniteTrajectory, ()) {
  ProjectedTrajectoryPreserves(Invariant::kI4Finite);
}
RC_GTEST_PROP(ProjectedInvariants, RestoredFromAnyFiniteState, ()) {
  ProjectedRestoresInvariants();
}

// ---- API boundary ---------------------------------------------------------------------------

RC_GTEST_PROP(PriorityValidation, RejectsNaNAndInfinityNamingTheField, ()) { RejectsNonFinite(); }
RC_GTEST_PROP(PriorityValidation, MapCommandsMatchesDefinition, ()) {
  MapCommandsMatchesDefinition();
}

// ---- Equivariance ---------------------------------------------------------------------------

RC_GTEST_PROP(PriorityEquivariance, ProjectedObjectRenaming, ()) {
  PermutationEquivariance(PriorityVariant::kProjected);
}
RC_GTEST_PROP(PriorityEquivariance, PaperObjectRenamingOfRawAndRequests, ()) {
  PermutationEquivariance(PriorityVariant::kPaper);
}

// ---- Responsiveness -------------------------------------------------------------------------

RC_GTEST_PROP(PriorityResponsiveness, CommandsExactFromTwoSupportStart, ()) {
  CommandResponsivenessTight();
}
RC_GTEST_PROP(PriorityResponsiveness, CommandsBoundFromAnyStart, ()) {
  CommandResponsivenessBound();
}
RC_GTEST_PROP(PriorityResponsiveness, CommandsFromUniformStart, ()) {
  CommandResponsivenessUniform();
}
RC_GTEST_PROP(PriorityResponsiveness, RequestExactFromAnyStart, ()) { RequestResponsiveness(); }

// One robot, worst-case start phi = e_m, commands +1 on l and -1 elsewhere, no communication.
ResponseCase WorstCaseCommands(double k, int M, int l, int m) {
  ResponseCase c;
  c.config = {PriorityVariant::kProjected, k, false};
  c.start = {1, M, std::vector<double>(M, 0.0), {m}, std::vector<unsigned char>(M, 0)};
  c.start.phi[m] = 1.0;
  c.held.cbar.assign(M, -1);
  c.held.cbar[l] = 1;
  c.held.alpha = {0};
  c.held.beta = {0};
  c.held.delivered.assign(M, 0);
  c.robot = 0;
  c.object = l;
  c.expected_steps = CommandResponseSteps(k, 0.0);
  return c;
}

// Two robots: robot 1 requests l (phi = e_l), robot 0 starts at e_m and answers.
ResponseCase WorstCaseRequest(double k, int M, int l, int m) {
  ResponseCase c;
  c.config = {PriorityVariant::kProjected, k, true};
  c.start = {2, M, std::vector<double>(2 * M, 0.0), {m, l}, std::vector<unsigned char>(M, 0)};
  c.start.phi[m] = 1.0;
  c.start.phi[M + l] = 1.0;
  c.held.cbar.assign(2 * M, 0);
  c.held.alpha = {0, 1};
  c.held.beta = {1, 0};
  c.held.delivered.assign(M, 0);
  c.robot = 0;
  c.object = l;
  c.expected_steps = RequestResponseSteps(k, 0.0, 1.0, l < m);
  return c;
}

TEST(PriorityResponsiveness, ClosedFormsAtThePaperValue) {
  // k = 0.1: a = 1/9, (1 - k) / (2k) = 4.5 -> 5 steps; ln 2 / -ln 0.9 = 6.58 -> 7 steps.
  EXPECT_EQ(CommandResponseSteps(0.1, 0.0), 5);
  EXPECT_EQ(RequestResponseSteps(0.1, 0.0, 1.0, false), 7);
  EXPECT_EQ(CommandResponseSteps(0.5, 0.0), 1);
  EXPECT_EQ(CommandResponseSteps(0.01, 0.0), 50);              // 49.5
  EXPECT_EQ(RequestResponseSteps(0.01, 0.0, 1.0, false), 69);  // 68.97
  EXPECT_EQ(CommandResponseSteps(0.1, 0.6), 0);
  EXPECT_EQ(RequestResponseSteps(0.1, 0.3, 0.3, true), 0);
  EXPECT_EQ(RequestResponseSteps(0.1, 0.3, 0.3, false), 1);
  EXPECT_FALSE(ResponseFailure(WorstCaseCommands(0.1, 3, 2, 0)).has_value());
  EXPECT_FALSE(ResponseFailure(WorstCaseRequest(0.1, 3, 2, 0)).has_value());
}

TEST(PriorityResponsiveness, WorstCaseStepCountsForManyKAndM) {
  // A grid of k from 0.002 to 0.99 and every M in [2, 12], l and m on both sides of each other.
  int checked = 0;
  for (int n = 0; n < 200; ++n) {
    const double k = 0.002 + n * (0.988 / 199);
    if (CommandTieDistance(k, 0.0) < kTieMargin || RequestTieDistance(k, 0.0, 1.0) < kTieMargin) {
      continue;  // exact ties hinge on rounding; see priority_properties.h
    }
    for (int M = 2; M <= 12; ++M) {
      for (auto [l, m] :
           {std::pair{0, M - 1}, std::pair{M - 1, 0}, std::pair{M / 2, (M / 2 + 1) % M}}) {
        const auto cmd = ResponseFailure(WorstCaseCommands(k, M, l, m));
        ASSERT_FALSE(cmd.has_value()) << "k = " << k << ", M = " << M << ": " << *cmd;
        const auto req = ResponseFailure(WorstCaseRequest(k, M, l, m));
        ASSERT_FALSE(req.has_value()) << "k = " << k << ", M = " << M << ": " << *req;
        ++checked;
      }
    }
  }
  EXPECT_GT(checked, 5000);
}

TEST(PriorityResponsiveness, UniformStartNeedsKAboveTheRoundingUnit) {
  // Uniform start, M = 2, l = 1: one step suffices for k = 1e-12 (tested range of
  // CommandsFromUniformStart), but for k = 1e-17 both 0.5 + k and 0.5 - k round to 0.5 (half an
  // ulp of 0.5 is 5.6e-17, of the doubles below it 2.8e-17): the tie stays and goes to object 0.
  for (double k : {1e-12, 1e-17}) {
    const PriorityInput in = {1, 2, {0.5, 0.5}, {0}, {-1, 1}, {0}, {0}, {0, 0}};
    const PriorityOutput out =
        policy::UpdatePriorities({PriorityVariant::kProjected, k, false}, in);
    EXPECT_EQ(out.target[0], k > 1e-15 ? 1 : 0) << "k = " << k;
  }
}

TEST(PriorityResponsiveness, ExactTieIsDecidedByTheLowerIndex) {
  // k = 1/2 is dyadic, so the request case's tie is exact in floating point too: q =
  // ln 2 / -ln(1/2) = 1, and after one step robot 0 holds phi_l = 0.5 = phi_m. The closed form
  // (strict inequality) gives floor(1) + 1 = 2; with the tie it is 1 if l has the lower index.
  ResponseCase lower = WorstCaseRequest(0.5, 2, 0, 1);
  lower.expected_steps = 1;
  EXPECT_FALSE(ResponseFailure(lower).has_value()) << *ResponseFailure(lower);
  ResponseCase higher = WorstCaseRequest(0.5, 2, 1, 0);
  EXPECT_EQ(higher.expected_steps, 2);
  EXPECT_FALSE(ResponseFailure(higher).has_value()) << *ResponseFailure(higher);
}

// ---- kPaper: counterexamples exist ----------------------------------------------------------
// The search is a fixed-seed loop (see FindPaperCounterexample): the test asserts that the
// paper's equations DO violate each invariant from a valid state, prints the shrunk input, and
// checks that other seeds find a violation as well (so the result does not rest on one seed).

struct PaperSearch {
  Invariant invariant;
  PaperFlaw flaw;
  const char* name;
};

class PaperCounterexample : public ::testing::TestWithParam<PaperSearch> {};

TEST_P(PaperCounterexample, IsFoundShrunkAndReproducible) {
  const auto [inv, flaw, name] = GetParam();
  const CounterexampleReport r = FindPaperCounterexample(inv, flaw);
  ASSERT_TRUE(r.found) << r;
  std::cout << r << "\n";
  // Replaying the shrunk input shows the violation again.
  const UpdateCase& c = r.input;
  EXPECT_TRUE(CheckInvariant(inv, properties::Run(c), c.state.num_robots, c.state.num_objects,
                             c.step.delivered)
                  .has_value());
  std::ostringstream a, b;
  a << r;
  b << FindPaperCounterexample(inv, flaw);
  EXPECT_EQ(a.str(), b.str());
  for (std::uint64_t seed = 1; seed <= 8; ++seed) {
    EXPECT_TRUE(FindPaperCounterexample(inv, flaw, seed).found) << "seed " << seed;
  }
}

INSTANTIATE_TEST_SUITE_P(
    Paper, PaperCounterexample,
    ::testing::Values(
        PaperSearch{Invariant::kI1Simplex, PaperFlaw::kAny, "I1"},
        PaperSearch{Invariant::kI2Delivered, PaperFlaw::kAny, "I2"},
        PaperSearch{Invariant::kI3Target, PaperFlaw::kAny, "I3"},
        PaperSearch{Invariant::kI4Finite, PaperFlaw::kAny, "I4"},
        PaperSearch{Invariant::kI1Simplex, PaperFlaw::kNegativePriority, "I1NegativePriority"},
        PaperSearch{Invariant::kI1Simplex, PaperFlaw::kNegativeNormalizer, "I1NegativeNormalizer"},
        PaperSearch{Invariant::kI4Finite, PaperFlaw::kZeroNormalizer, "I4ZeroNormalizer"},
        PaperSearch{Invariant::kI3Target, PaperFlaw::kDeliveredTarget, "I3DeliveredTarget"}),
    [](const ::testing::TestParamInfo<PaperSearch>& info) { return std::string(info.param.name); });

// ---- kPaper: concrete counterexamples, kept as regression tests ------------------------------
// The first five are the shrunk outputs of FindPaperCounterexample (seed 20240603), literally;
// the others are hand-made variants from states the policy actually produces (the uniform
// initial state, an object delivered with most of the mass).

PriorityOutput Paper(PriorityInput in, double k = 0.1) {
  return policy::UpdatePriorities({PriorityVariant::kPaper, k, true}, in);
}

std::string Violation(Invariant inv, const PriorityOutput& out, const PriorityInput& in) {
  return CheckInvariant(inv, out, in.num_robots, in.num_objects, in.delivered).value_or("(holds)");
}

TEST(PaperCounterexampleRegression, ReenteredObjectWithoutPriorityGivesNaNAndNoTarget) {
  // Found for I1, I3 and I4. The only object was delivered (phi = 0, no target) and is pushed
  // off its goal: phi' = 0.9 * 0 + 0.1 * 0 = 0, and phi = 0 / 0 = NaN, with no target although
  // the object needs transporting. (kProjected: the uniform fallback gives it phi = 1.)
  const PriorityInput in = {1, 1, {0.0}, {-1}, {0}, {0}, {0}, {0}};
  const PriorityOutput out = Paper(in);
  EXPECT_THAT(out.phi_raw, ::testing::ElementsAre(0.0));
  EXPECT_TRUE(std::isnan(out.phi[0]));
  EXPECT_THAT(out.target, ::testing::ElementsAre(-1));
  EXPECT_THAT(Violation(Invariant::kI1Simplex, out, in), HasSubstr("is not >= 0"));
  EXPECT_THAT(Violation(Invariant::kI3Target, out, in),
              HasSubstr("target = -1 but no undelivered object has a finite priority"));
  EXPECT_THAT(Violation(Invariant::kI4Finite, out, in), HasSubstr("phi[0][0] = "));
  const PriorityOutput proj =
      policy::UpdatePriorities({PriorityVariant::kProjected, 0.1, true}, in);
  EXPECT_THAT(proj.phi, ::testing::ElementsAre(1.0));
  EXPECT_THAT(proj.target, ::testing::ElementsAre(0));
}

TEST(PaperCounterexampleRegression, JustDeliveredObjectGetsNaNInsteadOfZero) {
  // Found for I2: phi = (1), the object is delivered now: phi' = 0 and phi = 0 / 0 = NaN on
  // the delivered object (the equation says 0).
  const PriorityInput in = {1, 1, {1.0}, {0}, {0}, {0}, {0}, {1}};
  const PriorityOutput out = Paper(in);
  EXPECT_TRUE(std::isnan(out.phi[0]));
  EXPECT_THAT(Violation(Invariant::kI2Delivered, out, in),
              HasSubstr("object 0 is delivered but phi[0][0] = "));
}

TEST(PaperCounterexampleRegression, PushingDownAZeroPriorityMakesItNegative) {
  // Found for I1 (negative priority): object 1 re-enters at phi = 0 and is pushed down:
  // phi' = (0.9, -0.1), sum 0.8, phi = (1.125, -0.125).
  const PriorityInput in = {1, 2, {1.0, 0.0}, {0}, {0, -1}, {0}, {0}, {0, 0}};
  const PriorityOutput out = Paper(in);
  EXPECT_THAT(out.phi_raw, ::testing::ElementsAre(0.90000000000000002, -0.10000000000000001));
  EXPECT_THAT(out.phi, ::testing::ElementsAre(1.125, -0.125));
  EXPECT_THAT(Violation(Invariant::kI1Simplex, out, in),
              HasSubstr("robot 0: phi[0][1] = -0.125 is not >= 0"));
}

TEST(PaperCounterexampleRegression, NegativeNormalizerInvertsTheRanking) {
  // Found for I1 (negative normalizer): every object re-enters at phi = 0; robot 2 pushes
  // objects 0 and 3 down and object 2 up: phi' = (-0.1, 0, 0.1, -0.1), sum -0.1, so
  // phi = (1, -0, -1, 1): the object it pushed up gets -1, and an object it pushed down, 0,
  // becomes its target.
  const PriorityInput in = {3,
                            4,
                            std::vector<double>(12, 0.0),
                            {-1, -1, -1},
                            {0, 0, 0, 1, 0, 0, 0, 1, -1, 0, 1, -1},
                            {0, 0, 0},
                            {0, 0, 0},
                            {0, 0, 0, 0}};
  const PriorityOutput out = Paper(in);
  EXPECT_THAT(std::vector<double>(out.phi.begin() + 8, out.phi.end()),
              ::testing::ElementsAre(1.0, -0.0, -1.0, 1.0));
  EXPECT_THAT(out.target, ::testing::ElementsAre(3, 3, 0));
  EXPECT_THAT(Violation(Invariant::kI1Simplex, out, in),
              HasSubstr("robot 2: phi[2][2] = -1 is not >= 0"));
}

TEST(PaperCounterexampleRegression, NormalizerOverflowMakesADeliveredObjectTheTarget) {
  // Found for I3 (delivered target), from a finite out-of-simplex state: k = 1e-9,
  // phi' = (0, -1.7976931330646226e308, 0, -9.99999999e299) sums to -inf, so phi = phi' / -inf
  // = (-0, 0, -0, 0), all tied, and the lowest index, the delivered object 0, is the target.
  const PriorityInput in = {1,
                            4,
                            {0, -1.7976931348623157e+308, 0, -1.0000000000000001e+300},
                            {-1},
                            {0, 0, 0, 0},
                            {0},
                            {0},
                            {1, 0, 0, 0}};
  const PriorityOutput out = Paper(in, 1.0000000000000001e-09);
  EXPECT_THAT(out.phi_raw,
              ::testing::ElementsAre(0.0, -1.7976931330646226e+308, 0.0, -9.9999999900000007e+299));
  EXPECT_THAT(out.phi, ::testing::ElementsAre(0.0, 0.0, 0.0, 0.0));
  EXPECT_THAT(out.target, ::testing::ElementsAre(0));
  EXPECT_THAT(Violation(Invariant::kI3Target, out, in), HasSubstr("target = 0 (delivered)"));
}

TEST(PaperCounterexampleRegression, DeliveringTheFavouriteFlipsSignsAndScale) {
  // Hand-made: object 2 held 0.9 of the mass and is delivered now; object 0 is pushed down:
  // phi' = (0.045 - 0.1, 0.045, 0) = (-0.055, 0.045, 0), sum -0.01, phi = (5.5, -4.5, -0):
  // the object pushed down becomes the target with priority 5.5.
  const PriorityInput in = {1, 3, {0.05, 0.05, 0.9}, {2}, {-1, 0, 0}, {0}, {0}, {0, 0, 1}};
  const PriorityOutput out = Paper(in);
  EXPECT_NEAR(out.phi[0], 5.5, 1e-12);
  EXPECT_NEAR(out.phi[1], -4.5, 1e-12);
  EXPECT_THAT(out.target, ::testing::ElementsAre(0));
  EXPECT_THAT(Violation(Invariant::kI1Simplex, out, in), HasSubstr("is not >= 0"));
}

TEST(PaperCounterexampleRegression, TenObjectsPushedDownFromTheUniformStart) {
  // Hand-made, from InitialPriorities' uniform state with M = 11 and k = 0.1: pushing 10
  // objects down gives phi' = 0.9/11 - 0.1 = -0.01818.. for them and 0.0818.. for object 10;
  // the sum is 0.9 - 10 * 0.1 = -0.1 and phi = (0.1818.. x 10, -0.8181..): the one object not
  // pushed down is the only negative one.
  const std::vector<unsigned char> none(11, 0);
  const PriorityOutput init = policy::InitialPriorities(1, none);
  std::vector<int> cbar(11, -1);
  cbar[10] = 0;
  const PriorityInput in = {1, 11, init.phi, init.target, cbar, {0}, {0}, none};
  const PriorityOutput out = Paper(in);
  EXPECT_NEAR(out.phi[0], 2.0 / 11, 1e-12);
  EXPECT_NEAR(out.phi[10], -9.0 / 11, 1e-12);
  EXPECT_THAT(out.target, ::testing::ElementsAre(0));
  EXPECT_THAT(Violation(Invariant::kI1Simplex, out, in),
              HasSubstr("robot 0: phi[0][10] = -0.81818181818181"));
}

TEST(PaperCounterexampleRegression, SumOverflowFromHugeFinitePriorities) {
  // Hand-made: phi' = (0, 0.9 DBL_MAX, 0.9 DBL_MAX) overflows to +inf: phi = (0, 0, 0), no
  // longer summing to 1, and the delivered object 0 is the target. kProjected used to return
  // the same zeros (see PriorityLayerBugTest in tests/policy/priority_layer_test.cpp); it now
  // normalizes by the row maximum and returns (0, 0.5, 0.5).
  const PriorityInput in = {1, 3, {0.0, DBL_MAX, DBL_MAX}, {1}, {0, 0, 0}, {0}, {0}, {1, 0, 0}};
  const PriorityOutput out = Paper(in);
  EXPECT_THAT(out.phi, ::testing::ElementsAre(0.0, 0.0, 0.0));
  EXPECT_THAT(out.target, ::testing::ElementsAre(0));
  EXPECT_THAT(Violation(Invariant::kI1Simplex, out, in), HasSubstr("sum_l phi = 0"));
  EXPECT_THAT(Violation(Invariant::kI3Target, out, in), HasSubstr("target = 0 (delivered)"));
  const PriorityOutput proj =
      policy::UpdatePriorities({PriorityVariant::kProjected, 0.1, true}, in);
  EXPECT_THAT(proj.phi, ::testing::ElementsAre(0.0, 0.5, 0.5));
  EXPECT_THAT(proj.target, ::testing::ElementsAre(1));
}

}  // namespace
}  // namespace analysis::properties
