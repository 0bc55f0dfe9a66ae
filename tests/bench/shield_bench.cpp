// The safety shield's cost (policy/shield.h): the rollout time of a team with and without the
// shield, `analysis::RunEpisodes` of 32 episodes x 400 steps (no recording), so that the
// figure is what an `eval` pays. Goal (issue 21): the shield costs at most 10 % of the rollout.
//
//   build/tests/bench/shield_bench [--benchmark_filter=...]
// Arguments: team (0 prioritized, 1 oracle, 2 the shipped TIHDP policy if present), shield
// (0 off, 1 on), simulator threads (1, 2). Counter: env-steps/s.

#include <benchmark/benchmark.h>

#include <filesystem>
#include <string>

#include "analysis/optimality/teams.h"
#include "analysis/run/runner.h"
#include "model/builtin_scenarios.h"
#include "policy/learned/loaded_policy.h"

namespace {

constexpr const char* kPolicy = TIHDP_SOURCE_DIR "/policies/tihdp/policy.pt";

void Rollout(benchmark::State& state) {
  static const model::Model m = model::Compile(model::LoadScenario("eval_3L2M1H_4R"));
  policy::TeamSpec team;
  switch (state.range(0)) {
    case 0: team.name = "prioritized"; break;
    case 1: team.name = "oracle"; break;
    default:
      if (!std::filesystem::exists(kPolicy)) {
        state.SkipWithError("no shipped policy");
        return;
      }
      team.name = "learned";
      team.policy_file = kPolicy;
      team.policy = policy::LoadPolicy(kPolicy);
  }
  team.shield.enabled = state.range(1) != 0;
  analysis::RunOptions o;
  o.episodes = 32;
  o.seed = 1;
  o.num_threads = static_cast<int>(state.range(2));
  o.make_team = analysis::optimality::MakeAnyTeam;
  long long steps = 0;
  for (auto _ : state) {
    const analysis::RunResult r = analysis::RunEpisodes(m, team, o);
    steps += r.env_steps;
  }
  state.counters["env_steps_per_s"] =
      benchmark::Counter(static_cast<double>(steps), benchmark::Counter::kIsRate);
  state.SetLabel(team.name + (team.shield.enabled ? " + shield" : ""));
}

BENCHMARK(Rollout)
    ->ArgsProduct({{0, 1, 2}, {0, 1}, {1, 2}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->MinTime(2.0);

}  // namespace

BENCHMARK_MAIN();
