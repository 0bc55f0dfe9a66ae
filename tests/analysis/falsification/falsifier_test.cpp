// The falsifier end to end on the simulator (analysis/falsification/falsifier.h): the worst
// case replays exactly from its written scenario, both searches spend the budget, bad
// specification names are refused.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "analysis/falsification/falsifier.h"
#include "model/builtin_scenarios.h"
#include "model/spec_yaml.h"

namespace analysis::falsification {
namespace {

using ::testing::HasSubstr;
namespace spec = analysis::specifications;

policy::TeamSpec Team(const std::string& name) {
  policy::TeamSpec t;
  t.name = name;
  return t;
}

TEST(Falsifier, TheWorstCaseReplaysExactlyFromItsScenarioText) {
  const model::Model m = model::Compile(model::LoadScenario("eval_2L1M1H_3R"));
  const spec::SpecificationSet specs = spec::LoadSpecifications("default");
  FalsifyOptions o;
  o.spec = "robot_clearance";
  o.search.budget = 12;
  o.search.seed = 5;
  o.space.mass_perturbation = 0.2;
  int last = 0, total = 0;
  const FalsificationReport r =
      Falsify(m, Team("prioritized"), specs, o, {}, [&](int done, int all) { last = done; total = all; });
  EXPECT_EQ(last, 24);
  EXPECT_EQ(total, 24);
  ASSERT_TRUE(r.optimizer);
  EXPECT_EQ(r.optimizer->rollouts, 12);
  ASSERT_TRUE(r.random);
  EXPECT_EQ(r.random->rollouts, 12);
  EXPECT_EQ(r.worst_robustness, std::min(r.optimizer->best_value, r.random->best_value));
  EXPECT_EQ(r.replay_robustness, r.worst_robustness);
  ASSERT_TRUE(r.worst_case.initial);
  EXPECT_EQ(r.worst_case.name, "eval_2L1M1H_3R-worst");
  EXPECT_THAT(r.worst_case.description, HasSubstr("specification robot_clearance"));
  EXPECT_EQ(r.dimensions.size(), 23u + 3u);
  // The scenario a user gets, run as any scenario is run, gives the same number.
  const model::ScenarioSpec text =
      model::LoadSpecFromString(model::SaveSpecToString(r.worst_case), "worst.yaml");
  EXPECT_EQ(EpisodeRobustness(text, Team("prioritized"), specs, 0, 5, {}), r.worst_robustness);
  // The masses were searched too.
  EXPECT_NE(text.objects.light_mass_kg, m.spec.objects.light_mass_kg);
}

TEST(Falsifier, BestValuesAreTheMinimaOfTheRollouts) {
  const model::Model m = model::Compile(model::LoadScenario("eval_2L1M1H_3R"));
  const spec::SpecificationSet specs = spec::LoadSpecifications("default");
  FalsifyOptions o;
  o.spec = "robot_clearance";
  o.search.budget = 8;
  o.run_random = false;
  const FalsificationReport r = Falsify(m, Team("greedy"), specs, o, {});
  EXPECT_FALSE(r.random);
  ASSERT_TRUE(r.optimizer);
  ASSERT_EQ(r.optimizer->values.size(), 8u);
  EXPECT_EQ(r.optimizer->best_value,
            *std::min_element(r.optimizer->values.begin(), r.optimizer->values.end()));
  EXPECT_EQ(r.worst_method, "optimizer");
}

TEST(Falsifier, AFixedLayoutHasNothingToSearchAndOneRolloutSaysAll) {
  model::ScenarioSpec s = model::LoadScenario("eval_2L1M1H_3R");
  s.layout.random_ring_phase = false;
  s.layout.random_heading = false;
  s.layout.shuffle_classes = false;
  s.layout.robot_offset_max_m = 0;
  s.layout.object_offset_max_m = 0;
  const model::Model m = model::Compile(s);
  FalsifyOptions o;
  o.spec = "robot_clearance";
  o.search.budget = 5;
  const FalsificationReport r = Falsify(m, Team("greedy"), spec::LoadSpecifications("default"), o, {});
  EXPECT_TRUE(r.dimensions.empty());
  EXPECT_EQ(r.optimizer->rollouts, 1);
  EXPECT_EQ(r.random->rollouts, 1);
  EXPECT_EQ(r.replay_robustness, r.worst_robustness);
}

TEST(Falsifier, RefusesMassPerturbationsThatBreakTheScenario) {
  model::ScenarioSpec s = model::LoadScenario("eval_2L1M1H_3R");
  s.objects.heavy_mass_kg = 1e6;  // the largest mass a scenario may have
  const model::Model m = model::Compile(s);
  EXPECT_THAT([&] { SearchSpace(m, {.mass_perturbation = 0.5}); },
              ::testing::ThrowsMessage<std::invalid_argument>(
                  HasSubstr("mass perturbation 0.5: the masses scaled by 1.5 do not make a valid scenario")));
}

TEST(Falsifier, RefusesUnknownSpecificationsNamingTheValidOnes) {
  const model::Model m = model::Compile(model::LoadScenario("eval_2L1M1H_3R"));
  const spec::SpecificationSet specs = spec::LoadSpecifications("default");
  FalsifyOptions o;
  o.spec = "nope";
  EXPECT_THAT([&] { Falsify(m, Team("greedy"), specs, o, {}); },
              ::testing::ThrowsMessage<std::invalid_argument>(HasSubstr(
                  "no specification 'nope' in default_specs.yaml (it has: robot_clearance, "
                  "impact_speed, wall_clearance, non_target_contact)")));
  o.spec = "robot_clearance";
  o.run_optimizer = o.run_random = false;
  EXPECT_THAT([&] { Falsify(m, Team("greedy"), specs, o, {}); },
              ::testing::ThrowsMessage<std::invalid_argument>(HasSubstr("neither")));
  o = {};
  o.spec = "";
  EXPECT_THAT([&] { Falsify(m, Team("greedy"), specs, o, {}); },
              ::testing::ThrowsMessage<std::invalid_argument>(HasSubstr("choose one with --spec")));
}

}  // namespace
}  // namespace analysis::falsification
