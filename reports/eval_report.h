#pragma once
// Evaluation results in the shape of the paper's Table III, as text, Markdown, HTML and JSON.

#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "analysis/run/metrics.h"
#include "analysis/trace/rollout.h"
#include "model/model.h"
#include "policy/team_spec.h"

namespace reports {

/// The cell of a team that cannot run on a scenario (the paper's dash), U+2013.
inline constexpr const char* kNotApplicableCell = "\u2013";

/// One (scenario, team) cell pair of Table III.
struct EvalRow {
  std::string scenario;
  int light = 0, medium = 0, heavy = 0, robots = 0;
  std::string team;              ///< The team's name ("greedy", "learned").
  /// The column heading; empty means `team`. Learned teams: "METHOD (FILE)", so that two
  /// policy files are two columns.
  std::string label;
  std::string team_description;  ///< policy::Describe of the spec ("prioritized (projected, ...)").
  std::string policy_file;       ///< Learned teams: the policy file; empty for scripted teams.
  std::string method;            ///< Learned teams: the policy's method ("tihdp", "global").
  /// Non-empty: the team cannot run on this scenario, and why (policy::NotApplicable). Such a
  /// row has no metrics: its cells are kNotApplicableCell and the reason is listed under the
  /// table.
  std::string not_applicable;
  analysis::TransportMetrics metrics;
  double wall_seconds = 0;
  long long layout_fallbacks = 0;  ///< Episodes that fell back to the reference layout.
  /// A shielded team: how often the shield acted (analysis::RunResult::shield).
  std::optional<policy::ShieldCounts> shield;

  const std::string& Column() const { return label.empty() ? team : label; }
};

/// The Table III row of `spec` on `model` before it runs: scenario, counts, team, column label
/// (`label`, "" for scripted teams), description, policy file and method.
EvalRow EvalRowFor(const model::Model& model, const policy::TeamSpec& spec,
                   const std::string& label, const std::string& method);

struct EvalMeta {
  std::string command;      ///< The command line that produced the results.
  std::uint64_t seed = 0;
  int episodes = 0;
  std::string date_utc;     ///< ISO 8601.
  sim::Provenance producer;  ///< Version, commit, build type, CPU model.
};

/// A shielded team's intervention counts as JSON: robot_steps, replaced, fallback,
/// intervention_rate and by_condition (the binding condition's name: interventions).
nlohmann::json ShieldJson(const policy::ShieldCounts& counts);

/// Fixed-width table for a terminal: one block of two rows (COR, TOCR) per scenario, one
/// column per team (EvalRow::Column), each cell "value [lo, hi]", "-" for a pair not run and
/// kNotApplicableCell for a team that cannot run there; then, if any, the not-applicable
/// reasons, one line per cell.
std::string FormatTable3Text(const std::vector<EvalRow>& rows);

/// The same table in GitHub Markdown, with a header describing the run and the
/// not-applicable reasons under the table.
std::string FormatTable3Markdown(const std::vector<EvalRow>& rows, const EvalMeta& meta);

/// A self-contained HTML page with the table (no scripts, no external resources).
std::string FormatTable3Html(const std::vector<EvalRow>& rows, const EvalMeta& meta);

/// Machine-readable results: {"meta": {...}, "rows": [{scenario, counts, team, cor: {value,
/// lo, hi}, tocr: {...}, episodes, mean_return}]}. Learned rows add label, policy_file and
/// method; a not-applicable row has "applicable": false, "not_applicable": the reason, 0
/// episodes and null cor, tocr and mean_return.
std::string FormatTable3Json(const std::vector<EvalRow>& rows, const EvalMeta& meta);

/// Writes report.html, report.md and results.json into `dir` (created if needed), all or
/// nothing: the three are formatted in memory first, then committed together (OutputSet). A
/// formatter or write that fails leaves none of them changed. Returns the paths written.
/// @throws std::runtime_error naming the path on I/O failure; whatever a formatter throws.
std::vector<std::string> WriteEvalReport(const std::string& dir, const std::vector<EvalRow>& rows,
                                         const EvalMeta& meta);

}  // namespace reports
