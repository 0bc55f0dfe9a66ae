#pragma once
// Formatting a falsification (analysis/falsification/falsifier.h) for people and machines.

#include <string>

#include "analysis/falsification/falsifier.h"
#include "reports/safety_report.h"

namespace reports {

/// The specification and the search, then per method: rollouts, rejected draws, the rollout of
/// the first violation, the lowest robustness; the worst case, its replay and a verdict line.
/// `replay_command` (may be empty) is printed as the way to rerun the worst case.
std::string FormatFalsificationSummary(const analysis::falsification::FalsificationReport& r,
                                       const std::string& worst_case_path,
                                       const std::string& replay_command);

/// JSON "tihdp-falsification" version 1: meta, verdict ("violated" | "not violated"), the
/// specification, the search space, per method its result and the robustness of every rollout,
/// and the worst case (its configuration and the file it was written to).
std::string FalsificationToJson(const analysis::falsification::FalsificationReport& r,
                                const std::string& worst_case_path,
                                const std::string& replay_command, const SafetyMeta& meta);

}  // namespace reports
