#include "model/builtin_scenarios.h"

#include <algorithm>
#include <filesystem>
#include <utility>

#include "model/error.h"
#include "model/spec_yaml.h"

namespace model {
namespace detail {
std::vector<std::pair<std::string_view, std::string_view>> EmbeddedScenarios();
}  // namespace detail

std::vector<std::string> BuiltinScenarioNames() {
  std::vector<std::string> names;
  for (const auto& [name, text] : detail::EmbeddedScenarios()) names.emplace_back(name);
  std::sort(names.begin(), names.end());
  return names;
}

std::optional<std::string_view> BuiltinScenarioYaml(std::string_view name) {
  for (const auto& [n, text] : detail::EmbeddedScenarios()) {
    if (n == name) return text;
  }
  return std::nullopt;
}

ScenarioSpec LoadScenario(const std::string& name_or_path) {
  if (auto text = BuiltinScenarioYaml(name_or_path)) {
    return LoadSpecFromString(*text, "<builtin:" + name_or_path + ">");
  }
  std::error_code ec;
  if (!std::filesystem::exists(name_or_path, ec)) {
    std::string known;
    for (const std::string& n : BuiltinScenarioNames()) known += (known.empty() ? "" : ", ") + n;
    throw SpecError(name_or_path, 0, "",
                    "no such file, and not a shipped scenario (shipped: " + known + ")");
  }
  return LoadSpecFromFile(name_or_path);
}

}  // namespace model
