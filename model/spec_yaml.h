#pragma once
// ScenarioSpec <-> YAML. Strict: unknown keys, wrong types, non-finite numbers and missing
// required fields are errors naming the source, the line, the field path and the reason.

#include <string>
#include <string_view>

#include "model/spec.h"

namespace model {

/// Parses a scenario from YAML text. `source_name` is used in error messages.
/// Does not run the semantic checks of Validate(); Compile() does.
/// @throws SpecError on any syntax, key, type or value-format problem.
ScenarioSpec LoadSpecFromString(std::string_view yaml, const std::string& source_name);

/// Reads and parses a scenario file. @throws SpecError (also if the file cannot be read).
ScenarioSpec LoadSpecFromFile(const std::string& path);

/// Writes every field (defaults included) as YAML that LoadSpecFromString reads back
/// to an equal spec.
std::string SaveSpecToString(const ScenarioSpec& spec);

}  // namespace model
