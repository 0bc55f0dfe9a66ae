#pragma once
// The report a person reads (`tihdp report`): every analysis of one audit in one document,
// per reports/html/SCHEMA.md ("tihdp-report" version 1), a Markdown summary beside it, and the
// verdict per gate (invariants, collisions, specifications, performance) that the command's exit code
// follows. The gates judge the audited team (the candidate); the other teams are context.

#include <optional>
#include <string>
#include <vector>

#include "analysis/collisions/audit.h"
#include "analysis/falsification/falsifier.h"
#include "analysis/gates/gates.h"
#include "analysis/monitors/monitors.h"
#include "analysis/optimality/gap.h"
#include "analysis/proofs/priority_proofs.h"
#include "analysis/specifications/checker.h"
#include "reports/eval_report.h"
#include "analysis/trace/rollout.h"

namespace reports {

/// One (scenario, team) run and what was measured on it.
struct ReportCell {
  EvalRow row;  ///< Table III (metrics, or the not-applicable reason).
  bool candidate = false;
  double dt_s = 0.1;  ///< The scenario's control period (time axis of the clearance curves).
  std::optional<analysis::optimality::GapReport> gap;
  std::optional<analysis::collisions::CollisionReport> collisions;
  std::optional<analysis::specifications::SpecReport> specs;
  std::optional<analysis::RolloutCheck> monitors;  ///< Runtime monitors (the candidate).
};

/// A training log (policy/learned: `tihdp train`'s log.csv) as a learning curve.
struct LearningCurve {
  struct Point {
    int iteration = 0;
    long long env_steps = 0;
    double wall_s = 0;  ///< Sum of rollout and update seconds up to this iteration.
    double cor = 0, return_hi = 0, return_lo = 0;
  };
  std::string run;     ///< E.g. "tihdp" (the folder name).
  std::string method;  ///< The training method (the caller's; `tihdp report` uses the run name).
  std::vector<Point> points;
};

/// Reads a training log. A log whose optional `imitation` column marks rows (1) gets
/// " (imitation)" after its run name: those rows' COR is the scripted allocation's with the
/// learned lower layer (policy/learned/imitation.h), not the learned policy's.
/// @throws std::runtime_error naming the file, line and column for a
/// file that cannot be read, a missing column or a value that is not a finite number.
LearningCurve ReadTrainingLog(const std::string& path, const std::string& run,
                              const std::string& method);

/// One recorded episode for the trajectory plots.
struct ReportTrajectory {
  std::string scenario, team;
  double dt_s = 0.1, arena_half_extent_m = 4, robot_radius_m = 0.16, object_radius_m = 0.15;
  double goal_radius_m = 0.1;
  int episode_steps = 0;
  analysis::trace::Episode episode;  ///< Possibly subsampled records.
};

struct ReportFalsification {
  analysis::falsification::FalsificationReport report;
  std::string worst_case_file;
};

struct ReportMeta {
  std::string command, generated_utc, tool_version;
  int episodes = 0;
  std::uint64_t seed = 0;
};

struct ReportInputs {
  ReportMeta meta;
  std::vector<std::string> scenarios;  ///< Table rows, in order.
  std::vector<std::string> teams;      ///< Table columns (EvalRow::Column), in order.
  std::string candidate;               ///< The audited team's column.
  std::string ceiling_team;            ///< "oracle" if it ran, else "".
  std::vector<ReportCell> cells;
  std::vector<LearningCurve> curves;
  std::vector<ReportTrajectory> trajectories;
  std::vector<ReportFalsification> falsification;  ///< Of the candidate.
  std::optional<analysis::ProofReport> proofs;
  analysis::gates::PerformanceRequirement requirement;  ///< The performance gate's.
};

using Gate = analysis::gates::Gate;
using Verdict = analysis::gates::Verdict;

/// The candidate's evidence in `in` (its cells, the proofs, the falsification); pointers into
/// `in`, valid while it is.
analysis::gates::Evidence CandidateEvidence(const ReportInputs& in);

/// The gates (analysis/gates/gates.h) on the candidate's evidence. A gate with nothing to judge
/// fails ("not run").
Verdict ComputeVerdict(const ReportInputs& in);

/// The JSON document (reports/html/SCHEMA.md).
std::string ReportToJson(const ReportInputs& in, const Verdict& verdict);

/// Markdown: the verdict and gates, Table III, and one short section per analysis.
std::string ReportToMarkdown(const ReportInputs& in, const Verdict& verdict);

}  // namespace reports
