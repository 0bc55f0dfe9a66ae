// Tests of the Z3 proofs about the priority layer: the projected invariants are proved, the
// paper's equations are refuted with counterexamples that the C++ layer reproduces, a false
// property is refuted (so the harness can fail). The report formats: tests/reports/proof_report_test.cpp.

#include "analysis/proofs/priority_proofs.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <string>
#include <vector>

namespace analysis {
namespace {

using ::testing::HasSubstr;
using policy::PriorityVariant;

// Generous: a loaded CI machine must not turn a proof into "unknown".
constexpr unsigned kTimeoutMs = 60000;

ProofOptions SmallOptions(std::vector<PriorityVariant> variants, int max_objects, int max_robots) {
  ProofOptions o;
  o.max_objects = max_objects;
  o.max_robots = max_robots;
  o.variants = std::move(variants);
  o.timeout_ms = kTimeoutMs;
  return o;
}

TEST(PriorityProofsTest, ProjectedInvariantsAreProvedAtSmallSizes) {
  const ProofReport report =
      ProvePriorityInvariants(SmallOptions({PriorityVariant::kProjected}, 4, 3));
  ASSERT_EQ(report.results.size(), 4u * 3u * 3u);  // sizes x {I1, I2, I3}
  for (const ProofResult& r : report.results) {
    SCOPED_TRACE(std::string(ToString(r.property)) + " M=" + std::to_string(r.num_objects) +
                 " N=" + std::to_string(r.num_robots));
    EXPECT_EQ(r.variant, PriorityVariant::kProjected);
    EXPECT_EQ(r.outcome, ProofOutcome::kProved) << r.note;
    EXPECT_FALSE(r.counterexample.has_value());
    EXPECT_GE(r.solver_ms, 0.0);
  }
  EXPECT_TRUE(IsExpectedState(report));
}

// Replays a counterexample independently of the stored output: the input must be accepted by
// UpdatePriorities, satisfy I1-I3 before the step, and violate the property after it.
void ExpectReplayConfirms(const ProofResult& r) {
  ASSERT_TRUE(r.counterexample.has_value());
  const ProofCounterexample& c = *r.counterexample;
  const policy::PriorityInput& in = c.input;
  const int N = in.num_robots, M = in.num_objects;
  EXPECT_EQ(N, r.num_robots);
  EXPECT_EQ(M, r.num_objects);
  for (ProofProperty p :
       {ProofProperty::kI1Simplex, ProofProperty::kI2Delivered, ProofProperty::kI3Target}) {
    EXPECT_EQ(CheckPriorityProperty(p, N, M, in.phi, in.target, c.delivered_before), "")
        << "pre-state violates " << ToString(p);
  }
  policy::PriorityConfig config;
  config.variant = r.variant;
  config.k_phi = c.k_phi;
  config.communication = true;
  const policy::PriorityOutput out = policy::UpdatePriorities(config, in);
  const std::string violation =
      CheckPriorityProperty(r.property, N, M, out.phi, out.target, in.delivered);
  EXPECT_NE(violation, "");
  EXPECT_EQ(violation, c.violation);
  EXPECT_TRUE(c.pre_state_valid);
  EXPECT_TRUE(c.confirmed);
  EXPECT_GT(c.k_phi, 0.0);
  EXPECT_LT(c.k_phi, 1.0);
  ASSERT_EQ(c.phi_exact.size(), in.phi.size());
}

TEST(PriorityProofsTest, PaperCounterexamplesAreFoundAndReplayed) {
  const ProofReport report = ProvePriorityInvariants(SmallOptions({PriorityVariant::kPaper}, 3, 2));
  ASSERT_EQ(report.results.size(), 3u * 2u * 3u);
  bool negative_priority = false;
  for (const ProofResult& r : report.results) {
    SCOPED_TRACE(std::string(ToString(r.property)) + " M=" + std::to_string(r.num_objects) +
                 " N=" + std::to_string(r.num_robots));
    ASSERT_EQ(r.outcome, ProofOutcome::kCounterexample) << r.note;
    ExpectReplayConfirms(r);
    if (r.property == ProofProperty::kI1Simplex) {
      for (double x : r.counterexample->output.phi) negative_priority |= x < 0;
    }
  }
  // The witness search prefers finite violations for I1: a negative priority, as cbar = -1
  // pulls phi' below 0 and the paper normalizes without clamping.
  EXPECT_TRUE(negative_priority);
  EXPECT_TRUE(IsExpectedState(report));
}

TEST(PriorityProofsTest, PaperZeroSumCounterexampleIsExactInDoubles) {
  // I3 of the paper fails only through a zero normalization sum (all entries NaN or inf, so
  // ArgmaxTarget returns -1); the replay needs the sum to be exactly 0 in doubles.
  const ProofResult r =
      ProvePriorityProperty(ProofProperty::kI3Target, PriorityVariant::kPaper, 2, 2, kTimeoutMs);
  ASSERT_EQ(r.outcome, ProofOutcome::kCounterexample);
  ExpectReplayConfirms(r);
  EXPECT_THAT(r.counterexample->violation, HasSubstr("target -1"));
  EXPECT_THAT(r.note, HasSubstr("exact in doubles"));
}

TEST(PriorityProofsTest, FalseControlPropertyIsRefuted) {
  // "phi <= 1/2" is false (one undelivered object gets phi = 1): a harness that proved it would
  // be broken. The refutation must hold for the projected variant, whose invariants are proved.
  for (int m : {1, 3}) {
    const ProofResult r = ProvePriorityProperty(ProofProperty::kControlFalse,
                                                PriorityVariant::kProjected, m, 2, kTimeoutMs);
    ASSERT_EQ(r.outcome, ProofOutcome::kCounterexample) << "M=" << m;
    ExpectReplayConfirms(r);
    bool above_half = false;
    for (double x : r.counterexample->output.phi) above_half |= x > 0.5;
    EXPECT_TRUE(above_half);
  }
}

TEST(PriorityProofsTest, ExpectedStateNeedsProofsAndConfirmedReplays) {
  ProofOptions o = SmallOptions({PriorityVariant::kProjected, PriorityVariant::kPaper}, 1, 1);
  o.include_control = true;
  ProofReport report = ProvePriorityInvariants(o);
  ASSERT_EQ(report.results.size(), 8u);
  std::vector<std::string> problems;
  EXPECT_TRUE(IsExpectedState(report, &problems));
  EXPECT_TRUE(problems.empty());

  ProofReport unknown = report;
  unknown.results[0].outcome = ProofOutcome::kUnknown;
  unknown.results[0].note = "solver: timeout";
  EXPECT_FALSE(IsExpectedState(unknown, &problems));
  ASSERT_EQ(problems.size(), 1u);
  EXPECT_THAT(problems[0], HasSubstr("projected I1 M=1 N=1: unknown (solver: timeout)"));

  ProofReport unconfirmed = report;
  for (ProofResult& r : unconfirmed.results) {
    if (r.variant == PriorityVariant::kPaper && r.counterexample) {
      r.counterexample->confirmed = false;
    }
  }
  problems.clear();
  EXPECT_FALSE(IsExpectedState(unconfirmed, &problems));
  EXPECT_THAT(problems.back(), HasSubstr("paper M=1 N=1: no confirmed counterexample"));
}

TEST(PriorityProofsTest, ProgressIsReportedPerSize) {
  ProofOptions o = SmallOptions({PriorityVariant::kProjected}, 2, 2);
  std::vector<ProofProgress> seen;
  o.progress = [&seen](const ProofProgress& p) { seen.push_back(p); };
  const ProofReport report = ProvePriorityInvariants(o);
  ASSERT_EQ(seen.size(), 4u);
  EXPECT_EQ(seen.back().done, 4);
  EXPECT_EQ(seen.back().total, 4);
  EXPECT_EQ(seen[1].num_objects, 1);
  EXPECT_EQ(seen[1].num_robots, 2);
  EXPECT_FALSE(report.options.progress);  // not kept in the report
}

TEST(PriorityProofsTest, BadSizesAreRejectedWithTheValues) {
  EXPECT_THAT([] { ProvePriorityProperty(ProofProperty::kI1Simplex, PriorityVariant::kPaper, 0, 1,
                                         1000); },
              ::testing::ThrowsMessage<std::invalid_argument>(HasSubstr("M = 0, N = 1")));
  ProofOptions o;
  o.max_robots = 0;
  EXPECT_THAT([&] { ProvePriorityInvariants(o); },
              ::testing::ThrowsMessage<std::invalid_argument>(HasSubstr("(got 8, 0)")));
  o.max_robots = 1;
  o.variants.clear();
  EXPECT_THAT([&] { ProvePriorityInvariants(o); },
              ::testing::ThrowsMessage<std::invalid_argument>(HasSubstr("no variant")));
}

// Random valid pre-states on a dyadic grid (so they satisfy I1-I3 exactly), arbitrary commands
// and an arbitrary mask after the step.
struct RandomCase {
  policy::PriorityConfig config;
  policy::PriorityInput input;
  std::vector<unsigned char> delivered_before;
};

RandomCase MakeRandomCase(std::mt19937& rng, PriorityVariant variant) {
  auto uniform = [&rng](int lo, int hi) { return std::uniform_int_distribution<int>(lo, hi)(rng); };
  RandomCase c;
  c.config.variant = variant;
  c.config.k_phi = uniform(1, 7) / 8.0;
  const int M = uniform(1, 5), N = uniform(1, 4);
  policy::PriorityInput& in = c.input;
  in.num_robots = N;
  in.num_objects = M;
  for (int l = 0; l < M; ++l) {
    c.delivered_before.push_back(uniform(0, 3) == 0);
    in.delivered.push_back(uniform(0, 3) == 0);
  }
  std::vector<int> open;
  for (int l = 0; l < M; ++l) {
    if (!c.delivered_before[l]) open.push_back(l);
  }
  for (int i = 0; i < N; ++i) {
    std::vector<double> row(M, 0.0);
    if (!open.empty()) {
      // 8 units of 1/8 spread over the undelivered objects; ties are frequent on purpose.
      for (int unit = 0; unit < 8; ++unit) row[open[uniform(0, open.size() - 1)]] += 0.125;
    }
    in.phi.insert(in.phi.end(), row.begin(), row.end());
    in.target.push_back(policy::ArgmaxTarget(row, c.delivered_before));
    for (int l = 0; l < M; ++l) in.cbar.push_back(uniform(-1, 1));
    in.alpha.push_back(uniform(0, 1));
    in.beta.push_back(uniform(0, 1));
  }
  return c;
}

TEST(PriorityProofsTest, EncodingAgreesWithTheLayerOnRandomInputs) {
  // The proofs are only as good as the encoding: evaluate it on concrete inputs and compare with
  // policy::UpdatePriorities, for both variants (zero sums and ties included).
  std::mt19937 rng(20240611);
  int non_finite = 0, uniform_fallback = 0, all_delivered = 0;
  for (PriorityVariant variant : {PriorityVariant::kProjected, PriorityVariant::kPaper}) {
    for (int trial = 0; trial < 75; ++trial) {
      const RandomCase c = MakeRandomCase(rng, variant);
      SCOPED_TRACE(std::string(policy::ToString(variant)) + " trial " + std::to_string(trial));
      EXPECT_EQ(CompareEncodingWithLayer(c.config, c.input, c.delivered_before), "");
      // Make sure the random inputs reach the corner cases the proofs are about.
      const policy::PriorityOutput out = policy::UpdatePriorities(c.config, c.input);
      const int M = c.input.num_objects;
      for (int i = 0; i < c.input.num_robots; ++i) {
        double raw_sum = 0;
        bool finite = true, any_open = false;
        for (int l = 0; l < M; ++l) {
          raw_sum += out.phi_raw[i * M + l];
          finite = finite && std::isfinite(out.phi[i * M + l]);
          any_open = any_open || !c.input.delivered[l];
        }
        non_finite += !finite;
        all_delivered += !any_open;
        uniform_fallback += variant == PriorityVariant::kProjected && any_open && raw_sum == 0;
      }
    }
  }
  EXPECT_GT(non_finite, 0);
  EXPECT_GT(uniform_fallback, 0);
  EXPECT_GT(all_delivered, 0);
  // A pre-state that violates the invariants (phi sums to 1/4) has no model: the encoding
  // assumes I1-I3 before the step.
  RandomCase bad;
  bad.input.num_objects = bad.input.num_robots = 1;
  bad.input.phi = {0.25};
  bad.input.target = {0};
  bad.input.cbar = {0};
  bad.input.alpha = {0};
  bad.input.beta = {0};
  bad.input.delivered = {0};
  EXPECT_THAT(CompareEncodingWithLayer(bad.config, bad.input, {0}), HasSubstr("no model"));
}

TEST(PriorityProofsTest, ConcreteCheckFindsEachKindOfViolation) {
  const std::vector<unsigned char> delivered = {0, 1, 0};
  // Valid: simplex over the undelivered objects 0 and 2, target 0 wins the tie with 2.
  EXPECT_EQ(CheckPriorityProperty(ProofProperty::kI1Simplex, 1, 3, {0.5, 0, 0.5}, {0}, delivered),
            "");
  EXPECT_EQ(CheckPriorityProperty(ProofProperty::kI3Target, 1, 3, {0.5, 0, 0.5}, {0}, delivered),
            "");
  EXPECT_THAT(CheckPriorityProperty(ProofProperty::kI3Target, 1, 3, {0.5, 0, 0.5}, {2}, delivered),
              HasSubstr("ties with lower index 0"));
  EXPECT_THAT(CheckPriorityProperty(ProofProperty::kI1Simplex, 1, 3, {1.5, 0, -0.5}, {0},
                                    delivered),
              HasSubstr("phi[0][2] = -0.5 < 0"));
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THAT(CheckPriorityProperty(ProofProperty::kI2Delivered, 1, 3, {nan, nan, nan}, {-1},
                                    delivered),
              HasSubstr("object 1 delivered"));
  EXPECT_THAT(CheckPriorityProperty(ProofProperty::kI3Target, 1, 3, {0, 1, 0}, {1}, delivered),
              HasSubstr("target 1 is delivered"));
  EXPECT_THAT(CheckPriorityProperty(ProofProperty::kI1Simplex, 1, 2, {0, 0}, {0}, {1, 1}),
              HasSubstr("every object delivered but target 0"));
  EXPECT_THAT([] { CheckPriorityProperty(ProofProperty::kI1Simplex, 2, 2, {0, 0}, {0}, {1, 1}); },
              ::testing::ThrowsMessage<std::invalid_argument>(HasSubstr("phi 2, target 1")));
}

}  // namespace
}  // namespace analysis
