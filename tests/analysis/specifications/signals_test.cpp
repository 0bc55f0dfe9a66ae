#include "analysis/specifications/signals.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>

#include "model/builtin_scenarios.h"
#include "model/model.h"

namespace analysis::specifications {
namespace {

using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

double Get(const Sample& s, Signal k) { return s[static_cast<int>(k)]; }

class SignalsTest : public ::testing::Test {
 protected:
  SignalsTest() : m_(model::Compile(model::LoadScenario("eval_3L2M1H_4R"))) {
    info_.classes = {"light", "light", "light", "medium", "medium", "heavy"};
    info_.goal_x.assign(6, 0);
    info_.goal_y.assign(6, 0);
    // Everything far apart on a grid inside the arena, at rest.
    step_.t = 25;
    for (int i = 0; i < 4; ++i) step_.robots.push_back({.x = -1.5 + i * 1.0, .y = -1.5});
    for (int l = 0; l < 6; ++l) step_.objects.push_back({.x = -1.5 + (l % 3) * 1.5, .y = 0.5 + (l / 3) * 1.0});
  }
  model::Model m_;
  analysis::trace::EpisodeInfo info_;
  analysis::trace::StepRecord step_;
};

TEST_F(SignalsTest, ModelIsAsAssumed) {
  EXPECT_EQ(m_.num_robots, 4);
  EXPECT_EQ(m_.num_objects, 6);
  EXPECT_NEAR(m_.robot_radius_m, 0.16, 1e-6);
  EXPECT_NEAR(m_.object_radius_m, 0.15, 1e-6);
  EXPECT_TRUE(m_.class_transportable[0]);
  EXPECT_FALSE(m_.class_transportable[2]);  // heavy: more robots than the team has
}

TEST_F(SignalsTest, ClearancesAreExactDiscDistances) {
  step_.robots[1].x = step_.robots[0].x + 0.4;  // centre distance 0.4 -> clearance 0.4 - 0.32
  const Sample s = ComputeSignals(m_, info_, step_);
  const double rr = m_.robot_radius_m, ro = m_.object_radius_m;
  EXPECT_NEAR(Get(s, Signal::kRobotRobotClearance), 0.4 - 2 * rr, 1e-12);
  EXPECT_NEAR(Get(s, Signal::kObjectObjectClearance), 1.0 - 2 * ro, 1e-12);
  // Robots at y = -1.5, objects from y = 0.5: robot at x = -1.5 under object 0, 2 m apart.
  EXPECT_NEAR(Get(s, Signal::kRobotObjectClearance), 2.0 - rr - ro, 1e-12);
  // Closest to a wall: robot 0 at (-1.5, -1.5) or the objects at y = 1.5.
  const double H = m_.arena_half_extent_m;
  EXPECT_NEAR(Get(s, Signal::kWallClearance), std::min(H - 1.5 - rr, H - 1.5 - ro), 1e-12);
  EXPECT_DOUBLE_EQ(Get(s, Signal::kImpactSpeed), 0.0);
  EXPECT_DOUBLE_EQ(Get(s, Signal::kTime), 2.5);
}

TEST_F(SignalsTest, TheTargetIsExcludedFromRobotObjectClearance) {
  step_.robots[0].x = step_.objects[0].x;
  step_.robots[0].y = step_.objects[0].y - 0.30;  // overlapping object 0 by 0.01
  const double rr = m_.robot_radius_m, ro = m_.object_radius_m;
  EXPECT_NEAR(Get(ComputeSignals(m_, info_, step_), Signal::kRobotObjectClearance), 0.30 - rr - ro, 1e-12);
  step_.internals.resize(4);
  step_.internals[0].target = 0;
  EXPECT_NEAR(Get(ComputeSignals(m_, info_, step_), Signal::kRobotObjectClearance),
              1.3 - rr - ro, 1e-12);  // next: object 3, 1.3 m above
  step_.internals[0].target = 6;
  EXPECT_THAT([&] { ComputeSignals(m_, info_, step_); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("step 25: robot 0 has target 6, not in [-1, 6)")));
}

// With the episode's memory, a push that continues after the team re-allocated the robot stays
// out of the robot-object clearance until the two separate (gap above the contact band); a
// contact that begins with a non-target object counts from its first record.
TEST_F(SignalsTest, APushThatEndsIsExcludedUntilTheTwoSeparate) {
  const double rr = m_.robot_radius_m, ro = m_.object_radius_m;
  step_.internals.resize(4);
  step_.robots[0].x = step_.objects[0].x;
  auto clearance = [&](double gap, int target, EpisodeMemory* memory) {
    step_.robots[0].y = step_.objects[0].y - rr - ro - gap;
    step_.internals[0].target = target;
    return Get(ComputeSignals(m_, info_, step_, {}, memory), Signal::kRobotObjectClearance);
  };
  // The next target, object 5, is far; with object 0 out the closest is object 3, 1 m above it.
  const auto next = [](double gap) { return 1.0 + gap; };
  EpisodeMemory memory;
  EXPECT_NEAR(clearance(0.0, 0, &memory), next(0.0), 1e-9);      // pushing its target
  EXPECT_NEAR(clearance(0.0, 5, &memory), next(0.0), 1e-9);      // re-allocated, touching
  EXPECT_NEAR(clearance(0.005, 5, &memory), next(0.005), 1e-9);  // within the band: still out
  EXPECT_NEAR(clearance(0.02, 5, &memory), 0.02, 1e-9);          // separated: it counts again
  EXPECT_NEAR(clearance(0.0, 5, &memory), 0.0, 1e-9);            // touching it again is contact
  // Without memory (a single record) only the current target is out.
  EXPECT_NEAR(clearance(0.0, 5, nullptr), 0.0, 1e-9);
  // A record's target is the decision for the next step: the robot drove into object 0 during
  // the step while it was its target (at the previous record), so the contact is a push.
  EpisodeMemory step;
  EXPECT_NEAR(clearance(0.05, 0, &step), next(0.05), 1e-9);
  EXPECT_NEAR(clearance(0.0, 5, &step), next(0.0), 1e-9);
  // A contact that begins with a non-target object counts from its first record.
  EpisodeMemory fresh;
  EXPECT_NEAR(clearance(0.05, 5, &fresh), 0.05, 1e-9);
  EXPECT_NEAR(clearance(0.0, 5, &fresh), 0.0, 1e-9);
}

TEST_F(SignalsTest, ImpactSpeedIsTheRelativeSpeedOfPairsInContact) {
  step_.robots[1].x = step_.robots[0].x + 2 * m_.robot_radius_m + 0.005;  // within the 1 cm margin
  step_.robots[0].vx = 0.3;
  step_.robots[1].vx = -0.1;
  step_.robots[1].vy = 0.3;
  step_.robots[3].vx = 0.6;  // fast but alone
  const Sample s = ComputeSignals(m_, info_, step_);
  EXPECT_NEAR(Get(s, Signal::kImpactSpeed), 0.5, 1e-12);  // |(0.4, -0.3)|
  EXPECT_NEAR(Get(s, Signal::kMaxRobotSpeed), 0.6, 1e-12);
  step_.robots[1].x += 0.01;  // gap 0.015 > margin
  EXPECT_DOUBLE_EQ(Get(ComputeSignals(m_, info_, step_), Signal::kImpactSpeed), 0.0);
}

TEST_F(SignalsTest, DeliveredFractionCountsTransportableObjectsOnly) {
  step_.objects[0].delivered = true;
  step_.objects[3].delivered = true;
  step_.objects[5].delivered = true;  // heavy: does not count
  EXPECT_NEAR(Get(ComputeSignals(m_, info_, step_), Signal::kDeliveredFraction), 2.0 / 5.0, 1e-12);
  info_.classes[1] = "feather";
  EXPECT_THAT([&] { ComputeSignals(m_, info_, step_); },
              ThrowsMessage<std::invalid_argument>(
                  HasSubstr("object 1 has unknown weight class 'feather' (known: light, medium, heavy)")));
}

TEST_F(SignalsTest, SizesMustFitTheModel) {
  step_.robots.pop_back();
  EXPECT_THAT([&] { ComputeSignals(m_, info_, step_); },
              ThrowsMessage<std::invalid_argument>(
                  HasSubstr("step 25: 3 robots and 6 objects, the scenario has 4 and 6")));
}

TEST(SignalNamesTest, RoundTrip) {
  for (int k = 0; k < kNumSignals; ++k) {
    Signal s;
    ASSERT_TRUE(SignalByName(SignalName(static_cast<Signal>(k)), &s));
    EXPECT_EQ(static_cast<int>(s), k);
  }
  Signal s;
  EXPECT_FALSE(SignalByName("clearance", &s));
}

}  // namespace
}  // namespace analysis::specifications

