// Rectangular linear assignment (analysis/optimality/assignment.h): time of one full solve
// (validation, solve, result) of an n x n matrix of U(0, 1) costs, row-major, as SciPy's
// linear_sum_assignment gets it from NumPy. BENCHMARKS.md ("Linear assignment vs SciPy").
//
//   build/tests/bench/assignment_bench                      own matrices (seed 1), n = 10..2000
//   build/tests/bench/assignment_bench --matrix=PATH:N ...  raw float64 row-major N x N files
//                                                           (tests/bench/assignment_side_by_side.py)
// Google Benchmark's own flags (--benchmark_filter, --benchmark_repetitions, ...) apply.
// The counter `cost` is the optimum found, for checking against SciPy.

#include <benchmark/benchmark.h>

#include <cstdio>
#include <cstring>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include "analysis/optimality/assignment.h"

namespace {

using analysis::optimality::AssignmentResult;
using analysis::optimality::SolveLinearAssignment;

void Solve(benchmark::State& state, const std::vector<double>& c, int n) {
  double cost = 0;
  for (auto _ : state) {
    const AssignmentResult r = SolveLinearAssignment(c.data(), n, n);
    benchmark::DoNotOptimize(r.row_to_col.data());
    cost = r.cost;
  }
  state.counters["cost"] = cost;
  state.counters["n"] = n;
}

std::vector<double> Uniform(int n, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  std::vector<double> c(static_cast<std::size_t>(n) * n);
  for (double& x : c) x = u01(rng);
  return c;
}

// Reads N*N float64 (native byte order) from `path`; exits with a message if it cannot.
std::vector<double> ReadMatrix(const std::string& path, int n) {
  std::vector<double> c(static_cast<std::size_t>(n) * n);
  std::ifstream in(path, std::ios::binary);
  in.read(reinterpret_cast<char*>(c.data()), static_cast<std::streamsize>(c.size() * sizeof(double)));
  if (!in || in.peek() != std::char_traits<char>::eof()) {
    std::fprintf(stderr, "assignment_bench: %s is not %d x %d float64\n", path.c_str(), n, n);
    std::exit(2);
  }
  return c;
}

}  // namespace

int main(int argc, char** argv) {
  // Our own --matrix=PATH:N flags; the rest goes to Google Benchmark.
  std::vector<char*> rest = {argv[0]};
  std::vector<std::pair<std::string, int>> files;
  for (int k = 1; k < argc; ++k) {
    if (std::strncmp(argv[k], "--matrix=", 9) == 0) {
      const std::string spec = argv[k] + 9;
      const auto colon = spec.rfind(':');
      const int n = colon == std::string::npos ? 0 : std::atoi(spec.c_str() + colon + 1);
      if (n <= 0) {
        std::fprintf(stderr, "assignment_bench: --matrix wants PATH:N, got '%s'\n", spec.c_str());
        return 2;
      }
      files.emplace_back(spec.substr(0, colon), n);
    } else {
      rest.push_back(argv[k]);
    }
  }
  // Matrices live until the end of main; the benchmarks refer to them.
  std::vector<std::vector<double>> matrices;
  matrices.reserve(files.empty() ? 7 : files.size());
  if (files.empty()) {
    for (int n : {10, 50, 100, 200, 500, 1000, 2000}) {
      matrices.push_back(Uniform(n, 1));
      benchmark::RegisterBenchmark(("uniform/" + std::to_string(n)).c_str(), Solve,
                                   matrices.back(), n)
          ->Unit(benchmark::kMicrosecond);
    }
  } else {
    for (const auto& [path, n] : files) {
      matrices.push_back(ReadMatrix(path, n));
      benchmark::RegisterBenchmark(("file/" + std::to_string(n)).c_str(), Solve,
                                   matrices.back(), n)
          ->Unit(benchmark::kMicrosecond);
    }
  }
  int rest_argc = static_cast<int>(rest.size());
  benchmark::Initialize(&rest_argc, rest.data());
  if (benchmark::ReportUnrecognizedArguments(rest_argc, rest.data())) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
