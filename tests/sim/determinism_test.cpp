// Same seed -> bitwise-identical trajectories, whatever the thread count or batch padding.

#include <gtest/gtest.h>

#include "sim/step.h"
#include "tests/sim/env_hash.h"
#include "tests/sim/sim_fixtures.h"

namespace sim {
namespace {

struct RunResult {
  std::uint64_t hash;
  int threads_used;
};

RunResult RunOnce(const model::Model& m, int envs, int threads, int steps, std::uint64_t seed,
                  StepOptions options) {
  BatchState s(m, {.num_envs = envs, .seed = seed});
  ResetAll(m, s);
  testing::RandomActions team(envs, seed);
  Actions a(s);
  ThreadPool pool(threads);
  for (int k = 0; k < steps; ++k) {
    team.Fill(s, a);
    if (!options.auto_reset) ResetDone(m, s);
    Step(m, s, a, &pool, options);
  }
  testing::EnvHasher h;
  for (int e = 0; e < envs; ++e) h.Add(testing::EnvHash(s, e));
  int used = 0;  // threads that stepped at least one block (each made its scratch)
  for (const auto& sc : s.scratch) used += sc ? 1 : 0;
  return {h.value(), used};
}

// The workers take blocks only when the OS runs them; on a loaded machine a short run may end
// before a worker wakes, and proves nothing about the workers: such runs are repeated (the
// bits must be the same either way).
RunResult RunAndHash(const model::Model& m, int envs, int threads, int steps, std::uint64_t seed,
                     StepOptions options = {}) {
  RunResult r = RunOnce(m, envs, threads, steps, seed, options);
  for (int attempt = 1; attempt < 20 && threads > 1 && r.threads_used < 2; ++attempt) {
    const RunResult again = RunOnce(m, envs, threads, steps, seed, options);
    EXPECT_EQ(again.hash, r.hash);
    r = again;
  }
  return r;
}

TEST(DeterminismTest, SameSeedSameBitsAtOneTwoAndThreeThreads) {
  const model::Model m = testing::MakeModel(3, 2, 1, 1, /*episode_steps=*/150);
  // 450 steps: three episodes with auto-reset (done inside the parallel loop), contacts,
  // walls. 300 envs (not a multiple of the block width): enough pieces for Step to wake the
  // workers (small batches are left to the threads that are awake).
  const RunResult h1 = RunAndHash(m, 300, 1, 450, 7);
  const RunResult h2 = RunAndHash(m, 300, 2, 450, 7);
  const RunResult h3 = RunAndHash(m, 300, 3, 450, 7);
  EXPECT_EQ(h2.threads_used, 2) << "in 20 runs the worker never stepped a block";
  EXPECT_GE(h3.threads_used, 2);
  EXPECT_EQ(h1.hash, h2.hash);
  EXPECT_EQ(h1.hash, h3.hash);
  EXPECT_EQ(h1.hash, RunAndHash(m, 300, 1, 450, 7).hash);
  EXPECT_NE(h1.hash, RunAndHash(m, 300, 1, 450, 8).hash) << "the seed must matter";
  // Without auto-reset (the caller resets ended envs between steps): same bits too.
  EXPECT_EQ(RunAndHash(m, 300, 1, 300, 7, {.auto_reset = false}).hash,
            RunAndHash(m, 300, 2, 300, 7, {.auto_reset = false}).hash);
  const model::Model big = testing::MakeModel(4, 3, 2, 1, 200);
  const RunResult b4 = RunAndHash(big, 1000, 4, 150, 2);
  EXPECT_GE(b4.threads_used, 2);
  EXPECT_EQ(RunAndHash(big, 1000, 1, 150, 2).hash, b4.hash);
}

TEST(DeterminismTest, EnvTrajectoryDoesNotDependOnBatchSize) {
  // Env e of a batch of 5 and env e of a batch of 21 see the same seed stream and actions.
  const model::Model m = testing::MakeModel(3, 2, 1, 1, 100);
  auto run = [&](int envs) {
    BatchState s(m, {.num_envs = envs, .seed = 11});
    ResetAll(m, s);
    testing::RandomActions team(envs, 11);
    Actions a(s);
    for (int k = 0; k < 250; ++k) {
      team.Fill(s, a);
      Step(m, s, a);
    }
    return GetConfiguration(s, 3);
  };
  const Configuration small = run(5), big = run(21);
  EXPECT_EQ(small.robot_x, big.robot_x);
  EXPECT_EQ(small.robot_y, big.robot_y);
  EXPECT_EQ(small.object_x, big.object_x);
  EXPECT_EQ(small.object_y, big.object_y);
}

TEST(DeterminismTest, EpisodeReplaysFromItsSeed) {
  const model::Model m = testing::MakeModel(3, 2, 1, 1);
  BatchState a(m, {.num_envs = 4, .seed = 5});
  ResetAll(m, a);
  BatchState b(m, {.num_envs = 1, .seed = 999});
  ResetEnvWithSeed(m, b, 0, a.episode_seed(2));
  const Configuration ca = GetConfiguration(a, 2), cb = GetConfiguration(b, 0);
  EXPECT_EQ(ca.robot_x, cb.robot_x);
  EXPECT_EQ(ca.object_y, cb.object_y);
  EXPECT_EQ(ca.classes, cb.classes);
}

TEST(DeterminismTest, NoNonFiniteValueInLongRandomRuns) {
  for (const auto& [robots, light, medium, heavy] :
       std::vector<std::array<int, 4>>{{3, 2, 1, 1}, {4, 3, 2, 1}, {8, 0, 0, 1}}) {
    const model::Model m = testing::MakeModel(robots, light, medium, heavy, 200);
    BatchState s(m, {.num_envs = 16, .seed = 3});
    ResetAll(m, s);
    testing::RandomActions team(16, 3);
    Actions a(s);
    for (int k = 0; k < 1000; ++k) {
      team.Fill(s, a);
      ASSERT_NO_THROW(Step(m, s, a));  // Step throws on any non-finite physics value
      for (int e = 0; e < 16; ++e) {
        for (int i = 0; i < robots; ++i) {
          ASSERT_TRUE(std::isfinite(s.robot_x(e, i)) && std::isfinite(s.robot_vx(e, i)));
          ASSERT_LE(std::hypot(s.robot_vx(e, i), s.robot_vy(e, i)), 1.0f);
        }
        for (int l = 0; l < m.num_objects; ++l) {
          ASSERT_TRUE(std::isfinite(s.object_x(e, l)) && std::isfinite(s.reward(e, l)));
          ASSERT_LE(std::abs(s.object_x(e, l)), m.arena_half_extent_m);
        }
      }
    }
  }
}

}  // namespace
}  // namespace sim
