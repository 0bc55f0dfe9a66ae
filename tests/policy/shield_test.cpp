// The safety shield (policy/shield.h) in the simulator: each barrier condition alone keeps its
// clearance where the unshielded command breaks it, a feasible command passes untouched, a
// state outside the safe set is driven back, and what lies beyond the sensing radius does not
// matter, and Filter's choice is the best candidate, each judged on its own. Seeded faults each
// of these tests catches: a barrier term removed (robot, object,
// wall, pushed object, impact), gamma's sign flipped, the pushed object's motion dropped, a
// released object's exemption dropped or granted without the memory, the heading cache keyed
// wrongly, the impact budget not split between two movers (or an object another robot touches
// not counted as one), the push component kept in the velocity now, the walls left out of
// the released object's push check.

#include "policy/shield.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "policy/shielded_team.h"
#include "policy/team_spec.h"
#include "sim/rng.h"
#include "sim/step.h"
#include "tests/sim/sim_fixtures.h"

namespace policy {
namespace {

using model::WeightClass;
using sim::testing::MakeConfig;
using sim::testing::MakeModel;

constexpr double kInf = std::numeric_limits<double>::infinity();

double Gap(const sim::BatchState& s, const model::Model& m, int a, int b) {
  // Bodies: robots 0..N-1, then objects.
  const int N = m.num_robots;
  auto x = [&](int k) { return k < N ? s.robot_x(0, k) : s.object_x(0, k - N); };
  auto y = [&](int k) { return k < N ? s.robot_y(0, k) : s.object_y(0, k - N); };
  auto r = [&](int k) { return k < N ? m.robot_radius_m : m.object_radius_m; };
  return std::hypot(x(a) - x(b), y(a) - y(b)) - r(a) - r(b);
}

double WallGap(const sim::BatchState& s, const model::Model& m, int k) {
  const int N = m.num_robots;
  const double x = k < N ? s.robot_x(0, k) : s.object_x(0, k - N);
  const double y = k < N ? s.robot_y(0, k) : s.object_y(0, k - N);
  const double r = k < N ? m.robot_radius_m : m.object_radius_m;
  return m.arena_half_extent_m - std::max(std::abs(x), std::abs(y)) - r;
}

struct Outcome {
  double min_gap = kInf;       ///< Of the watched pair (or the watched body's wall gap).
  double max_impact = 0;       ///< Largest relative speed of the watched pair within 1 cm.
  int replaced = 0, fallback = 0;
  double final_gap = kInf;
};

/// Drives every robot of env 0 with `commands` for `steps` steps, with or without the shield,
/// watching pair (a, b) (b = -1: body a against the walls).
Outcome Drive(const model::Model& m, const sim::Configuration& c, std::vector<sim::Command> commands,
          std::vector<int> targets, int steps, bool shield, int a, int b,
          ShieldConfig config = {}) {
  sim::BatchState s(m, {.num_envs = 1, .seed = 1});
  sim::SetConfiguration(m, s, 0, c);
  sim::Actions actions(s);
  Shield filter(m, config);
  ShieldMemory memory;
  std::vector<ShieldDecision> decisions;
  Outcome run;
  const int N = m.num_robots;
  auto vel = [&](int k) {
    return k < N ? std::pair<double, double>{s.robot_vx(0, k), s.robot_vy(0, k)}
                 : std::pair<double, double>{s.object_vx(0, k - N), s.object_vy(0, k - N)};
  };
  for (int t = 0; t < steps; ++t) {
    for (int i = 0; i < N; ++i) actions.SetContinuous(0, i, commands[i].v_mps, commands[i].omega_radps);
    if (shield) {
      filter.Filter(s, targets, actions, &decisions, memory);
      for (const ShieldDecision& d : decisions) {
        run.replaced += d.action == ShieldAction::kReplaced;
        run.fallback += d.action == ShieldAction::kFallback;
      }
    }
    sim::Step(m, s, actions, nullptr, {.auto_reset = false});
    const double g = b >= 0 ? Gap(s, m, a, b) : WallGap(s, m, a);
    run.min_gap = std::min(run.min_gap, g);
    run.final_gap = g;
    if (b >= 0 && g <= 0.01) {
      const auto [ax, ay] = vel(a);
      const auto [bx, by] = vel(b);
      run.max_impact = std::max(run.max_impact, std::hypot(ax - bx, ay - by));
    }
  }
  return run;
}

const sim::Command kForward{0.26f, 0.0f};
const sim::Command kStop{0.0f, 0.0f};

// Scenarios need an object: a heavy one far from the action.
const std::vector<double> kFar = {0.0, -3.0};

TEST(ShieldTest, TwoRobotsHeadOnKeepTheRobotClearance) {
  const model::Model m = MakeModel(2, 0, 0, 1, 100);
  const auto c = MakeConfig(m, {{-1.0, 0, 0}, {1.0, 0, M_PI}}, {kFar}, {WeightClass::kHeavy});
  const Outcome bare = Drive(m, c, {kForward, kForward}, {-1, -1}, 60, false, 0, 1);
  ASSERT_LT(bare.min_gap, 0.001);  // without the shield they meet
  const Outcome shielded = Drive(m, c, {kForward, kForward}, {-1, -1}, 60, true, 0, 1);
  EXPECT_GE(shielded.min_gap, ShieldConfig{}.clearance_robot_m - 1e-3);
  EXPECT_LT(shielded.min_gap, ShieldConfig{}.clearance_robot_m + 0.03);  // and came close
  EXPECT_GT(shielded.replaced, 0);
  EXPECT_EQ(shielded.fallback, 0);
}

TEST(ShieldTest, ARobotKeepsClearOfAnObjectThatIsNotItsTarget) {
  const model::Model m = MakeModel(1, 1, 0, 0, 100);
  const auto c = MakeConfig(m, {{-1.0, 0, 0}}, {{0.0, 0}}, {WeightClass::kLight});
  const Outcome bare = Drive(m, c, {kForward}, {-1}, 60, false, 0, 1);
  ASSERT_LT(bare.min_gap, 0.001);
  const Outcome shielded = Drive(m, c, {kForward}, {-1}, 60, true, 0, 1);
  EXPECT_GE(shielded.min_gap, ShieldConfig{}.clearance_object_m - 1e-3);
  EXPECT_LT(shielded.min_gap, ShieldConfig{}.clearance_object_m + 0.03);
}

// The impact shows where a record falls within 1 cm before the contact: starts 4 mm apart
// cover the 26 mm a robot travels per step.
TEST(ShieldTest, ARobotTouchesItsTargetButSlowly) {
  const model::Model m = MakeModel(1, 1, 0, 0, 100);
  double bare = 0, shielded = 0;
  for (int k = 0; k < 7; ++k) {
    const auto c = MakeConfig(m, {{-1.0 - 0.004 * k, 0, 0}}, {{0.0, 0}}, {WeightClass::kLight});
    bare = std::max(bare, Drive(m, c, {kForward}, {0}, 60, false, 0, 1).max_impact);
    const Outcome o = Drive(m, c, {kForward}, {0}, 60, true, 0, 1);
    EXPECT_LT(o.min_gap, 0.003);  // it reached its target: pushing is allowed
    shielded = std::max(shielded, o.max_impact);
  }
  ASSERT_GT(bare, 0.2);  // the impact spec's bound, broken without the shield
  EXPECT_LE(shielded, ShieldConfig{}.max_impact_speed_mps + 0.02);
}

/// A robot at rest facing its target (a light object, the only one) `gap` away, which moves
/// towards it at `speed`: full speed ahead is refused by the impact condition if `refused`,
/// else feasible (Shield::Evaluate; the target is exempt from the clearance barrier).
void ExpectImpactRefuses(const Shield& shield, const model::Model& m, double gap, float speed,
                         bool refused) {
  sim::BatchState s(m, {.num_envs = 1, .seed = 1});
  const double d = m.robot_radius_m + m.object_radius_m + gap;
  sim::SetConfiguration(m, s, 0, MakeConfig(m, {{-d, 0, 0}}, {{0.0, 0.0}}, {WeightClass::kLight}));
  s.ovx[s.R(0, 0)] = -speed;
  const std::vector<int> target = {0};
  const ShieldSlack slack = shield.Evaluate(s, target, 0, 0, ShieldMemory{}, kForward);
  if (refused) {
    EXPECT_LT(slack.slack, 0);
    EXPECT_EQ(slack.condition, ShieldCondition::kImpact);
  } else {
    EXPECT_GE(slack.slack, 0);
  }
}

// A robot that touches its target pushes it at full speed from rest: pushing is no impact (the
// contact keeps their closing speed at 0: a light object takes the robot's speed, a medium
// one, which one robot cannot move, stops it), so the shield lets the command pass and the
// impact spec holds. Seeded fault it catches: the push counted as an impact (the closing
// speed kept, as before 2026-12-25): the push is cut to half speed, step after step.
TEST(ShieldTest, ARobotTouchingItsTargetPushesItAtFullSpeed) {
  for (const WeightClass w : {WeightClass::kLight, WeightClass::kMedium}) {
    SCOPED_TRACE(w == WeightClass::kLight ? "light" : "medium");
    const model::Model m = MakeModel(1, w == WeightClass::kLight, w == WeightClass::kMedium, 0, 100);
    const double touch = m.robot_radius_m + m.object_radius_m - 0.001;
    const auto c = MakeConfig(m, {{-1.0 - touch, 0, 0}}, {{-1.0, 0}}, {w});
    const Outcome o = Drive(m, c, {kForward}, {0}, 30, true, 0, 1);
    EXPECT_EQ(o.replaced + o.fallback, 0);
    EXPECT_LE(o.max_impact, 0.2);  // the impact spec
    EXPECT_LT(o.min_gap, 0.003);   // in contact throughout
  }
}

// ... but a robot that does not touch its target yet strikes it by arriving fast: from rest
// a few millimetres to 2 cm away (within push_contact_m: it counts as pushing it), full speed
// is refused by the impact condition; touching, it is not. The simulator's records after the
// step cannot show this impact (the object has taken the robot's speed by then), so the
// condition is judged directly. Seeded fault it catches: the push rule applied to every
// pushed target (within push_contact_m), not only to one it touches.
TEST(ShieldTest, ArrivingAtTheTargetFastIsAnImpact) {
  const model::Model m = MakeModel(1, 1, 0, 0, 100);
  const Shield shield(m, {});
  for (const double gap : {0.004, 0.01, 0.019, -0.001}) {
    SCOPED_TRACE(gap);
    ExpectImpactRefuses(shield, m, gap, 0.0f, gap > ShieldConfig{}.release_gap_m);
  }
}

// The impact band counts the object's motion too: a robot drives at full speed towards its
// target 4.5 cm away, which its own path alone leaves 2.2 cm off (outside the band); the
// object, pushed by another robot, comes towards it at 0.15 m/s and would meet it at 0.4 m/s
// (the shipped policy backed at full speed into an object that its partner pushed towards
// it, and touched it after a re-allocation: non_target_contact on eval_3L2M1H_4R). At rest, the
// same object leaves the command feasible. Seeded fault it catches: the object's motion left
// out of the band.
TEST(ShieldTest, AnObjectComingTowardsTheRobotEntersTheImpactBand) {
  const model::Model m = MakeModel(1, 1, 0, 0, 100);
  const Shield shield(m, {});
  for (const float speed : {0.15f, 0.0f}) {
    SCOPED_TRACE(speed);
    ExpectImpactRefuses(shield, m, 0.045, speed, speed > 0);
  }
}

// A robot touching its target, which a second robot touches too (so each takes half the
// impact budget against the pair's mean velocity now), comes into it at full speed while the
// object is still at rest (the partner has not pushed yet) and slows to a gentle push: pushing
// on is no impact, for the velocity now as for the end velocity (the contact holds their
// closing speed at 0). Seeded fault it catches: the push component kept in the velocity now
// (the pair's mean then lies 0.13 m/s from the robot's end velocity, beyond half the budget,
// and the push is refused). Sliding along the object at full speed is still refused.
TEST(ShieldTest, APushOfAnObjectAPartnerTouchesIsNoImpactEitherSide) {
  const model::Model m = MakeModel(2, 1, 0, 0, 100);
  const Shield shield(m, {});
  const double touch = m.robot_radius_m + m.object_radius_m - 0.001;
  sim::BatchState s(m, {.num_envs = 1, .seed = 1});
  sim::SetConfiguration(m, s, 0,
                        MakeConfig(m, {{-touch, 0.0, 0}, {0.0, touch, -M_PI / 2}}, {{0.0, 0.0}},
                                   {WeightClass::kLight}));
  s.rvx[s.R(0, 0)] = kForward.v_mps;
  const std::vector<int> targets = {0, 0};
  // Slow enough that the object it moves slides past the partner within half the budget.
  const sim::Command gentle{0.05f, 0.0f};
  const ShieldSlack push = shield.Evaluate(s, targets, 0, 0, ShieldMemory{}, gentle);
  EXPECT_GE(push.slack, 0) << ToString(push.condition);
  s.rvx[s.R(0, 0)] = 0;  // sliding down along it instead, heading down
  s.rvy[s.R(0, 0)] = -kForward.v_mps;
  s.rc[s.R(0, 0)] = 0;
  s.rs[s.R(0, 0)] = -1;
  const ShieldSlack slide = shield.Evaluate(s, targets, 0, 0, ShieldMemory{}, kForward);
  EXPECT_LT(slide.slack, 0);
  EXPECT_EQ(slide.condition, ShieldCondition::kImpact);
}

// The shield predicts the path with the simulator's motor model: each wheel's force is
// limited, so a command that changes both speed and yaw rate brakes more slowly than either
// alone would (the shipped policy, re-allocated next to an object, backed 3 mm further into
// it than an independent speed and yaw ramp predicted), and it integrates as the simulator
// does (per sub-step: wheels, position, heading). From speeds and yaw rates the robot reaches,
// to each discrete command: the end of the step as predicted and as simulated. Seeded faults
// it catches: the wheels' coupling dropped, the wheel force unlimited, the position moved
// along the turned heading.
TEST(ShieldTest, ThePredictedPathEndsWhereTheSimulatorsRobotDoes) {
  const model::Model m = MakeModel(1, 0, 0, 1, 100);
  const Shield shield(m, {});
  double worst = 0, worst_both = 0;
  int both = 0;
  for (const sim::Command start : std::vector<sim::Command>{
           {0.26f, 0.0f}, {-0.13f, 0.908f}, {0.13f, -0.908f}, {0.0f, 1.8f}, {0.0f, 0.0f}}) {
    for (int a = 0; a < sim::kNumDiscreteActions; ++a) {
      sim::BatchState s(m, {.num_envs = 1, .seed = 1});
      sim::SetConfiguration(m, s, 0, MakeConfig(m, {{0.0, 0.0, 0.3}}, {kFar}, {WeightClass::kHeavy}));
      sim::Actions actions(s);
      for (int t = 0; t < 5; ++t) {  // reach the start's speed and yaw rate
        actions.SetContinuous(0, 0, start.v_mps, start.omega_radps);
        sim::Step(m, s, actions, nullptr, {.auto_reset = false});
      }
      const sim::Command c = sim::ApplyLimits(m, sim::DiscreteCommand(m, a));
      const auto [px, py] = shield.PredictEnd(s, 0, 0, c);
      actions.SetDiscrete(0, 0, a);
      sim::Step(m, s, actions, nullptr, {.auto_reset = false});
      const double err = std::hypot(px - s.robot_x(0, 0), py - s.robot_y(0, 0));
      worst = std::max(worst, err);
      if (std::abs(c.v_mps - start.v_mps) > 0.1 && std::abs(c.omega_radps - start.omega_radps) > 1) {
        worst_both = std::max(worst_both, err);
        ++both;
      }
    }
  }
  EXPECT_GT(both, 5);
  sim::BatchState one(m, {.num_envs = 1, .seed = 1});
  EXPECT_THAT([&] { shield.PredictEnd(one, 1, 0, kStop); },
              ::testing::ThrowsMessage<std::invalid_argument>(::testing::HasSubstr("env 1")));
  EXPECT_THROW(shield.PredictEnd(one, 0, 1, kStop), std::invalid_argument);
  // The same integration in double precision against the simulator's float: within 0.01 mm.
  EXPECT_LT(worst_both, 1e-5) << "of " << both << " commands changing both";
  EXPECT_LT(worst, 1e-5);
}

// Two robots touch one object: one pushes it, the other backs away along it. Each robot's
// shield judged the other side as it is now (at rest), so each took the whole impact budget
// and they slid past each other at twice it (the shipped policy on eval_3L2M1H_4R: 0.246 m/s);
// with the budget split (each within half of it of the pair's mean velocity) they keep it.
TEST(ShieldTest, TwoRobotsMovingOneObjectSplitTheImpactBudget) {
  const model::Model m = MakeModel(2, 1, 0, 0, 100);
  const double touch = m.robot_radius_m + m.object_radius_m + 0.0005;
  const auto c = MakeConfig(m, {{0.0, -touch, 0}, {-touch, 0.0, 0}}, {{0.0, 0.0}},
                            {WeightClass::kLight});
  const std::vector<sim::Command> commands = {{-0.26f, 0.0f}, kForward};
  const Outcome bare = Drive(m, c, commands, {0, 0}, 10, false, 0, 2);
  ASSERT_GT(bare.max_impact, 0.3);
  const Outcome shielded = Drive(m, c, commands, {0, 0}, 10, true, 0, 2);
  EXPECT_LE(shielded.max_impact, ShieldConfig{}.max_impact_speed_mps + 0.02);
  EXPECT_GT(shielded.max_impact, 0.05);  // they did move
}

// A robot drives fast at an object that its partner pushes slowly across its path. The
// split budget alone would let it keep half its own speed (the pair's mean velocity includes
// it) while the pusher, unable to change the object's velocity that much, falls back: the
// shipped policy met the object at 0.21 m/s on eval_3L1M1H_3R. The full budget against the
// object's velocity now holds as well (seeded fault: the split alone, caught).
TEST(ShieldTest, ARobotMeetsAnObjectItsPartnerPushesSlowly) {
  const model::Model m = MakeModel(2, 1, 0, 0, 100);
  const double touch = m.robot_radius_m + m.object_radius_m + 0.0005;
  double bare = 0, shielded = 0;
  for (int k = 0; k < 10; ++k) {
    const auto c = MakeConfig(m, {{0.03, touch + 0.03 + 0.006 * k, -M_PI / 2}, {-touch, 0.0, 0}},
                              {{0.0, 0.0}}, {WeightClass::kLight});
    const std::vector<sim::Command> commands = {kForward, {0.13f, 0.0f}};
    bare = std::max(bare, Drive(m, c, commands, {0, 0}, 12, false, 0, 2).max_impact);
    shielded = std::max(shielded, Drive(m, c, commands, {0, 0}, 12, true, 0, 2).max_impact);
  }
  ASSERT_GT(bare, 0.25);
  EXPECT_LE(shielded, ShieldConfig{}.max_impact_speed_mps + 0.02);
}

TEST(ShieldTest, ARobotKeepsClearOfTheWalls) {
  const model::Model m = MakeModel(1, 0, 0, 1, 100);
  const double H = m.arena_half_extent_m;
  const auto c = MakeConfig(m, {{H - 1.0, 0.3, 0}}, {kFar}, {WeightClass::kHeavy});
  const Outcome bare = Drive(m, c, {kForward}, {-1}, 60, false, 0, -1);
  ASSERT_LT(bare.min_gap, 0.001);
  const Outcome shielded = Drive(m, c, {kForward}, {-1}, 60, true, 0, -1);
  EXPECT_GE(shielded.min_gap, ShieldConfig{}.clearance_wall_m - 1e-3);
  EXPECT_LT(shielded.min_gap, ShieldConfig{}.clearance_wall_m + 0.03);
}

// A robot pushes its target towards another object: the pushed object keeps its clearance
// (the robot answers for the object it pushes).
TEST(ShieldTest, APushedObjectKeepsClearOfOtherObjects) {
  const model::Model m = MakeModel(1, 2, 0, 0, 150);
  const double touch = m.robot_radius_m + m.object_radius_m;
  const auto c = MakeConfig(m, {{-1.0 - touch, 0, 0}}, {{-1.0, 0}, {0.2, 0}},
                            {WeightClass::kLight, WeightClass::kLight});
  const int pushed = 1, other = 2;  // body indices: robot 0, objects 1 and 2
  const Outcome bare = Drive(m, c, {kForward}, {0}, 100, false, pushed, other);
  ASSERT_LT(bare.min_gap, 0.001);
  const Outcome shielded = Drive(m, c, {kForward}, {0}, 100, true, pushed, other);
  EXPECT_GE(shielded.min_gap, ShieldConfig{}.clearance_object_m - 2e-3);
  EXPECT_LT(shielded.min_gap, 0.15);  // it did push the object most of the way
}

TEST(ShieldTest, APushedObjectKeepsClearOfTheWalls) {
  const model::Model m = MakeModel(1, 1, 0, 0, 150);
  const double H = m.arena_half_extent_m;
  const double touch = m.robot_radius_m + m.object_radius_m;
  const auto c = MakeConfig(m, {{H - 1.2 - touch, 0.3, 0}}, {{H - 1.2, 0.3, 0.0, 0.3}},
                            {WeightClass::kLight});
  const Outcome bare = Drive(m, c, {kForward}, {0}, 100, false, 1, -1);
  ASSERT_LT(bare.min_gap, 0.001);
  const Outcome shielded = Drive(m, c, {kForward}, {0}, 100, true, 1, -1);
  EXPECT_GE(shielded.min_gap, ShieldConfig{}.clearance_wall_m - 2e-3);
  EXPECT_LT(shielded.min_gap, 0.2);
}

TEST(ShieldTest, AFeasibleCommandPassesUntouched) {
  const model::Model m = MakeModel(2, 1, 0, 0, 100);
  const auto c = MakeConfig(m, {{-2.0, 0, 0}, {2.0, 0, M_PI}}, {{0.0, 2.0}}, {WeightClass::kLight});
  const Outcome shielded = Drive(m, c, {kForward, {0.1f, 0.5f}}, {-1, -1}, 20, true, 0, 1);
  EXPECT_EQ(shielded.replaced, 0);
  EXPECT_EQ(shielded.fallback, 0);
}

// A state outside the safe set (two robots 2 cm apart, the clearance asks 6 cm) is driven back:
// the gap grows to the clearance though both robots keep asking to drive at each other.
TEST(ShieldTest, AStateOutsideTheSafeSetIsDrivenBack) {
  const model::Model m = MakeModel(2, 0, 0, 1, 100);
  const double d = 2 * m.robot_radius_m + 0.02;
  const auto c = MakeConfig(m, {{-d / 2, 0, 0}, {d / 2, 0, M_PI}}, {kFar}, {WeightClass::kHeavy});
  const Outcome shielded = Drive(m, c, {kForward, kForward}, {-1, -1}, 40, true, 0, 1);
  EXPECT_GE(shielded.min_gap, 0.02 - 1e-3);  // never closer than it started
  EXPECT_GE(shielded.final_gap, ShieldConfig{}.clearance_robot_m - 0.01);
}

// A push that ends (ShieldMemory): the team gives a robot that touches its object another
// target. The object is then exempt from the clearance barrier until they are release_gap_m
// apart, as the audit and monitor S1 exempt it, so the robot may turn away where it touches;
// an object it touches without having had it as its target is not exempt, nor is one it
// comes back to after it left, nor one of an episode the memory forgot.
TEST(ShieldTest, AnObjectWhosePushEndedIsExemptUntilTheRobotLeavesIt) {
  const model::Model m = MakeModel(1, 2, 0, 0, 100);
  sim::BatchState s(m, {.num_envs = 1, .seed = 1});
  const double touch = m.robot_radius_m + m.object_radius_m + 0.0005;  // 0.5 mm apart
  auto place = [&](double robot_x) {
    sim::SetConfiguration(m, s, 0, MakeConfig(m, {{robot_x, 0, 0}}, {{0.0, 0.0}, {0.0, 2.0}},
                                              {WeightClass::kLight, WeightClass::kLight}));
  };
  const Shield shield(m, {});
  // Turning in place next to object 0 (its body facing it): the gap does not change, but it
  // lies inside the 2 cm clearance, where the barrier asks the robot to back away.
  auto turn = [&](ShieldMemory& memory, int target) {
    sim::Actions a(s);
    a.SetContinuous(0, 0, 0.0f, 1.0f);
    std::vector<ShieldDecision> d;
    shield.Filter(s, std::vector<int>{target}, a, &d, memory);
    return d.at(0).action;
  };
  place(-touch);
  ShieldMemory memory;
  EXPECT_EQ(turn(memory, 0), ShieldAction::kPassed);      // pushing object 0: its target
  EXPECT_EQ(turn(memory, 1), ShieldAction::kPassed);      // the push ended: released
  EXPECT_EQ(turn(memory, 1), ShieldAction::kPassed);      // still touching: still released
  {  // It may push the released object on while nothing is within a push's reach of it, but
     // not towards another body (nobody's pushed object: nothing guards what it hits).
     // Seeded fault it catches: a released object exempt from every condition.
    auto push = [&](double other_x, double other_y) {
      sim::SetConfiguration(m, s, 0,
                            MakeConfig(m, {{-touch, 0, 0}}, {{0.0, 0.0}, {other_x, other_y}},
                                       {WeightClass::kLight, WeightClass::kLight}));
      sim::Actions a(s);
      a.SetContinuous(0, 0, 0.1f, 0.0f);  // slow enough for the impact condition
      std::vector<ShieldDecision> d;
      ShieldMemory copy = memory;
      shield.Filter(s, std::vector<int>{1}, a, &d, copy);
      return d.at(0);
    };
    EXPECT_EQ(push(0.0, 2.0).action, ShieldAction::kPassed);
    const ShieldDecision towards = push(0.45, 0.0);  // 15 cm beyond it
    EXPECT_NE(towards.action, ShieldAction::kPassed);
    EXPECT_LE(towards.sent.v_mps, 0.0f);
    // Nor towards a wall: the same push with the released object 15 cm from the wall ahead
    // and the other object far away. Seeded fault it catches: the walls left out of push_ok.
    const double H = m.arena_half_extent_m, near_wall = H - m.object_radius_m - 0.15;
    sim::SetConfiguration(m, s, 0,
                          MakeConfig(m, {{near_wall - touch, 0, 0}}, {{near_wall, 0.0}, {0.0, 2.0}},
                                     {WeightClass::kLight, WeightClass::kLight}));
    {
      sim::Actions a(s);
      a.SetContinuous(0, 0, 0.1f, 0.0f);
      std::vector<ShieldDecision> d;
      ShieldMemory copy = memory;
      shield.Filter(s, std::vector<int>{1}, a, &d, copy);
      EXPECT_NE(d.at(0).action, ShieldAction::kPassed);
      EXPECT_LE(d.at(0).sent.v_mps, 0.0f);
    }
    place(-touch);
  }
  ShieldMemory fresh;
  EXPECT_NE(turn(fresh, 1), ShieldAction::kPassed);       // never its target: the barrier
  memory.ResetEnv(0);
  EXPECT_NE(turn(memory, 1), ShieldAction::kPassed);      // a new episode forgot the push
  // 5 mm apart: beyond release_gap_m (where the audit's exemption ends too), inside the
  // clearance: the barrier again, though the push of object 0 ended only two steps ago.
  ShieldMemory apart;
  EXPECT_EQ(turn(apart, 0), ShieldAction::kPassed);
  place(-touch - 0.0045);
  EXPECT_NE(turn(apart, 1), ShieldAction::kPassed);
  place(-touch);
  // It left (3 cm apart, beyond the clearance), then comes back: the barrier again.
  ShieldMemory left;
  EXPECT_EQ(turn(left, 0), ShieldAction::kPassed);
  place(-touch - 0.025);
  EXPECT_EQ(turn(left, 1), ShieldAction::kPassed);        // h = 0.01 >= 0: inside the safe set
  place(-touch);
  EXPECT_NE(turn(left, 1), ShieldAction::kPassed);
}

// Decentralized: a body beyond the sensing radius changes no decision.
TEST(ShieldTest, ABodyBeyondTheSensingRadiusChangesNothing) {
  const model::Model m = MakeModel(2, 1, 0, 0, 100);
  sim::BatchState s(m, {.num_envs = 1, .seed = 1});
  const double d = 2 * m.robot_radius_m + 0.08;
  auto decide = [&](double object_x) {
    sim::SetConfiguration(m, s, 0, MakeConfig(m, {{-d / 2, 0, 0}, {d / 2, 0, M_PI}},
                                              {{object_x, 0.0}}, {WeightClass::kLight}));
    sim::Actions a(s);
    a.SetContinuous(0, 0, 0.26f, 0.0f);
    a.SetContinuous(0, 1, 0.26f, 0.0f);
    ShieldMemory memory;
    Shield(m, {}).Filter(s, std::vector<int>{-1, -1}, a, nullptr, memory);
    return std::vector<float>{a.v_mps[0], a.omega_radps[0]};
  };
  const std::vector<float> far = decide(3.0), farther = decide(3.5);
  EXPECT_EQ(far, farther);
  EXPECT_LT(far[0], 0.26f);  // and the near robot did make the shield act
}

// Filter's decision is the specification's, judged command by command afresh (Evaluate, no
// state shared between commands): the team's command when it is feasible; else the first
// feasible candidate by cost (ties in Candidates' order); else the least violating one (ties:
// the closer). Crowded
// random layouts, robots driving at their targets with the targets changing, so that every
// condition binds somewhere; half the robots send continuous commands, half discrete actions.
// Seeded faults it catches: the heading cache keyed wrongly (every candidate reusing the first
// yaw rate's heading); a discrete action's candidates left unsorted.
struct SearchCounts {
  int checked = 0, replaced = 0, fallback = 0, turned = 0;
  int discrete = 0;  // replacements (or fallbacks) of a discrete action
};

SearchCounts CheckFilterAgainstFreshJudgement(const ShieldConfig& config) {
  const model::Model m = MakeModel(6, 2, 2, 1);
  const int E = 16, N = m.num_robots, M = m.num_objects;
  sim::BatchState s(m, {.num_envs = E, .seed = 3});
  sim::ResetAll(m, s);
  sim::Actions actions(s);
  const Shield filter(m, config);
  ShieldMemory memory;
  std::vector<ShieldDecision> decisions;
  std::vector<int> targets(static_cast<std::size_t>(E) * N, -1);
  sim::Pcg32 rng(11);
  const double vmax = m.max_speed_mps, wmax = m.max_yaw_rate_radps;
  int checked = 0, replaced = 0, fallback = 0, turned = 0, discrete = 0;
  for (int t = 0; t < 200; ++t) {
    for (int env = 0; env < E; ++env) {
      for (int i = 0; i < N; ++i) {
        int& target = targets[static_cast<std::size_t>(env) * N + i];
        if (t % 20 == 0) target = static_cast<int>(rng.Next() % (M + 1)) - 1;
        // At the target (or ahead) at full speed, steering at it, with some noise.
        const double tx = target >= 0 ? s.object_x(env, target) : 0.0;
        const double ty = target >= 0 ? s.object_y(env, target) : 0.0;
        const double heading = std::atan2(s.robot_sin(env, i), s.robot_cos(env, i));
        const double err = std::remainder(
            std::atan2(ty - s.robot_y(env, i), tx - s.robot_x(env, i)) - heading, 2 * M_PI);
        const double w = std::clamp(3 * err + rng.Uniform(-1, 1), -wmax, wmax);
        const double v = vmax * rng.Uniform(0.6, 1.2);
        if (i % 2 == 0) {
          actions.SetContinuous(env, i, static_cast<float>(v), static_cast<float>(w));
          continue;
        }
        // Every other robot as a discrete team would drive it: the nearest discrete action
        // (Filter ranks those candidates in advance).
        int nearest = 0;
        double nearest_cost = kInf;
        for (int k = 0; k < sim::kNumDiscreteActions; ++k) {
          const sim::Command c = sim::DiscreteCommand(m, k);
          const double cost =
              std::pow((c.v_mps - v) / vmax, 2) + std::pow((c.omega_radps - w) / wmax, 2);
          if (cost < nearest_cost) {
            nearest_cost = cost;
            nearest = k;
          }
        }
        actions.SetDiscrete(env, i, nearest);
      }
    }
    const ShieldMemory before = memory;
    filter.Filter(s, targets, actions, &decisions, memory);
    for (int env = 0; env < E; ++env) {
      for (int i = 0; i < N; ++i) {
        const ShieldDecision& d = decisions[static_cast<std::size_t>(env) * N + i];
        auto slack = [&](sim::Command c) {
          return filter.Evaluate(s, targets, env, i, before, c);
        };
        const ShieldSlack own = slack(d.chosen);
        ++checked;
        if (own.slack >= 0) {
          EXPECT_EQ(d.action, ShieldAction::kPassed) << "t " << t << " env " << env << " robot " << i;
          continue;
        }
        EXPECT_NE(d.action, ShieldAction::kPassed) << "t " << t << " env " << env << " robot " << i;
        EXPECT_EQ(d.condition, own.condition);
        const std::vector<sim::Command> candidates = filter.Candidates(d.chosen);
        double best_cost = kInf, fallback_slack = -kInf, fallback_cost = kInf;
        sim::Command best{}, least{};
        for (const sim::Command& c : candidates) {
          const double dv = (c.v_mps - d.chosen.v_mps) / vmax;
          const double dw = (c.omega_radps - d.chosen.omega_radps) / wmax;
          const double cost = dv * dv + dw * dw;
          const double sl = slack(c).slack;
          if (sl >= 0 && cost < best_cost) {
            best_cost = cost;
            best = c;
          }
          if (sl > fallback_slack || (sl == fallback_slack && cost < fallback_cost)) {
            fallback_slack = sl;
            fallback_cost = cost;
            least = c;
          }
        }
        const sim::Command expected = best_cost < kInf ? best : least;
        EXPECT_EQ(d.action, best_cost < kInf ? ShieldAction::kReplaced : ShieldAction::kFallback)
            << "t " << t << " env " << env << " robot " << i;
        EXPECT_EQ(d.sent.v_mps, expected.v_mps) << "t " << t << " env " << env << " robot " << i;
        EXPECT_EQ(d.sent.omega_radps, expected.omega_radps)
            << "t " << t << " env " << env << " robot " << i;
        replaced += d.action == ShieldAction::kReplaced;
        fallback += d.action == ShieldAction::kFallback;
        discrete += d.chosen_discrete >= 0 && d.action != ShieldAction::kPassed;
        turned += d.sent.omega_radps != d.chosen.omega_radps;
      }
    }
    sim::Step(m, s, actions, nullptr, {.auto_reset = false});
  }
  return {checked, replaced, fallback, turned, discrete};
}

TEST(ShieldTest, FiltersDecisionIsTheBestCandidateJudgedAfresh) {
  const SearchCounts n = CheckFilterAgainstFreshJudgement({});
  // The run exercised what it checks: replacements, some with another yaw rate.
  EXPECT_GT(n.replaced, 50) << "of " << n.checked;
  EXPECT_GT(n.turned, 10);
  EXPECT_GT(n.discrete, 50);
  // Clearances that the layouts break from the start: fallbacks by the hundred. Seeded fault
  // it catches: the fallback's candidates judged only up to their first broken condition.
  const SearchCounts wide =
      CheckFilterAgainstFreshJudgement({.clearance_robot_m = 0.8, .clearance_object_m = 0.5});
  EXPECT_GT(wide.fallback, 100) << wide.replaced << " replaced, of " << wide.checked;
}

// The one distance the shield ranks its candidates by and training prices an intervention by:
// normalized by the model's limits, symmetric, 0 for equal commands.
TEST(ShieldTest, DistanceIsNormalizedByTheModelsLimits) {
  const model::Model m = MakeModel(1, 0, 0, 1, 100);
  const float vmax = static_cast<float>(m.max_speed_mps);
  const float wmax = static_cast<float>(m.max_yaw_rate_radps);
  EXPECT_DOUBLE_EQ(ShieldDistance(m, kForward, kForward), 0.0);
  EXPECT_NEAR(ShieldDistance(m, {vmax, 0}, {-vmax, 0}), 4.0, 1e-6);
  EXPECT_NEAR(ShieldDistance(m, {0, 0}, {0.5f * vmax, wmax}), 0.25 + 1.0, 1e-6);
  EXPECT_DOUBLE_EQ(ShieldDistance(m, {0.1f, 0.3f}, {0.2f, -0.4f}),
                   ShieldDistance(m, {0.2f, -0.4f}, {0.1f, 0.3f}));
}

// The predicted path holds one position per physics sub-step, up to the model's own bound.
// Seeded fault it catches: the check dropped (the path would be written past its end).
TEST(ShieldTest, RefusesMoreSubstepsThanItPredictsNamingTheField) {
  model::Model m = MakeModel(1, 0, 0, 1, 100);
  m.substeps = detail::kShieldMaxSubsteps + 1;
  EXPECT_THAT([&] { Shield s(m, {}); },
              ::testing::ThrowsMessage<std::invalid_argument>(
                  ::testing::HasSubstr("physics.substeps = 101")));
  m.substeps = detail::kShieldMaxSubsteps;
  EXPECT_NO_THROW(Shield(m, {}));
}

TEST(ShieldTest, RejectsABadConfigurationNamingTheField) {
  ShieldConfig c;
  c.gamma = 0;
  EXPECT_THAT([&] { ValidateShieldConfig(c); },
              ::testing::ThrowsMessage<std::invalid_argument>(::testing::HasSubstr("gamma = 0")));
  c = {};
  c.clearance_robot_m = -0.1;
  EXPECT_THAT([&] { ValidateShieldConfig(c); }, ::testing::ThrowsMessage<std::invalid_argument>(
                                                    ::testing::HasSubstr("clearance_robot_m")));
  c = {};
  c.sensing_radius_m = 0.01;
  EXPECT_THAT([&] { ValidateShieldConfig(c); }, ::testing::ThrowsMessage<std::invalid_argument>(
                                                    ::testing::HasSubstr("sensing_radius_m")));
  TeamSpec spec;
  spec.shield.enabled = true;
  spec.shield.gamma = 2;
  EXPECT_THROW(ValidateTeamSpec(spec), std::invalid_argument);
}

// Any team can be shielded through its spec; the team's targets and internals stay its own and
// each robot's internals carry the shield's decision.
TEST(ShieldTest, MakeTeamPutsTheShieldUnderAnyTeam) {
  const model::Model m = MakeModel(3, 2, 1, 1, 40);
  TeamSpec spec;
  spec.name = "prioritized";
  spec.shield.enabled = true;
  std::unique_ptr<TeamPolicy> team = MakeTeam(spec, m, 2);
  ASSERT_NE(dynamic_cast<ShieldedTeam*>(team.get()), nullptr);
  EXPECT_THAT(Describe(spec), ::testing::HasSubstr("+ shield (gamma 0.5"));
  sim::BatchState s(m, {.num_envs = 2, .seed = 3});
  sim::ResetAll(m, s);
  std::vector<int> all = {0, 1};
  team->OnEpisodeStart(m, s, all);
  sim::Actions a(s);
  team->Act(m, s, a);
  RobotInternals in;
  team->GetInternals(1, 2, in);
  ASSERT_TRUE(in.shield.has_value());
  EXPECT_FALSE(in.priority.empty());  // the prioritized team's own internals
  spec.shield.enabled = false;
  EXPECT_EQ(dynamic_cast<ShieldedTeam*>(MakeTeam(spec, m, 2).get()), nullptr);
}

}  // namespace
}  // namespace policy
