// Physical validation of the simulator: measured figures against the requirements
// and against closed-form mechanics.

#include <gtest/gtest.h>

#include <cmath>

#include "sim/step.h"
#include "tests/sim/sim_fixtures.h"

namespace sim {
namespace {

using model::WeightClass;
using testing::Drive;
using testing::MakeConfig;
using testing::MakeModel;

constexpr double kGap = 0.005;  // initial gap between a robot and the object it faces

double Contact(const model::Model& m) { return m.robot_radius_m + m.object_radius_m + kGap; }

TEST(PhysicsTest, OneRobotPushesLightObjectAtTopSpeed) {
  const model::Model m = MakeModel(1, 1, 0, 0);
  BatchState s(m, {.num_envs = 1, .seed = 1});
  SetConfiguration(m, s, 0, MakeConfig(m, {{-2.0, 0, 0}}, {{-2.0 + Contact(m), 0, 3.5, 0}},
                                       {WeightClass::kLight}));
  Drive(m, s, 20, m.max_speed_mps, 0);  // 2 s to get going
  const double x0 = s.object_x(0, 0);
  Drive(m, s, 50, m.max_speed_mps, 0);  // 5 s measured
  const double speed = (s.object_x(0, 0) - x0) / 5.0;
  RecordProperty("push_speed_mps", std::to_string(speed));
  // One robot pushes a light object at its top speed (traction 10 N > mu m g = 3.9 N).
  EXPECT_GE(speed, 0.99 * m.max_speed_mps) << "object speed " << speed;
  EXPECT_LE(speed, m.max_speed_mps * 1.001);
  EXPECT_NEAR(s.object_y(0, 0), 0.0, 0.02);  // straight toward its goal (along +x)
  EXPECT_GT(s.reward(0, 0), 0.6 * m.max_speed_mps);  // eq. (1): velocity toward the goal
}

TEST(PhysicsTest, OneRobotCannotMoveMediumObject) {
  const model::Model m = MakeModel(1, 0, 1, 0);
  BatchState s(m, {.num_envs = 1, .seed = 1});
  SetConfiguration(m, s, 0, MakeConfig(m, {{0, 0, 0}}, {{Contact(m), 0}}, {WeightClass::kMedium}));
  const double x0 = s.object_x(0, 0), y0 = s.object_y(0, 0);
  Drive(m, s, 100, m.max_speed_mps, 0);  // 10 s full throttle
  const double moved = std::hypot(s.object_x(0, 0) - x0, s.object_y(0, 0) - y0);
  EXPECT_LT(moved, 0.01) << "medium object moved " << moved << " m";
  EXPECT_LT(std::abs(s.robot_vx(0, 0)), 0.01) << "robot should stall";
}

TEST(PhysicsTest, StictionHoldsExactlyBelowMuMG) {
  // A robot in touch with a medium object pushes with its full 10 N < mu m g = 13.7 N: the
  // object does not move at all (static friction takes the whole push), and neither does
  // the robot.
  const model::Model m = MakeModel(1, 0, 1, 0);
  BatchState s(m, {.num_envs = 1, .seed = 1});
  const double touch = m.robot_radius_m + m.object_radius_m;
  SetConfiguration(m, s, 0, MakeConfig(m, {{0, 0, 0}}, {{touch, 0}}, {WeightClass::kMedium}));
  const float x0 = s.object_x(0, 0);
  double farthest = 0;
  for (int k = 0; k < 100; ++k) {
    Drive(m, s, 1, m.max_speed_mps, 0);
    farthest = std::max<double>(farthest, std::hypot(s.object_x(0, 0) - x0, s.object_y(0, 0)));
  }
  EXPECT_LT(farthest, 1e-6) << "object crept " << farthest << " m";
  EXPECT_LT(std::abs(s.robot_vx(0, 0)), 1e-6);
}

TEST(PhysicsTest, TwoRobotsSideBySideMoveMediumObject) {
  const model::Model m = MakeModel(2, 0, 1, 0);
  BatchState s(m, {.num_envs = 1, .seed = 1});
  const double r = m.robot_radius_m + 0.002;  // robots side by side, almost touching
  const double dx = std::sqrt(std::pow(m.robot_radius_m + m.object_radius_m + kGap, 2) - r * r);
  SetConfiguration(m, s, 0, MakeConfig(m, {{-dx, r, 0}, {-dx, -r, 0}}, {{0, 0}},
                                       {WeightClass::kMedium}));
  Drive(m, s, 100, m.max_speed_mps, 0);
  const double moved = s.object_x(0, 0);
  EXPECT_GT(moved, 0.5 * m.max_speed_mps * 10.0) << "two robots moved medium by " << moved;
  EXPECT_NEAR(s.object_y(0, 0), 0.0, 0.05);
}

TEST(PhysicsTest, FourRobotsCannotMoveHeavyObject) {
  const model::Model m = MakeModel(4, 0, 0, 1);
  BatchState s(m, {.num_envs = 1, .seed = 1});
  // A fan of four robots behind the object, each facing its centre.
  std::vector<std::vector<double>> robots;
  const double d = Contact(m);
  for (double deg : {-60.0, -20.0, 20.0, 60.0}) {
    const double a = std::numbers::pi + deg * std::numbers::pi / 180.0;
    robots.push_back({d * std::cos(a), d * std::sin(a), a + std::numbers::pi});
  }
  SetConfiguration(m, s, 0, MakeConfig(m, robots, {{0, 0}}, {WeightClass::kHeavy}));
  Drive(m, s, 100, m.max_speed_mps, 0);
  const double moved = std::hypot(s.object_x(0, 0), s.object_y(0, 0));
  EXPECT_LT(moved, 0.01) << "heavy object moved " << moved << " m";
}

TEST(PhysicsTest, SlidingObjectStopsAtTheCoulombDistance) {
  // No contact, initial speed v0: Coulomb friction stops it after v0^2 / (2 mu g), at every
  // speed robots push at. Backward Euler alone stopped it short by about v0 h / 2 (ratio 0.66
  // at 0.26 m/s, 0.04 at 0.1 m/s); the tolerance, 2 % + 0.1 mm, is far below that error.
  const model::Model m = MakeModel(1, 1, 0, 0);
  const double mu_g = m.spec.objects.ground_friction * m.spec.physics.gravity_mps2;
  for (const float v0 : {0.05f, 0.1f, 0.15f, 0.2f, 0.26f, 0.5f}) {
    SCOPED_TRACE(v0);
    BatchState s(m, {.num_envs = 1, .seed = 1});
    SetConfiguration(m, s, 0, MakeConfig(m, {{-3, -3, 0}}, {{0, 0}}, {WeightClass::kLight}));
    s.ovx[s.R(0, 0)] = 0.6f * v0;
    s.ovy[s.R(0, 0)] = 0.8f * v0;
    Drive(m, s, 10, 0, 0);
    const double expected = v0 * v0 / (2 * mu_g);
    const double slid = std::hypot(s.object_x(0, 0), s.object_y(0, 0));
    EXPECT_NEAR(slid, expected, 0.02 * expected + 1e-4) << "ratio " << slid / expected;
    EXPECT_NEAR(std::atan2(s.object_y(0, 0), s.object_x(0, 0)), std::atan2(0.8, 0.6), 1e-4);
    EXPECT_EQ(s.object_vx(0, 0), 0.0f);  // and then it stays at rest
    EXPECT_EQ(s.object_vy(0, 0), 0.0f);
    RecordProperty("slide_ratio_" + std::to_string(v0), std::to_string(slid / expected));
  }
}

TEST(PhysicsTest, SpinningObjectStopsAtTheTorsionalFrictionAngle) {
  // Torsional friction (2/3) mu m g r decelerates a spinning disc at 4 mu g / (3 r): it stops
  // after w0^2 / (2 alpha) radians.
  const model::Model m = MakeModel(1, 1, 0, 0);
  BatchState s(m, {.num_envs = 1, .seed = 1});
  SetConfiguration(m, s, 0, MakeConfig(m, {{-3, -3, 0}}, {{0, 0}}, {WeightClass::kLight}));
  const float w0 = 2.0f;
  s.ow[s.R(0, 0)] = w0;
  Drive(m, s, 10, 0, 0);
  const double mu_g = m.spec.objects.ground_friction * m.spec.physics.gravity_mps2;
  const double alpha = 4.0 * mu_g / (3.0 * m.object_radius_m);
  const double expected = w0 * w0 / (2 * alpha);
  EXPECT_NEAR(s.object_theta(0, 0), expected, 0.02 * expected);
  EXPECT_EQ(s.object_omega(0, 0), 0.0f);
  EXPECT_EQ(s.object_x(0, 0), 0.0);  // spinning in place does not move it
}

TEST(PhysicsTest, NothingAcceleratesWithoutAForce) {
  // Isolated bodies at rest with zero commands stay exactly where they are.
  const model::Model m = MakeModel(2, 1, 1, 1);
  BatchState s(m, {.num_envs = 1, .seed = 1});
  SetConfiguration(m, s, 0, MakeConfig(m, {{-1, -1, 0.3}, {1, -1, 2.0}},
                                       {{-1, 1}, {0, 1}, {1, 1}},
                                       {WeightClass::kLight, WeightClass::kMedium,
                                        WeightClass::kHeavy}));
  const Configuration before = GetConfiguration(s, 0);
  Drive(m, s, 200, 0, 0);
  const Configuration after = GetConfiguration(s, 0);
  EXPECT_EQ(before.robot_x, after.robot_x);
  EXPECT_EQ(before.robot_y, after.robot_y);
  EXPECT_EQ(before.object_x, after.object_x);
  EXPECT_EQ(before.object_y, after.object_y);
  for (int i = 0; i < 2; ++i) EXPECT_NEAR(after.robot_theta[i], before.robot_theta[i], 1e-6);
}

TEST(PhysicsTest, FreeSlidingObjectNeverGainsEnergy) {
  const model::Model m = MakeModel(1, 1, 0, 0);
  BatchState s(m, {.num_envs = 1, .seed = 1});
  SetConfiguration(m, s, 0, MakeConfig(m, {{-3, -3, 0}}, {{0, 0}}, {WeightClass::kLight}));
  s.ovx[s.R(0, 0)] = 0.3f;
  s.ovy[s.R(0, 0)] = -0.2f;
  s.ow[s.R(0, 0)] = 2.0f;
  double last = 1e9;
  for (int k = 0; k < 30; ++k) {
    Drive(m, s, 1, 0, 0);
    const double e = std::pow(s.object_vx(0, 0), 2) + std::pow(s.object_vy(0, 0), 2) +
                     std::pow(s.object_omega(0, 0), 2);
    EXPECT_LE(e, last);
    last = e;
  }
  EXPECT_EQ(last, 0.0);
}

TEST(PhysicsTest, RobotReachesCommandedSpeedAndYawRate) {
  const model::Model m = MakeModel(1, 1, 0, 0);
  BatchState s(m, {.num_envs = 1, .seed = 1});
  SetConfiguration(m, s, 0, MakeConfig(m, {{-2, 0, 0}}, {{2, 2}}, {WeightClass::kLight}));
  Drive(m, s, 10, 0.2f, 0);
  EXPECT_NEAR(s.robot_vx(0, 0), 0.2, 1e-4);
  EXPECT_NEAR(s.robot_vy(0, 0), 0.0, 1e-4);
  Drive(m, s, 10, 0, 1.0f);
  EXPECT_NEAR(s.robot_omega(0, 0), 1.0, 1e-3);
  EXPECT_NEAR(std::hypot(s.robot_vx(0, 0), s.robot_vy(0, 0)), 0.0, 1e-4);
}

TEST(PhysicsTest, NoLateralSlipWhenPushedSideways) {
  // A robot hit from the side by a sliding object does not slide sideways.
  const model::Model m = MakeModel(1, 1, 0, 0);
  BatchState s(m, {.num_envs = 1, .seed = 1});
  SetConfiguration(m, s, 0, MakeConfig(m, {{0, 0, 0}}, {{0, -0.5}}, {WeightClass::kLight}));
  s.ovy[s.R(0, 0)] = 1.5f;  // toward the robot's right side
  for (int k = 0; k < 20; ++k) {
    Drive(m, s, 1, 0, 0);
    const double lateral = -s.robot_sin(0, 0) * s.robot_vx(0, 0) + s.robot_cos(0, 0) * s.robot_vy(0, 0);
    EXPECT_LT(std::abs(lateral), 1e-3);
  }
}

TEST(PhysicsTest, StressEveryRobotDrivesIntoTheOthers) {
  // Eight robots and four objects in a ring, all driving at full speed toward the centre for
  // 30 s, with the arena walls close by: no contact may penetrate more than 1 cm. Also with no
  // relax iterations (allowed: they only remove push-out velocity; with the no-slip row of
  // the old solver, 0 left robots sliding sideways at 2.3 mm/s after the heading update).
  for (const int relax : {1, 0}) {
    SCOPED_TRACE(relax);
    model::ScenarioSpec spec;
    spec.name = "stress";
    spec.robots.count = 8;
    spec.objects.light = 2;
    spec.objects.medium = 1;
    spec.objects.heavy = 1;
    spec.layout.robot_ring_radius_m = 1.0;
    spec.layout.robot_offset_max_m = 0.0;
    spec.layout.object_ring_radius_m = 1.6;
    spec.layout.object_offset_max_m = 0.0;
    spec.layout.goal_ring_radius_m = 1.8;
    spec.layout.arena_half_extent_m = 2.0;
    spec.physics.relax_iterations = relax;
    const model::Model m = model::Compile(spec);
    BatchState s(m, {.num_envs = 16, .seed = 3});
    ResetAll(m, s);
    Actions a(s);
    float worst = 0, worst_slip = 0;
    for (int k = 0; k < 300; ++k) {
      for (int e = 0; e < s.num_envs(); ++e) {
        for (int i = 0; i < m.num_robots; ++i) {
          // Steer toward the centre, with a per-env twist so the pile-ups differ.
          const float to_c = std::atan2(-s.robot_y(e, i), -s.robot_x(e, i)) + 0.05f * (e % 5);
          const float err = std::remainder(to_c - static_cast<float>(s.robot_theta(e, i)),
                                           2.0f * std::numbers::pi_v<float>);
          a.SetContinuous(e, i, m.max_speed_mps, 3.0f * err);
        }
      }
      Step(m, s, a, nullptr, {.auto_reset = false});
      for (int e = 0; e < s.num_envs(); ++e) {
        worst = std::max(worst, s.max_penetration(e));
        for (int i = 0; i < m.num_robots; ++i) {
          const float lateral = -s.robot_sin(e, i) * s.robot_vx(e, i) +
                                s.robot_cos(e, i) * s.robot_vy(e, i);
          worst_slip = std::max(worst_slip, std::abs(lateral));
        }
      }
    }
    EXPECT_LT(worst, 0.01f) << "deepest penetration " << worst << " m";
    // No lateral slip even for robots pressed from all sides (this was 0.1 m/s when the wheel
    // and no-slip constraints were solved before the contacts in each iteration).
    EXPECT_LT(worst_slip, 1e-4f) << "largest lateral speed " << worst_slip << " m/s";
    RecordProperty("max_penetration_m_relax" + std::to_string(relax), std::to_string(worst));
  }
}

}  // namespace
}  // namespace sim
