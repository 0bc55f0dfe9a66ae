#pragma once
// The pipeline behind `tihdp report`, as library code (the command parses flags, checks its
// inputs and calls this): for every scenario it runs every team once and feeds each run's
// records to all analyses at the same time (analysis::Drive): Table III, the optimality gap, the
// FCL collision audit, the safety specifications, the runtime monitors (the candidate only) and
// the trajectories of episode 0 (first scenario); then the Z3 proofs of the priority layer and
// one falsification of the candidate on the first scenario. The result is what
// reports/report_document.h formats and judges.

#include <functional>
#include <string>
#include <vector>

#include "analysis/proofs/priority_proofs.h"
#include "analysis/run/runner.h"
#include "analysis/specifications/spec_file.h"
#include "model/model.h"
#include "policy/team_spec.h"
#include "reports/report_document.h"

namespace reports {

/// One column of the report.
struct ReportTeam {
  policy::TeamSpec spec;
  std::string label;   ///< Its column ("greedy", "tihdp (policies/tihdp/policy.pt)", ...).
  std::string method;  ///< The training method of a policy file, else "".
  bool candidate = false;
  bool from_policy_file = false;  ///< The table shows `label` for it (EvalRow::label).
};

struct ReportPlan {
  std::vector<model::Model> models;  ///< Table rows, in order; the first is falsified.
  std::vector<ReportTeam> teams;     ///< Table columns; exactly one is the candidate.
  /// [scenario][team]: why the team cannot run there (a not-applicable cell), or "" if it can.
  /// Empty: every team runs everywhere.
  std::vector<std::vector<std::string>> not_applicable;
  analysis::specifications::SpecificationSet specs;
  /// Episodes, seed, threads, batch and the team factory of every run (observer and progress
  /// are the pipeline's).
  analysis::RunOptions run;
  analysis::ProofOptions proofs;     ///< `progress` is the pipeline's.
  std::string falsify_spec;          ///< A specification name in `specs`.
  int falsify_budget = 0;            ///< Rollouts per method; 0: no falsification.
  std::string worst_case_file;       ///< Where the report says the worst case is written.
  ReportMeta meta;
  std::vector<LearningCurve> curves;
  analysis::gates::PerformanceRequirement requirement;  ///< The performance gate's.
};

/// What a caller sees of a long pipeline: a stage begins (one progress bar), advances, ends, and
/// remarks. Any may be empty; a hook that throws (Ctrl-C) stops the pipeline there.
struct ReportHooks {
  std::function<void(const std::string& stage)> begin;
  std::function<void(double fraction)> progress;
  std::function<void()> end;
  std::function<void(const std::string& note)> note;
};

/// Runs the plan. @throws std::invalid_argument for a plan without exactly one candidate, with
///   a not_applicable table of the wrong shape, or without scenarios; whatever a run throws (a
///   run that stopped: analysis::trace::ThrowIfFailed) or a hook throws.
ReportInputs RunReportPipeline(const ReportPlan& plan, const ReportHooks& hooks = {});

}  // namespace reports
