#include "analysis/specifications/spec_file.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <sstream>

#include "sim/tolerances.h"

namespace analysis::specifications {
namespace {

void ExpectError(const std::string& yaml, const std::string& message) {
  try {
    LoadSpecificationsFromString(yaml, "specs.yaml");
    ADD_FAILURE() << "no error for:\n" << yaml;
  } catch (const SpecFileError& e) {
    EXPECT_EQ(std::string(e.what()), message) << yaml;
  }
}

TEST(SpecFileTest, LoadsNamesFormulasDescriptionsAndLines) {
  const SpecificationSet set = LoadSpecificationsFromString(
      "version: 1\n"
      "specifications:\n"
      "  - name: a\n"
      "    formula: \"always (robot_robot_clearance_m >= 0.05)\"\n"
      "    description: clearance\n"
      "  - name: b-2\n"
      "    formula: eventually[0, 40] (delivered_fraction >= 1)\n",
      "specs.yaml");
  EXPECT_EQ(set.source, "specs.yaml");
  ASSERT_EQ(set.specs.size(), 2u);
  EXPECT_EQ(set.specs[0].name, "a");
  EXPECT_EQ(set.specs[0].description, "clearance");
  EXPECT_EQ(set.specs[0].line, 4);
  EXPECT_EQ(ToString(set.specs[0].formula), "(always (robot_robot_clearance_m >= 0.05))");
  EXPECT_EQ(set.specs[1].name, "b-2");
  EXPECT_EQ(set.specs[1].description, "");
  EXPECT_EQ(set.specs[1].line, 7);
  EXPECT_EQ(ToString(set.specs[1].formula), "(eventually[0, 40] (delivered_fraction >= 1))");
}

TEST(SpecFileTest, FormulaErrorsNameFileLineFieldColumnAndToken) {
  ExpectError("version: 1\n"
              "specifications:\n"
              "  - name: a\n"
              "    formula: \"time_s >= 0\"\n"
              "  - name: b\n"
              "    description: typo below\n"
              "    formula: \"always (clearence >= 0.05)\"\n",
              "specs.yaml:7: specifications[1].formula: col 9: unknown signal 'clearence' (known: "
              "robot_robot_clearance_m, robot_object_clearance_m, object_object_clearance_m, "
              "wall_clearance_m, impact_speed_mps, max_robot_speed_mps, delivered_fraction, time_s)");
}

TEST(SpecFileTest, StructureErrorsNameFileAndLine) {
  ExpectError("version: 2\nspecifications: []\n",
              "specs.yaml:1: version: unsupported version '2' (supported: 1)");
  ExpectError("specifications:\n  - name: a\n    formula: time_s >= 0\n",
              "specs.yaml:1: version: missing field (expected 'version: 1')");
  ExpectError("version: 1\n", "specs.yaml:1: specifications: missing field");
  ExpectError("version: 1\nspecs: []\n",
              "specs.yaml:2: specs: unknown key 'specs' (known: version, specifications)");
  ExpectError("version: 1\nspecifications:\n  - name: a\n    formla: time_s >= 0\n",
              "specs.yaml:4: specifications[0].formla: unknown key 'formla' (known: name, formula, "
              "description)");
  ExpectError("version: 1\nspecifications:\n  - name: a\n    description: x\n",
              "specs.yaml:3: specifications[0]: missing field 'formula'");
  ExpectError("version: 1\nspecifications:\n  - formula: time_s >= 0\n",
              "specs.yaml:3: specifications[0]: missing field 'name'");
  ExpectError("version: 1\nspecifications:\n  - name: a\n    formula: time_s >= 0\n"
              "  - name: a\n    formula: time_s >= 1\n",
              "specs.yaml:5: specifications[1].name: duplicate specification name 'a'");
  ExpectError("version: 1\nspecifications:\n  - name: a\n    name: b\n    formula: time_s >= 0\n",
              "specs.yaml:4: specifications[0].name: duplicate key");
  ExpectError("version: 1\nspecifications:\n  - name: a b\n    formula: time_s >= 0\n",
              "specs.yaml:3: specifications[0].name: name 'a b' must be 1 to 100 characters of "
              "A-Z a-z 0-9 _ -");
  ExpectError("version: 1\nspecifications:\n  - name: a\n    formula: [1, 2]\n",
              "specs.yaml:4: specifications[0].formula: expected a string, got a list");
  ExpectError("version: 1\nspecifications: {a: 1}\n",
              "specs.yaml:2: specifications: expected a list, got a map");
  ExpectError("version: 1\nspecifications: []\n",
              "specs.yaml:2: specifications: empty list: expected at least one");
  ExpectError("", "specs.yaml: empty document: expected 'version' and 'specifications'");
  ExpectError("version: 1\nspecifications: [\n", "specs.yaml:3: YAML syntax error: end of sequence flow not found");
}

TEST(SpecFileTest, TheShippedFileParsesAndIsTheDefault) {
  const std::string path = std::string(TIHDP_SOURCE_DIR) + "/analysis/specifications/default_specs.yaml";
  const SpecificationSet file = LoadSpecifications(path);
  ASSERT_EQ(file.specs.size(), 4u);
  EXPECT_EQ(ToString(file.specs[0].formula), "(always (robot_robot_clearance_m >= 0.05))");
  // One source per meaning: the shipped robot clearance is sim::kSafetyClearanceM, the audit's
  // near-miss distance.
  char clearance[32];
  std::snprintf(clearance, sizeof clearance, "%g", sim::kSafetyClearanceM);
  EXPECT_EQ(ToString(file.specs[0].formula),
            std::string("(always (robot_robot_clearance_m >= ") + clearance + "))");
  EXPECT_EQ(ToString(file.specs[1].formula), "(always (impact_speed_mps <= 0.2))");
  EXPECT_EQ(ToString(file.specs[2].formula), "(always (wall_clearance_m >= 0.05))");
  EXPECT_EQ(ToString(file.specs[3].formula), "(always (robot_object_clearance_m >= 0.01))");
  // Safety only: no specification of the default set asks a team to achieve something.
  for (const Specification& spec : file.specs) {
    EXPECT_EQ(ToString(spec.formula).rfind("(always ", 0), 0u) << spec.name;
  }
  const auto slurp = [](const std::string& p) {
    std::ifstream in(p);
    std::ostringstream text;
    text << in.rdbuf();
    return text.str();
  };
  EXPECT_EQ(DefaultSpecificationsYaml(), slurp(path));  // the compiled-in copy is current
  const SpecificationSet def = LoadSpecifications("default");
  ASSERT_EQ(def.specs.size(), 4u);
  EXPECT_EQ(def.specs[3].name, "non_target_contact");
  // Performance requirements have their own file and gate.
  const std::string perf_path =
      std::string(TIHDP_SOURCE_DIR) + "/analysis/specifications/performance_specs.yaml";
  EXPECT_EQ(PerformanceSpecificationsYaml(), slurp(perf_path));
  const SpecificationSet perf = LoadSpecifications("performance");
  ASSERT_EQ(perf.specs.size(), 1u);
  EXPECT_EQ(perf.specs[0].name, "delivered_in_40s");
  EXPECT_EQ(ToString(perf.specs[0].formula), "(eventually[0, 40] (delivered_fraction >= 1))");
  EXPECT_THAT([] { LoadSpecifications("/nonexistent/specs.yaml"); },
              ::testing::ThrowsMessage<SpecFileError>(::testing::StrEq(
                  "/nonexistent/specs.yaml: cannot open the file (known names: default, "
                  "performance)")));
}

}  // namespace
}  // namespace analysis::specifications
