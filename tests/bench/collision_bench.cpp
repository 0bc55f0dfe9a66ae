// The FCL collision audit (analysis/collisions/audit.h): time to audit a recorded run of
// 128 episodes x 400 steps of eval_3L2M1H_4R (the greedy team, seed 1), records in memory, so
// that only the audit is timed (goal: under 10 s with continuous collision on).
//
//   build/tests/bench/collision_bench      disc footprint with and without CCD, box footprint
// Counters: frames/s, narrowphase and CCD queries, events.

#include <benchmark/benchmark.h>

#include <cstdio>
#include <set>
#include <string>
#include <vector>

#include "analysis/collisions/audit.h"
#include "analysis/run/runner.h"
#include "analysis/trace/capture.h"
#include "analysis/trace/feed.h"
#include "analysis/trace/observers.h"
#include "model/builtin_scenarios.h"

namespace {

using analysis::collisions::CollisionAuditor;
using analysis::collisions::CollisionOptions;
using analysis::collisions::CollisionReport;
using analysis::collisions::Footprint;

// A run's records, kept in memory with the episode recorder (every step of every episode).

const model::Model& Model() {
  static const model::Model m = model::Compile(model::LoadScenario("eval_3L2M1H_4R"));
  return m;
}

const analysis::trace::Rollout& Run() {
  static const analysis::trace::Rollout rec = [] {
    std::set<int> all;
    for (int k = 0; k < 128; ++k) all.insert(k);
    analysis::trace::EpisodeRecorder keep(all, 1);
    analysis::RunOptions o;
    o.episodes = 128;
    o.seed = 1;
    o.observer = &keep;
    policy::TeamSpec team;
    team.name = "greedy";
    analysis::RunEpisodes(Model(), team, o);
    analysis::trace::Rollout r;
    r.header = analysis::trace::MakeRolloutHeader(Model(), team, o.seed);
    r.episodes = keep.Episodes();
    return r;
  }();
  return rec;
}

void Audit(benchmark::State& state, Footprint footprint, bool ccd) {
  const analysis::trace::Rollout& rec = Run();
  CollisionOptions o;
  o.footprint = footprint;
  o.ccd = ccd;
  CollisionReport report;
  for (auto _ : state) {
    CollisionAuditor a(o);
    analysis::trace::FeedRollout(rec, Model(), "bench", a);
    report = a.Result();
  }
  state.counters["frames"] = static_cast<double>(report.summary.frames);
  state.counters["frames/s"] = benchmark::Counter(
      static_cast<double>(report.summary.frames) * static_cast<double>(state.iterations()),
      benchmark::Counter::kIsRate);
  state.counters["pair_queries"] = static_cast<double>(report.summary.pair_queries);
  state.counters["ccd_queries"] = static_cast<double>(report.summary.ccd_queries);
  state.counters["events"] = static_cast<double>(report.events.size());
  state.counters["xcheck_over"] = static_cast<double>(report.cross_check.over_tolerance);
  state.counters["xcheck_max_m"] = report.cross_check.max_abs_diff_m;
  state.counters["fcl_errors"] = static_cast<double>(report.fcl_errors.size());
  for (int k = 0; k < analysis::collisions::kNumEventKinds; ++k) {
    std::fprintf(stderr, "events: %s: %lld\n",
                 analysis::collisions::ToString(static_cast<analysis::collisions::EventKind>(k)),
                 report.summary.events[k]);
  }
  // Disagreements with the simulator are findings: show them.
  for (const std::string& f : report.cross_check.findings) std::fprintf(stderr, "cross-check: %s\n", f.c_str());
}

BENCHMARK_CAPTURE(Audit, disc_ccd, Footprint::kDisc, true)->Unit(benchmark::kSecond)->Iterations(1);
BENCHMARK_CAPTURE(Audit, disc_no_ccd, Footprint::kDisc, false)->Unit(benchmark::kSecond)->Iterations(1);
BENCHMARK_CAPTURE(Audit, box_ccd, Footprint::kBox, true)->Unit(benchmark::kSecond)->Iterations(1);

}  // namespace

BENCHMARK_MAIN();
