#include "policy/learned/observations.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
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

constexpr double kPi = std::numbers::pi;
// cos(pi/2) is -4.4e-8 in float; positions up to a few metres times 0.5.
constexpr float kTol = 1e-6f;

void ExpectSlice(const std::vector<float>& row, int offset, const std::vector<float>& want,
                 const std::string& what) {
  ASSERT_LE(offset + want.size(), row.size()) << what;
  for (std::size_t q = 0; q < want.size(); ++q) {
    EXPECT_NEAR(row[offset + q], want[q], kTol) << what << " [" << q << "]";
  }
}

std::vector<float> Zeros(int n) { return std::vector<float>(n, 0.0f); }

TEST(ObsSizesTest, MatchTheLayouts) {
  const ObsConfig c;  // J = 2, K = 3
  EXPECT_EQ(HigherLocalObsSize(c), 2 + 5 * 2 + 7 * 3);
  EXPECT_EQ(HigherLocalObsSize({.j_robots = 4, .k_objects = 1}), 2 + 20 + 7);
  EXPECT_EQ(HigherGlobalObsSize(3, 2), 2 + 5 * 2 + 7 * 2);
  EXPECT_EQ(LowerObsSize(), 21);
  EXPECT_EQ(CriticStateSize(3, 2), 1 + 18 + 14);
}

TEST(ValidateObsConfigTest, AcceptsDefaultsAndBounds) {
  EXPECT_NO_THROW(ValidateObsConfig({}));
  EXPECT_NO_THROW(ValidateObsConfig({.j_robots = 1, .k_objects = 16}));
  EXPECT_NO_THROW(ValidateObsConfig({.j_robots = 16, .k_objects = 1}));
}

