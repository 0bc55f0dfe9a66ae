// Tests of the semantic checks (model::Validate) and of Compile's derived quantities.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>

#include "model/builtin_scenarios.h"
#include "model/error.h"
#include "model/model.h"
#include "model/spec_yaml.h"

namespace model {
namespace {

using ::testing::HasSubstr;

/// A valid spec to break one field at a time (programmatic: no line numbers).
ScenarioSpec Train() {
  ScenarioSpec s = LoadScenario("train");
  s.source = {};
  return s;
}

/// The message Validate throws for `spec`; fails the test if it passes.
std::string ValidateError(const ScenarioSpec& spec) {
  try {
    Validate(spec);
  } catch (const SpecError& e) {
    return e.what();
  }
  ADD_FAILURE() << "expected a SpecError";
  return "<no error>";
}

/// The message Compile throws for YAML `text` loaded as "test.yaml".
std::string CompileError(const std::string& text) {
  try {
    Compile(LoadSpecFromString(text, "test.yaml"));
  } catch (const SpecError& e) {
    return e.what();
  }
  ADD_FAILURE() << "expected a SpecError for:\n" << text;
  return "<no error>";
}

// ---------------------------------------------------------------------------------------------
// Compile's derived quantities.

TEST(Compile, TrainScenarioDerivedQuantities) {
  const Model m = Compile(LoadScenario("train"));
  EXPECT_EQ(m.num_robots, 3);
  EXPECT_EQ(m.num_objects, 4);
  EXPECT_EQ(m.num_bodies, 7);
  // Robots needed = ceil(mu m g / F) = ceil(0.4 * m * 9.81 / 10).
  EXPECT_EQ(m.class_robots_needed[static_cast<int>(WeightClass::kLight)], 1);   // 0.39
  EXPECT_EQ(m.class_robots_needed[static_cast<int>(WeightClass::kMedium)], 2);  // 1.37
  EXPECT_EQ(m.class_robots_needed[static_cast<int>(WeightClass::kHeavy)], 8);   // 7.85
  EXPECT_TRUE(m.class_transportable[static_cast<int>(WeightClass::kLight)]);
  EXPECT_TRUE(m.class_transportable[static_cast<int>(WeightClass::kMedium)]);
  EXPECT_FALSE(m.class_transportable[static_cast<int>(WeightClass::kHeavy)]);
  EXPECT_EQ(m.num_transportable, 3);
  EXPECT_FLOAT_EQ(m.class_friction_force_n[static_cast<int>(WeightClass::kHeavy)],
                  0.4f * 20.0f * 9.81f);
  EXPECT_EQ(m.base_classes,
            (std::vector<WeightClass>{WeightClass::kLight, WeightClass::kLight,
                                      WeightClass::kMedium, WeightClass::kHeavy}));
  EXPECT_FLOAT_EQ(m.substep_dt_s, 0.025f);
  EXPECT_FLOAT_EQ(m.wheel_force_max_n, 5.0f);
}

TEST(Compile, HeavyIsNotTransportableEvenWithFourRobots) {
  const Model m = Compile(LoadScenario("eval_3L2M1H_4R"));
  EXPECT_EQ(m.num_robots, 4);
  EXPECT_TRUE(m.class_transportable[static_cast<int>(WeightClass::kMedium)]);
  EXPECT_FALSE(m.class_transportable[static_cast<int>(WeightClass::kHeavy)]);
  EXPECT_EQ(m.num_transportable, 5);
}

TEST(Compile, VmasLikePackageNeedsTheWholeTeam) {
  const Model m = Compile(LoadScenario("vmas_transport_like"));
  EXPECT_EQ(m.class_robots_needed[static_cast<int>(WeightClass::kHeavy)], 4);
  EXPECT_TRUE(m.class_transportable[static_cast<int>(WeightClass::kHeavy)]);
  EXPECT_EQ(m.num_transportable, 1);
}

TEST(Compile, FingerprintDependsOnTheResolvedSpec) {
  ScenarioSpec a = LoadScenario("train");
  ScenarioSpec b = a;
  b.source = {};  // Source info is not part of the scenario.
  EXPECT_EQ(Compile(a).fingerprint, Compile(b).fingerprint);
  b.task.goal_radius_m = 0.11;
  EXPECT_NE(Compile(a).fingerprint, Compile(b).fingerprint);
}

TEST(Validate, AcceptsEveryShippedScenario) {
  for (const std::string& name : BuiltinScenarioNames()) {
    SCOPED_TRACE(name);
    EXPECT_NO_THROW(Validate(LoadScenario(name)));
  }
}

// ---------------------------------------------------------------------------------------------
// Field ranges.

TEST(Validate, NegativeMassWithLineFromTheFile) {
  EXPECT_EQ(CompileError("name: t\nrobots:\n  count: 3\n  mass_kg: -1.5\nobjects: {light: 1}\n"),
            "test.yaml:4: robots.mass_kg: must be positive (got -1.5)");
  EXPECT_THAT(CompileError("name: t\nrobots: {count: 3}\nobjects: {light: 1, heavy_mass_kg: 0}\n"),
              HasSubstr("test.yaml:3: objects.heavy_mass_kg: must be positive (got 0)"));
}

TEST(Validate, RobotCount) {
  EXPECT_EQ(CompileError("name: t\nrobots: {count: 0}\nobjects: {light: 1}\n"),
            "test.yaml:2: robots.count: must be at least 1 (got 0)");
  ScenarioSpec s = Train();
  s.robots.count = 65;
  EXPECT_EQ(ValidateError(s), "<spec>: robots.count: must be at most 64 (got 65)");
}

TEST(Validate, ObjectCounts) {
  EXPECT_EQ(CompileError("name: t\nrobots: {count: 3}\nobjects:\n  light: 0\n"),
            "test.yaml:3: objects: a scenario needs at least one object (got light 0 + medium 0 "
            "+ heavy 0)");
  EXPECT_THAT(CompileError("name: t\nrobots: {count: 3}\nobjects: {}\n"),
              HasSubstr("objects: a scenario needs at least one object"));
  ScenarioSpec s = Train();
  s.objects.medium = -1;
  EXPECT_THAT(ValidateError(s), HasSubstr("objects.medium: must be at least 0 (got -1)"));
  s = Train();
  s.objects.light = 40;
  s.objects.heavy = 40;
  EXPECT_THAT(ValidateError(s),
              HasSubstr("objects: at most 64 objects are supported (got 81: light 40 + medium 1 "
                        "+ heavy 40)"));
}

TEST(Validate, GoalRadiusMustBePositive) {
  EXPECT_EQ(CompileError("name: t\nrobots: {count: 3}\nobjects: {light: 1}\n"
                         "task: {goal_radius_m: 0}\n"),
            "test.yaml:4: task.goal_radius_m: must be positive (got 0)");
  ScenarioSpec s = Train();
  s.task.goal_radius_m = -0.1;
  EXPECT_THAT(ValidateError(s), HasSubstr("task.goal_radius_m: must be positive (got -0.1)"));
}

TEST(Validate, NonFiniteValuesFromCode) {
  ScenarioSpec s = Train();
  s.robots.max_speed_mps = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THAT(ValidateError(s),
              HasSubstr("robots.max_speed_mps: must be a finite number (got nan)"));
  s = Train();
  s.physics.contact_friction = std::numeric_limits<double>::infinity();
  EXPECT_THAT(ValidateError(s),
              HasSubstr("physics.contact_friction: must be a finite number (got inf)"));
  s = Train();
  s.physics.position_correction = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THAT(ValidateError(s), HasSubstr("physics.position_correction: must be a finite number"));
}

TEST(Validate, MagnitudesStayInTheSupportedRange) {
  ScenarioSpec s = Train();
  s.objects.light_mass_kg = 1e300;
  EXPECT_THAT(ValidateError(s),
              HasSubstr("objects.light_mass_kg: is outside the supported range [1e-06, 1e+06] "
                        "(got 1e+300)"));
  s = Train();
  s.robots.mass_kg = 1e-9;
  EXPECT_THAT(ValidateError(s), HasSubstr("robots.mass_kg: is outside the supported range"));
}

TEST(Validate, TeamSizeNeededMustBeSane) {
  ScenarioSpec s = Train();
  s.robots.max_push_force_n = 1e-6;
  EXPECT_EQ(ValidateError(s),
            "<spec>: objects.light_mass_kg: moving one light object would take 3.92e+06 robots "
            "(ground friction 3.92 N / push force 1e-06 N); at most 1e+06 are supported");
}

TEST(Validate, TaskAndPhysicsRanges) {
  struct Case {
    void (*edit)(ScenarioSpec&);
    const char* message;
  };
  const Case cases[] = {
      {[](ScenarioSpec& s) { s.task.episode_steps = 0; },
       "task.episode_steps: must be at least 1 (got 0)"},
      {[](ScenarioSpec& s) { s.task.episode_steps = 2'000'000; },
       "task.episode_steps: must be at most 1000000 (got 2000000)"},
      {[](ScenarioSpec& s) { s.task.control_period_s = 0; },
       "task.control_period_s: must be positive (got 0)"},
      {[](ScenarioSpec& s) { s.physics.substeps = 0; },
       "physics.substeps: must be at least 1 (got 0)"},
      {[](ScenarioSpec& s) { s.physics.substeps = 101; },
       "physics.substeps: must be at most 100 (got 101)"},
      {[](ScenarioSpec& s) { s.physics.solver_iterations = 0; },
       "physics.solver_iterations: must be at least 1 (got 0)"},
      {[](ScenarioSpec& s) { s.physics.relax_iterations = -1; },
       "physics.relax_iterations: must be at least 0 (got -1)"},
      {[](ScenarioSpec& s) { s.physics.position_correction = 1.5; },
       "physics.position_correction: must be between 0 and 1 (got 1.5)"},
      {[](ScenarioSpec& s) { s.physics.contact_slop_m = -0.001; },
       "physics.contact_slop_m: must not be negative (got -0.001)"},
      {[](ScenarioSpec& s) { s.physics.speculative_margin_m = -1; },
       "physics.speculative_margin_m: must be positive (got -1)"},
      {[](ScenarioSpec& s) { s.physics.max_correction_speed_mps = -1; },
       "physics.max_correction_speed_mps: must be positive (got -1)"},
      {[](ScenarioSpec& s) { s.physics.gravity_mps2 = 0; },
       "physics.gravity_mps2: must be positive (got 0)"},
      {[](ScenarioSpec& s) { s.objects.ground_friction = -0.1; },
       "objects.ground_friction: must not be negative (got -0.1)"},
      {[](ScenarioSpec& s) { s.robots.wheel_track_m = 0; },
       "robots.wheel_track_m: must be positive (got 0)"},
      {[](ScenarioSpec& s) { s.robots.footprint_width_m = -0.3; },
       "robots.footprint_width_m: must be positive (got -0.3)"},
      {[](ScenarioSpec& s) { s.layout.robot_offset_max_m = -0.5; },
       "layout.robot_offset_max_m: must not be negative (got -0.5)"},
      {[](ScenarioSpec& s) { s.layout.goal_ring_radius_m = -3; },
       "layout.goal_ring_radius_m: must not be negative (got -3)"},
      {[](ScenarioSpec& s) { s.layout.arena_half_extent_m = 0; },
       "layout.arena_half_extent_m: must be positive (got 0)"},
      {[](ScenarioSpec& s) { s.version = 2; },
       "version: unsupported format version 2; only version 1 exists"},
      {[](ScenarioSpec& s) { s.name.clear(); }, "name: must be a non-empty string (got '')"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.message);
    ScenarioSpec s = Train();
    c.edit(s);
    EXPECT_EQ(ValidateError(s), std::string("<spec>: ") + c.message);
  }
  ScenarioSpec ok = Train();
  ok.physics.relax_iterations = 0;       // Allowed: no relaxation pass.
  ok.objects.ground_friction = 0;        // Allowed: frictionless floor.
  ok.physics.position_correction = 1;    // Allowed: full correction.
  ok.layout.robot_offset_max_m = 0;
  EXPECT_NO_THROW(Validate(ok));
}

// ---------------------------------------------------------------------------------------------
// Solver limits (derived in model/spec.h).

TEST(ValidateSolverLimits, HugeControlPeriodIsRejectedWithFileAndLine) {
  // Passed validation and then stopped rollouts with a non-finite value.
  EXPECT_EQ(CompileError("name: t\nrobots: {count: 3}\nobjects: {light: 1}\n"
                         "task: {control_period_s: 10000}\n"),
            "test.yaml:4: task.control_period_s: bodies can tunnel through each other: in one "
            "sub-step h = control_period_s 10000 s / substeps 4 = 2.5e+03 s two bodies close by "
            "up to (2 * max_speed_mps 0.26 + max_correction_speed_mps 0.5) * h = 2.55e+03 m > "
            "speculative_margin_m 0.05 m (use more substeps)");
  // More sub-steps make the same period valid (T: 0.52 * 0.196 = 0.1 m > 0.05; 0.0255 ok).
  ScenarioSpec s = Train();
  s.task.control_period_s = 0.4;
  EXPECT_THAT(ValidateError(s), HasSubstr("bodies can tunnel"));
  s.physics.substeps = 16;
  EXPECT_NO_THROW(Validate(s));
}

TEST(ValidateSolverLimits, TunnellingBlamesTheFieldTheFileGave) {
  EXPECT_THAT(CompileError("name: t\nrobots: {count: 3, max_speed_mps: 2.0}\n"
                           "objects: {light: 1}\n"),
              HasSubstr("test.yaml:2: robots.max_speed_mps: bodies can tunnel"));
  EXPECT_THAT(CompileError("name: t\nrobots: {count: 3}\nobjects: {light: 1}\n"
                           "physics: {speculative_margin_m: 0.02}\n"),
              HasSubstr("test.yaml:4: physics.speculative_margin_m: bodies can tunnel"));
}

TEST(ValidateSolverLimits, RotationPerSubstep) {
  ScenarioSpec s = Train();
  s.robots.max_yaw_rate_radps = 21;  // 21 * 0.025 = 0.525 rad per sub-step
  EXPECT_EQ(ValidateError(s),
            "<spec>: task.control_period_s: a robot turns by max_yaw_rate_radps 21 rad/s * "
            "sub-step h = control_period_s 0.1 s / substeps 4 = 0.025 s = 0.525 rad per sub-step "
            "> 0.5 rad: it moves along its start heading for a whole sub-step (use more "
            "substeps)");
  s.robots.max_yaw_rate_radps = 20;  // 0.5 rad: allowed
  EXPECT_NO_THROW(Validate(s));
}

TEST(ValidateSolverLimits, LightRobotsWhoseMotorsOverpowerContacts) {
  // The 1 g robot overlapped objects by 2.5 cm.
  EXPECT_EQ(CompileError("name: t\nrobots:\n  count: 3\n  mass_kg: 0.001\nobjects: {light: 1}\n"),
            "test.yaml:4: robots.mass_kg: the motors overpower the contacts: full traction "
            "changes the robot's speed by max_push_force_n 10 N * h / mass_kg 0.001 kg = 250 m/s "
            "in one sub-step h = control_period_s 0.1 s / substeps 4 = 0.025 s, more than a full "
            "reversal 2 * max_speed_mps = 0.52 m/s (robots then push into what they touch by "
            "more than 1 cm)");
  ScenarioSpec s = Train();
  s.robots.mass_kg = 0.48;  // 10 * 0.025 / 0.48 = 0.521 > 0.52
  EXPECT_THAT(ValidateError(s), HasSubstr("robots.mass_kg: the motors overpower"));
  s.robots.mass_kg = 0.5;   // 0.5 m/s: allowed (measured: overlaps below 3.4 mm)
  EXPECT_NO_THROW(Validate(s));
}

TEST(ValidateSolverLimits, MarginSlopCorrectionAndWheels) {
  struct Case {
    void (*edit)(ScenarioSpec&);
    const char* message;
  };
  const Case cases[] = {
      {[](ScenarioSpec& s) { s.physics.speculative_margin_m = 0.151; },
       "physics.speculative_margin_m: speculative_margin_m must be at most the smallest disc "
       "radius 0.15 m"},
      {[](ScenarioSpec& s) { s.physics.contact_slop_m = 0.006; },
       "physics.contact_slop_m: must be at most 0.005 m"},
      {[](ScenarioSpec& s) { s.physics.position_correction = 0; },
       "physics.position_correction: must be positive: with 0 no penetration is ever pushed "
       "out (got 0)"},
      {[](ScenarioSpec& s) { s.physics.max_correction_speed_mps = 0; },
       "physics.max_correction_speed_mps: must be positive (got 0)"},
      {[](ScenarioSpec& s) { s.robots.wheel_track_m = 0.33; },
       "robots.wheel_track_m: wheel_track_m must be at most the collision disc's diameter 2 * "
       "0.16 m"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.message);
    ScenarioSpec s = Train();
    c.edit(s);
    EXPECT_THAT(ValidateError(s), HasSubstr(c.message));
  }
  ScenarioSpec ok = Train();
  ok.robots.wheel_track_m = 0.01;        // Physics holds (tests/sim/effects_test.cpp).
  ok.physics.relax_iterations = 0;       // Physics holds (no-slip is structural).
  ok.physics.contact_slop_m = 0.005;
  ok.physics.speculative_margin_m = 0.15;
  EXPECT_NO_THROW(Validate(ok));
}

// ---------------------------------------------------------------------------------------------
// Layout feasibility.

TEST(ValidateLayout, TooManyRobotsOnASmallRing) {
  ScenarioSpec s = Train();
  s.robots.count = 12;
  s.layout.robot_ring_radius_m = 0.3;
  s.layout.object_ring_radius_m = 2.0;
  EXPECT_EQ(ValidateError(s),
            "<spec>: layout.robot_ring_radius_m: 12 robots of radius 0.16 m do not fit on a ring "
            "of radius 0.3 m (neighbour spacing 0.155 m < 0.32 m)");
  // Radius 0.65 m: spacing 2 * 0.65 * sin(pi / 12) = 0.336 m > 0.32 m.
  s.layout.robot_ring_radius_m = 0.65;
  EXPECT_NO_THROW(Validate(s));
}

TEST(ValidateLayout, OneRobotNeedsNoRingSpacing) {
  ScenarioSpec s = Train();
  s.robots.count = 1;
  s.layout.robot_ring_radius_m = 0;
  EXPECT_NO_THROW(Validate(s));
}

TEST(ValidateLayout, TooManyObjectsOnTheRing) {
  const std::string msg = CompileError(
      "name: t\nrobots: {count: 3}\nobjects: {light: 30}\nlayout:\n  object_ring_radius_m: 1.4\n");
  EXPECT_EQ(msg,
            "test.yaml:5: layout.object_ring_radius_m: 30 objects of radius 0.15 m do not fit on "
            "a ring of radius 1.4 m (neighbour spacing 0.293 m < 0.3 m)");
}

TEST(ValidateLayout, RingsTooClose) {
  EXPECT_EQ(CompileError("name: t\nrobots: {count: 3}\nobjects: {light: 2}\n"
                         "layout: {object_ring_radius_m: 1.2}\n"),
            "test.yaml:4: layout.object_ring_radius_m: the object ring (radius 1.2 m) is too "
            "close to the robot ring (radius 1 m): robots and objects can overlap (ring gap 0.2 m "
            "<= robot radius + object radius 0.31 m)");
  // Objects inside the robot ring are fine if the gap is large enough.
  ScenarioSpec s = Train();
  s.layout.robot_ring_radius_m = 2.0;
  s.layout.object_ring_radius_m = 1.0;
  EXPECT_NO_THROW(Validate(s));
  s.layout.object_ring_radius_m = 1.75;
  EXPECT_THAT(ValidateError(s), HasSubstr("is too close to the robot ring"));
}

TEST(ValidateLayout, FileSourcedErrorsNameFileAndLine) {
  const std::string path =
      (std::filesystem::temp_directory_path() / "tihdp_validate_test_layout.yaml").string();
  {
    std::ofstream out(path);
    out << "version: 1\nname: crowded\nrobots:\n  count: 12\nobjects:\n  light: 2\n"
           "layout:\n  robot_ring_radius_m: 0.3\n";
  }
  try {
    Compile(LoadSpecFromFile(path));
    ADD_FAILURE() << "no error";
  } catch (const SpecError& e) {
    EXPECT_EQ(std::string(e.what()),
              path + ":8: layout.robot_ring_radius_m: 12 robots of radius 0.16 m do not fit on a "
                     "ring of radius 0.3 m (neighbour spacing 0.155 m < 0.32 m)");
    EXPECT_EQ(e.line(), 8);
  }
  std::filesystem::remove(path);
}

TEST(ValidateLayout, ArenaTooSmall) {
  EXPECT_EQ(CompileError("name: t\nrobots: {count: 3}\nobjects: {light: 2}\n"
                         "layout: {arena_half_extent_m: 1.5}\n"),
            "test.yaml:4: layout.arena_half_extent_m: robots can leave the arena: robot ring 1 m "
            "+ offset 0.5 m + radius 0.16 m = 1.66 m > arena half extent 1.5 m");
  ScenarioSpec s = Train();
  s.layout.arena_half_extent_m = 2.0;
  EXPECT_THAT(ValidateError(s),
              HasSubstr("objects can leave the arena: object ring 2 m + offset 0.3 m + radius "
                        "0.15 m = 2.45 m > arena half extent 2 m"));
  s.layout.arena_half_extent_m = 3.1;
  EXPECT_THAT(ValidateError(s),
              HasSubstr("goals can leave the arena: goal ring 3 m + radius 0.15 m = 3.15 m > "
                        "arena half extent 3.1 m"));
  s.layout.arena_half_extent_m = 3.15;  // Exactly touching the wall is allowed.
  EXPECT_NO_THROW(Validate(s));
}

}  // namespace
}  // namespace model
