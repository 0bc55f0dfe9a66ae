// The oracle team: built by analysis::optimality::MakeAnyTeam, plans with the derived coalition
// sizes, sends coalitions to medium objects and nobody to heavy ones, replans on delivery, and
// delivers at least as much as the scripted teams on the paper's scenarios.

#include "analysis/optimality/oracle_team.h"

#include <gtest/gtest.h>

#include <numeric>

#include "analysis/optimality/teams.h"
#include "analysis/run/runner.h"
#include "model/builtin_scenarios.h"
#include "sim/step.h"
#include "tests/common/model_fixtures.h"

namespace analysis::optimality {
namespace {

// The plan takes at most kMaxPlanRobots robots: beyond, the oracle is not applicable, said
// before any episode, and building it says why instead of failing inside its first plan.
TEST(OracleTeam, BeyondThePlansRobotsItIsNotApplicable) {
  model::ScenarioSpec spec;
  spec.name = "ring_31R";
  spec.robots.count = 31;
  spec.objects.light = 2;
  spec.layout.robot_ring_radius_m = 1.7f;
  spec.layout.robot_offset_max_m = 0.1f;
  spec.layout.object_ring_radius_m = 2.4f;
  spec.layout.goal_ring_radius_m = 3.3f;
  const model::Model m31 = model::Compile(spec);
  const std::string why = NotApplicable("oracle", m31);
  EXPECT_EQ(why, "the oracle's time-extended plan takes at most 30 robots; scenario 'ring_31R' "
                 "has N = 31");
  EXPECT_EQ(NotApplicable("greedy", m31), "");
  EXPECT_EQ(NotApplicable("oracle", tihdp_testing::MakeModel(3, 1, 1, 1)), "");
  policy::TeamSpec oracle;
  oracle.name = "oracle";
  try {
    MakeAnyTeam(oracle, m31, 1);
    ADD_FAILURE() << "built";
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()), "team 'oracle' is not applicable: " + why);
  }
}

policy::TeamSpec Spec(const std::string& name) {
  policy::TeamSpec s;
  s.name = name;
  return s;
}

TEST(OracleTeamTest, IsBuiltByTheOptimalityFactoryWhichBuildsEveryOtherTeamToo) {
  const model::Model m = tihdp_testing::MakeModel(2, 1, 1, 1);
  EXPECT_EQ(MakeAnyTeam(Spec("oracle"), m, 2)->name(), "oracle");
  EXPECT_EQ(MakeAnyTeam(Spec("greedy"), m, 2)->name(), "greedy");
  EXPECT_THROW(MakeAnyTeam(Spec("bogus"), m, 2), std::invalid_argument);
  EXPECT_THROW(MakeAnyTeam(Spec("oracle"), m, 0), std::invalid_argument);
}

// Two robots, a medium and a light object in a line: the plan sends both robots to the medium
// object together (a lone robot cannot move it) and the light one after it, or the other way.
TEST(OracleTeamTest, SendsACoalitionToTheMediumObjectAndDeliversBoth) {
  const model::Model m = tihdp_testing::MakeModel(2, 1, 1, 0, 400);
  OracleTeam team(m, 1);
  EXPECT_EQ(team.robots_needed()[0], 1);
  EXPECT_EQ(team.robots_needed()[1], 2);
  sim::BatchState s(m, {.num_envs = 1, .seed = 3});
  sim::Configuration c;
  c.robot_x = {-0.4, 0.4};
  c.robot_y = {-1.0, -1.0};
  c.robot_theta = {1.57, 1.57};
  c.object_x = {1.5, 0.0};
  c.object_y = {0.0, 0.0};
  c.goal_x = {2.5, 0.0};
  c.goal_y = {0.0, 1.5};
  c.classes = {model::WeightClass::kLight, model::WeightClass::kMedium};
  sim::SetConfiguration(m, s, 0, c);
  const int env = 0;
  team.OnEpisodeStart(m, s, std::span<const int>(&env, 1));
  ASSERT_EQ(team.plan(0).info.status, SolveStatus::kOptimal);
  ASSERT_EQ(team.plan(0).num_planned, 2);
  bool medium_together = false;
  for (const PlannedTask& task : team.plan(0).tasks) {
    if (task.object == 1) medium_together = task.robots == std::vector<int>{0, 1};
  }
  EXPECT_TRUE(medium_together);
  sim::Actions actions(s);
  for (int t = 0; t < m.episode_steps && !(s.delivered(0, 0) && s.delivered(0, 1)); ++t) {
    team.Act(m, s, actions);
    sim::Step(m, s, actions, nullptr, {.auto_reset = false});
  }
  EXPECT_TRUE(s.delivered(0, 0));
  EXPECT_TRUE(s.delivered(0, 1));
  EXPECT_GE(team.plans_made(0), 2);  // replanned after the first delivery
}

TEST(OracleTeamTest, NeverTargetsAnImmovableObject) {
  const model::Model m = model::Compile(model::LoadScenario("eval_3L2M1H_4R"));
  auto team = MakeAnyTeam(Spec("oracle"), m, 8);
  sim::BatchState s(m, {.num_envs = 8, .seed = 9});
  sim::ResetAll(m, s);
  std::vector<int> all(8);
  std::iota(all.begin(), all.end(), 0);
  team->OnEpisodeStart(m, s, all);
  sim::Actions actions(s);
  int targeted = 0;
  for (int t = 0; t < 150; ++t) {
    team->Act(m, s, actions);
    for (int e = 0; e < 8; ++e) {
      for (int i = 0; i < m.num_robots; ++i) {
        const int l = team->Target(e, i);
        if (l < 0) continue;
        ++targeted;
        ASSERT_NE(s.true_class(e, l), model::WeightClass::kHeavy) << "env " << e << " t " << t;
        ASSERT_FALSE(s.delivered(e, l));
      }
    }
    sim::Step(m, s, actions, nullptr, {.auto_reset = false});
  }
  EXPECT_GT(targeted, 8 * 150);  // robots do work
}

// The ceiling: on every paper scenario the oracle delivers at least as much as each scripted
// team over the same 24 episodes (BENCHMARKS.md and the issue note have 128 with intervals).
TEST(OracleTeamTest, DeliversAtLeastAsMuchAsTheScriptedTeams) {
  for (const char* scenario : {"eval_2L1M1H_3R", "eval_3L2M1H_4R"}) {
    const model::Model m = model::Compile(model::LoadScenario(scenario));
    RunOptions o;
    o.episodes = 24;
    o.make_team = MakeAnyTeam;
    const TransportMetrics oracle = ComputeMetrics(RunEpisodes(m, Spec("oracle"), o).outcomes);
    for (const char* other : {"greedy", "prioritized"}) {
      const TransportMetrics t = ComputeMetrics(RunEpisodes(m, Spec(other), o).outcomes);
      EXPECT_GT(oracle.cor.value, t.cor.value) << scenario << " vs " << other;
      EXPECT_GE(oracle.tocr.value, t.tocr.value) << scenario << " vs " << other;
    }
  }
}

}  // namespace
}  // namespace analysis::optimality
