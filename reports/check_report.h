#pragma once
// Formatting the results of runtime monitors (analysis/monitors/monitors.h) for people and machines:
// a text summary table, a JSON document and JUnit XML (one testcase per monitor per input,
// so CI systems show each invariant as a test).

#include <string>
#include <vector>

#include "analysis/monitors/monitors.h"

namespace reports {

using analysis::RolloutCheck;

/// Who produced a check, recorded in JSON and JUnit.
struct CheckMeta {
  std::string command;   ///< The command line.
  std::string time_utc;  ///< ISO 8601.
};

/// Overall verdict of several inputs, as `tihdp check` turns it into an exit code.
enum class CheckVerdict {
  kPassed,    ///< Every input read completely, no violation.
  kViolated,  ///< Some monitor found a violation (and every input was readable).
  kBadInput,  ///< Some input could not be read or is corrupt.
};
CheckVerdict Verdict(const std::vector<RolloutCheck>& checks);

/// Per input: a title line, a table (monitor, applicable, steps checked, violations, first
/// violation or note), warnings and errors; then up to `max_listed` violations per violated
/// monitor, each with its source:line; then a one-line verdict.
std::string FormatCheckSummary(const std::vector<RolloutCheck>& checks, int max_listed = 5);

/// JSON document "tihdp-check" version 1: meta, verdict, totals and every input with its
/// monitors and kept violations. Non-finite values are the strings "nan", "inf", "-inf", as in
/// rollout files. Strings that are not valid UTF-8 get U+FFFD replacements.
std::string CheckResultsToJson(const std::vector<RolloutCheck>& checks, const CheckMeta& meta);

/// JUnit XML: a <testsuite> per input, a <testcase> per monitor ("I1 simplex"); a violated
/// monitor carries a <failure> listing its kept violations, a not-applicable one <skipped>, an
/// unreadable input an extra "read" testcase with an <error>. Text is XML-escaped; control
/// characters and invalid UTF-8 are replaced, so the document is always well-formed.
std::string CheckResultsToJUnit(const std::vector<RolloutCheck>& checks, const CheckMeta& meta);

}  // namespace reports
