// Tests of ScenarioSpec <-> YAML (model/spec_yaml.h): shipped scenarios, round trips, and the
// messages of every kind of malformed input.

#include "model/spec_yaml.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

#include <bit>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>
#include <vector>

#include "model/builtin_scenarios.h"
#include "model/error.h"
#include "model/model.h"

namespace model {
namespace {

using ::testing::EndsWith;
using ::testing::HasSubstr;
using ::testing::Not;
using ::testing::StartsWith;

// Every serialized field, for comparisons that do not go through SaveSpecToString.
#define TIHDP_SPEC_FIELDS(X)                                                                    \
  X(version) X(name) X(description) X(robots.count) X(robots.max_speed_mps)                     \
  X(robots.max_yaw_rate_radps) X(robots.mass_kg) X(robots.footprint_length_m)                   \
  X(robots.footprint_width_m) X(robots.collision_radius_m) X(robots.wheel_track_m)              \
  X(robots.max_push_force_n) X(objects.light) X(objects.medium) X(objects.heavy)                \
  X(objects.radius_m) X(objects.light_mass_kg) X(objects.medium_mass_kg)                        \
  X(objects.heavy_mass_kg) X(objects.ground_friction) X(task.goal_radius_m)                     \
  X(task.episode_steps) X(task.control_period_s) X(layout.robot_ring_radius_m)                  \
  X(layout.robot_offset_max_m) X(layout.object_ring_radius_m) X(layout.object_offset_max_m)     \
  X(layout.goal_ring_radius_m) X(layout.arena_half_extent_m) X(layout.random_ring_phase)        \
  X(layout.random_heading) X(layout.shuffle_classes) X(physics.substeps)                        \
  X(physics.solver_iterations) X(physics.relax_iterations) X(physics.gravity_mps2)              \
  X(physics.contact_friction) X(physics.contact_slop_m) X(physics.position_correction)          \
  X(physics.max_correction_speed_mps) X(physics.speculative_margin_m)

template <typename T>
bool SameValue(const T& a, const T& b) {
  return a == b;
}
// Bitwise, so that -0.0 vs 0.0 (or a lost last digit) counts as a difference.
template <>
bool SameValue<double>(const double& a, const double& b) {
  return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b);
}

/// The first serialized field in which `a` and `b` differ, or "" if none.
std::string SpecDiff(const ScenarioSpec& a, const ScenarioSpec& b) {
#define TIHDP_COMPARE(f) \
  if (!SameValue(a.f, b.f)) return #f;
  TIHDP_SPEC_FIELDS(TIHDP_COMPARE)
#undef TIHDP_COMPARE
  return "";
}

/// The SpecError that loading `yaml` throws; fails the test if it loads.
SpecError LoadError(const std::string& yaml, const std::string& source = "test.yaml") {
  try {
    LoadSpecFromString(yaml, source);
  } catch (const SpecError& e) {
    return e;
  }
  ADD_FAILURE() << "expected a SpecError for:\n" << yaml;
  return SpecError(source, 0, "", "<no error>");
}

std::string ErrorText(const std::string& yaml) { return LoadError(yaml).what(); }

constexpr const char* kMinimal = "name: t\nrobots: {count: 3}\nobjects: {light: 1}\n";

std::string TempPath(const std::string& name) {
  return (std::filesystem::temp_directory_path() / ("tihdp_spec_yaml_test_" + name)).string();
}

// ---------------------------------------------------------------------------------------------
// Shipped scenarios.

TEST(ShippedScenarios, AreThePaperAndBenchmarkSet) {
  EXPECT_THAT(BuiltinScenarioNames(),
              ::testing::ElementsAre("eval_2L1M1H_3R", "eval_3L1M1H_3R", "eval_3L2M1H_3R",
                                     "eval_3L2M1H_4R", "train", "vmas_transport_like"));
}

TEST(ShippedScenarios, EveryOneLoadsAndCompiles) {
  for (const std::string& name : BuiltinScenarioNames()) {
    SCOPED_TRACE(name);
    const ScenarioSpec spec = LoadScenario(name);
    EXPECT_EQ(spec.name, name);  // File name = scenario name.
    EXPECT_FALSE(spec.description.empty());
    EXPECT_EQ(spec.source.name, "<builtin:" + name + ">");
    EXPECT_GT(spec.source.line_of.at("robots.count"), 0);
    EXPECT_NO_THROW(Compile(spec));
  }
}

TEST(ShippedScenarios, MatchTheirNames) {
  struct Expected {
    const char* name;
    int light, medium, heavy, robots;
  };
  for (const Expected& x : {Expected{"train", 2, 1, 1, 3}, Expected{"eval_2L1M1H_3R", 2, 1, 1, 3},
                            Expected{"eval_3L1M1H_3R", 3, 1, 1, 3},
                            Expected{"eval_3L2M1H_3R", 3, 2, 1, 3},
                            Expected{"eval_3L2M1H_4R", 3, 2, 1, 4},
                            Expected{"vmas_transport_like", 0, 0, 1, 4}}) {
    SCOPED_TRACE(x.name);
    const ScenarioSpec s = LoadScenario(x.name);
    EXPECT_EQ(s.objects.light, x.light);
    EXPECT_EQ(s.objects.medium, x.medium);
    EXPECT_EQ(s.objects.heavy, x.heavy);
    EXPECT_EQ(s.robots.count, x.robots);
  }
}

TEST(ShippedScenarios, FilesOnDiskEqualTheEmbeddedCopies) {
  for (const std::string& name : BuiltinScenarioNames()) {
    SCOPED_TRACE(name);
    const std::string path = std::string(TIHDP_SOURCE_DIR) + "/model/scenarios/" + name + ".yaml";
    const ScenarioSpec from_file = LoadSpecFromFile(path);
    EXPECT_EQ(from_file.source.name, path);
    EXPECT_EQ(SpecDiff(from_file, LoadScenario(name)), "");
  }
}

TEST(ShippedScenarios, TrainStatesThePaperParameters) {
  const ScenarioSpec s = LoadScenario("train");
  EXPECT_EQ(s.task.goal_radius_m, 0.1);
  EXPECT_EQ(s.task.episode_steps, 400);
  EXPECT_EQ(s.layout.robot_ring_radius_m, 1.0);
  EXPECT_EQ(s.layout.object_ring_radius_m, 2.0);
  EXPECT_EQ(s.layout.goal_ring_radius_m, 3.0);
  // Key parameters are written in the file, not left to defaults.
  for (const char* field : {"robots.max_speed_mps", "robots.max_push_force_n", "objects.radius_m",
                            "objects.heavy_mass_kg", "objects.ground_friction",
                            "task.goal_radius_m", "layout.robot_offset_max_m"}) {
    EXPECT_TRUE(s.source.line_of.contains(field)) << field;
  }
}

// ---------------------------------------------------------------------------------------------
// Defaults, source info, round trips.

TEST(LoadSpec, MissingFieldsTakeTheStructDefaults) {
  const ScenarioSpec s = LoadSpecFromString(kMinimal, "<string>");
  ScenarioSpec expected;
  expected.name = "t";
  expected.robots.count = 3;
  expected.objects.light = 1;
  EXPECT_EQ(SpecDiff(s, expected), "");
}

TEST(LoadSpec, RecordsSourceAndLineOfEveryGivenField) {
  const ScenarioSpec s = LoadSpecFromString(
      "# comment\nname: t\nrobots:\n  count: 3\n\n  mass_kg: 2\nobjects: {light: 1}\n", "a.yaml");
  EXPECT_EQ(s.source.name, "a.yaml");
  EXPECT_EQ(s.source.line_of.at("name"), 2);
  EXPECT_EQ(s.source.line_of.at("robots"), 3);
  EXPECT_EQ(s.source.line_of.at("robots.count"), 4);
  EXPECT_EQ(s.source.line_of.at("robots.mass_kg"), 6);
  EXPECT_EQ(s.source.line_of.at("objects.light"), 7);
  EXPECT_FALSE(s.source.line_of.contains("robots.max_speed_mps"));  // Not in the file.
}

TEST(LoadSpec, AcceptsYamlNumberAndBoolSpellings) {
  const ScenarioSpec s = LoadSpecFromString(
      "name: t\nrobots: {count: +3, mass_kg: 2, max_speed_mps: .5, max_push_force_n: 1.5e1}\n"
      "objects: {light: 1, radius_m: 15E-2}\nlayout: {random_heading: False, "
      "shuffle_classes: TRUE}\nphysics:\n",
      "<string>");
  EXPECT_EQ(s.robots.count, 3);
  EXPECT_EQ(s.robots.mass_kg, 2.0);
  EXPECT_EQ(s.robots.max_speed_mps, 0.5);
  EXPECT_EQ(s.robots.max_push_force_n, 15.0);
  EXPECT_EQ(s.objects.radius_m, 0.15);
  EXPECT_FALSE(s.layout.random_heading);
  EXPECT_TRUE(s.layout.shuffle_classes);
}

TEST(SaveSpec, WritesEveryFieldWithDefaults) {
  const std::string text = SaveSpecToString(LoadSpecFromString(kMinimal, "<string>"));
  EXPECT_THAT(text, StartsWith("version: 1\nname: \"t\"\n"));
  EXPECT_THAT(text, HasSubstr("robots:\n  count: 3\n  max_speed_mps: 0.26\n"));
  EXPECT_THAT(text, HasSubstr("  max_push_force_n: 10.0\n"));
  EXPECT_THAT(text, HasSubstr("  random_ring_phase: true\n"));
  EXPECT_THAT(text, EndsWith("  speculative_margin_m: 0.05\n"));
}

TEST(SaveSpec, RoundTripsEveryShippedScenario) {
  for (const std::string& name : BuiltinScenarioNames()) {
    SCOPED_TRACE(name);
    const ScenarioSpec spec = LoadScenario(name);
    const std::string text = SaveSpecToString(spec);
    const ScenarioSpec back = LoadSpecFromString(text, "<saved>");
    EXPECT_EQ(SpecDiff(spec, back), "") << text;
    EXPECT_EQ(SaveSpecToString(back), text);  // Saving is a fixed point.
  }
}

TEST(SaveSpec, RoundTripsAwkwardValuesExactly) {
  ScenarioSpec s;
  s.name = "quote \" backslash \\ tab\t newline\n nul";
  s.name += '\0';
  s.name += " ctrl \x01\x04\x7f utf8 \xc3\xa9 nel \xc2\x85 ls \xe2\x80\xa8 bom \xef\xbb\xbf end ";
  s.description = "  leading and trailing spaces, # not a comment, : colon, - dash  ";
  s.robots.count = -7;  // Loading does not validate.
  s.robots.max_speed_mps = 0.1 + 0.2;
  s.robots.mass_kg = std::numeric_limits<double>::denorm_min();
  s.robots.footprint_length_m = std::numeric_limits<double>::max();
  s.robots.footprint_width_m = -0.0;
  s.robots.collision_radius_m = 1e-300;
  s.objects.radius_m = 123456789012345678.0;
  s.task.episode_steps = std::numeric_limits<int>::min();
  s.physics.substeps = std::numeric_limits<int>::max();
  s.layout.random_ring_phase = false;
  const std::string text = SaveSpecToString(s);
  const ScenarioSpec back = LoadSpecFromString(text, "<saved>");
  EXPECT_EQ(SpecDiff(s, back), "") << text;
}

RC_GTEST_PROP(SaveSpec, RoundTripsArbitrarySpecs, ()) {
  const auto finite = [] {
    return rc::gen::suchThat(rc::gen::arbitrary<double>(), [](double d) {
      return std::isfinite(d);
    });
  };
  ScenarioSpec s;
  s.name = *rc::gen::nonEmpty(rc::gen::arbitrary<std::string>());
  s.description = *rc::gen::arbitrary<std::string>();
  s.robots.count = *rc::gen::arbitrary<int>();
  s.robots.max_speed_mps = *finite();
  s.robots.mass_kg = *finite();
  s.objects.heavy = *rc::gen::arbitrary<int>();
  s.objects.ground_friction = *finite();
  s.task.control_period_s = *finite();
  s.layout.arena_half_extent_m = *finite();
  s.layout.shuffle_classes = *rc::gen::arbitrary<bool>();
  s.physics.position_correction = *finite();
  const std::string text = SaveSpecToString(s);
  const ScenarioSpec back = LoadSpecFromString(text, "<saved>");
  RC_ASSERT(SpecDiff(s, back) == "");
}

// ---------------------------------------------------------------------------------------------
// Keys.

TEST(LoadSpecErrors, UnknownTopLevelKeySuggestsAndListsValidKeys) {
  const SpecError e = LoadError("nmae: t\nrobots: {count: 3}\nobjects: {light: 1}\n");
  EXPECT_STREQ(e.what(),
               "test.yaml:1: nmae: unknown key 'nmae' (did you mean 'name'?); valid keys: "
               "version, name, description, robots, objects, task, layout, physics, initial");
  EXPECT_EQ(e.line(), 1);
  EXPECT_EQ(e.field(), "nmae");
}

TEST(LoadSpecErrors, UnknownNestedKeyNamesThePath) {
  const SpecError e =
      LoadError("name: t\nrobots:\n  count: 3\n  max_sped_mps: 0.3\nobjects: {light: 1}\n");
  EXPECT_EQ(e.field(), "robots.max_sped_mps");
  EXPECT_EQ(e.line(), 4);
  EXPECT_THAT(e.what(), StartsWith("test.yaml:4: robots.max_sped_mps: unknown key "
                                   "'max_sped_mps' (did you mean 'max_speed_mps'?); valid keys: "
                                   "count, max_speed_mps, max_yaw_rate_radps,"));
  EXPECT_THAT(ErrorText("name: t\nrobots: {count: 3}\nobjects: {light: 1}\nphysics: {zzz: 1}\n"),
              HasSubstr("test.yaml:4: physics.zzz: unknown key 'zzz'; valid keys: substeps,"));
}

TEST(LoadSpecErrors, SourceIsNotASerializedKey) {
  EXPECT_THAT(ErrorText(std::string(kMinimal) + "source: {name: x}\n"),
              HasSubstr("source: unknown key 'source'"));
}

TEST(LoadSpecErrors, DuplicateKey) {
  EXPECT_THAT(ErrorText("name: t\nrobots: {count: 3}\nobjects: {light: 1}\nname: u\n"),
              HasSubstr("test.yaml:4: name: duplicate key 'name' (first given on line 1)"));
  EXPECT_THAT(ErrorText("name: t\nrobots:\n  count: 3\n  count: 4\nobjects: {light: 1}\n"),
              HasSubstr("test.yaml:4: robots.count: duplicate key 'count' (first given on "
                        "line 3)"));
}

TEST(LoadSpecErrors, NonScalarKey) {
  EXPECT_THAT(ErrorText("[a, b]: 1\n"),
              HasSubstr("test.yaml:1: keys must be strings, got a list as a key"));
  EXPECT_THAT(ErrorText(": 1\n"), HasSubstr("keys must be strings, got nothing (null) as a key"));
}

// ---------------------------------------------------------------------------------------------
// Types and values.

TEST(LoadSpecErrors, FloatWhereAnIntegerIsExpected) {
  const std::string yaml =
      "# The paper's training scenario.\nversion: 1\nname: train\ndescription: x\n"
      "objects: {light: 2}\nrobots:\n  count: 2.5\n";
  try {
    LoadSpecFromString(yaml, "train.yaml");
    FAIL() << "no error";
  } catch (const SpecError& e) {
    EXPECT_STREQ(e.what(), "train.yaml:7: robots.count: expected an integer, got '2.5'");
    EXPECT_EQ(e.line(), 7);
    EXPECT_EQ(e.field(), "robots.count");
  }
  EXPECT_THAT(ErrorText("name: t\nrobots: {count: 1e3}\nobjects: {light: 1}\n"),
              HasSubstr("robots.count: expected an integer, got '1e3'"));
  EXPECT_THAT(ErrorText("name: t\nrobots: {count: 0x10}\nobjects: {light: 1}\n"),
              HasSubstr("robots.count: expected an integer, got '0x10'"));
}

TEST(LoadSpecErrors, IntegerOutOfRange) {
  EXPECT_THAT(ErrorText("name: t\nrobots: {count: 99999999999}\nobjects: {light: 1}\n"),
              HasSubstr("test.yaml:2: robots.count: integer out of range, got '99999999999'"));
}

TEST(LoadSpecErrors, MapWhereAScalarIsExpected) {
  EXPECT_THAT(ErrorText("name: t\nrobots:\n  count:\n    value: 3\nobjects: {light: 1}\n"),
              HasSubstr("test.yaml:4: robots.count: expected an integer, got a map"));
  EXPECT_THAT(ErrorText("name: [t]\nrobots: {count: 3}\nobjects: {light: 1}\n"),
              HasSubstr("test.yaml:1: name: expected a string, got a list"));
}

TEST(LoadSpecErrors, ScalarWhereASectionIsExpected) {
  EXPECT_THAT(ErrorText("name: t\nrobots: 3\nobjects: {light: 1}\n"),
              HasSubstr("test.yaml:2: robots: expected a map of robots fields, got '3'"));
  EXPECT_THAT(ErrorText("name: t\nrobots: [3]\nobjects: {light: 1}\n"),
              HasSubstr("robots: expected a map of robots fields, got a list"));
}

TEST(LoadSpecErrors, StringWhereANumberIsExpected) {
  EXPECT_THAT(ErrorText("name: t\nrobots: {count: 3, mass_kg: heavy}\nobjects: {light: 1}\n"),
              HasSubstr("test.yaml:2: robots.mass_kg: expected a number, got 'heavy'"));
  // Quotes make a string, even if it looks like a number.
  EXPECT_THAT(ErrorText("name: t\nrobots: {count: \"3\"}\nobjects: {light: 1}\n"),
              HasSubstr("robots.count: expected an integer, got the quoted string '3'"));
  EXPECT_THAT(ErrorText("name: t\nrobots: {count: 3, mass_kg: }\nobjects: {light: 1}\n"),
              HasSubstr("test.yaml:2: robots.mass_kg: has no value (expected a number)"));
}

TEST(LoadSpecErrors, BoolMustBeTrueOrFalse) {
  EXPECT_THAT(ErrorText(std::string(kMinimal) + "layout:\n  random_heading: yes\n"),
              HasSubstr("test.yaml:5: layout.random_heading: expected true or false, got 'yes'"));
  EXPECT_THAT(ErrorText(std::string(kMinimal) + "layout: {shuffle_classes: 1}\n"),
              HasSubstr("layout.shuffle_classes: expected true or false, got '1'"));
}

TEST(LoadSpecErrors, NonFiniteNumbers) {
  for (const char* v : {".nan", ".NaN", ".inf", "-.inf", "+.Inf", "nan", "inf"}) {
    SCOPED_TRACE(v);
    EXPECT_THAT(ErrorText("name: t\nrobots: {count: 3}\nobjects: {light: 1, radius_m: " +
                          std::string(v) + "}\n"),
                HasSubstr("test.yaml:3: objects.radius_m: must be a finite number, got '" +
                          std::string(v) + "'"));
  }
  EXPECT_THAT(ErrorText("name: t\nrobots: {count: 3, mass_kg: 1e400}\nobjects: {light: 1}\n"),
              HasSubstr("robots.mass_kg: number out of range (too large or too small for a "
                        "double), got '1e400'"));
}

TEST(LoadSpecErrors, VersionMustBeOne) {
  EXPECT_THAT(ErrorText(std::string("version: 2\n") + kMinimal),
              HasSubstr("test.yaml:1: version: unsupported format version 2; only version 1 "
                        "exists"));
}

TEST(LoadSpecErrors, AliasesAndTagsAreRejected) {
  EXPECT_THAT(ErrorText("name: &n t\ndescription: *n\nrobots: {count: 3}\nobjects: {light: 1}\n"),
              HasSubstr("test.yaml:2: YAML aliases (*name) are not supported"));
  EXPECT_THAT(ErrorText("a: &a [*a]\n"), HasSubstr("YAML aliases (*name) are not supported"));
  EXPECT_THAT(ErrorText("name: t\nrobots: {count: !!int 3}\nobjects: {light: 1}\n"),
              HasSubstr("test.yaml:2: explicit YAML tags are not supported"));
}

// A key with no value ("count:" then a newline). yaml-cpp marks such an implicit null with the
// position of the *next* token, so the line must come from the key instead.
TEST(LoadSpecErrors, KeyWithoutValueNamesItsOwnLine) {
  const SpecError e = LoadError("name: t\nrobots:\n  count:\n  mass_kg: 2\nobjects: {light: 1}\n");
  EXPECT_STREQ(e.what(), "test.yaml:3: robots.count: has no value (expected an integer)");
  EXPECT_EQ(e.line(), 3);
  EXPECT_EQ(e.field(), "robots.count");
  // The next token several lines (and comments) further down, or the end of the file.
  EXPECT_STREQ(LoadError("name: t\nobjects: {light: 1}\nrobots:\n  mass_kg:\n\n# c\n\n"
                         "  count: 3\n").what(),
               "test.yaml:4: robots.mass_kg: has no value (expected a number)");
  EXPECT_STREQ(LoadError("name: t\nobjects: {light: 1}\nrobots: {count: 3}\nlayout:\n"
                         "  random_heading:\n").what(),
               "test.yaml:5: layout.random_heading: has no value (expected true or false)");
  EXPECT_STREQ(LoadError("robots: {count: 3}\nobjects: {light: 1}\nname:\n\n\nversion: 1\n")
                   .what(),
               "test.yaml:3: name: has no value (expected a string)");
  // The line recorded for the field (used by Validate's messages) is the key's too.
  const ScenarioSpec s =
      LoadSpecFromString("name: t\ndescription:\n\nrobots: {count: 3}\nobjects: {light: 1}\n",
                         "test.yaml");
  EXPECT_EQ(s.description, "");
  EXPECT_EQ(s.source.line_of.at("description"), 2);
}

// yaml-cpp reads a raw NUL in a plain scalar as an escape: "ab<NUL> cd" would load as "ab cd"
// and "a<NUL>b" as "a<BS>". The loader refuses the byte instead of passing on altered text.
TEST(LoadSpecErrors, RawNulByteIsRejectedNotAltered) {
  const std::string nul(1, '\0');
  const SpecError e =
      LoadError("robots: {count: 3}\nobjects: {light: 1}\nname: ab" + nul + " cd\n");
  EXPECT_STREQ(e.what(),
               "test.yaml:3: NUL byte at byte offset 47 (column 9): YAML does not allow NUL "
               "characters in a file (scenario files are UTF-8, not UTF-16 or UTF-32)");
  for (const std::string& yaml :
       {"name: a" + nul + "b\nrobots: {count: 3}\nobjects: {light: 1}\n",
        "name: 'a" + nul + "b'\nrobots: {count: 3}\nobjects: {light: 1}\n",
        "name: t\n# a comment with " + nul + "\nrobots: {count: 3}\nobjects: {light: 1}\n"}) {
    EXPECT_THAT(ErrorText(yaml), HasSubstr("NUL byte at byte offset"));
  }
  // Written as an escape, the NUL loads exactly (Validate rejects it in a text field).
  EXPECT_EQ(LoadSpecFromString("name: \"a\\0b\"\nrobots: {count: 3}\nobjects: {light: 1}\n",
                               "test.yaml")
                .name,
            std::string("a") + nul + "b");
}

// ---------------------------------------------------------------------------------------------
// Required fields.

TEST(LoadSpecErrors, MissingName) {
  EXPECT_STREQ(LoadError("robots: {count: 3}\nobjects: {light: 1}\n").what(),
               "test.yaml: name: required field is missing");
  EXPECT_THAT(ErrorText("name: ''\nrobots: {count: 3}\nobjects: {light: 1}\n"),
              HasSubstr("test.yaml:1: name: must be a non-empty string (got '')"));
  EXPECT_THAT(ErrorText("name:\nrobots: {count: 3}\nobjects: {light: 1}\n"),
              HasSubstr("test.yaml:1: name: has no value (expected a string)"));
}

TEST(LoadSpecErrors, MissingRobotCount) {
  EXPECT_STREQ(LoadError("name: t\nrobots:\n  mass_kg: 2\nobjects: {light: 1}\n").what(),
               "test.yaml:2: robots.count: required field is missing");
  EXPECT_STREQ(LoadError("name: t\nobjects: {light: 1}\n").what(),
               "test.yaml: robots.count: required field is missing (there is no robots section)");
}

TEST(LoadSpecErrors, NoObjectsSection) {
  EXPECT_THAT(ErrorText("name: t\nrobots: {count: 3}\n"),
              HasSubstr("objects: required section is missing (give at least one of light, "
                        "medium, heavy)"));
}

// ---------------------------------------------------------------------------------------------
// Document structure and syntax.

TEST(LoadSpecErrors, EmptyDocument) {
  for (const char* yaml : {"", "\n\n", "# only a comment\n", "---\n", "~\n"}) {
    SCOPED_TRACE(yaml);
    EXPECT_THAT(ErrorText(yaml), HasSubstr("empty document: expected a map of scenario fields"));
  }
}

TEST(LoadSpecErrors, TopLevelMustBeAMap) {
  EXPECT_STREQ(LoadError("- name: t\n- robots: {count: 3}\n").what(),
               "test.yaml:1: the top level must be a map of scenario fields, got a list");
  EXPECT_THAT(ErrorText("just a string\n"),
              HasSubstr("the top level must be a map of scenario fields, got 'just a string'"));
}

TEST(LoadSpecErrors, MoreThanOneDocument) {
  EXPECT_THAT(ErrorText(std::string(kMinimal) + "---\nname: u\n"),
              HasSubstr("test.yaml:4: more than one YAML document"));
}

TEST(LoadSpecErrors, SyntaxErrorReportsTheLine) {
  const SpecError e = LoadError("name: t\nrobots:\n  count: [3\nobjects: {light: 1}\n");
  EXPECT_THAT(e.what(), HasSubstr("YAML syntax error"));
  EXPECT_GT(e.line(), 0);
  const SpecError bad_indent = LoadError("name: t\nrobots:\n  count: 3\n mass_kg: 2\n");
  EXPECT_THAT(bad_indent.what(), StartsWith("test.yaml:4: YAML syntax error: "));
  EXPECT_STREQ(LoadError("name: t\nrobots: {count: 3}}\n").what(),
               "test.yaml:2: YAML syntax error: illegal flow end");
  EXPECT_STREQ(LoadError("name: t: u\n").what(),
               "test.yaml:1: YAML syntax error: illegal map value");
}

std::string Nested(int depth, bool flow) {
  std::string yaml = "name: t\nrobots: {count: 3}\nobjects: {light: 1}\ndeep:";
  for (int i = 0; i < depth; ++i) {
    if (flow) {
      yaml += i == 0 ? " [" : "[";
    } else {
      yaml += '\n';
      yaml.append(static_cast<std::size_t>(2 * i + 2), ' ');
      yaml += "k:";
    }
  }
  yaml += flow ? std::string(static_cast<std::size_t>(depth), ']') + "\n" : " 1\n";
  return yaml;
}

TEST(LoadSpecErrors, OverDeepNestingIsRejectedBeforeParsing) {
  EXPECT_THAT(ErrorText(Nested(40, /*flow=*/true)), HasSubstr("nesting deeper than 32 levels"));
  EXPECT_THAT(ErrorText(Nested(40, /*flow=*/false)), HasSubstr("nesting deeper than 32 levels"));
  EXPECT_THAT(ErrorText(std::string(100000, '[')), HasSubstr("nesting deeper than 32 levels"));
  EXPECT_THAT(ErrorText(std::string(30000, '-') + " x"), Not(HasSubstr("nesting")));
  std::string dashes;
  for (int i = 0; i < 50000; ++i) dashes += "- ";
  EXPECT_THAT(ErrorText(dashes), HasSubstr("nesting deeper than 32 levels"));
  // Moderate nesting is not a nesting error (here: the unknown key is reported instead).
  EXPECT_THAT(ErrorText(Nested(20, /*flow=*/true)), HasSubstr("deep: unknown key 'deep'"));
}

TEST(LoadSpecErrors, OverDeepNestingHiddenFromThePrescanIsStillRejected) {
  // The pre-scan takes `"` after a space for an opening quote; YAML sees a plain scalar there,
  // so the brackets on the next line are real flow nesting, caught while parsing.
  const std::string yaml =
      "description: a \"b\nname: " + std::string(40, '[') + std::string(40, ']') + "\n";
  EXPECT_THAT(ErrorText(yaml), HasSubstr("test.yaml:2: nesting deeper than 32 levels"));
}

TEST(LoadSpecErrors, OversizedInput) {
  std::string yaml = kMinimal;
  yaml += "description: \"" + std::string(std::size_t{1} << 20, 'x') + "\"\n";
  EXPECT_THAT(ErrorText(yaml), HasSubstr("input is larger than the limit of 1 MiB"));
}

TEST(LoadSpecErrors, TooManyNodes) {
  std::string yaml = "x: [";
  for (int i = 0; i < 20000; ++i) yaml += "1,";
  yaml += "]\n";
  EXPECT_THAT(ErrorText(yaml), HasSubstr("more than 10000 YAML nodes"));
}

// ---------------------------------------------------------------------------------------------
// Files.

TEST(LoadSpecFile, UnreadableFileNamesThePath) {
  const std::string path = "/nonexistent/dir/scenario.yaml";
  EXPECT_STREQ([&] {
    try {
      LoadSpecFromFile(path);
    } catch (const SpecError& e) {
      return std::string(e.what());
    }
    return std::string("<no error>");
  }().c_str(), "/nonexistent/dir/scenario.yaml: cannot open the file for reading "
                "(No such file or directory)");
  const std::string dir = std::filesystem::temp_directory_path().string();
  try {
    LoadSpecFromFile(dir);
    ADD_FAILURE() << "no error";
  } catch (const SpecError& e) {
    EXPECT_EQ(std::string(e.what()), dir + ": error while reading the file (Is a directory)");
  }
}

TEST(LoadSpecFile, ErrorsCarryThePathAndLine) {
  const std::string path = TempPath("bad.yaml");
  {
    std::ofstream out(path);
    out << "version: 1\nname: t\nrobots:\n  count: 3\n  mass_kg: -nope\nobjects: {light: 1}\n";
  }
  try {
    LoadSpecFromFile(path);
    ADD_FAILURE() << "no error";
  } catch (const SpecError& e) {
    EXPECT_EQ(std::string(e.what()), path + ":5: robots.mass_kg: expected a number, got '-nope'");
    EXPECT_EQ(e.source(), path);
    EXPECT_EQ(e.line(), 5);
  }
  std::filesystem::remove(path);
}

TEST(LoadSpecFile, ReadsAValidFile) {
  const std::string path = TempPath("good.yaml");
  {
    std::ofstream out(path);
    out << kMinimal;
  }
  const ScenarioSpec s = LoadSpecFromFile(path);
  EXPECT_EQ(s.name, "t");
  EXPECT_EQ(s.source.name, path);
  std::filesystem::remove(path);
}

TEST(LoadScenario, UnknownNameListsTheShippedScenarios) {
  try {
    LoadScenario("no_such_scenario");
    ADD_FAILURE() << "no error";
  } catch (const SpecError& e) {
    EXPECT_THAT(e.what(), HasSubstr("no_such_scenario: no such file, and not a shipped scenario"));
    EXPECT_THAT(e.what(), HasSubstr("train"));
  }
}

// ---------------------------------------------------------------------------------------------
// Hostile inputs: each must produce a clean SpecError, nothing else. Inputs that crash
// tests/fuzz/fuzz_scenario_loader.cpp belong in this list once fixed.

TEST(LoadSpecFuzzRegressions, GarbageGivesSpecErrorOnly) {
  const std::vector<std::string> inputs = {
      std::string("\0\0\xfe\xff", 4),
      "\xff\xfe",
      "{",
      "]",
      "? ? ? ?",
      "&a &b x",
      "!<tag:yaml.org,2002:str> x",
      "%YAML 1.2\n%YAML 1.2\n---\nx\n",
      "%TAG ! !\n--- !x\n",
      "'",
      "\"\\",
      "|\n x",
      "a: |\n  b\n c: d",
      "\t- x",
      "- - - - - - - - - - - - - - - - - - - - - - - - - - - - - - - - - - - -",
      "{a: {b: {c: {d: {e: {f: {g: {h: {i: {j: {k: {l: {m: {n: {o: {p: {q: {r: {s: {t: {u: {v: "
      "{w: {x: {y: {z: {A: {B: {C: {D: {E: {F: {G: {H: 1}}}}}}}}}}}}}}}}}}}}}}}}}}}}}}}}}",
      // Inputs reported upstream as yaml-cpp crashes, hangs or memory blow-ups (issues #519,
      // #364, #793, #1475): fixed or unreachable in 0.7, kept here so a regression shows.
      "!2\n",
      "{\"access\"",
      "{\"access\":",
      "{\"access\":\"abc\"",
      "[[:",
      "{!\xdb:",
      "!\n: |\nb\n>\n|\n  !\n>",
  };
  for (const std::string& input : inputs) {
    SCOPED_TRACE(input);
    try {
      LoadSpecFromString(input, "fuzz");
      ADD_FAILURE() << "loaded";
    } catch (const SpecError&) {
      SUCCEED();
    }
  }
}

}  // namespace
}  // namespace model
