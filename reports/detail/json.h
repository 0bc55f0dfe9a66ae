#pragma once
// JSON helpers shared by the formatters in reports/ (internal: included by .cpp files only, so
// the JSON library stays out of the public headers).

#include <cmath>
#include <nlohmann/json.hpp>
#include <string>

namespace reports::detail {

/// A double as JSON: the number, or "nan", "inf", "-inf" (as in rollout files; JSON has no
/// literal for them and nlohmann would write null).
inline nlohmann::json JsonNumber(double x) {
  if (std::isfinite(x)) return x;
  return std::isnan(x) ? "nan" : (x > 0 ? "inf" : "-inf");
}

/// Serializes a document; strings that are not valid UTF-8 get U+FFFD replacements instead of
/// an exception after the whole run (the text was validated where it entered, if at all).
inline std::string DumpJson(const nlohmann::json& j) {
  return j.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) + "\n";
}

}  // namespace reports::detail
