#include <gtest/gtest.h>
#include <gmock/gmock.h>

#include <cmath>
#include <limits>

#include "sim/layout.h"
#include "sim/tolerances.h"
#include "sim/step.h"
#include "tests/sim/sim_fixtures.h"

namespace sim {
namespace {

using ::testing::HasSubstr;
using model::WeightClass;

TEST(ActionsTest, DiscreteActionsFollowThePaperCommandSpace) {
  const model::Model m = testing::MakeModel(1, 1, 0, 0);
  EXPECT_EQ(DiscreteCommand(m, 0).v_mps, 0.0f);
  EXPECT_EQ(DiscreteCommand(m, 0).omega_radps, 0.0f);
  EXPECT_EQ(DiscreteCommand(m, 3).v_mps, m.max_speed_mps);         // forward
  EXPECT_EQ(DiscreteCommand(m, 6).v_mps, -m.max_speed_mps);        // backward
  EXPECT_EQ(DiscreteCommand(m, 1).omega_radps, m.max_yaw_rate_radps);   // left
  EXPECT_EQ(DiscreteCommand(m, 2).omega_radps, -m.max_yaw_rate_radps);  // right
  // Forward + left saturates the outer wheel: both scaled so the wheel runs at top speed.
  const Command c = ApplyLimits(m, DiscreteCommand(m, 4));
  EXPECT_NEAR(c.v_mps + m.half_track_m * c.omega_radps, m.max_speed_mps, 1e-6);
  EXPECT_NEAR(c.omega_radps / c.v_mps, m.max_yaw_rate_radps / m.max_speed_mps, 1e-4);
}

TEST(StepTest, RejectsNonFiniteCommandsNamingEnvAndRobot) {
  const model::Model m = testing::MakeModel(2, 1, 0, 0);
  BatchState s(m, {.num_envs = 3, .seed = 1});
  ResetAll(m, s);
  Actions a(s);
  a.SetContinuous(2, 1, std::numeric_limits<float>::quiet_NaN(), 0);
  try {
    Step(m, s, a);
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("env 2 robot 1"));
    EXPECT_THAT(e.what(), HasSubstr("not finite"));
  }
  EXPECT_THROW(a.SetDiscrete(0, 0, 9), std::invalid_argument);
}

TEST(StepTest, RequiresResetAndMatchingModel) {
  const model::Model m = testing::MakeModel(2, 1, 0, 0);
  BatchState s(m, {.num_envs = 2, .seed = 1});
  Actions a(s);
  EXPECT_THROW(Step(m, s, a), std::logic_error);
  const model::Model other = testing::MakeModel(2, 2, 0, 0);
  EXPECT_THROW(ResetAll(other, s), std::logic_error);
  EXPECT_THROW(BatchState(m, {.num_envs = 0}), std::invalid_argument);
}

TEST(StepTest, EpisodeEndsAfterEpisodeStepsAndAutoResets) {
  const model::Model m = testing::MakeModel(2, 1, 0, 0, /*episode_steps=*/5);
  BatchState s(m, {.num_envs = 2, .seed = 1});
  ResetAll(m, s);
  Actions a(s);
  for (int k = 1; k <= 4; ++k) {
    Step(m, s, a);
    EXPECT_EQ(s.step_in_episode(0), k);
    EXPECT_FALSE(s.done(0));
  }
  const std::uint64_t first = s.episode_seed(0);
  Step(m, s, a);
  EXPECT_TRUE(s.done(0));
  EXPECT_EQ(s.step_in_episode(0), 0);
  EXPECT_EQ(s.episode_index(0), 1);
  EXPECT_NE(s.episode_seed(0), first);
  Step(m, s, a);
  EXPECT_FALSE(s.done(0));
  // Without auto-reset the terminal state stays and stepping on is an error.
  BatchState t(m, {.num_envs = 1, .seed = 1});
  ResetAll(m, t);
  for (int k = 0; k < 5; ++k) Step(m, t, a.num_robots == 2 ? Actions(t) : a, nullptr, {false});
  EXPECT_TRUE(t.done(0));
  EXPECT_EQ(t.step_in_episode(0), 5);
  EXPECT_THROW(Step(m, t, Actions(t), nullptr, {false}), std::logic_error);
  ResetDone(m, t);
  EXPECT_EQ(t.step_in_episode(0), 0);
}

TEST(TaskLayerTest, DeliveryFollowsGeometryAndObjectsCanBeUndelivered) {
  const model::Model m = testing::MakeModel(1, 1, 0, 0);
  BatchState s(m, {.num_envs = 1, .seed = 1});
  const double c = m.robot_radius_m + m.object_radius_m + 0.005;
  // Object 5 cm short of its goal (D = 0.1 m): delivered from the start.
  SetConfiguration(m, s, 0, testing::MakeConfig(m, {{-c, 0, 0}}, {{0, 0, 0.05, 0}},
                                                {WeightClass::kLight}));
  EXPECT_TRUE(s.delivered(0, 0));
  // Push it through and past the goal: delivered while within D, then undelivered again.
  bool was_delivered_late = false;
  for (int k = 0; k < 20; ++k) {
    testing::Drive(m, s, 1, m.max_speed_mps, 0);
    const double d = std::hypot(s.object_x(0, 0) - 0.05, s.object_y(0, 0));
    EXPECT_EQ(s.delivered(0, 0), d <= m.goal_radius_m) << "step " << k << " d=" << d;
    if (k > 3 && s.delivered(0, 0)) was_delivered_late = true;
  }
  EXPECT_FALSE(s.delivered(0, 0));
  (void)was_delivered_late;
}

TEST(TaskLayerTest, RewardIsVelocityTowardTheGoal) {
  const model::Model m = testing::MakeModel(1, 1, 0, 0);
  BatchState s(m, {.num_envs = 1, .seed = 1});
  SetConfiguration(m, s, 0, testing::MakeConfig(m, {{-3, -3, 0}}, {{0, 0, 0, 2}},
                                                {WeightClass::kLight}));
  s.ovx[s.R(0, 0)] = 0.3f;  // sliding sideways relative to the goal (+y)
  s.ovy[s.R(0, 0)] = 0.4f;
  testing::Drive(m, s, 1, 0, 0);
  const double dx = 0 - s.object_x(0, 0), dy = 2 - s.object_y(0, 0);
  const double expected = (s.object_vx(0, 0) * dx + s.object_vy(0, 0) * dy) / std::hypot(dx, dy);
  EXPECT_NEAR(s.reward(0, 0), expected, 1e-6);
  EXPECT_GT(s.reward(0, 0), 0.0);
}

TEST(SetConfigurationTest, RejectsBadSizesAndNonFiniteValues) {
  const model::Model m = testing::MakeModel(2, 1, 0, 0);
  BatchState s(m, {.num_envs = 1, .seed = 1});
  Configuration c = testing::MakeConfig(m, {{0, 0, 0}}, {{1, 1}}, {WeightClass::kLight});
  try {
    SetConfiguration(m, s, 0, c);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("robot_x has 1 entries, the model has 2"));
  }
  c = testing::MakeConfig(m, {{0, 0, 0}, {0.5, 0, std::nan("")}}, {{1, 1}},
                          {WeightClass::kLight});
  try {
    SetConfiguration(m, s, 0, c);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("robot_theta[1] is not finite"));
  }
}

