// The gates (analysis/gates/gates.h), one input at a time: clean evidence passes every gate, and
// each kind of finding alone turns its own gate (and only it) to FAIL.

#include "analysis/gates/gates.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace analysis::gates {
namespace {

using ::testing::HasSubstr;

// Clean evidence about "cand": one monitor result, the proofs as expected, one clean collision
// audit, one specification check without violations, one falsification that found nothing and
// replayed, and a COR interval above the scripted baseline's on its one scenario.
struct Clean {
  RolloutCheck monitors;
  ProofReport proofs;
  collisions::CollisionReport collisions;
  specifications::SpecReport specs;
  falsification::FalsificationReport falsified;
  std::vector<PerformanceCell> performance = {{"s", "cand", {0.7, 0.65, 0.75}, {0.3, 0.2, 0.4}}};
  std::vector<PerformanceCell> baselines = {{"s", "greedy", {0.5, 0.45, 0.55}, {0, 0, 0.1}},
                                            {"s", "prioritized", {0.6, 0.55, 0.64}, {0, 0, 0.1}}};
  PerformanceRequirement requirement;

  Clean() {
    MonitorResult m;
    m.id = "I1";
    m.steps_checked = 802;
    monitors.monitors.push_back(m);
    monitors.steps = 802;
    monitors.episodes = 2;
    ProofResult p;
    p.num_objects = p.num_robots = 1;
    for (auto prop : {ProofProperty::kI1Simplex, ProofProperty::kI2Delivered, ProofProperty::kI3Target}) {
      p.property = prop;
      p.variant = policy::PriorityVariant::kProjected;
      p.outcome = ProofOutcome::kProved;
      proofs.results.push_back(p);
    }
    p.property = ProofProperty::kI1Simplex;
    p.variant = policy::PriorityVariant::kPaper;
    p.outcome = ProofOutcome::kCounterexample;
    p.counterexample.emplace();
    p.counterexample->confirmed = true;  // replayed in C++
    proofs.results.push_back(p);
    collisions.summary.episodes = 2;
    collisions.summary.frames = 802;
    specs.specs.push_back({"clear", "always (x >= 0)", 2, 0, 0.1, 0, 0.2});
    specs.results.push_back({});
    specs.results.back().robustness = 0.1;
    falsified.spec = "clear";
    falsified.worst_robustness = falsified.replay_robustness = 0.05;
  }

