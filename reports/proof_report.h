#pragma once
// Text and JSON forms of a ProofReport (analysis/proofs/priority_proofs.h), for `tihdp prove`.

#include <string>

#include "analysis/proofs/priority_proofs.h"

namespace reports {

/// A table, one row per result, and the counterexamples below it (input and C++ output).
std::string FormatProofReportText(const analysis::ProofReport& report);

/// The report as JSON (an object with "z3_version", "options", "results", "total_ms",
/// "expected_state"); doubles are written with full precision, non-finite ones as strings.
std::string FormatProofReportJson(const analysis::ProofReport& report);

}  // namespace reports
