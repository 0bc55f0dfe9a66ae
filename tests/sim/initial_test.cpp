// Scenarios with an explicit initial configuration (model::ScenarioSpec::initial): every
// episode, whatever its seed, starts from it; ToInitialSpec and InitialConfiguration invert
// each other.

#include <gtest/gtest.h>

#include "model/builtin_scenarios.h"
#include "model/model.h"
#include "sim/layout.h"
#include "sim/step.h"

namespace sim {
namespace {

model::ScenarioSpec WithInitial() {
  model::ScenarioSpec s = model::LoadScenario("eval_2L1M1H_3R");
  const model::Model m = model::Compile(s);
  Pcg32 rng(42);
  bool fallback = false;
  s.initial = ToInitialSpec(m, SampleLayout(m, rng, &fallback));
  s.initial->robots[0].x_m += 0.0123;  // not a layout the random draw makes from any seed
  return s;
}

TEST(InitialConfiguration, EveryEpisodeStartsThere) {
  const model::Model m = model::Compile(WithInitial());
  const Configuration want = InitialConfiguration(m);
  BatchState s(m, {.num_envs = 3, .seed = 7});
  ResetAll(m, s);
  for (int round = 0; round < 2; ++round) {
    for (int e = 0; e < 3; ++e) {
      const Configuration got = GetConfiguration(s, e);
      for (int i = 0; i < m.num_robots; ++i) {
        EXPECT_EQ(got.robot_x[i], static_cast<float>(want.robot_x[i])) << "env " << e;
        EXPECT_EQ(got.robot_y[i], static_cast<float>(want.robot_y[i]));
      }
      for (int l = 0; l < m.num_objects; ++l) {
        EXPECT_EQ(got.object_x[l], static_cast<float>(want.object_x[l]));
        EXPECT_EQ(got.goal_y[l], static_cast<float>(want.goal_y[l]));
        EXPECT_EQ(got.classes[l], want.classes[l]);
      }
    }
    ResetEnvWithSeed(m, s, 1, 999);  // a new seed does not move it
    ResetEnv(m, s, 2);
  }
  for (int e = 0; e < 3; ++e) EXPECT_EQ(s.layout_fallbacks(e), 0);
}

TEST(InitialConfiguration, RoundTripsThroughTheSpec) {
  const model::Model m = model::Compile(WithInitial());
  const Configuration c = InitialConfiguration(m);
  const model::InitialSpec back = ToInitialSpec(m, c);
  ASSERT_EQ(back.robots.size(), m.spec.initial->robots.size());
  for (std::size_t i = 0; i < back.robots.size(); ++i) {
    EXPECT_EQ(back.robots[i].x_m, m.spec.initial->robots[i].x_m);
    EXPECT_EQ(back.robots[i].theta_rad, m.spec.initial->robots[i].theta_rad);
  }
  for (std::size_t l = 0; l < back.objects.size(); ++l) {
    EXPECT_EQ(back.objects[l].weight_class, m.spec.initial->objects[l].weight_class);
    EXPECT_EQ(back.objects[l].goal_x_m, m.spec.initial->objects[l].goal_x_m);
  }
  Configuration wrong = c;
  wrong.robot_x.pop_back();
  EXPECT_THROW(ToInitialSpec(m, wrong), std::invalid_argument);
  EXPECT_THROW(InitialConfiguration(model::Compile(model::LoadScenario("train"))), std::logic_error);
}

}  // namespace
}  // namespace sim
