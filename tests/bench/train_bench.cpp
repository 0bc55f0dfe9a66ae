// Training throughput: one whole MAPPO iteration (policy::Trainer::RunIteration) on the
// builtin `train` scenario with the shipped TrainConfig defaults, and two references through
// the same BLAS: a 2048^2 SGEMM (the machine's GEMM peak) and a plain MLP
// forward + backward + Adam step. Run: build/tests/bench/train_bench (see BENCHMARKS.md,
// "Training throughput").
#include <benchmark/benchmark.h>
#include <torch/torch.h>

#include <cstdio>
#include <memory>
#include <vector>

#include "model/builtin_scenarios.h"
#include "model/model.h"
#include "policy/learned/observations.h"
#include "policy/learned/policy_file.h"
#include "policy/learned/train_config.h"
#include "policy/learned/trainer.h"

namespace {

// Multiply-adds per row of an MLP in -> hidden... (-> out if out > 0).
double Macs(int in, const std::vector<int>& hidden, int out) {
  double macs = 0;
  int w = in;
  for (int h : hidden) {
    macs += double(w) * h;
    w = h;
  }
  if (out > 0) macs += double(w) * out;
  return macs;
}

// The update's matrix FLOPs per iteration: each of the 4 networks (2 actors, 2 critics) runs
// forward + backward (3 x 2 MACs per weight) on every row in every epoch, plus the critics'
// forward for the old values (2 x MACs, once). The LSTM cell counts 4H(in + H) MACs per step.
// Elementwise work (LayerNorm, activations, Adam) is not counted.
double UpdateFlops(const model::Model& m, const policy::TrainConfig& c) {
  const policy::PolicyInfo s = policy::ExpectedShapes(c, m.num_robots, m.num_objects);
  const int d = policy::CriticStateSize(m.num_robots, m.num_objects);
  const int last = c.actor_hidden.back();
  const double actor_hi = Macs(s.higher_obs, c.actor_hidden, 0) +
                          4.0 * c.lstm_size * (last + c.lstm_size) +
                          double(c.lstm_size) * s.higher_outputs;
  const double actor_lo = Macs(s.lower_obs, c.actor_hidden, s.lower_outputs);
  const double critics =
      Macs(d + s.higher_obs, c.critic_hidden, 1) + Macs(d + s.lower_obs, c.critic_hidden, 1);
  const double rows = double(c.num_envs) * m.episode_steps * m.num_robots;  // per layer
  return rows * (c.epochs * 6.0 * (actor_hi + actor_lo + critics) + 2.0 * critics);
}

// One RunIteration per benchmark iteration (after one untimed warm-up iteration).
void BM_TrainIteration(benchmark::State& bench) {
  const model::Model m = model::Compile(model::LoadScenario("train"));
  policy::TrainConfig c;
  c.torch_threads = static_cast<int>(bench.range(0));
  std::unique_ptr<policy::Trainer> trainer = policy::MakeTrainer(m, c);
  trainer->RunIteration();
  double rollout = 0, update = 0;
  int n = 0;
  for (auto _ : bench) {
    const policy::IterationLog log = trainer->RunIteration();
    rollout += log.rollout_s;
    update += log.update_s;
    ++n;
  }
  const double robot_steps = double(c.num_envs) * m.episode_steps * m.num_robots;
  bench.counters["robot_steps/s"] = n * robot_steps / (rollout + update);
  bench.counters["rollout_s"] = rollout / n;
  bench.counters["update_s"] = update / n;
  bench.counters["rollout_robot_steps/s"] = n * robot_steps / rollout;
  bench.counters["update_GFLOP"] = UpdateFlops(m, c) * 1e-9;
  bench.counters["update_GFLOP/s"] = n * UpdateFlops(m, c) * 1e-9 / update;
  bench.SetLabel("N=" + std::to_string(m.num_robots) + " M=" + std::to_string(m.num_objects) +
                 " envs=" + std::to_string(c.num_envs) +
                 " steps=" + std::to_string(m.episode_steps));
}
BENCHMARK(BM_TrainIteration)->Arg(1)->Arg(2)->Iterations(2)->Unit(benchmark::kSecond)
    ->UseRealTime();

void BM_Sgemm(benchmark::State& bench) {
  torch::set_num_threads(static_cast<int>(bench.range(0)));
  constexpr int64_t n = 2048;
  torch::manual_seed(1);
  const torch::Tensor a = torch::randn({n, n}), b = torch::randn({n, n});
  torch::Tensor out = torch::empty({n, n});
  for (auto _ : bench) {
    torch::mm_out(out, a, b);
    benchmark::DoNotOptimize(out.data_ptr<float>());
  }
  bench.counters["GFLOP/s"] =
      benchmark::Counter(2.0 * n * n * n * 1e-9, benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_Sgemm)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

// 30 -> [256, 128, 64] -> 9, Linear + ReLU, MSE to a fixed target, one Adam step per batch.
void BM_MlpForwardBackwardAdam(benchmark::State& bench) {
  const int64_t rows = bench.range(0);
  torch::set_num_threads(static_cast<int>(bench.range(1)));
  torch::manual_seed(1);
  torch::nn::Sequential net(torch::nn::Linear(30, 256), torch::nn::ReLU(),
                            torch::nn::Linear(256, 128), torch::nn::ReLU(),
                            torch::nn::Linear(128, 64), torch::nn::ReLU(),
                            torch::nn::Linear(64, 9));
  torch::optim::Adam opt(net->parameters(), torch::optim::AdamOptions(7e-4).eps(1e-5));
  const torch::Tensor x = torch::randn({rows, 30}), y = torch::randn({rows, 9});
  for (auto _ : bench) {
    opt.zero_grad();
    const torch::Tensor loss = torch::mse_loss(net->forward(x), y);
    loss.backward();
    opt.step();
  }
  const double macs = Macs(30, {256, 128, 64}, 9);
  bench.counters["rows/s"] =
      benchmark::Counter(double(rows), benchmark::Counter::kIsIterationInvariantRate);
  bench.counters["GFLOP/s"] = benchmark::Counter(
      6.0 * macs * rows * 1e-9, benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_MlpForwardBackwardAdam)
    ->ArgsProduct({{768, 12288}, {1, 2}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace

// As `tihdp train` runs: with the allocator keeping freed memory (policy/learned/trainer.h).
int main(int argc, char** argv) {
  if (!policy::KeepFreedMemoryForReuse()) {
    std::fprintf(stderr, "train_bench: the allocator refused KeepFreedMemoryForReuse\n");
    return 1;
  }
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
