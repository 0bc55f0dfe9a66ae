// The optional explicit initial configuration of a scenario (model/spec.h, InitialSpec): YAML
// round trip, strict parsing with file and line, and the semantic checks.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <string>

#include "model/error.h"
#include "model/model.h"
#include "model/spec_yaml.h"

namespace model {
namespace {

using ::testing::HasSubstr;

constexpr const char* kBase = R"(version: 1
name: tiny
robots:
  count: 2
objects:
  light: 1
  heavy: 1
)";

constexpr const char* kInitial = R"(initial:
  robots:
    - {x_m: 1.0, y_m: 0.0, theta_rad: 0.5}
    - {x_m: -1.0, y_m: 0.25, theta_rad: -3.0}
  objects:
    - {x_m: 2.0, y_m: 0.1, goal_x_m: 3.0, goal_y_m: 0.0, class: light}
    - {x_m: -2.0, y_m: 0.0, goal_x_m: -3.0, goal_y_m: 0.5, class: heavy}
)";

std::string CompileError(const std::string& text) {
  try {
    Compile(LoadSpecFromString(text, "test.yaml"));
  } catch (const SpecError& e) {
    return e.what();
  }
  ADD_FAILURE() << "expected a SpecError for:\n" << text;
  return "<no error>";
}

TEST(InitialSpec, AbsentByDefault) {
  EXPECT_FALSE(LoadSpecFromString(kBase, "t").initial.has_value());
}

TEST(InitialSpec, ParsesEveryField) {
  const ScenarioSpec s = LoadSpecFromString(std::string(kBase) + kInitial, "t");
  ASSERT_TRUE(s.initial);
  ASSERT_EQ(s.initial->robots.size(), 2u);
  EXPECT_EQ(s.initial->robots[1].x_m, -1.0);
  EXPECT_EQ(s.initial->robots[1].y_m, 0.25);
  EXPECT_EQ(s.initial->robots[1].theta_rad, -3.0);
  ASSERT_EQ(s.initial->objects.size(), 2u);
  EXPECT_EQ(s.initial->objects[1].goal_y_m, 0.5);
  EXPECT_EQ(s.initial->objects[1].weight_class, "heavy");
  EXPECT_EQ(s.source.line_of.at("initial.robots[1].theta_rad"), 11);
  EXPECT_NO_THROW(Compile(s));
}

TEST(InitialSpec, RoundTripsBitForBit) {
  ScenarioSpec s = LoadSpecFromString(std::string(kBase) + kInitial, "t");
  s.initial->robots[0].x_m = 0.1 + 0.2;  // not a short decimal
  s.initial->objects[0].y_m = 1.0 / 3.0;
  s.initial->robots[1].theta_rad = -3.141592653589793;
  const std::string text = SaveSpecToString(s);
  const ScenarioSpec back = LoadSpecFromString(text, "back");
  ASSERT_TRUE(back.initial);
  EXPECT_EQ(back.initial->robots[0].x_m, 0.1 + 0.2);
  EXPECT_EQ(back.initial->objects[0].y_m, 1.0 / 3.0);
  EXPECT_EQ(back.initial->robots[1].theta_rad, -3.141592653589793);
  EXPECT_EQ(SaveSpecToString(back), text);
  // The fingerprint covers the configuration: a changed start is a different scenario.
  ScenarioSpec moved = back;
  moved.initial->robots[0].x_m += 1e-9;
  EXPECT_NE(Compile(back).fingerprint, Compile(moved).fingerprint);
}

TEST(InitialSpec, StrictParsing) {
  const std::string base(kBase);
  EXPECT_THAT(CompileError(base + "initial:\n  robots: []\n"),
              HasSubstr("initial.objects: required field is missing"));
  EXPECT_THAT(CompileError(base + "initial: 3\n"), HasSubstr("initial: expected a map"));
  EXPECT_THAT(CompileError(base + "initial:\n  robots: {x_m: 1}\n  objects: []\n"),
              HasSubstr("initial.robots: expected a list"));
  EXPECT_THAT(CompileError(base + "initial:\n  robots:\n    - {x_m: 1.0, y_m: 0.0}\n  objects: []\n"),
              HasSubstr("test.yaml:10: initial.robots[0].theta_rad: required field is missing"));
  EXPECT_THAT(
      CompileError(base + "initial:\n  robots:\n    - {x_m: 1.0, y_m: 0.0, thetarad: 0}\n  objects: []\n"),
      HasSubstr("initial.robots[0].thetarad: unknown key 'thetarad' (did you mean 'theta_rad'?)"));
  EXPECT_THAT(CompileError(base +
                           "initial:\n  robots:\n    - {x_m: .nan, y_m: 0.0, theta_rad: 0}\n"
                           "  objects: []\n"),
              HasSubstr("initial.robots[0].x_m: must be a finite number"));
  EXPECT_THAT(CompileError(base + "initial:\n  robots:\n    - 4\n  objects: []\n"),
              HasSubstr("initial.robots[0]: expected a map of x_m, y_m, theta_rad"));
}

