// The simulator's floating-point mode (sim/fp_env.h): every entry point runs with FTZ/DAZ and
// round-to-nearest on every thread that does the work, whatever mode the caller or the pool's
// creator had, and gives the caller its exact MXCSR back.

#include "sim/fp_env.h"

#include <gtest/gtest.h>

#include <cstring>

#include <limits>
#include <memory>
#include <vector>

#include "sim/detail/solver.h"
#include "tests/sim/env_hash.h"
#include "tests/sim/lane_run.h"
#include "tests/sim/sim_fixtures.h"

#if TIHDP_FP_ENV_X86

namespace sim {
namespace {

constexpr std::uint32_t kDefault = 0x1f80;                      // power-on MXCSR
constexpr std::uint32_t kFtzDaz = 0x1f80 | 0x8000 | 0x0040;     // what -ffast-math sets
constexpr std::uint32_t kRoundUp = 0x1f80 | 0x4000;             // round toward +inf
// Round toward zero, FTZ without DAZ, and a sticky "inexact" flag the caller must get back.
constexpr std::uint32_t kOdd = 0x1f80 | 0x6000 | 0x8000 | 0x0020;
constexpr std::uint32_t kModes[] = {kDefault, kFtzDaz, kRoundUp, kOdd};

// Runs fn with this thread's MXCSR set to `mode`, then restores it; returns the MXCSR fn left.
template <typename Fn>
std::uint32_t WithMxcsr(std::uint32_t mode, Fn&& fn) {
  const std::uint32_t saved = _mm_getcsr();
  _mm_setcsr(mode);
  try {
    fn();
  } catch (...) {
    _mm_setcsr(saved);
    throw;
  }
  const std::uint32_t after = _mm_getcsr();
  _mm_setcsr(saved);
  return after;
}

TEST(FpEnvTest, GuardSetsTheSimulatorModeAndRestoresTheCallersExactly) {
  for (std::uint32_t mode : kModes) {
    std::uint32_t inside = 0, nested = 0, after_nested = 0;
    const std::uint32_t after = WithMxcsr(mode, [&] {
      const FpEnvGuard guard;
      inside = _mm_getcsr();
      {
        const FpEnvGuard inner;
        nested = _mm_getcsr();
      }
      after_nested = _mm_getcsr();
    });
    EXPECT_EQ(inside, kSimMxcsr) << std::hex << mode;
    // Spelled out: exceptions masked (0x1f80), FTZ (0x8000), DAZ (0x40), nearest, no flags.
    EXPECT_EQ(inside, 0x9fc0u) << std::hex << inside;
    EXPECT_EQ(nested, kSimMxcsr);
    EXPECT_EQ(after_nested, kSimMxcsr);
    EXPECT_EQ(after, mode) << std::hex << "caller's MXCSR " << mode << " came back as " << after;
  }
  // FTZ/DAZ really are on inside: a denormal input reads as zero (DAZ: 2^-149 * 2^24 would
  // be the normal 2^-125) and a product that underflows is flushed (FTZ).
  volatile float denormal = std::numeric_limits<float>::denorm_min();
  volatile float tiny = 1e-30f;
  float scaled = 1, product = 1, scaled_outside = 0;
  WithMxcsr(kDefault, [&] {
    {
      const FpEnvGuard guard;
      scaled = denormal * 0x1p24f;
      product = tiny * tiny;
    }
    scaled_outside = denormal * 0x1p24f;
  });
  EXPECT_EQ(scaled, 0.0f);
  EXPECT_EQ(product, 0.0f);
  EXPECT_EQ(scaled_outside, 0x1p-125f) << "the caller's default mode has gradual underflow";
}

// Robots move for a while, then get zero commands for good: velocities and impulses decay
// toward zero, which is where denormals come from.
struct RestRun {
  model::Model m = model::Compile(model::LoadScenario("train"));
  // 300 envs: enough for Step to use a second thread (it keeps small batches on one).
  BatchState s{m, {.num_envs = 300, .seed = 9}};
  std::vector<Pcg32> rng;
  Actions a{s};
  RestRun() {
    for (int e = 0; e < s.num_envs(); ++e) rng.emplace_back(DeriveSeed(4, e));
    ResetAll(m, s);
  }
  void Fill(int k) {
    for (int e = 0; e < s.num_envs(); ++e) {
      for (int i = 0; i < m.num_robots; ++i) {
        a.SetDiscrete(e, i, k < 40 ? static_cast<int>(rng[e].Below(kNumDiscreteActions)) : 0);
      }
    }
  }
};

std::uint64_t BatchHash(const BatchState& s) {
  testing::EnvHasher h;
  for (int e = 0; e < s.num_envs(); ++e) h.Add(testing::EnvHash(s, e));
  return h.value();
}

// Every (pool-creation mode, caller mode, threads) combination gives the same bits, step for
// step: workers inherit their creator's mode, so they must set their own.
TEST(FpEnvTest, StepBitsDependNeitherOnTheCallersModeNorOnThreads) {
  constexpr int kSteps = 200;
  std::vector<std::uint64_t> reference;
  int runs = 0;
  for (int threads : {1, 2}) {
    for (std::uint32_t creator : {kDefault, kFtzDaz}) {
      for (std::uint32_t caller : kModes) {
        // The workers take blocks only when the OS runs them; on a loaded machine a short run
        // may finish before a worker wakes. Such a run proves nothing about the workers, so
        // it is repeated (bits must match either way).
        std::vector<std::uint64_t> hashes;
        int used = 0;  // threads that stepped at least one block
        for (int attempt = 0; attempt < 20 && used < threads; ++attempt) {
          std::unique_ptr<ThreadPool> pool;
          WithMxcsr(creator, [&] { pool = std::make_unique<ThreadPool>(threads); });
          RestRun run;
          hashes.clear();
          for (int k = 0; k < kSteps; ++k) {
            run.Fill(k);
            const std::uint32_t after =
                WithMxcsr(caller, [&] { Step(run.m, run.s, run.a, pool.get()); });
            ASSERT_EQ(after, caller) << std::hex << "Step did not restore MXCSR " << caller;
            if (k % 10 == 9) hashes.push_back(BatchHash(run.s));
          }
          used = 0;
          for (const auto& sc : run.s.scratch) used += sc ? 1 : 0;
        }
        ASSERT_EQ(used, threads) << "in 20 runs the worker never stepped a block";
        ++runs;
        if (reference.empty()) {
          reference = hashes;
          continue;
        }
        for (std::size_t k = 0; k < hashes.size(); ++k) {
          ASSERT_EQ(hashes[k], reference[k])
              << "threads " << threads << ", pool made under MXCSR " << std::hex << creator
              << ", Step called under " << caller << std::dec << ": differs by step " << 10 * k + 9;
        }
      }
    }
  }
  EXPECT_EQ(runs, 16);
}

// The test above means something only if the mode matters for this run: stepping the blocks
// directly (no guard) under the caller's mode, default and FTZ/DAZ give different bits.
TEST(FpEnvTest, TheRestRunIsSensitiveToTheMode) {
  auto run_unguarded = [](std::uint32_t mode) {
    RestRun run;
    detail::Scratch sc(run.m);
    std::uint64_t h = 0;
    WithMxcsr(mode, [&] {
      for (int k = 0; k < 300; ++k) {
        run.Fill(k);
        Step(run.m, run.s, run.a);  // applies commands and bookkeeping (guarded) ...
        // ... then one more physics step per block with the caller's mode, unguarded.
        for (int b = 0; b < run.s.num_blocks(); ++b) detail::StepBlock(run.m, run.s, b, sc);
      }
    });
    h = BatchHash(run.s);
    return h;
  };
  EXPECT_NE(run_unguarded(kDefault), run_unguarded(kFtzDaz))
      << "no denormal ever occurred: the mode tests above would pass without any guard";
}

TEST(FpEnvTest, EntryPointsRestoreTheCallersModeAlsoWhenThrowing) {
  const model::Model m = model::Compile(model::LoadScenario("train"));
  BatchState s(m, {.num_envs = 20, .seed = 1});
  ThreadPool pool(2);
  for (std::uint32_t mode : kModes) {
    EXPECT_EQ(WithMxcsr(mode, [&] { ResetAll(m, s); }), mode);
    EXPECT_EQ(WithMxcsr(mode, [&] { ResetDone(m, s); }), mode);
    EXPECT_EQ(WithMxcsr(mode, [&] { ResetEnv(m, s, 3); }), mode);
    EXPECT_EQ(WithMxcsr(mode, [&] { ResetEnvWithSeed(m, s, 4, 99); }), mode);
    Configuration c6;
    EXPECT_EQ(WithMxcsr(mode, [&] { c6 = GetConfiguration(s, 6); }), mode);
    EXPECT_EQ(WithMxcsr(mode, [&] { SetConfiguration(m, s, 5, c6); }), mode);
    Actions a(s);
    EXPECT_EQ(WithMxcsr(mode, [&] { Step(m, s, a, &pool); }), mode);
    // NaN: checking it raises the "invalid" flag, which the caller must not see.
    a.SetContinuous(7, 1, std::numeric_limits<float>::quiet_NaN(), 0);
    std::uint32_t after = 0;
    const std::uint32_t saved = _mm_getcsr();
    _mm_setcsr(mode);
    try {
      Step(m, s, a, &pool);
    } catch (const std::invalid_argument&) {
      after = _mm_getcsr();
    }
    _mm_setcsr(saved);
    EXPECT_EQ(after, mode) << std::hex << "after a throwing Step under " << mode;
    Configuration bad = GetConfiguration(s, 0);
    bad.robot_x[0] = std::numeric_limits<double>::quiet_NaN();
    _mm_setcsr(mode);
    try {
      SetConfiguration(m, s, 0, bad);
    } catch (const std::invalid_argument&) {
      after = _mm_getcsr();
    }
    _mm_setcsr(saved);
    EXPECT_EQ(after, mode) << std::hex << "after a throwing SetConfiguration under " << mode;
  }
}

// Layouts are drawn in double precision with libm (cos, sin): under the caller's rounding
// mode they would come out differently.
TEST(FpEnvTest, ResetBitsDoNotDependOnTheCallersMode) {
  const model::Model m = model::Compile(model::LoadScenario("eval_3L2M1H_4R"));
  std::vector<std::uint64_t> hashes;
  for (std::uint32_t mode : kModes) {
    BatchState s(m, {.num_envs = 16, .seed = 3});
    WithMxcsr(mode, [&] {
      ResetAll(m, s);
      ResetEnv(m, s, 2);
      ResetEnvWithSeed(m, s, 3, 12345);
      SetConfiguration(m, s, 4, GetConfiguration(s, 5));
    });
    hashes.push_back(BatchHash(s));
  }
  for (std::size_t k = 1; k < hashes.size(); ++k) {
    EXPECT_EQ(hashes[k], hashes[0]) << "caller mode " << std::hex << kModes[k];
  }
}

// Recorded headings (rollouts read robot_theta, outside any simulator entry point) must not
// depend on the caller's mode either. They come from atan2, which glibc evaluates in
// round-to-nearest whatever the caller's mode (it sets and restores the rounding itself), so
// robot_theta needs no guard of its own: this checks that promise, not code of ours (a guard
// added or removed in robot_theta does not change the result here).
TEST(FpEnvTest, HeadingsReadBackDoNotDependOnTheCallersMode) {
  const model::Model m = model::Compile(model::LoadScenario("train"));
  BatchState s(m, {.num_envs = 256, .seed = 5});
  ResetAll(m, s);
  std::vector<std::vector<double>> thetas;
  for (std::uint32_t mode : kModes) {
    std::vector<double> t;
    WithMxcsr(mode, [&] {
      for (int e = 0; e < s.num_envs(); ++e) {
        for (int i = 0; i < m.num_robots; ++i) t.push_back(s.robot_theta(e, i));
      }
    });
    thetas.push_back(std::move(t));
  }
  for (std::size_t k = 1; k < thetas.size(); ++k) {
    EXPECT_EQ(std::memcmp(thetas[k].data(), thetas[0].data(), thetas[0].size() * sizeof(double)),
              0)
        << "caller mode " << std::hex << kModes[k];
  }
}

}  // namespace
}  // namespace sim

#endif  // TIHDP_FP_ENV_X86