TEST(LayoutTest, FollowsThePaperRingsWithoutOverlap) {
  const model::Model m = testing::MakeModel(4, 3, 2, 1);
  Pcg32 rng(42);
  int fallbacks = 0;
  for (int k = 0; k < 500; ++k) {
    bool fb = false;
    const Configuration c = SampleLayout(m, rng, &fb);
    fallbacks += fb;
    for (int i = 0; i < 4; ++i) {
      const double r = std::hypot(c.robot_x[i], c.robot_y[i]);
      EXPECT_LE(std::abs(r - 1.0), 0.5 + 1e-9);
    }
    std::vector<int> count(3, 0);
    for (int l = 0; l < 6; ++l) {
      const double r = std::hypot(c.object_x[l], c.object_y[l]);
      EXPECT_LE(std::abs(r - 2.0), 0.3 + 1e-9);
      EXPECT_NEAR(std::hypot(c.goal_x[l], c.goal_y[l]), 3.0, 1e-9);
      count[static_cast<int>(c.classes[l])]++;
    }
    EXPECT_EQ(count, (std::vector<int>{3, 2, 1}));
    std::vector<std::array<double, 3>> all;
    for (int i = 0; i < 4; ++i) all.push_back({c.robot_x[i], c.robot_y[i], m.robot_radius_m});
    for (int l = 0; l < 6; ++l) all.push_back({c.object_x[l], c.object_y[l], m.object_radius_m});
    for (std::size_t a = 0; a < all.size(); ++a) {
      for (std::size_t b = a + 1; b < all.size(); ++b) {
        EXPECT_GT(std::hypot(all[a][0] - all[b][0], all[a][1] - all[b][1]),
                  all[a][2] + all[b][2]);
      }
    }
  }
  EXPECT_LT(fallbacks, 5);
}

// A fresh layout breaks no safety specification before anyone moves: 8 robots on the 1 m ring
// (0.77 m apart, offsets up to 0.5 m) start at least the robot_clearance spec's 5 cm apart.
// It failed before the layout kept that clearance (1 cm only): the held-out 8-robot scenario
// had robot_clearance violations at t = 0 under every team.
TEST(LayoutTest, RobotsStartAtLeastTheSafetyClearanceApart) {
  const model::Model m = testing::MakeModel(8, 3, 2, 1);
  Pcg32 rng(7);
  double closest = std::numeric_limits<double>::infinity();
  for (int k = 0; k < 2000; ++k) {
    bool fb = false;
    const Configuration c = SampleLayout(m, rng, &fb);
    for (int i = 0; i < 8; ++i) {
      for (int j = i + 1; j < 8; ++j) {
        const double gap = std::hypot(c.robot_x[i] - c.robot_x[j], c.robot_y[i] - c.robot_y[j]) -
                           2 * m.robot_radius_m;
        closest = std::min(closest, gap);
      }
    }
  }
  EXPECT_GE(closest, kSafetyClearanceM);
  EXPECT_LT(closest, kSafetyClearanceM + 0.01);  // the bound is reached: it binds, 2000 draws
}

}  // namespace
}  // namespace sim
