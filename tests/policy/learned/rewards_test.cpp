// The rewards of the learned layers (policy/learned/rewards.h).

#include "policy/learned/rewards.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "sim/step.h"
#include "tests/common/model_fixtures.h"
#include "tests/policy/learned/obs_fixtures.h"

namespace policy {
namespace {

using ::testing::HasSubstr;
using tihdp_testing::MakeModel;
using tihdp_testing::MakeState;
using tihdp_testing::Obj;
using tihdp_testing::Pose;


// Rewards: r_l comes from the sim; these tests write it (and velocities) directly.
class RewardTest : public ::testing::Test {
 protected:
  void SetR(sim::BatchState& s, int l, float r) { s.reward_[s.R(0, l)] = r; }
  void SetV(sim::BatchState& s, int i, float vx, float vy) {
    s.rvx[s.R(0, i)] = vx;
    s.rvy[s.R(0, i)] = vy;
  }
  void SetObjectV(sim::BatchState& s, int l, float vx, float vy) {
    s.ovx[s.R(0, l)] = vx;
    s.ovy[s.R(0, l)] = vy;
  }
};

TEST_F(RewardTest, HigherIsTheSumOfObjectRewardsAfterARealPush) {
  const model::Model m = MakeModel(1, 2, 0, 0);
  // The robot touches object 0 from behind and pushes it toward its goal (+x).
  sim::BatchState s = MakeState(m, {{0, 0, 0}}, {{0.32, 0, 2, 0}, {-2, 2, -3, 3}});
  sim::Actions a(s);
  a.SetContinuous(0, 0, 0.2f, 0.0f);
  for (int t = 0; t < 5; ++t) sim::Step(m, s, a);
  ASSERT_GT(s.reward(0, 0), 0.01f);
  EXPECT_FLOAT_EQ(HigherReward(s, 0), s.reward(0, 0) + s.reward(0, 1));
  SetR(s, 0, 0.25f);
  SetR(s, 1, -0.5f);
  EXPECT_FLOAT_EQ(HigherReward(s, 0), -0.25f);
}

TEST_F(RewardTest, LowerTermsOneByOne) {
  const model::Model m = MakeModel(1, 3, 0, 0);
  const ObsConfig c{.approach_bonus = 1.0f};  // near_m = 0.4, the paper's weight of e_i
  // Robot at the origin; target 0 at (1, 0); object 1 at (0, 1.5) is the nearest other
  // object; object 2 at (-2, 0) is farther.
  sim::BatchState s = MakeState(m, {{0, 0, 0}}, {{1, 0, 3, 0}, {0, 1.5, 3, 3}, {-2, 0, -3, 3}});
  SetR(s, 0, 0.3f);
  SetR(s, 1, 0.0f);
  SetR(s, 2, -0.7f);
  // Still, 1 m away: e = 0; object 2's penalty does not count (not the nearest).
  EXPECT_FLOAT_EQ(LowerReward(s, c, 0, 0, 0), 0.3f);
  // Moving toward the target: e = 1.
  SetV(s, 0, 0.1f, 0.05f);
  EXPECT_FLOAT_EQ(LowerReward(s, c, 0, 0, 0), 1.3f);
  // Moving away or sideways: e = 0.
  SetV(s, 0, -0.1f, 0.0f);
  EXPECT_FLOAT_EQ(LowerReward(s, c, 0, 0, 0), 0.3f);
  SetV(s, 0, 0.0f, 0.2f);
  EXPECT_FLOAT_EQ(LowerReward(s, c, 0, 0, 0), 0.3f);
  // A positive reward of the nearest other object adds nothing; a negative one is a penalty.
  SetR(s, 1, 0.5f);
  EXPECT_FLOAT_EQ(LowerReward(s, c, 0, 0, 0), 0.3f);
  SetR(s, 1, -0.2f);
  EXPECT_FLOAT_EQ(LowerReward(s, c, 0, 0, 0), 0.3f - 0.2f);
  // Target 1: the nearest other object is now 0 (reward 0.3 > 0: no penalty); 1.5 m, sideways
  // motion toward it: e = 1.
  EXPECT_FLOAT_EQ(LowerReward(s, c, 0, 0, 1), -0.2f + 1.0f);
  // No target (every object delivered): the bonus e = 1, plus min(0, r_nearest) of the
  // nearest object (0, r = 0.3) -> 0; then negative.
  EXPECT_FLOAT_EQ(LowerReward(s, c, 0, 0, -1), 1.0f);
  SetR(s, 0, -0.4f);
  EXPECT_FLOAT_EQ(LowerReward(s, c, 0, 0, -1), 1.0f - 0.4f);
}

TEST_F(RewardTest, LowerBonusByDistance) {
  const model::Model m = MakeModel(1, 1, 0, 0);
  const ObsConfig c{.near_m = 0.4f, .approach_bonus = 1.0f};
  // Robot moving away from the target (e by velocity is 0); distance decides.
  sim::BatchState near = MakeState(m, {{0, 0, 0}}, {{0.35, 0, 3, 0}});
  SetV(near, 0, -0.1f, 0.0f);
  SetR(near, 0, 0.1f);
  EXPECT_FLOAT_EQ(LowerReward(near, c, 0, 0, 0), 1.1f);  // M == 1: no nearest-object term
  sim::BatchState far = MakeState(m, {{0, 0, 0}}, {{0.45, 0, 3, 0}});
  SetV(far, 0, -0.1f, 0.0f);
  SetR(far, 0, 0.1f);
  EXPECT_FLOAT_EQ(LowerReward(far, c, 0, 0, 0), 0.1f);
  EXPECT_FLOAT_EQ(LowerReward(far, {.near_m = 0.5f, .approach_bonus = 1.0f}, 0, 0, 0), 1.1f);
  // No target: the bonus whatever the distance, and M == 1 leaves min(0, r_nearest) of
  // object 0.
  SetR(near, 0, -0.3f);
  EXPECT_FLOAT_EQ(LowerReward(near, c, 0, 0, -1), 1.0f - 0.3f);
  EXPECT_FLOAT_EQ(LowerReward(far, c, 0, 0, -1), 1.0f + 0.0f);  // far: r = 0.1 > 0, no term
  EXPECT_FLOAT_EQ(LowerReward(near, c, 0, 0, 0), 0.7f);
  // The shipped weight of the bonus (ObsConfig::approach_bonus = 0.1) scales e_i only.
  EXPECT_FLOAT_EQ(LowerReward(near, ObsConfig{}, 0, 0, 0), -0.3f + 0.1f);
  EXPECT_FLOAT_EQ(LowerReward(near, {.approach_bonus = 0.0f}, 0, 0, 0), -0.3f);
}

// The delivery bonus pays once per object and episode: the simulator's delivered flag is the
// distance test of the step, so an object pushed out of its goal and back is "delivered"
// again; FirstDeliveries latches the first time.
TEST_F(RewardTest, FirstDeliveriesMarksOnlyTheFirstEntryIntoTheGoal) {
  const model::Model m = MakeModel(1, 2, 0, 0);
  // Object 0 starts 5 cm from its goal: inside, so it never pays. Object 1 starts outside.
  sim::BatchState s = MakeState(m, {{-2, -2, 0}}, {{1, 0, 1.05, 0}, {2, 2, 2.5, 2}});
  FirstDeliveries d(1, 2);
  d.Reset(s, 0);
  auto place = [&](int l, float x, float y) {
    s.ox[s.R(0, l)] = x;
    s.oy[s.R(0, l)] = y;
  };
  sim::Actions a(s);
  a.Clear();
  sim::Step(m, s, a);
  d.Update(s, 0);
  EXPECT_FALSE(d.first(0, 0));  // inside from the start
  EXPECT_FALSE(d.first(0, 1));
  place(1, 2.45f, 2.0f);  // into its goal
  sim::Step(m, s, a);
  ASSERT_TRUE(s.delivered(0, 1));
  d.Update(s, 0);
  EXPECT_TRUE(d.first(0, 1));
  sim::Step(m, s, a);
  d.Update(s, 0);
  EXPECT_FALSE(d.first(0, 1));  // still inside: paid already
  place(1, 2.0f, 2.0f);         // out ...
  sim::Step(m, s, a);
  d.Update(s, 0);
  ASSERT_FALSE(s.delivered(0, 1));
  place(1, 2.45f, 2.0f);        // ... and back in: no second bonus
  sim::Step(m, s, a);
  d.Update(s, 0);
  ASSERT_TRUE(s.delivered(0, 1));
  EXPECT_FALSE(d.first(0, 1));
  // A new episode pays again.
  place(1, 2.0f, 2.0f);
  sim::Step(m, s, a);
  d.Reset(s, 0);
  place(1, 2.45f, 2.0f);
  sim::Step(m, s, a);
  d.Update(s, 0);
  EXPECT_TRUE(d.first(0, 1));
  EXPECT_THROW(d.Update(s, 1), std::invalid_argument);
  EXPECT_THROW(FirstDeliveries(1, 0), std::invalid_argument);
  EXPECT_THROW(FirstDeliveries(1, 3).Update(s, 0), std::invalid_argument);  // 2 objects here
}

// The push point of target 0 at (1, 0) with its goal at (3, 0) lies at (1 - contact, 0),
// contact = r_robot + r_object; the distance to it is the potential of the shaping term.
TEST_F(RewardTest, PushPointDistanceIsMeasuredBehindTheTargetOnItsGoalLine) {
  const model::Model m = MakeModel(1, 2, 0, 0);
  const float contact = m.robot_radius_m + m.object_radius_m;
  const float bx = 1.0f - contact;
  const sim::BatchState s = MakeState(m, {{bx, -1, 0}}, {{1, 0, 3, 0}, {-2, 2, -3, 3}});
  EXPECT_FLOAT_EQ(PushPointDistance(m, s, 0, 0, 0), 1.0f);
  // The goal decides the side: goal at (-3, 0) puts the push point at (1 + contact, 0).
  const sim::BatchState t = MakeState(m, {{bx, -1, 0}}, {{1, 0, -3, 0}, {-2, 2, -3, 3}});
  EXPECT_FLOAT_EQ(PushPointDistance(m, t, 0, 0, 0), std::hypot(2.0f * contact, 1.0f));
  const sim::BatchState on = MakeState(m, {{bx, 0, 0}}, {{1, 0, 3, 0}, {-2, 2, -3, 3}});
  EXPECT_NEAR(PushPointDistance(m, on, 0, 0, 0), 0.0f, 1e-6f);
  // The task done (0): no target, a delivered target.
  EXPECT_EQ(PushPointDistance(m, s, 0, 0, -1), 0.0f);
  sim::BatchState done = MakeState(m, {{bx, -1, 0}}, {{1, 0, 1.05, 0}, {-2, 2, -3, 3}});
  sim::Actions a(done);
  a.Clear();
  sim::Step(m, done, a);
  ASSERT_TRUE(done.delivered(0, 0));
  EXPECT_EQ(PushPointDistance(m, done, 0, 0, 0), 0.0f);
  EXPECT_THROW(PushPointDistance(m, s, 0, 0, 2), std::invalid_argument);
  EXPECT_THROW(PushPointDistance(m, s, 0, 1, 0), std::invalid_argument);
}

// The discounted sum of F over a path of push-point distances d_0..d_n.
float DiscountedShaping(const ObsConfig& c, const std::vector<float>& d, float gamma) {
  float sum = 0, discount = 1;
  for (std::size_t t = 0; t + 1 < d.size(); ++t) {
    sum += discount * PushShaping(c, d[t], d[t + 1], 0.1f, gamma);
    discount *= gamma;
  }
  return sum;
}

// F = w_s (d_before - gamma d_after) / dt = gamma Phi' - Phi with Phi = -w_s d / dt.
TEST_F(RewardTest, PushShapingIsADiscountedPotentialDifference) {
  const ObsConfig c{.push_shaping = 2.0f};
  EXPECT_NEAR(PushShaping(c, 1.0f, 0.98f, 0.1f, 1.0f), 2.0f * 0.02f / 0.1f, 1e-5f);
  EXPECT_NEAR(PushShaping(c, 0.98f, 1.0f, 0.1f, 1.0f), -2.0f * 0.02f / 0.1f, 1e-5f);
  EXPECT_NEAR(PushShaping(c, 1.0f, 0.98f, 0.1f, 0.9f), 2.0f * (1.0f - 0.9f * 0.98f) / 0.1f, 1e-5f);
  EXPECT_EQ(PushShaping({.push_shaping = 0.0f}, 1.0f, 0.5f, 0.1f, 0.99f), 0.0f);
  // A loop earns nothing undiscounted.
  EXPECT_NEAR(DiscountedShaping(c, {0.5f, 0.98f, 0.7f, 0.5f}, 1.0f), 0.0f, 1e-5f);
  // Discounted, the sum is gamma^n Phi_n - Phi_0: paths with the same ends and length earn the
  // same, whatever lies between.
  const float g = 0.99f;
  const float ends = (2.0f / 0.1f) * (0.4f - g * g * g * g * 0.1f);
  EXPECT_NEAR(DiscountedShaping(c, {0.4f, 0.3f, 0.2f, 0.1f, 0.1f}, g), ends, 1e-4f);
  EXPECT_NEAR(DiscountedShaping(c, {0.4f, 2.0f, 1.0f, 0.0f, 0.1f}, g), ends, 1e-4f);
}

TEST_F(RewardTest, PushShapingRejectsADiscountOrStepThatIsNoneAndNamesIt) {
  const ObsConfig c{.push_shaping = 2.0f};
  for (float gamma : {-0.1f, 1.5f, std::numeric_limits<float>::quiet_NaN()}) {
    try {
      PushShaping(c, 1.0f, 0.9f, 0.1f, gamma);
      ADD_FAILURE() << "gamma " << gamma << " accepted";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("gamma"), std::string::npos) << e.what();
    }
  }
  for (float dt : {0.0f, -0.1f, std::numeric_limits<float>::infinity()}) {
    EXPECT_THROW(PushShaping(c, 1.0f, 0.9f, dt, 0.99f), std::invalid_argument) << dt;
  }
  EXPECT_NO_THROW(PushShaping(c, 1.0f, 0.9f, 0.1f, 0.0f));
  EXPECT_NO_THROW(PushShaping(c, 1.0f, 0.9f, 0.1f, 1.0f));
}

// The regression of the gamma = 1 version: standing at the push point of an object that is
// never delivered (d stays 0) must not earn more than delivering it, switching to a target
// 2 m away (d jumps) and approaching that one to the same end point. Both earn the same.
TEST_F(RewardTest, DeliveringAndSwitchingTargetEarnsWhatParkingEarns) {
  const ObsConfig c{.push_shaping = 1.0f};
  const float g = 0.99f;
  std::vector<float> park(41, 0.0f), deliver = {0.0f, 0.0f};
  for (int k = 0; k <= 38; ++k) deliver.push_back(2.0f - 2.0f * static_cast<float>(k) / 38.0f);
  ASSERT_EQ(park.size(), deliver.size());
  EXPECT_NEAR(DiscountedShaping(c, deliver, g), DiscountedShaping(c, park, g), 1e-3f);
}

// The one place r_lo is composed: the delivery bonus is added exactly when the robot's target
// was delivered for the first time in this step.
TEST_F(RewardTest, LowerStepRewardAddsTheDeliveryBonusOnlyOnAFirstDelivery) {
  const model::Model m = MakeModel(1, 1, 0, 0);
  sim::BatchState s = MakeState(m, {{0, 0, 0}}, {{1.0, 0, 3.0, 0}});
  SetR(s, 0, 0.2f);
  ObsConfig c;
  c.delivery_bonus = 5.0f;
  EXPECT_FLOAT_EQ(LowerStepReward(s, c, 0, 0, 0, false), LowerReward(s, c, 0, 0, 0));
  EXPECT_FLOAT_EQ(LowerStepReward(s, c, 0, 0, 0, true), LowerReward(s, c, 0, 0, 0) + 5.0f);
  c.delivery_bonus = 0.0f;
  EXPECT_FLOAT_EQ(LowerStepReward(s, c, 0, 0, 0, true), LowerReward(s, c, 0, 0, 0));
}

}  // namespace
}  // namespace policy
