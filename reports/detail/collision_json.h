#pragma once
// One collision event as JSON: the one writer of its fields for every document (the audit's
// "tihdp-collisions" JSON, reports/safety_report.h, and the report's, reports/report_document.h).
// Internal: included by .cpp files only.

#include <cmath>
#include <nlohmann/json.hpp>

#include "analysis/collisions/audit.h"
#include "reports/detail/json.h"

namespace reports::detail {

/// kind, severity, episode, env, t, time_s, end_t, a, b, depth_m, clearance_m,
/// relative_speed_mps. Numbers that are not finite (depth of a near miss, clearance of a
/// contact) are "nan", "inf", "-inf", or null with `null_for_non_finite` (the report's "not
/// available").
inline nlohmann::json CollisionEventFields(const analysis::collisions::CollisionEvent& e,
                                           bool null_for_non_finite) {
  const auto num = [null_for_non_finite](double x) -> nlohmann::json {
    if (null_for_non_finite && !std::isfinite(x)) return nullptr;
    return JsonNumber(x);
  };
  return {{"kind", analysis::collisions::ToString(e.kind)},
          {"severity", analysis::collisions::ToString(e.severity)},
          {"episode", e.episode},
          {"env", e.env},
          {"t", e.t},
          {"time_s", num(e.time_s)},
          {"end_t", e.end_t},
          {"a", e.a},
          {"b", e.b},
          {"depth_m", num(e.depth_m)},
          {"clearance_m", num(e.clearance_m)},
          {"relative_speed_mps", num(e.relative_speed_mps)}};
}

}  // namespace reports::detail
