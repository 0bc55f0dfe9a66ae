// TeamSpec: the one place team names and priority settings are checked, the one way a team is
// built, and what a rollout header records of it.

#include "policy/team_spec.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <limits>

#include "policy/team_policy.h"
#include "sim/step.h"
#include "tests/common/model_fixtures.h"

namespace policy {
namespace {

using ::testing::HasSubstr;
using ::testing::ThrowsMessage;
using tihdp_testing::MakeModel;

TeamSpec Spec(const std::string& name) {
  TeamSpec s;
  s.name = name;
  return s;
}

TEST(TeamSpecTest, EveryKnownNameBuildsItsTeam) {
  const model::Model m = MakeModel(1, 1, 0, 0);
  ASSERT_EQ(TeamNames(),
            (std::vector<std::string>{"greedy", "oracle", "prioritized", "learned", "random"}));
  for (const std::string& n : TeamNames()) {
    if (FindTeamKind(n)->needs_policy_file) continue;  // tests/policy/learned/trainer_test.cpp
    if (FindTeamKind(n)->knows_weights) continue;      // tests/analysis/optimality/oracle_test.cpp
    EXPECT_EQ(MakeTeam(Spec(n), m, 2)->name(), n);
    ASSERT_NE(FindTeamKind(n), nullptr);
    EXPECT_EQ(MakeTeam(Spec(n), m, 2)->HasInternals(), FindTeamKind(n)->priority_layer) << n;
  }
  EXPECT_EQ(FindTeamKind("bogus"), nullptr);
}

TEST(TeamSpecTest, TeamsThatKnowWeightsAreNotBuiltHere) {
  const model::Model m = MakeModel(1, 1, 0, 0);
  ASSERT_NE(FindTeamKind("oracle"), nullptr);
  EXPECT_TRUE(FindTeamKind("oracle")->knows_weights);
  EXPECT_NO_THROW(ValidateTeamSpec(Spec("oracle")));
  EXPECT_THAT([&] { MakeTeam(Spec("oracle"), m, 1); },
              ThrowsMessage<std::invalid_argument>(
                  HasSubstr("team 'oracle' knows the true weights and is built by the optimality audit")));
  for (const TeamKind& k : TeamKinds()) {
    if (k.name != "oracle") {
      EXPECT_FALSE(k.knows_weights) << k.name;
    }
  }
}

TEST(TeamSpecTest, UnknownNameIsRejectedListingTheKnownOnes) {
  const model::Model m = MakeModel(1, 1, 0, 0);
  EXPECT_THAT([&] { MakeTeam(Spec("bogus"), m, 1); },
              ThrowsMessage<std::invalid_argument>(HasSubstr(
                  "team 'bogus': unknown team (known: greedy, oracle, prioritized, learned, random)")));
  EXPECT_THAT([&] { ValidateTeamSpec(Spec("")); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("team '': unknown team")));
}

TEST(TeamSpecTest, KPhiMustLieInTheOpenUnitInterval) {
  for (double bad : {0.0, 1.0, 1.5, -0.1, std::numeric_limits<double>::quiet_NaN(),
                     std::numeric_limits<double>::infinity()}) {
    TeamSpec s = Spec("prioritized");
    s.priority.k_phi = bad;
    EXPECT_THAT([&] { ValidateTeamSpec(s); },
                ThrowsMessage<std::invalid_argument>(HasSubstr("must lie in (0, 1)")))
        << bad;
  }
  TeamSpec s = Spec("prioritized");
  s.priority.k_phi = 1.5;
  EXPECT_THAT([&] { ValidateTeamSpec(s); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("k_phi = 1.5:")));
  // Checked for every team: a bad flag is an error whichever team it is given with.
  s.name = "greedy";
  EXPECT_THROW(ValidateTeamSpec(s), std::invalid_argument);
  s.priority.k_phi = 0.5;
  EXPECT_NO_THROW(ValidateTeamSpec(s));
  const model::Model m = MakeModel(1, 1, 0, 0);
  s.priority.k_phi = 0.0;
  EXPECT_THROW(MakeTeam(s, m, 1), std::invalid_argument);  // MakeTeam validates too
}

TEST(TeamSpecTest, ScriptedTeamsTakeNoPolicyFile) {
  TeamSpec s = Spec("greedy");
  s.policy_file = "policy.pt";
  EXPECT_THAT([&] { ValidateTeamSpec(s); },
              ThrowsMessage<std::invalid_argument>(
                  HasSubstr("team 'greedy' is scripted and takes no policy file (got 'policy.pt')")));
}

TEST(TeamSpecTest, DescribeNamesThePrioritySettingsOfTeamsThatHaveThem) {
  TeamSpec s = Spec("prioritized");
  s.priority.variant = PriorityVariant::kPaper;
  s.priority.k_phi = 0.25;
  s.priority.communication = false;
  EXPECT_EQ(Describe(s), "prioritized (paper, k_phi 0.25, communication off)");
  EXPECT_EQ(Describe(Spec("greedy")), "greedy");
}

// The prioritized team built from a spec uses the spec's k_phi and communication: with
// communication off no robot's priorities see another's requests, so the runs differ.
TEST(TeamSpecTest, BuiltTeamUsesTheSpecsPrioritySettings) {
  const model::Model m = MakeModel(3, 2, 1, 0);
  auto run = [&](const TeamSpec& spec) {
    sim::BatchState s(m, {.num_envs = 2, .seed = 3});
    sim::ResetAll(m, s);
    auto team = MakeTeam(spec, m, 2);
    const int all[] = {0, 1};
    team->OnEpisodeStart(m, s, all);
    sim::Actions a(s);
    std::vector<double> phi;
    for (int t = 0; t < 60; ++t) {
      team->Act(m, s, a);
      sim::Step(m, s, a);
      policy::RobotInternals in;
      team->GetInternals(0, 0, in);
      phi.insert(phi.end(), in.priority.begin(), in.priority.end());
    }
    return phi;
  };
  TeamSpec base = Spec("prioritized");
  TeamSpec slow = base;
  slow.priority.k_phi = 0.01;
  EXPECT_NE(run(base), run(slow));
  EXPECT_EQ(run(base), run(base));
}

}  // namespace
}  // namespace policy