TEST(ValidateObsConfigTest, MessagesNameFieldAndValue) {
  auto message = [](const ObsConfig& c) {
    try {
      ValidateObsConfig(c);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("(no throw)");
  };
  EXPECT_EQ(message({.k_objects = 0}), "obs.k_objects = 0: must be in [1, 16]");
  EXPECT_EQ(message({.k_objects = 17}), "obs.k_objects = 17: must be in [1, 16]");
  EXPECT_EQ(message({.j_robots = 0}), "obs.j_robots = 0: must be in [1, 16]");
  EXPECT_EQ(message({.j_robots = 17}), "obs.j_robots = 17: must be in [1, 16]");
  EXPECT_EQ(message({.pos_scale = 0.0f}), "obs.pos_scale = 0: must be finite and > 0");
  EXPECT_EQ(message({.pos_scale = -0.5f}), "obs.pos_scale = -0.5: must be finite and > 0");
  EXPECT_EQ(message({.pos_scale = std::numeric_limits<float>::infinity()}),
            "obs.pos_scale = inf: must be finite and > 0");
  EXPECT_EQ(message({.near_m = std::numeric_limits<float>::quiet_NaN()}),
            "obs.near_m = nan: must be finite and > 0");
  EXPECT_EQ(message({.near_m = 0.0f}), "obs.near_m = 0: must be finite and > 0");
  EXPECT_EQ(message({.approach_bonus = -0.5f}), "obs.approach_bonus = -0.5: must be finite and >= 0");
  EXPECT_EQ(message({.push_shaping = -1.0f}), "obs.push_shaping = -1: must be finite and >= 0");
  EXPECT_EQ(message({.push_shaping = std::numeric_limits<float>::infinity()}),
            "obs.push_shaping = inf: must be finite and >= 0");
  EXPECT_EQ(message({.delivery_bonus = -2.0f}), "obs.delivery_bonus = -2: must be finite and >= 0");
}

TEST(HigherLocalObsTest, RotatesIntoTheRobotFrameAndScales) {
  const model::Model m = MakeModel(2, 1, 0, 0);
  // Robot 0 at (1, 0) facing +y; robot 1 at the origin; object at (1, 2), goal (3, 2).
  const sim::BatchState s = MakeState(m, {{1, 0, kPi / 2}, {0, 0, 0}}, {{1, 2, 3, 2}});
  const ObsConfig c{.j_robots = 1, .k_objects = 1};
  std::vector<float> row(HigherLocalObsSize(c), -9.0f);
  std::vector<int> ids(1, -9);
  BuildHigherLocalObs(m, s, c, 0, 0, row, ids);
  ExpectSlice(row, 0, {0, 0}, "own command (no step yet)");
  // Robot 1 is 1 m to robot 0's left: world offset (-1, 0) -> (0, 1) * 0.5.
  ExpectSlice(row, 2, {1, 0, 0.5f, 0, 0}, "robot slot");
  // Object world offset (0, 2) -> (2, 0) * 0.5; goal offset (2, 2) -> (2, -2) * 0.5.
  ExpectSlice(row, 7, {1, 1, 0, 1, -1, 0, 0}, "object slot");
  EXPECT_EQ(ids[0], 0);
}

TEST(HigherLocalObsTest, NearestFirstTiesByLowerIndex) {
  const model::Model m = MakeModel(1, 4, 0, 0);
  // Distances from the robot at the origin: 3, 1, 2, 1 (objects 1 and 3 tie).
  const sim::BatchState s = MakeState(
      m, {{0, 0, 0}}, {{3, 0, 3.5, 3.5}, {0, 1, 3.5, 3.5}, {-2, 0, 3.5, 3.5}, {0, -1, 3.5, 3.5}});
  {
    const ObsConfig c{.j_robots = 2, .k_objects = 3};
    std::vector<float> row(HigherLocalObsSize(c), -9.0f);
    std::vector<int> ids(3, -9);
    BuildHigherLocalObs(m, s, c, 0, 0, row, ids);
    EXPECT_THAT(ids, ::testing::ElementsAre(1, 3, 2));
    // No other robot: both robot slots are zeros.
    ExpectSlice(row, 2, Zeros(10), "robot slots (N = 1)");
    const int o = 2 + 10;
    EXPECT_NEAR(row[o + 2], 0.5f, kTol);        // object 1 at y = +1
    EXPECT_NEAR(row[o + 7 + 2], -0.5f, kTol);   // object 3 at y = -1
    EXPECT_NEAR(row[o + 14 + 1], -1.0f, kTol);  // object 2 at x = -2
  }
  {
    const ObsConfig c{.j_robots = 1, .k_objects = 2};
    std::vector<float> row(HigherLocalObsSize(c));
    std::vector<int> ids(2);
    BuildHigherLocalObs(m, s, c, 0, 0, row, ids);
    EXPECT_THAT(ids, ::testing::ElementsAre(1, 3));
  }
  {
    const ObsConfig c{.j_robots = 1, .k_objects = 1};
    std::vector<float> row(HigherLocalObsSize(c));
    std::vector<int> ids(1);
    BuildHigherLocalObs(m, s, c, 0, 0, row, ids);
    EXPECT_THAT(ids, ::testing::ElementsAre(1));
  }
}

TEST(HigherLocalObsTest, NearestRobotsFirstAndEmptySlotsZero) {
  const model::Model m = MakeModel(4, 1, 0, 0);
  // Robot 0 at the origin facing +x; others at distance 3 (robot 1), 1 (robot 2), 2 (robot 3).
  const sim::BatchState s =
      MakeState(m, {{0, 0, 0}, {3, 0, 0}, {0, 1, 0}, {-2, 0, 0}}, {{0, -2, 3, 3}});
  const ObsConfig c{.j_robots = 2, .k_objects = 1};
  std::vector<float> row(HigherLocalObsSize(c));
  std::vector<int> ids(1);
  BuildHigherLocalObs(m, s, c, 0, 0, row, ids);
  ExpectSlice(row, 2, {1, 0, 0.5f, 0, 0}, "nearest robot (2)");
  ExpectSlice(row, 7, {1, -1, 0, 0, 0}, "second robot (3)");

  // Robot 0 of a 2-robot team with J = 3: one real slot, two zero slots.
  const model::Model m2 = MakeModel(2, 1, 0, 0);
  const sim::BatchState s2 = MakeState(m2, {{0, 0, 0}, {1, 1, 0}}, {{0, -2, 3, 3}});
  const ObsConfig c3{.j_robots = 3, .k_objects = 1};
  std::vector<float> row3(HigherLocalObsSize(c3), -9.0f);
  std::vector<int> ids3(1);
  BuildHigherLocalObs(m2, s2, c3, 0, 0, row3, ids3);
  ExpectSlice(row3, 2, {1, 0.5f, 0.5f, 0, 0}, "only other robot");
  ExpectSlice(row3, 7, Zeros(10), "empty robot slots");
}

TEST(HigherLocalObsTest, DeliveredObjectsAreSkippedAndSlotsMasked) {
  const model::Model m = MakeModel(1, 3, 0, 0);
  // Object 0 sits on its goal (delivered) and is the nearest; objects 1, 2 remain.
  const sim::BatchState s =
      MakeState(m, {{0, 0, 0}}, {{0.5, 0, 0.5, 0}, {2, 0, 3, 3}, {1, 0, -3, 3}});
  ASSERT_TRUE(s.delivered(0, 0));
  ASSERT_FALSE(s.delivered(0, 1));
  const ObsConfig c{.j_robots = 1, .k_objects = 3};
  std::vector<float> row(HigherLocalObsSize(c), -9.0f);
  std::vector<int> ids(3, -9);
  BuildHigherLocalObs(m, s, c, 0, 0, row, ids);
  EXPECT_THAT(ids, ::testing::ElementsAre(2, 1, -1));
  const int o = 2 + 5;
  ExpectSlice(row, o, {1, 0.5f, 0, -1.5f, 1.5f, 0, 0}, "object 2");
  ExpectSlice(row, o + 7, {1, 1, 0, 1.5f, 1.5f, 0, 0}, "object 1");
  ExpectSlice(row, o + 14, Zeros(7), "empty object slot");
}

TEST(HigherLocalObsTest, OwnCommandAndVelocitiesAfterAStep) {
  const model::Model m = MakeModel(2, 1, 0, 0);
  // Robot 0 at the origin facing +y stands still; robot 1 drives along +x.
  sim::BatchState s = MakeState(m, {{0, 0, kPi / 2}, {1.5, 0, 0}}, {{-2, -2, -3, -3}});
  sim::Actions a(s);
  a.SetContinuous(0, 0, 0.0f, 0.91f);
  a.SetContinuous(0, 1, 0.2f, 0.0f);
  sim::Step(m, s, a);
  const float vx1 = s.robot_vx(0, 1);
  ASSERT_GT(vx1, 0.05f);
  ASSERT_NEAR(s.applied_omega(0, 0), 0.91f, 1e-6f);
  const ObsConfig c{.j_robots = 1, .k_objects = 1};
  std::vector<float> row(HigherLocalObsSize(c));
  std::vector<int> ids(1);
  // Robot 0 (after turning a little): its own command is [0, 0.91 / 1.82].
  BuildHigherLocalObs(m, s, c, 0, 0, row, ids);
  EXPECT_NEAR(row[0], 0.0f, kTol);
  EXPECT_NEAR(row[1], 0.5f, 1e-6f);
  // Robot 1's velocity, world +x, seen from a robot facing about +y: about (0, -vx1) / vmax.
  EXPECT_NEAR(row[2 + 3], 0.0f, 0.1f * vx1 / m.max_speed_mps);
  EXPECT_NEAR(row[2 + 4], -vx1 / m.max_speed_mps, 0.01f);
  // Robot 1 itself: its command [0.2 / 0.26, 0].
  BuildHigherLocalObs(m, s, c, 0, 1, row, ids);
  EXPECT_NEAR(row[0], s.applied_v(0, 1) / m.max_speed_mps, kTol);
  EXPECT_GT(row[0], 0.5f);
  EXPECT_NEAR(row[1], 0.0f, kTol);
}

TEST(HigherLocalObsTest, RejectsWrongSizes) {
  const model::Model m = MakeModel(1, 1, 0, 0);
  const sim::BatchState s = MakeState(m, {{0, 0, 0}}, {{1, 0, 3, 3}});
  const ObsConfig c;
  std::vector<float> row(HigherLocalObsSize(c) - 1);
  std::vector<int> ids(c.k_objects);
  try {
    BuildHigherLocalObs(m, s, c, 0, 0, row, ids);
    FAIL() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("row has size 32, expected 33"));
  }
  std::vector<float> ok(HigherLocalObsSize(c));
  EXPECT_THROW(BuildHigherLocalObs(m, s, c, 0, 1, ok, ids), std::invalid_argument);
  EXPECT_THROW(BuildHigherLocalObs(m, s, c, 1, 0, ok, ids), std::invalid_argument);
  const ObsConfig big{.k_objects = 17};
  std::vector<float> rb(HigherLocalObsSize(big));
  std::vector<int> ib(17);
  EXPECT_THROW(BuildHigherLocalObs(m, s, big, 0, 0, rb, ib), std::invalid_argument);
}

