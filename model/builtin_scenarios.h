#pragma once
// The scenarios shipped in model/scenarios/*.yaml, embedded into the library at build time so
// the `tihdp` program works from any directory.

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "model/spec.h"

namespace model {

/// Names of the shipped scenarios (file names without .yaml), sorted.
std::vector<std::string> BuiltinScenarioNames();

/// The YAML text of a shipped scenario, or nullopt.
std::optional<std::string_view> BuiltinScenarioYaml(std::string_view name);

/// Loads `name_or_path`: a shipped scenario name, else a path to a YAML file.
/// @throws SpecError (an unknown name that is not a readable file lists the shipped names).
ScenarioSpec LoadScenario(const std::string& name_or_path);

}  // namespace model
