// The FCL collision audit (analysis/collisions/audit.h): time to audit a recorded run of
// 128 episodes x 400 steps of eval_3L2M1H_4R (the greedy team, seed 1), records in memory, so
// that only the audit is timed (goal: under 10 s with continuous collision on).
//
//   build/tests/bench/collision_bench      disc footprint with and without CCD, box footprint
// Counters: frames/s, narrowphase and CCD queries, events.

#include <benchmark/benchmark.h>

#include <cstdio>
#include <string>
#include <vector>

#include "analysis/collisions/audit.h"
#include "analysis/run/runner.h"
#include "model/builtin_scenarios.h"

namespace {

using analysis::collisions::CollisionAuditor;
using analysis::collisions::CollisionOptions;
using analysis::collisions::CollisionReport;
using analysis::collisions::Footprint;

struct Recorded {
  struct Episode {
    sim::EpisodeInfo info;
    std::vector<sim::StepRecord> steps;
  };
  std::vector<Episode> episodes;
};

// Keeps a run's records, in the order they came.
class Keep final : public analysis::RunObserver {
 public:
  explicit Keep(Recorded& r) : r_(r) {}
  void BeginEpisode(const sim::EpisodeInfo& info) override {
    if (static_cast<int>(r_.episodes.size()) <= info.episode) r_.episodes.resize(info.episode + 1);
    r_.episodes[info.episode].info = info;
  }
  void Step(int, int episode, const sim::StepRecord& step) override {
    r_.episodes[episode].steps.push_back(step);
  }
  void EndEpisode(int, int, int) override {}

 private:
  Recorded& r_;
};

const model::Model& Model() {
  static const model::Model m = model::Compile(model::LoadScenario("eval_3L2M1H_4R"));
  return m;
}

const Recorded& Run() {
  static const Recorded rec = [] {
    Recorded r;
    Keep keep(r);
    analysis::RunOptions o;
    o.episodes = 128;
    o.seed = 1;
    o.observer = &keep;
    policy::TeamSpec team;
    team.name = "greedy";
    analysis::RunEpisodes(Model(), team, o);
    return r;
  }();
  return rec;
}

void Audit(benchmark::State& state, Footprint footprint, bool ccd) {
  const Recorded& rec = Run();
  CollisionOptions o;
  o.footprint = footprint;
  o.ccd = ccd;
  CollisionReport report;
  for (auto _ : state) {
    CollisionAuditor a(Model(), o);
    for (const Recorded::Episode& ep : rec.episodes) {
      a.BeginEpisode(ep.info);
      for (const sim::StepRecord& s : ep.steps) a.Step(ep.info.env, ep.info.episode, s);
      a.EndEpisode(ep.info.env, ep.info.episode, static_cast<int>(ep.steps.size()));
    }
    report = a.Finish();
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