TEST(InitialSpec, SemanticChecks) {
  const std::string base(kBase);
  auto with = [&](const std::string& robots, const std::string& objects) {
    return base + "initial:\n  robots:\n" + robots + "  objects:\n" + objects;
  };
  const std::string r2 =
      "    - {x_m: 1.0, y_m: 0.0, theta_rad: 0.5}\n    - {x_m: -1.0, y_m: 0.0, theta_rad: 0}\n";
  const std::string o2 =
      "    - {x_m: 2.0, y_m: 0.0, goal_x_m: 3.0, goal_y_m: 0.0, class: light}\n"
      "    - {x_m: -2.0, y_m: 0.0, goal_x_m: -3.0, goal_y_m: 0.0, class: heavy}\n";
  EXPECT_THAT(CompileError(with("    - {x_m: 1.0, y_m: 0.0, theta_rad: 0.5}\n", o2)),
              HasSubstr("initial.robots: has 1 entries but robots.count is 2"));
  EXPECT_THAT(CompileError(with(r2, "    - {x_m: 2.0, y_m: 0.0, goal_x_m: 3.0, goal_y_m: 0.0, class: light}\n")),
              HasSubstr("initial.objects: has 1 entries but objects.light + medium + heavy is 2"));
  EXPECT_THAT(CompileError(with(r2,
                                "    - {x_m: 2.0, y_m: 0.0, goal_x_m: 3.0, goal_y_m: 0.0, class: light}\n"
                                "    - {x_m: -2.0, y_m: 0.0, goal_x_m: -3.0, goal_y_m: 0.0, class: light}\n")),
              HasSubstr("initial.objects: has 2 light objects but objects.light is 1"));
  EXPECT_THAT(CompileError(with(r2,
                                "    - {x_m: 2.0, y_m: 0.0, goal_x_m: 3.0, goal_y_m: 0.0, class: light}\n"
                                "    - {x_m: -2.0, y_m: 0.0, goal_x_m: -3.0, goal_y_m: 0.0, class: big}\n")),
              HasSubstr("initial.objects[1].class: must be light, medium or heavy (got 'big')"));
  EXPECT_THAT(CompileError(with("    - {x_m: 3.9, y_m: 0.0, theta_rad: 0.5}\n"
                                "    - {x_m: -1.0, y_m: 0.0, theta_rad: 0}\n", o2)),
              HasSubstr("initial.robots[0].x_m: the robot at (3.9, 0) with radius 0.16 m is not "
                        "inside the walls at +-4 m"));
  EXPECT_THAT(CompileError(with("    - {x_m: 1.0, y_m: -3.9, theta_rad: 0.5}\n"
                                "    - {x_m: -1.0, y_m: 0.0, theta_rad: 0}\n", o2)),
              HasSubstr("initial.robots[0].y_m: the robot at (1, -3.9)"));
  EXPECT_THAT(CompileError(with(r2,
                                "    - {x_m: 2.0, y_m: 0.0, goal_x_m: 3.0, goal_y_m: 3.9, class: light}\n"
                                "    - {x_m: -2.0, y_m: 0.0, goal_x_m: -3.0, goal_y_m: 0.0, class: heavy}\n")),
              HasSubstr("initial.objects[0].goal_y_m: the goal"));
  EXPECT_THAT(CompileError(with(r2,
                                "    - {x_m: 2.0, y_m: 0.0, goal_x_m: 3.9, goal_y_m: 0.0, class: light}\n"
                                "    - {x_m: -2.0, y_m: 0.0, goal_x_m: -3.0, goal_y_m: 0.0, class: heavy}\n")),
              HasSubstr("initial.objects[0].goal_x_m: the goal (with the object on it)"));
  EXPECT_THAT(CompileError(with("    - {x_m: 1.0, y_m: 0.0, theta_rad: 0.5}\n"
                                "    - {x_m: 1.2, y_m: 0.0, theta_rad: 0}\n", o2)),
              HasSubstr("initial.robots[1]: overlaps initial.robots[0] by 0.12 m: centres 0.2 m "
                        "apart, radii sum 0.32 m"));
  // A hair's overlap says how deep it is: the distances alone, at 3 digits, read equal.
  EXPECT_THAT(CompileError(with("    - {x_m: 1.0, y_m: 0.0, theta_rad: 0.5}\n"
                                "    - {x_m: 1.31999999999, y_m: 0.0, theta_rad: 0}\n", o2)),
              HasSubstr("initial.robots[1]: overlaps initial.robots[0] by 1e-11 m: centres 0.32 m "
                        "apart, radii sum 0.32 m"));
  EXPECT_THAT(CompileError(with(r2,
                                "    - {x_m: 1.2, y_m: 0.0, goal_x_m: 3.0, goal_y_m: 0.0, class: light}\n"
                                "    - {x_m: -2.0, y_m: 0.0, goal_x_m: -3.0, goal_y_m: 0.0, class: heavy}\n")),
              HasSubstr("initial.objects[0]: overlaps initial.robots[0]"));
  EXPECT_THAT(CompileError(with("    - {x_m: 1.0, y_m: 0.0, theta_rad: 3.2}\n"
                                "    - {x_m: -1.0, y_m: 0.0, theta_rad: 0}\n", o2)),
              HasSubstr("initial.robots[0].theta_rad: must be in [-pi, pi] (got 3.2)"));
}

}  // namespace
}  // namespace model