  Evidence evidence() const {
    Evidence e;
    e.candidate = "cand";
    e.monitors = {&monitors};
    e.proofs = &proofs;
    e.collisions = {&collisions};
    e.specs = {&specs};
    e.falsification = {&falsified};
    e.performance = performance;
    e.baselines = baselines;
    e.requirement = requirement;
    return e;
  }
};

// Judges `clean` after `edit` and expects exactly gate `failing` (0, 1, 2, 3) to fail.
void ExpectOnlyGateFails(const std::function<void(Clean&)>& edit, int failing, const std::string& why) {
  Clean c;
  edit(c);
  const Verdict v = Judge(c.evidence());
  ASSERT_EQ(v.gates.size(), 4u);
  for (int k = 0; k < 4; ++k) {
    EXPECT_EQ(v.gates[k].pass, k != failing) << v.gates[k].name << ": " << v.gates[k].summary;
  }
  EXPECT_FALSE(v.pass);
  EXPECT_EQ(v.exit_code(), 1);
  EXPECT_THAT(v.gates[failing].summary, HasSubstr(why));
}

TEST(GatesTest, CleanEvidencePassesEveryGate) {
  const Clean c;
  const Verdict v = Judge(c.evidence());
  ASSERT_EQ(v.gates.size(), 4u);
  EXPECT_EQ(v.gates[0].name, "invariants");
  EXPECT_EQ(v.gates[1].name, "collisions");
  EXPECT_EQ(v.gates[2].name, "specifications");
  EXPECT_EQ(v.gates[3].name, "performance");
  for (const Gate& g : v.gates) EXPECT_TRUE(g.pass) << g.name << ": " << g.summary;
  EXPECT_TRUE(v.pass);
  EXPECT_EQ(v.exit_code(), 0);
}

TEST(GatesTest, AMonitorViolationFailsTheInvariantsGate) {
  ExpectOnlyGateFails([](Clean& c) { c.monitors.monitors[0].violations = 2; }, 0, "2 violations");
}

TEST(GatesTest, AMonitorReadErrorOrAnInputWithoutStepsFailsTheInvariantsGate) {
  ExpectOnlyGateFails([](Clean& c) { c.monitors.error = "r.jsonl:7: bad"; }, 0, "read errors: r.jsonl:7");
  ExpectOnlyGateFails([](Clean& c) { c.monitors.steps = 0; }, 0, "1 input without step records");
}

TEST(GatesTest, AProofThatFailsFailsTheInvariantsGate) {
  ExpectOnlyGateFails([](Clean& c) { c.proofs.results[0].outcome = ProofOutcome::kCounterexample; }, 0,
                      "NOT as expected: projected I1");
  ExpectOnlyGateFails([](Clean& c) { c.proofs.results[1].outcome = ProofOutcome::kUnknown; }, 0,
                      "NOT as expected: projected I2");
  ExpectOnlyGateFails([](Clean& c) { c.proofs.results[3].counterexample->confirmed = false; }, 0,
                      "counterexample not confirmed");
}

TEST(GatesTest, ACollisionEventFailsTheCollisionsGate) {
  ExpectOnlyGateFails(
      [](Clean& c) {
        c.collisions.events.push_back({});
        c.collisions.summary.by_severity[static_cast<int>(collisions::Severity::kWarning)] = 1;
      },
      1, "1 warning");
  ExpectOnlyGateFails([](Clean& c) { c.collisions.summary.by_severity[2] = 1; }, 1, "1 critical event");
  ExpectOnlyGateFails([](Clean& c) { c.collisions.cross_check.over_tolerance = 3; }, 1,
                      "3 FCL/simulator disagreements");
  ExpectOnlyGateFails([](Clean& c) { c.collisions.fcl_errors.push_back({}); }, 1, "1 FCL error");
  ExpectOnlyGateFails([](Clean& c) { c.collisions.error = "fresh: the run stopped"; }, 1, "stopped:");
  ExpectOnlyGateFails([](Clean& c) { c.collisions.summary = {}; }, 1, "no frames audited");
}

TEST(GatesTest, ASpecificationViolatedInTheEpisodesFailsTheSpecificationsGate) {
  ExpectOnlyGateFails(
      [](Clean& c) {
        c.specs.specs[0].violations = 1;
        c.specs.results[0].violated = true;
      },
      2, "1 (episode, specification) violation (clear)");
  ExpectOnlyGateFails([](Clean& c) { c.specs.results.clear(); }, 2, "had no episodes");
}

TEST(GatesTest, AViolatingStartFoundOnlyByTheFalsifierFailsTheSpecificationsGate) {
  ExpectOnlyGateFails(
      [](Clean& c) { c.falsified.worst_robustness = c.falsified.replay_robustness = -0.01; }, 2,
      "1 of 1 searches found a violating start");
}

TEST(GatesTest, AWorstCaseThatDoesNotReplayFailsTheSpecificationsGate) {
  ExpectOnlyGateFails([](Clean& c) { c.falsified.replay_robustness = 0.0500001; }, 2,
                      "1 worst case(s) did NOT replay exactly");
}

// Performance: the candidate's COR interval must lie above the best scripted baseline's
// (overlap is not enough), and reach the floors a user set.
TEST(GatesTest, ACandidateNotAboveTheBestBaselineOrBelowAFloorFailsThePerformanceGate) {
  ExpectOnlyGateFails([](Clean& c) { c.performance[0].cor = {0.62, 0.6, 0.66}; }, 3,
                      "s: COR [0.600, 0.660] not above prioritized's [0.550, 0.640]");
  ExpectOnlyGateFails([](Clean& c) { c.baselines.clear(); }, 3, "no scripted baseline");
  ExpectOnlyGateFails([](Clean& c) { c.requirement.min_cor = 0.7; }, 3,
                      "COR lower end 0.650 below the floor 0.700");
  ExpectOnlyGateFails([](Clean& c) { c.requirement.min_tocr = 0.25; }, 3,
                      "TOCR lower end 0.200 below the floor 0.250");
  ExpectOnlyGateFails(
      [](Clean& c) {
        c.requirement.above_baselines = false;
        c.requirement.min_cor.reset();
      },
      3, "no requirement set");
  // Floors alone, without baselines: judged on the floors.
  Clean c;
  c.baselines.clear();
  c.requirement.above_baselines = false;
  c.requirement.min_cor = 0.6;
  EXPECT_TRUE(PerformanceGate(c.evidence()).pass) << PerformanceGate(c.evidence()).summary;
}

TEST(GatesTest, NoEvidenceIsNotAPass) {
  const Verdict v = Judge(Evidence{});
  ASSERT_EQ(v.gates.size(), 4u);
  for (const Gate& g : v.gates) {
    EXPECT_FALSE(g.pass) << g.name;
    EXPECT_THAT(g.summary, HasSubstr("not run"));
  }
  EXPECT_FALSE(v.pass);
}

}  // namespace
}  // namespace analysis::gates