TEST(HigherGlobalObsTest, EveryRobotAndObjectInIndexOrder) {
  const model::Model m = MakeModel(3, 2, 0, 0);
  // Robot 1 observes: robots 0 and 2 in index order; object 1 is delivered but keeps its slot.
  const sim::BatchState s = MakeState(m, {{3, 0, 0}, {0, 0, kPi}, {1, 0, 0}},
                                      {{0, 2, 2, 2}, {-1, -1, -1, -1}});
  ASSERT_TRUE(s.delivered(0, 1));
  std::vector<float> row(HigherGlobalObsSize(3, 2), -9.0f);
  BuildHigherGlobalObs(m, s, {}, 0, 1, row);
  // Facing -x: world (dx, dy) -> (-dx, -dy).
  ExpectSlice(row, 0, {0, 0}, "own");
  ExpectSlice(row, 2, {1, -1.5f, 0, 0, 0}, "robot 0");
  ExpectSlice(row, 7, {1, -0.5f, 0, 0, 0}, "robot 2");
  ExpectSlice(row, 12, {1, 0, -1, -1, -1, 0, 0}, "object 0");
  ExpectSlice(row, 19, {0, 0.5f, 0.5f, 0.5f, 0.5f, 0, 0}, "object 1 (delivered)");
}

