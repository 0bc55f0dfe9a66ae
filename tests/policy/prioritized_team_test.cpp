#include "policy/prioritized_team.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numeric>

#include "sim/step.h"
#include "tests/common/model_fixtures.h"

namespace policy {
namespace {

using tihdp_testing::MakeModel;

TEST(PrioritizedTeamTest, ProjectedInternalsStayOnTheSimplexAndTargetIsArgmax) {
  const model::Model m = MakeModel(3, 2, 1, 1);
  sim::BatchState s(m, {.num_envs = 4, .seed = 2});
  sim::ResetAll(m, s);
  PrioritizedTeam team(m, 4, PriorityConfig{});
  std::vector<int> all = {0, 1, 2, 3};
  team.OnEpisodeStart(m, s, all);
  sim::Actions a(s);
  int requests = 0;
  for (int t = 0; t < 400; ++t) {
    team.Act(m, s, a);
    for (int e = 0; e < 4; ++e) {
      std::vector<unsigned char> delivered(m.num_objects);
      for (int l = 0; l < m.num_objects; ++l) delivered[l] = s.delivered(e, l);
      for (int i = 0; i < 3; ++i) {
        policy::RobotInternals in;
        team.GetInternals(e, i, in);
        ASSERT_EQ(in.priority.size(), 4u);
        ASSERT_EQ(in.c.size(), 3u);  // K = 3 nearest
        const double sum = std::accumulate(in.priority.begin(), in.priority.end(), 0.0);
        if (std::count(delivered.begin(), delivered.end(), 0) > 0) {
          EXPECT_NEAR(sum, 1.0, 1e-12);
          EXPECT_EQ(in.target, ArgmaxTarget(in.priority, delivered));
          EXPECT_FALSE(delivered[in.target]);
        }
        for (double p : in.priority) EXPECT_GE(p, 0.0);
        requests += in.alpha;
      }
    }
    sim::Step(m, s, a, nullptr, {.auto_reset = false});
  }
  EXPECT_GT(requests, 0) << "stalls on the medium / heavy objects must raise requests";
}

TEST(PrioritizedTeamTest, RequestsBringASecondRobotToAMediumObject) {
  // Two robots, one light and one medium object, 32 random layouts: the medium one needs both
  // robots side by side; the greedy team never achieves it (0 of 32 measured).
  const model::Model m = MakeModel(2, 1, 1, 0);
  int medium_delivered = 0;
  for (int k = 0; k < 32; ++k) {
    sim::BatchState s(m, {.num_envs = 1, .seed = static_cast<std::uint64_t>(k)});
    sim::ResetAll(m, s);
    PrioritizedTeam team(m, 1, PriorityConfig{});
    std::vector<int> all = {0};
    team.OnEpisodeStart(m, s, all);
    sim::Actions a(s);
    for (int t = 0; t < m.episode_steps; ++t) {
      team.Act(m, s, a);
      sim::Step(m, s, a, nullptr, {.auto_reset = false});
    }
    for (int l = 0; l < 2; ++l) {
      medium_delivered += s.true_class(0, l) == model::WeightClass::kMedium && s.delivered(0, l);
    }
  }
  EXPECT_GE(medium_delivered, 3) << medium_delivered << " of 32";
}

TEST(PrioritizedTeamTest, PaperVariantGoesNegativeWithoutCrashing) {
  const model::Model m = MakeModel(3, 2, 1, 1);
  sim::BatchState s(m, {.num_envs = 2, .seed = 2});
  sim::ResetAll(m, s);
  PrioritizedTeam team(m, 2, PriorityConfig{.variant = PriorityVariant::kPaper});
  std::vector<int> all = {0, 1};
  team.OnEpisodeStart(m, s, all);
  sim::Actions a(s);
  bool negative = false;
  for (int t = 0; t < 200; ++t) {
    ASSERT_NO_THROW(team.Act(m, s, a));
    policy::RobotInternals in;
    team.GetInternals(0, 0, in);
    for (double p : in.priority) negative = negative || p < 0;
    sim::Step(m, s, a, nullptr, {.auto_reset = false});
  }
  EXPECT_TRUE(negative) << "with c = -1 the paper's update drives priorities below zero";
}

}  // namespace
}  // namespace policy
