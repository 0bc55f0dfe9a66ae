// One test per physical effect of the simulator, each written so that it fails when the
// effect is removed or doubled in sim/detail/solver.cpp: the four walls, the three pair kinds,
// contact friction, the motors' traction and speed limits, narrow-track turning and the exact
// heading update. (Ground friction, torsional friction, stiction and no-slip are covered in
// physics_test.cpp.) Each effect was removed and doubled in the solver once, and these tests
// were seen to fail (the list is in the issue 6 closing note).

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "sim/step.h"
#include "tests/sim/sim_fixtures.h"

namespace sim {
namespace {

using model::WeightClass;
using testing::Drive;
using testing::MakeConfig;
using testing::MakeModel;

model::Model ModelWith(void (*edit)(model::ScenarioSpec&)) {
  model::ScenarioSpec spec;
  spec.name = "effects";
  spec.robots.count = 2;
  spec.objects.light = 2;
  edit(spec);
  return model::Compile(spec);
}

TEST(EffectsTest, EachWallStopsAnObjectSlidingIntoIt) {
  // 1.5 m/s slides 0.29 m: from 0.2 m before the wall it would cross it by 9 cm. Inelastic:
  // it comes to rest touching the wall (a doubled wall impulse bounces it back).
  const model::Model m = MakeModel(1, 1, 0, 0);
  const double L = m.arena_half_extent_m, r = m.object_radius_m;
  const double start = L - r - 0.2;
  const struct {
    double x, y, vx, vy;
  } walls[4] = {{start, 0, 1.5, 0}, {-start, 0, -1.5, 0}, {0, start, 0, 1.5}, {0, -start, 0, -1.5}};
  for (int w = 0; w < 4; ++w) {
    SCOPED_TRACE(w);
    BatchState s(m, {.num_envs = 1, .seed = 1});
    SetConfiguration(m, s, 0, MakeConfig(m, {{0.5, 0.5, 0}}, {{walls[w].x, walls[w].y}},
                                         {WeightClass::kLight}));
    s.ovx[s.R(0, 0)] = static_cast<float>(walls[w].vx);
    s.ovy[s.R(0, 0)] = static_cast<float>(walls[w].vy);
    // Inelastic: the object never moves away from the wall (a bounce would, at ~1 m/s).
    const double nx = walls[w].vx / 1.5, ny = walls[w].vy / 1.5;
    double outward = 0;
    for (int k = 0; k < 20; ++k) {
      Drive(m, s, 1, 0, 0);
      outward = std::max(outward, -(nx * s.object_vx(0, 0) + ny * s.object_vy(0, 0)));
    }
    EXPECT_LT(outward, 0.01) << "bounced off wall " << w;
    const double reach = std::max(std::abs(s.object_x(0, 0)), std::abs(s.object_y(0, 0))) + r;
    EXPECT_LE(reach, L + m.contact_slop_m + 1e-4) << "through wall " << w;
    EXPECT_GE(reach, L - 0.003) << "bounced off wall " << w;
  }
}

TEST(EffectsTest, RobotDrivingIntoASideOnRobotStopsAtContact) {
  // Robot 1 stands across robot 0's path; it cannot slide sideways, so robot 0 stalls at it.
  const model::Model m = MakeModel(2, 1, 0, 0);
  BatchState s(m, {.num_envs = 1, .seed = 1});
  const double d = 2 * m.robot_radius_m + 0.05;
  SetConfiguration(m, s, 0, MakeConfig(m, {{0, 0, 0}, {d, 0, std::numbers::pi / 2}}, {{-3, 3}},
                                       {WeightClass::kLight}));
  Actions a(s);
  a.SetContinuous(0, 0, m.max_speed_mps, 0);
  a.SetContinuous(0, 1, 0, 0);
  double closest = 1e9, backwards = 0;
  for (int k = 0; k < 30; ++k) {
    Step(m, s, a, nullptr, {.auto_reset = false});
    closest = std::min<double>(closest, s.robot_x(0, 1) - s.robot_x(0, 0));
    backwards = std::max<double>(backwards, -s.robot_vx(0, 0));
  }
  EXPECT_LT(backwards, 1e-3) << "robot 0 bounced back";  // inelastic
  EXPECT_GE(closest, 2 * m.robot_radius_m - m.contact_slop_m - 1e-4) << "robots overlap";
  EXPECT_LE(closest, 2 * m.robot_radius_m + 0.002) << "robot 0 stopped short or bounced";
  EXPECT_NEAR(s.robot_y(0, 1), 0.0, 1e-6);  // side-on: not pushed sideways
}

TEST(EffectsTest, RobotsSideBySideTurningInPlaceStayCalm) {
  // Two robots side by side, touching, both turning in place: the contact normal is nearly
  // perpendicular to both headings, where a robot's true effective mass along it diverges
  // (it cannot slide sideways). Solved with that mass, such a pair launched robots at tens of
  // m/s (seen in a prioritized episode of eval_3L1M1H_3R); nothing here may move fast.
  const model::Model m = MakeModel(2, 1, 0, 0);
  for (const double turn1 : {1.0, -1.0}) {
    for (const double overlap : {0.0, 0.002}) {
      SCOPED_TRACE(turn1 * 10 + overlap);
      BatchState s(m, {.num_envs = 1, .seed = 1});
      const double d = 2 * m.robot_radius_m - overlap, th = 2.4589;
      SetConfiguration(m, s, 0, MakeConfig(m, {{0, 0, th}, {d * std::sin(th), -d * std::cos(th),
                                                            th - 0.0034}},
                                           {{-3, 3}}, {WeightClass::kLight}));
      Actions a(s);
      a.SetContinuous(0, 0, 0, m.max_yaw_rate_radps);
      a.SetContinuous(0, 1, 0, static_cast<float>(turn1) * m.max_yaw_rate_radps);
      double fastest = 0;
      for (int k = 0; k < 20; ++k) {
        Step(m, s, a, nullptr, {.auto_reset = false});
        for (int i = 0; i < 2; ++i) {
          fastest = std::max<double>(fastest, std::hypot(s.robot_vx(0, i), s.robot_vy(0, i)));
        }
      }
      EXPECT_LT(fastest, m.max_speed_mps) << "a robot was launched";
    }
  }
}

TEST(EffectsTest, ObjectHitsObjectInelastically) {
  // Equal masses, inelastic: right after the hit both move at v/2 (momentum conserved, no
  // bounce). A doubled impulse would stop the striker (elastic exchange); none lets it pass.
  const model::Model m = MakeModel(1, 2, 0, 0);
  BatchState s(m, {.num_envs = 1, .seed = 1});
  const double gap = 0.02;
  const float v0 = 1.0f;
  SetConfiguration(m, s, 0, MakeConfig(m, {{-3, -3, 0}}, {{0, 0}, {2 * m.object_radius_m + gap, 0}},
                                       {WeightClass::kLight, WeightClass::kLight}));
  s.ovx[s.R(0, 0)] = v0;
  Drive(m, s, 1, 0, 0);  // contact happens during this step
  const double mu_g = m.spec.objects.ground_friction * m.spec.physics.gravity_mps2;
  // Friction takes at most mu g * dt off the pair's momentum per unit mass.
  const double p = s.object_vx(0, 0) + s.object_vx(0, 1);
  EXPECT_NEAR(p, v0 - 2 * mu_g * m.control_dt_s, mu_g * m.control_dt_s);
  EXPECT_NEAR(s.object_vx(0, 0), s.object_vx(0, 1), 0.02);  // moving together
  EXPECT_GT(s.object_vx(0, 0), 0.05);  // the striker is not stopped (elastic exchange)
  EXPECT_GE(s.object_x(0, 1) - s.object_x(0, 0), 2 * m.object_radius_m - m.contact_slop_m - 1e-4);
}

TEST(EffectsTest, ContactFrictionLimitsTheTangentialImpulse) {
  // An oblique hit on the +x wall at (0.5, 1.0) m/s: the normal impulse m * 0.5 allows at most
  // mu_c * 0.5 = 0.15 m/s of tangential speed change (sticking would take 1/3 of 1.0 m/s), so
  // with contact friction the object's vy drops by 0.15 m/s more than without.
  auto vy_drop = [](double mu_c) {
    model::ScenarioSpec spec;
    spec.name = "wall";
    spec.robots.count = 1;
    spec.objects.light = 1;
    spec.physics.contact_friction = mu_c;
    const model::Model m = model::Compile(spec);
    BatchState s(m, {.num_envs = 1, .seed = 1});
    const double x = m.arena_half_extent_m - m.object_radius_m - 0.005;
    SetConfiguration(m, s, 0, MakeConfig(m, {{-3, -3, 0}}, {{x, -2}}, {WeightClass::kLight}));
    s.ovx[s.R(0, 0)] = 0.5f;
    s.ovy[s.R(0, 0)] = 1.0f;
    Drive(m, s, 1, 0, 0);
    return 1.0 - s.object_vy(0, 0);
  };
  const double with = vy_drop(0.3), without = vy_drop(0.0);
  EXPECT_NEAR(with - without, 0.3 * 0.5, 0.02) << "with " << with << ", without " << without;
}

TEST(EffectsTest, TractionLimitsTheRobotsAcceleration) {
  // From rest, full throttle: each sub-step adds at most F h / m of speed until top speed.
  const model::Model m = MakeModel(1, 1, 0, 0);
  BatchState s(m, {.num_envs = 1, .seed = 1});
  SetConfiguration(m, s, 0, MakeConfig(m, {{0, 0, 0}}, {{2, 2}}, {WeightClass::kLight}));
  Drive(m, s, 1, m.max_speed_mps, 0);
  const double h = m.substep_dt_s, dv = 2 * m.wheel_force_max_n * h / m.robot_mass_kg;
  double v = 0, x = 0;
  for (int k = 0; k < m.substeps; ++k) {
    v = std::min<double>(v + dv, m.max_speed_mps);
    x += h * v;
  }
  EXPECT_NEAR(s.robot_x(0, 0), x, 1e-5);
  EXPECT_NEAR(s.robot_vx(0, 0), v, 1e-5);
}

TEST(EffectsTest, WheelSpeedLimitHoldsForAnyCommand) {
  const model::Model m = MakeModel(1, 1, 0, 0);
  BatchState s(m, {.num_envs = 1, .seed = 1});
  SetConfiguration(m, s, 0, MakeConfig(m, {{0, 0, 0}}, {{2, 2}}, {WeightClass::kLight}));
  Drive(m, s, 10, 5.0f, 0);  // far above the limit
  EXPECT_NEAR(s.robot_vx(0, 0), m.max_speed_mps, 1e-5);
  // Turning while driving: both wheels within the limit, |v| + ht |w| = v_max.
  Drive(m, s, 10, m.max_speed_mps, m.max_yaw_rate_radps);
  const double v = std::hypot(s.robot_vx(0, 0), s.robot_vy(0, 0));
  EXPECT_NEAR(v + m.half_track_m * std::abs(s.robot_omega(0, 0)), m.max_speed_mps, 1e-4);
  EXPECT_GT(s.robot_omega(0, 0), 0.5);
}

TEST(EffectsTest, NarrowTrackRobotTurnsAtExactlyItsYawLimit) {
  // A 1 cm track: the yaw mode is ~800x stiffer to drive than the forward mode. Wheel by
  // wheel, the solver let such a robot overshoot its limit (1.92 for 1.82 rad/s).
  const model::Model m = ModelWith([](model::ScenarioSpec& s) { s.robots.wheel_track_m = 0.01; });
  BatchState s(m, {.num_envs = 1, .seed = 1});
  SetConfiguration(m, s, 0, MakeConfig(m, {{0, 0, 0}, {1, 1, 0}}, {{2, 2}, {-2, 2}},
                                       {WeightClass::kLight, WeightClass::kLight}));
  double fastest = 0;
  for (int k = 0; k < 100; ++k) {
    const float w = k % 20 < 10 ? m.max_yaw_rate_radps : -m.max_yaw_rate_radps;
    Drive(m, s, 1, k < 60 ? 0.0f : 0.2f, w);
    fastest = std::max<double>(fastest, std::abs(s.robot_omega(0, 0)));
  }
  EXPECT_LE(fastest, m.max_yaw_rate_radps + 1e-4);
  EXPECT_GT(fastest, 0.2);  // it does turn (traction limits how fast it spins up)
}

TEST(EffectsTest, HeadingRotatesExactlyForLargeAnglesPerSubstep) {
  // A robot spinning at 100 rad/s (e.g. after a hit) turns 2.5 rad per sub-step; its motors
  // brake the spin by a fixed amount per sub-step (both wheels at their traction limits).
  const model::Model m = MakeModel(1, 1, 0, 0);
  BatchState s(m, {.num_envs = 1, .seed = 1});
  SetConfiguration(m, s, 0, MakeConfig(m, {{0, 0, 0}}, {{2, 2}}, {WeightClass::kLight}));
  s.rw[s.R(0, 0)] = 100.0f;
  Drive(m, s, 1, 0, 0);
  const double h = m.substep_dt_s;
  const double dw = 2 * m.wheel_force_max_n * h * m.half_track_m * m.robot_inv_inertia;
  double w = 100, theta = 0;
  for (int k = 0; k < m.substeps; ++k) {
    w -= dw;
    theta += h * w;
  }
  EXPECT_NEAR(s.robot_omega(0, 0), w, 1e-3);
  EXPECT_NEAR(std::remainder(s.robot_theta(0, 0) - theta, 2 * std::numbers::pi), 0.0, 1e-4);
  EXPECT_NEAR(std::hypot(s.robot_cos(0, 0), s.robot_sin(0, 0)), 1.0, 1e-6);
}

}  // namespace
}  // namespace sim
