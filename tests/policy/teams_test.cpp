#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <numbers>

#include "policy/greedy_team.h"
#include "policy/random_team.h"
#include "policy/team_policy.h"
#include "sim/step.h"
#include "tests/common/model_fixtures.h"

namespace policy {
namespace {

using model::WeightClass;

using tihdp_testing::MakeModel;

// Runs until every transportable object is delivered or the episode ends; returns steps used.
int RunToDelivery(const model::Model& m, sim::BatchState& s, TeamPolicy& team) {
  sim::Actions a(s);
  std::vector<int> envs = {0};
  team.OnEpisodeStart(m, s, envs);
  for (int t = 0; t < m.episode_steps; ++t) {
    team.Act(m, s, a);
    sim::Step(m, s, a, nullptr, {.auto_reset = false});
    bool all = true;
    for (int l = 0; l < m.num_objects; ++l) {
      if (m.class_transportable[static_cast<int>(s.true_class(0, l))] && !s.delivered(0, l)) {
        all = false;
      }
    }
    if (all) return t + 1;
  }
  return -1;
}

TEST(GreedyTeamTest, OneRobotDeliversALightObjectStartingOnTheWrongSide) {
  const model::Model m = MakeModel(1, 1, 0, 0);
  sim::BatchState s(m, {.num_envs = 1, .seed = 1});
  // Robot in front of the object (between it and its goal), facing away: it must go around.
  sim::Configuration c;
  c.robot_x = {0.6};
  c.robot_y = {0.1};
  c.robot_theta = {std::numbers::pi / 2};
  c.object_x = {0.0};
  c.object_y = {0.0};
  c.goal_x = {1.5};
  c.goal_y = {0.5};
  c.classes = {WeightClass::kLight};
  sim::SetConfiguration(m, s, 0, c);
  GreedyTeam team(m, 1);
  const int steps = RunToDelivery(m, s, team);
  EXPECT_GT(steps, 0) << "not delivered; object at (" << s.object_x(0, 0) << ", "
                      << s.object_y(0, 0) << ")";
  EXPECT_LT(steps, 250);
  EXPECT_EQ(team.Target(0, 0), 0);
}

TEST(GreedyTeamTest, DeliversBothLightObjectsOfTheTrainingLayoutOften) {
  // Over 32 random layouts of 2 light objects, two robots deliver both in most episodes.
  const model::Model m = MakeModel(2, 2, 0, 0);
  int both = 0;
  for (int k = 0; k < 32; ++k) {
    sim::BatchState s(m, {.num_envs = 1, .seed = static_cast<std::uint64_t>(k)});
    sim::ResetAll(m, s);
    GreedyTeam team(m, 1);
    both += RunToDelivery(m, s, team) > 0;
  }
  EXPECT_GE(both, 24) << both << " of 32";
}

TEST(GreedyTeamTest, TargetsOnlyUndeliveredObjects) {
  const model::Model m = MakeModel(2, 2, 0, 0);
  sim::BatchState s(m, {.num_envs = 1, .seed = 1});
  sim::Configuration c;
  c.robot_x = {-1, 1};
  c.robot_y = {0, 0};
  c.robot_theta = {0, 0};
  c.object_x = {-0.5, 2};   // object 0 sits on its goal: delivered
  c.object_y = {0, 0};
  c.goal_x = {-0.5, 3};
  c.goal_y = {0, 0};
  c.classes = {WeightClass::kLight, WeightClass::kLight};
  sim::SetConfiguration(m, s, 0, c);
  GreedyTeam team(m, 1);
  sim::Actions a(s);
  team.Act(m, s, a);
  EXPECT_EQ(team.Target(0, 0), 1);
  EXPECT_EQ(team.Target(0, 1), 1);
}

TEST(RandomTeamTest, DrawsAllNineActionsDeterministically) {
  const model::Model m = MakeModel(3, 1, 0, 0);
  sim::BatchState s(m, {.num_envs = 4, .seed = 1});
  sim::ResetAll(m, s);
  RandomTeam a(m, 4, 7), b(m, 4, 7);
  sim::Actions xa(s), xb(s);
  std::vector<int> seen(9, 0);
  for (int k = 0; k < 100; ++k) {
    a.Act(m, s, xa);
    b.Act(m, s, xb);
    EXPECT_EQ(xa.discrete, xb.discrete);
    for (int i = 0; i < 3; ++i) seen[xa.discrete[s.R(0, i)]]++;
  }
  for (int n : seen) EXPECT_GT(n, 10);
}

// The random team's actions in an episode depend on (team seed, episode seed) only: the same
// episode in env 3 of one batch and env 0 of another acts the same. Before, each env's stream
// came from its index in the batch.
TEST(RandomTeamTest, ActionsFollowTheEpisodeSeedNotTheEnvIndex) {
  const model::Model m = MakeModel(3, 1, 0, 0);
  sim::BatchState s4(m, {.num_envs = 4, .seed = 1});
  sim::BatchState s1(m, {.num_envs = 1, .seed = 99});
  sim::ResetAll(m, s4);
  sim::ResetAll(m, s1);
  sim::ResetEnvWithSeed(m, s4, 3, 12345);
  sim::ResetEnvWithSeed(m, s1, 0, 12345);
  RandomTeam a(m, 4, 7), b(m, 1, 7);
  const int all4[] = {0, 1, 2, 3};
  const int all1[] = {0};
  a.OnEpisodeStart(m, s4, all4);
  b.OnEpisodeStart(m, s1, all1);
  sim::Actions xa(s4), xb(s1);
  for (int k = 0; k < 50; ++k) {
    a.Act(m, s4, xa);
    b.Act(m, s1, xb);
    for (int i = 0; i < 3; ++i) ASSERT_EQ(xa.discrete[s4.R(3, i)], xb.discrete[s1.R(0, i)]) << k;
  }
}

}  // namespace
}  // namespace policy
