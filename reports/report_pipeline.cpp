#include "reports/report_pipeline.h"

#include <algorithm>
#include <set>
#include <stdexcept>

#include "analysis/collisions/audit.h"
#include "analysis/falsification/falsifier.h"
#include "analysis/monitors/monitors.h"
#include "analysis/optimality/gap.h"
#include "analysis/run/drive.h"
#include "analysis/specifications/checker.h"
#include "analysis/trace/observers.h"

namespace reports {
namespace {

void CheckPlan(const ReportPlan& p) {
  if (p.models.empty()) throw std::invalid_argument("report plan: no scenario");
  int candidates = 0;
  for (const ReportTeam& t : p.teams) candidates += t.candidate;
  if (candidates != 1) {
    throw std::invalid_argument("report plan: " + std::to_string(candidates) +
                                " candidates (exactly one team is audited)");
  }
  if (!p.not_applicable.empty()) {
    bool shape = p.not_applicable.size() == p.models.size();
    for (const auto& row : p.not_applicable) shape = shape && row.size() == p.teams.size();
    if (!shape) {
      throw std::invalid_argument("report plan: not_applicable must be [scenario][team] (" +
                                  std::to_string(p.models.size()) + " x " +
                                  std::to_string(p.teams.size()) + ")");
    }
  }
}

// One (scenario, team) cell: one run feeding every analysis at once.
void RunCell(const ReportPlan& p, const model::Model& m, const ReportTeam& t,
             bool record_trajectory, const ReportHooks& hooks, ReportCell& cell, ReportInputs& in) {
  EvalRow& row = cell.row;
  analysis::optimality::GapAnalyzer gap({});
  analysis::collisions::CollisionAuditor collisions({});
  analysis::specifications::SpecificationChecker checker(p.specs);
  analysis::trace::EpisodeRecorder recorder(record_trajectory ? std::set<int>{0} : std::set<int>{}, 2);
  analysis::MonitorSuite suite;
  std::vector<analysis::trace::TraceObserver*> observers{&gap, &collisions, &checker, &recorder};
  if (t.candidate) observers.push_back(&suite);  // the runtime monitors watch the candidate
  analysis::RunOptions o = p.run;
  o.observer = nullptr;
  o.progress = hooks.progress;
  if (hooks.begin) hooks.begin(m.spec.name + " / " + t.label);
  const analysis::DriveResult driven = analysis::Drive(analysis::FreshRun{&m, t.spec, o}, observers);
  analysis::trace::ThrowIfFailed(driven.end);
  if (hooks.end) hooks.end();
  const analysis::RunResult& run = *driven.run;
  if (t.candidate) cell.monitors = suite.Result();
  row.metrics = analysis::ComputeMetrics(run.outcomes);
  row.wall_seconds = run.wall_seconds;
  row.layout_fallbacks = run.layout_fallbacks;
  row.shield = run.shield;
  cell.gap = gap.Result();
  cell.collisions = collisions.Result();
  cell.specs = checker.Result();
  for (analysis::trace::Episode& e : recorder.Episodes()) {
    in.trajectories.push_back({m.spec.name, row.Column(), m.control_dt_s, m.arena_half_extent_m,
                               m.robot_radius_m, m.object_radius_m, m.goal_radius_m,
                               m.episode_steps, std::move(e)});
  }
}

}  // namespace

ReportInputs RunReportPipeline(const ReportPlan& p, const ReportHooks& hooks) {
  CheckPlan(p);
  ReportInputs in;
  in.meta = p.meta;
  in.curves = p.curves;
  in.requirement = p.requirement;
  const ReportTeam* candidate = nullptr;
  for (const ReportTeam& t : p.teams) {
    in.teams.push_back(t.label);
    if (t.spec.name == "oracle") in.ceiling_team = t.label;
    if (t.candidate) candidate = &t;
  }
  in.candidate = candidate->label;
  for (const model::Model& m : p.models) in.scenarios.push_back(m.spec.name);

  for (std::size_t mi = 0; mi < p.models.size(); ++mi) {
    const model::Model& m = p.models[mi];
    for (std::size_t ti = 0; ti < p.teams.size(); ++ti) {
      const ReportTeam& t = p.teams[ti];
      ReportCell cell;
      cell.candidate = t.candidate;
      cell.dt_s = m.control_dt_s;
      cell.row = EvalRowFor(m, t.spec, t.from_policy_file ? t.label : "", t.method);
      cell.row.not_applicable = p.not_applicable.empty() ? "" : p.not_applicable[mi][ti];
      if (cell.row.not_applicable.empty()) RunCell(p, m, t, mi == 0, hooks, cell, in);
      in.cells.push_back(std::move(cell));
    }
  }

  // The priority layer's proofs (the invariants gate).
  analysis::ProofOptions po = p.proofs;
  if (hooks.begin) {
    hooks.begin("proofs: I1-I3 for M <= " + std::to_string(po.max_objects) +
                ", N <= " + std::to_string(po.max_robots));
  }
  const double sizes = static_cast<double>(po.max_objects) * po.max_robots * po.variants.size();
  int done = 0;
  po.progress = [&](const analysis::ProofProgress&) {
    if (hooks.progress) hooks.progress(std::min(1.0, ++done / sizes));
  };
  in.proofs = analysis::ProvePriorityInvariants(po);
  if (hooks.end) hooks.end();

  // One falsification of the candidate on the first scenario, unless it cannot run there.
  if (p.falsify_budget > 0) {
    const model::Model& m = p.models[0];
    const bool applicable = [&] {
      for (const ReportCell& c : in.cells) {
        if (c.candidate && c.row.scenario == m.spec.name) return c.row.not_applicable.empty();
      }
      return false;
    }();
    if (!applicable) {
      if (hooks.note) hooks.note("falsification: skipped, " + candidate->label + " does not run on " + m.spec.name);
    } else {
      analysis::falsification::FalsifyOptions fo;
      fo.spec = p.falsify_spec;
      fo.search.budget = p.falsify_budget;
      fo.search.seed = p.run.seed;
      analysis::RunOptions one = p.run;
      one.episodes = 1;
      one.observer = nullptr;
      one.progress = nullptr;
      if (hooks.begin) hooks.begin("falsify " + candidate->label + " on " + m.spec.name);
      ReportFalsification f;
      f.report = analysis::falsification::Falsify(m, candidate->spec, p.specs, fo, one,
                                                  [&](int n, int total) {
                                                    if (hooks.progress) hooks.progress(static_cast<double>(n) / total);
                                                  });
      if (hooks.end) hooks.end();
      f.worst_case_file = p.worst_case_file;
      in.falsification.push_back(std::move(f));
    }
  }
  return in;
}

}  // namespace reports
