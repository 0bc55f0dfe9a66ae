// Simulator throughput: environment control steps per second (each = all physics sub-steps,
// contacts, the task layer and auto-reset), with pre-drawn random discrete actions so that
// policy cost is not measured. Run: build/tests/bench/sim_bench (see BENCHMARKS.md).

#include <benchmark/benchmark.h>

#include <vector>

#include "model/builtin_scenarios.h"
#include "model/model.h"
#include "sim/rng.h"
#include "sim/step.h"

namespace {

void Run(benchmark::State& bench, const std::string& scenario) {
  const int envs = static_cast<int>(bench.range(0));
  const int threads = static_cast<int>(bench.range(1));
  const model::Model m = model::Compile(model::LoadScenario(scenario));
  sim::BatchState s(m, {.num_envs = envs, .seed = 1});
  sim::ResetAll(m, s);
  sim::ThreadPool pool(threads);
  // 64 pre-drawn action sets, cycled; actions are held for 5 steps like a slow policy.
  std::vector<sim::Actions> actions;
  sim::Pcg32 rng(9);
  for (int k = 0; k < 64; ++k) {
    actions.emplace_back(s);
    for (int e = 0; e < envs; ++e) {
      for (int i = 0; i < m.num_robots; ++i) {
        actions.back().SetDiscrete(e, i, static_cast<int>(rng.Below(sim::kNumDiscreteActions)));
      }
    }
  }
  std::size_t k = 0;
  for (auto _ : bench) {
    sim::Step(m, s, actions[(k++ / 5) % actions.size()], &pool);
  }
  bench.counters["env_steps_per_s"] =
      benchmark::Counter(static_cast<double>(bench.iterations()) * envs, benchmark::Counter::kIsRate);
  bench.counters["bodies"] = m.num_bodies;
  bench.counters["substeps"] = m.substeps;
}

void BM_TrainScenario(benchmark::State& bench) { Run(bench, "train"); }
void BM_VmasTransportLike(benchmark::State& bench) { Run(bench, "vmas_transport_like"); }

void Args(benchmark::internal::Benchmark* b) {
  for (int threads : {1, 2}) {
    for (int envs : {1, 64, 1024, 4096}) b->Args({envs, threads});
  }
  b->ArgNames({"envs", "threads"})->UseRealTime()->Unit(benchmark::kMicrosecond);
}

BENCHMARK(BM_TrainScenario)->Apply(Args);
BENCHMARK(BM_VmasTransportLike)->Apply(Args);

}  // namespace

BENCHMARK_MAIN();
