#pragma once
// Specification files: the YAML a user edits, a list of named STL formulas (formula.h).
//
//   version: 1
//   specifications:
//     - name: robot_clearance                     # [A-Za-z0-9_-]+, unique
//       formula: "always (robot_robot_clearance_m >= 0.05)"
//       description: "..."                        # optional
//
// Strict like scenario files: unknown keys, missing fields, wrong types, duplicate names and
// version != 1 are errors "<file>:<line>: <field>: <reason>"; a formula that does not parse
// reads "<file>:<line>: specifications[i].formula: col <c>: <reason>", the column counted in
// the formula string.

#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "analysis/specifications/formula.h"

namespace analysis::specifications {

/// A specification file that cannot be loaded. what() reads "<source>:<line>: <field>: <reason>".
class SpecFileError : public std::invalid_argument {
 public:
  SpecFileError(const std::string& source, int line, const std::string& field,
                const std::string& reason);
  int line() const { return line_; }

 private:
  int line_;
};

struct Specification {
  std::string name;
  std::string description;  ///< "" if not given.
  Formula formula;
  int line = 0;             ///< Line of the formula in its file (1-based).
};

struct SpecificationSet {
  std::string source;       ///< The file (or name) it was loaded from.
  std::vector<Specification> specs;
};

/// Parses a specification file's text. @throws SpecFileError.
SpecificationSet LoadSpecificationsFromString(std::string_view yaml, const std::string& source);

/// Loads "default" (the shipped safety specifications, default_specs.yaml, compiled in),
/// "performance" (performance_specs.yaml, compiled in) or a file path.
/// @throws SpecFileError (also if the file cannot be read).
SpecificationSet LoadSpecifications(const std::string& name_or_path);

/// The text of the shipped analysis/specifications/default_specs.yaml.
std::string_view DefaultSpecificationsYaml();
/// The text of the shipped analysis/specifications/performance_specs.yaml.
std::string_view PerformanceSpecificationsYaml();

}  // namespace analysis::specifications
