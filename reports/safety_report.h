#pragma once
// Formatting the safety audits for people and machines: the FCL collision audit
// (analysis/collisions/audit.h) and the STL specification check
// (analysis/specifications/checker.h), each as a text summary and a JSON document.

#include <string>
#include <vector>

#include "analysis/collisions/audit.h"
#include "analysis/specifications/checker.h"

namespace reports {

struct SafetyMeta {
  std::string command;   ///< The command line.
  std::string time_utc;  ///< ISO 8601.
};

/// Per input: events by kind and severity, the smallest clearance per pair class, the
/// FCL-vs-simulator cross-check, FCL exceptions, then up to `max_listed` events (critical
/// first) and a verdict line.
std::string FormatCollisionSummary(const std::vector<analysis::collisions::CollisionReport>& reports,
                                   int max_listed = 10);

/// JSON "tihdp-collisions" version 1: meta, verdict, and per input its summary, events,
/// cross-check, FCL findings and the min-clearance series. Non-finite values are "nan", "inf".
std::string CollisionReportsToJson(const std::vector<analysis::collisions::CollisionReport>& reports,
                                   const SafetyMeta& meta);

/// Per input: one row per specification (episodes, violations, min robustness and its
/// episode, mean), then the first violations with their times, and a verdict line.
std::string FormatSpecSummary(const std::vector<analysis::specifications::SpecReport>& reports,
                              int max_listed = 10);

/// JSON "tihdp-specifications" version 1: meta, verdict, per input its summaries and every
/// (episode, specification) result.
std::string SpecReportsToJson(const std::vector<analysis::specifications::SpecReport>& reports,
                              const SafetyMeta& meta);

}  // namespace reports