TEST(LowerObsTest, TargetNearestRobotAndNearestOtherObject) {
  const model::Model m = MakeModel(3, 3, 0, 0);
  // Robot 0 at the origin facing +x. Nearest other robot: 2. Target 1 is the nearest object;
  // the nearest other object is 2 (object 0 is farther).
  const sim::BatchState s = MakeState(m, {{0, 0, 0}, {0, 3, 0}, {-1, 0, 0}},
                                      {{3, 0, 3, 3}, {1, 0, 1, 2}, {0, -2, 2, -2}});
  std::vector<float> row(LowerObsSize(), -9.0f);
  BuildLowerObs(m, s, {}, 0, 0, 1, row);
  ExpectSlice(row, 0, {0, 0}, "own");
  ExpectSlice(row, 2, {1, -0.5f, 0, 0, 0}, "nearest robot (2)");
  ExpectSlice(row, 7, {1, 0.5f, 0, 0.5f, 1, 0, 0}, "target (1)");
  ExpectSlice(row, 14, {1, 0, -1, 0, 0, 0, 0}, "nearest other object (2), no goal");

  // Target 2: the nearest other object is now 1.
  BuildLowerObs(m, s, {}, 0, 0, 2, row);
  ExpectSlice(row, 7, {1, 0, -1, 1, -1, 0, 0}, "target (2)");
  ExpectSlice(row, 14, {1, 0.5f, 0, 0, 0, 0, 0}, "nearest other object (1)");

  // No target: zeros; the nearest object overall (1) fills the last slot.
  BuildLowerObs(m, s, {}, 0, 0, -1, row);
  ExpectSlice(row, 7, Zeros(7), "no target");
  ExpectSlice(row, 14, {1, 0.5f, 0, 0, 0, 0, 0}, "nearest object (1)");
}

TEST(LowerObsTest, NoOtherRobotOrObject) {
  const model::Model m = MakeModel(1, 1, 0, 0);
  const sim::BatchState s = MakeState(m, {{0, 0, kPi / 2}}, {{0, 1, 1, 1}});
  std::vector<float> row(LowerObsSize(), -9.0f);
  BuildLowerObs(m, s, {}, 0, 0, 0, row);
  ExpectSlice(row, 2, Zeros(5), "no other robot");
  ExpectSlice(row, 7, {1, 0.5f, 0, 0.5f, -0.5f, 0, 0}, "target");
  ExpectSlice(row, 14, Zeros(7), "no other object");
  EXPECT_THROW(BuildLowerObs(m, s, {}, 0, 0, 1, row), std::invalid_argument);
  EXPECT_THROW(BuildLowerObs(m, s, {}, 0, 0, -2, row), std::invalid_argument);
}

TEST(CriticStateTest, WorldFrameScaledWithClock) {
  const model::Model m = MakeModel(2, 2, 0, 0, /*episode_steps=*/200);
  sim::BatchState s =
      MakeState(m, {{1, 0, kPi / 2}, {-1, 0, 0}}, {{2, 2, 3, 3}, {-3, -3, -3, -3}});
  sim::Actions a(s);
  a.SetContinuous(0, 1, 0.2f, 0.0f);
  for (int t = 0; t < 5; ++t) sim::Step(m, s, a);
  ASSERT_EQ(s.step_in_episode(0), 5);
  std::vector<float> row(CriticStateSize(2, 2), -9.0f);
  const ObsConfig c{.pos_scale = 0.25f};
  BuildCriticState(m, s, c, 0, row);
  EXPECT_FLOAT_EQ(row[0], 5.0f / 200.0f);
  const float iv = 1.0f / m.max_speed_mps;
  ExpectSlice(row, 1, {0.25f, 0, 0, 1, 0, 0}, "robot 0 (still)");
  ASSERT_GT(s.robot_vx(0, 1), 0.05f);
  ExpectSlice(row, 7,
              {s.robot_x(0, 1) * 0.25f, s.robot_y(0, 1) * 0.25f, s.robot_cos(0, 1),
               s.robot_sin(0, 1), s.robot_vx(0, 1) * iv, s.robot_vy(0, 1) * iv},
              "robot 1 (moving)");
  EXPECT_GT(row[7], -0.25f);  // it moved forward (+x) from -1 m
  ExpectSlice(row, 13, {0.5f, 0.5f, 0.75f, 0.75f, 0, 0, 0}, "object 0");
  ExpectSlice(row, 20, {-0.75f, -0.75f, -0.75f, -0.75f, 0, 0, 1}, "object 1 (delivered)");
}

}  // namespace
}  // namespace policy
