// Simulator throughput: environment control steps per second (each = all physics sub-steps,
// contacts, the task layer and auto-reset), with pre-drawn random discrete actions so that
// policy cost is not measured. Run: build/tests/bench/sim_bench (see BENCHMARKS.md). The
// output's context block names the CPU, the block width and the floating-point mode, because
// the figures depend on them (BENCHMARKS.md has one table per CPU model).

#include <benchmark/benchmark.h>

#include <fstream>
#include <string>
#include <vector>

#include "model/builtin_scenarios.h"
#include "model/model.h"
#include "sim/fp_env.h"
#include "sim/rng.h"
#include "sim/step.h"

namespace {

// How the robots are commanded.
enum class Drive {
  kRandom,  // pre-drawn random discrete actions, each held for 5 steps
  // The worst case for denormal floats: random actions for the first 40 steps of each
  // episode, then "stop" for the remaining 360, so for 90 % of the time robots and objects
  // are coming to rest and staying there (velocities and warm-start impulses decaying toward
  // zero). All envs start their episodes together, so all are in the same phase.
  kComeToRest,
};

void Run(benchmark::State& bench, const std::string& scenario, Drive drive) {
  const int envs = static_cast<int>(bench.range(0));
  const int threads = static_cast<int>(bench.range(1));
  const model::Model m = model::Compile(model::LoadScenario(scenario));
  sim::BatchState s(m, {.num_envs = envs, .seed = 1});
  sim::ResetAll(m, s);
  sim::ThreadPool pool(threads);
  // 64 pre-drawn action sets, cycled.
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
  sim::Actions stop(s);  // every robot "stop"
  constexpr int kMoveSteps = 40;
  std::size_t k = 0;
  for (auto _ : bench) {
    const bool resting = drive == Drive::kComeToRest && s.step_in_episode(0) >= kMoveSteps;
    sim::Step(m, s, resting ? stop : actions[(k / 5) % actions.size()], &pool);
    ++k;
  }
  bench.counters["env_steps_per_s"] =
      benchmark::Counter(static_cast<double>(bench.iterations()) * envs,
                         benchmark::Counter::kIsRate);
  bench.counters["bodies"] = m.num_bodies;
  bench.counters["substeps"] = m.substeps;
}

void BM_TrainScenario(benchmark::State& bench) { Run(bench, "train", Drive::kRandom); }
void BM_VmasTransportLike(benchmark::State& bench) {
  Run(bench, "vmas_transport_like", Drive::kRandom);
}
void BM_TrainAtRest(benchmark::State& bench) { Run(bench, "train", Drive::kComeToRest); }

void Args(benchmark::internal::Benchmark* b) {
  for (int threads : {1, 2}) {
    for (int envs : {1, 64, 1024, 4096}) b->Args({envs, threads});
  }
  b->ArgNames({"envs", "threads"})->UseRealTime()->Unit(benchmark::kMicrosecond);
}

void LargeArgs(benchmark::internal::Benchmark* b) {
  for (int threads : {1, 2}) {
    for (int envs : {1024, 4096}) b->Args({envs, threads});
  }
  b->ArgNames({"envs", "threads"})->UseRealTime()->Unit(benchmark::kMicrosecond);
}

BENCHMARK(BM_TrainScenario)->Apply(Args);
BENCHMARK(BM_VmasTransportLike)->Apply(Args);
BENCHMARK(BM_TrainAtRest)->Apply(LargeArgs);

// "model name" of the first CPU in /proc/cpuinfo (Linux), else "unknown".
std::string CpuModel() {
  std::ifstream in("/proc/cpuinfo");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("model name", 0) == 0) {
      const std::size_t colon = line.find(':');
      if (colon != std::string::npos) {
        std::size_t start = line.find_first_not_of(" \t", colon + 1);
        return start == std::string::npos ? "" : line.substr(start);
      }
    }
  }
  return "unknown";
}

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::AddCustomContext("cpu_model", CpuModel());
  benchmark::AddCustomContext("sim_lanes", std::to_string(sim::kLanes));
  benchmark::AddCustomContext(
      "sim_fp_mode", sim::kFpEnvControlled ? "FTZ+DAZ, round to nearest, in every Step"
                                           : "platform default (no FP mode control)");
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
