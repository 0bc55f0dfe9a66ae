#pragma once
// Formatting optimality-gap analyses (analysis/optimality/gap.h): a text summary table for the
// terminal and a JSON document for reports (per-decision and per-episode data included, for
// distributions).

#include <string>
#include <vector>

#include "analysis/optimality/gap.h"

namespace reports {

struct GapMeta {
  std::string command;   ///< The command line.
  std::string time_utc;  ///< ISO 8601.
};

/// One block per analysed input: the coalition sizes used, then a table of the allocation gap
/// (agreement, optimal decisions, served gap, distance gap), coalition errors per episode,
/// delivery and completion against the oracle's plan, and solve times.
std::string FormatGapSummary(const std::vector<analysis::optimality::GapReport>& reports);

/// JSON document "tihdp-optimality" version 1: meta and, per input, its summary, every episode
/// and every decision. Non-finite values are the strings "nan", "inf", "-inf".
std::string GapReportsToJson(const std::vector<analysis::optimality::GapReport>& reports,
                             const GapMeta& meta);

}  // namespace reports
