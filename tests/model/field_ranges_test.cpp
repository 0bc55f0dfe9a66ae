// Every numeric field of the scenario has a test of its invalid range.
//
// The fields are enumerated from the YAML field table itself (SaveSpecToString writes every
// field of model/spec_yaml.cpp's table), so a numeric field added to the table without a row
// here fails FieldTableAndRangeTableAgree. Each row gives values just outside the field's
// range, loaded from YAML as a user would write them, and the start of the reason
// Validate must give, with file and line.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "model/builtin_scenarios.h"
#include "model/error.h"
#include "model/model.h"
#include "model/spec_yaml.h"

namespace model {
namespace {

using ::testing::HasSubstr;

struct Invalid {
  std::string value;   ///< As written in YAML.
  std::string reason;  ///< Expected in the message after "file:line: field: ".
  /// The field the message names if not this one: layout bounds that span several fields
  /// name the arena or the ring they are about (model/validate.cpp, CheckLayout).
  std::string named = "";
  int line = 3;        ///< 0 where the named field was not in the file.
};

/// Invalid values of every numeric field, just outside its range.
const std::map<std::string, std::vector<Invalid>>& RangeTable() {
  static const std::map<std::string, std::vector<Invalid>> table = {
      {"robots.count", {{"0", "must be at least 1"}, {"65", "must be at most 64"}}},
      {"robots.max_speed_mps",
       {{"0", "must be positive"}, {"1.0", "bodies can tunnel"}, {"2e6", "outside the supported"}}},
      {"robots.max_yaw_rate_radps", {{"0", "must be positive"}, {"20.1", "a robot turns by"}}},
      {"robots.mass_kg", {{"-1", "must be positive"}, {"0.48", "the motors overpower"}}},
      {"robots.footprint_length_m", {{"0", "must be positive"}, {"1e7", "outside the supported"}}},
      {"robots.footprint_width_m",
       {{"-0.1", "must be positive"}, {"1e7", "outside the supported"}}},
      {"robots.collision_radius_m", {{"0", "must be positive"}, {"0.14", "wheel_track_m"}}},
      {"robots.wheel_track_m",
       {{"0", "must be positive"}, {"0.33", "must be at most the collision"}}},
      {"robots.max_push_force_n", {{"0", "must be positive"}, {"40", "the motors overpower"}}},
      {"objects.light", {{"-1", "must be at least 0"}, {"65", "must be at most 64"}}},
      {"objects.medium", {{"-1", "must be at least 0"}, {"65", "must be at most 64"}}},
      {"objects.heavy", {{"-1", "must be at least 0"}, {"65", "must be at most 64"}}},
      {"objects.radius_m", {{"0", "must be positive"}, {"0.04", "smallest disc radius"}}},
      {"objects.light_mass_kg", {{"0", "must be positive"}, {"1e7", "outside the supported"}}},
      {"objects.medium_mass_kg", {{"0", "must be positive"}, {"1e7", "outside the supported"}}},
      {"objects.heavy_mass_kg", {{"0", "must be positive"}, {"1e7", "outside the supported"}}},
      {"objects.ground_friction",
       {{"-0.1", "must not be negative"}, {"2e6", "outside the supported"}}},
      {"task.goal_radius_m", {{"0", "must be positive"}, {"2e6", "outside the supported"}}},
      {"task.episode_steps", {{"0", "must be at least 1"}, {"1000001", "must be at most 1000000"}}},
      {"task.control_period_s", {{"0", "must be positive"}, {"0.2", "bodies can tunnel"}}},
      {"layout.robot_ring_radius_m",
       {{"-1", "must not be negative"}, {"1.8", "too close", "layout.object_ring_radius_m", 0}}},
      {"layout.robot_offset_max_m",
       {{"-1", "must not be negative"},
        {"3", "robots can leave", "layout.arena_half_extent_m", 0}}},
      {"layout.object_ring_radius_m", {{"-1", "must not be negative"}, {"1.2", "too close"}}},
      {"layout.object_offset_max_m",
       {{"-1", "must not be negative"},
        {"2", "objects can leave", "layout.arena_half_extent_m", 0}}},
      {"layout.goal_ring_radius_m",
       {{"-1", "must not be negative"},
        {"3.9", "goals can leave", "layout.arena_half_extent_m", 0}}},
      {"layout.arena_half_extent_m", {{"0", "must be positive"}, {"3.1", "goals can leave"}}},
      {"physics.substeps", {{"0", "must be at least 1"}, {"101", "must be at most 100"}}},
      {"physics.solver_iterations", {{"0", "must be at least 1"}, {"101", "must be at most 100"}}},
      {"physics.relax_iterations", {{"-1", "must be at least 0"}, {"101", "must be at most 100"}}},
      {"physics.gravity_mps2", {{"0", "must be positive"}, {"2e6", "outside the supported"}}},
      {"physics.contact_friction",
       {{"-1", "must not be negative"}, {"2e6", "outside the supported"}}},
      {"physics.contact_slop_m",
       {{"-0.001", "must not be negative"}, {"0.0051", "must be at most 0.005"}}},
      {"physics.position_correction",
       {{"0", "must be positive"}, {"1.01", "must be between 0 and 1"}}},
      {"physics.max_correction_speed_mps",
       {{"0", "must be positive"}, {"1.5", "bodies can tunnel"}}},
      {"physics.speculative_margin_m", {{"0", "must be positive"}, {"0.01", "bodies can tunnel"},
                                        {"0.16", "smallest disc radius"}}},
  };
  return table;
}

/// "section.key" of every numeric field in the field table, from the saved YAML.
std::vector<std::string> NumericFieldsOfTheTable() {
  std::istringstream in(SaveSpecToString(LoadScenario("train")));
  std::vector<std::string> fields;
  std::string line, section;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    const std::size_t colon = line.find(':');
    if (line[0] != ' ') {
      section = line.substr(0, colon);
      continue;
    }
    const std::string key = line.substr(2, colon - 2);
    const std::string value = line.substr(colon + 2);
    if (value == "true" || value == "false") continue;  // booleans have no range
    fields.push_back(section + "." + key);
  }
  return fields;
}

TEST(FieldRanges, FieldTableAndRangeTableAgree) {
  const std::vector<std::string> fields = NumericFieldsOfTheTable();
  EXPECT_EQ(fields.size(), 35u);  // 9 robot, 8 object, 3 task, 6 layout, 9 physics
  std::set<std::string> seen;
  for (const std::string& f : fields) {
    EXPECT_TRUE(RangeTable().contains(f)) << "numeric field " << f << " has no range test";
    seen.insert(f);
  }
  for (const auto& [f, cases] : RangeTable()) EXPECT_TRUE(seen.contains(f)) << f;
}

TEST(FieldRanges, EveryNumericFieldRejectsValuesOutsideItsRange) {
  for (const auto& [field, cases] : RangeTable()) {
    const std::size_t dot = field.find('.');
    const std::string section = field.substr(0, dot), key = field.substr(dot + 1);
    for (const Invalid& bad : cases) {
      SCOPED_TRACE(field + ": " + bad.value);
      // The field always sits on line 3; robots.count and one object are required.
      std::map<std::string, std::string> extra = {{"robots", "  count: 3\n"},
                                                  {"objects", "  light: 2\n"}};
      if (field == "robots.count") extra["robots"] = "";
      if (field == "objects.light") extra["objects"] = "  medium: 1\n";
      std::string yaml = "name: ranges\n" + section + ":\n  " + key + ": " + bad.value + "\n" +
                         extra[section];
      for (const auto& [other, text] : extra) {
        if (other != section) yaml += other + ":\n" + text;
      }
      try {
        Compile(LoadSpecFromString(yaml, "ranges.yaml"));
        ADD_FAILURE() << "accepted:\n" << yaml;
      } catch (const SpecError& e) {
        const std::string msg = e.what();
        const std::string named = bad.named.empty() ? field : bad.named;
        const std::string where = bad.line ? ":" + std::to_string(bad.line) : "";
        EXPECT_THAT(msg, HasSubstr("ranges.yaml" + where + ": " + named + ": ")) << msg;
        EXPECT_THAT(msg, HasSubstr(bad.reason)) << msg;
      }
    }
  }
}

TEST(FieldRanges, TheShippedValuesAreInsideEveryRange) {
  for (const std::string& name : BuiltinScenarioNames()) {
    SCOPED_TRACE(name);
    EXPECT_NO_THROW(Compile(LoadScenario(name)));
  }
}

}  // namespace
}  // namespace model