namespace analysis::specifications {
namespace {

// A NaN position used to vanish inside min/max, so that a clearance specification passed on a
// broken rollout (review finding): now it is refused, naming the body, episode and step.
TEST(SignalsNonFiniteTest, ANonFinitePositionOrVelocityIsRefused) {
  const model::Model m = model::Compile(model::LoadScenario("eval_2L1M1H_3R"));
  analysis::trace::EpisodeInfo info;
  info.episode = 3;
  info.classes = {"light", "light", "medium", "heavy"};
  info.goal_x.assign(4, 0);
  info.goal_y.assign(4, 0);
  analysis::trace::StepRecord step;
  step.t = 7;
  for (int i = 0; i < 3; ++i) step.robots.push_back({.x = -1.0 + i, .y = -1.5});
  for (int l = 0; l < 4; ++l) step.objects.push_back({.x = -1.5 + l, .y = 1.0});
  EXPECT_NO_THROW(ComputeSignals(m, info, step));
  step.robots[1].x = std::nan("");
  EXPECT_THAT([&] { ComputeSignals(m, info, step); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("robot 1 has a non-finite position or velocity")));
  step.robots[1].x = 0;
  step.objects[2].vy = INFINITY;
  EXPECT_THAT([&] { ComputeSignals(m, info, step); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("object 2 has a non-finite position or velocity")));
}

}  // namespace
}  // namespace analysis::specifications
