// Block width: an environment's bits depend neither on the other environments of its vector
// block nor on the block width (8 or 16 lanes). The solver skips a disc pair or wall for a
// whole block when no lane is near it and runs it masked otherwise, so a lane whose pair is
// far must come out of the masked pass exactly as if the pair had been skipped (signed zeros
// included: -0.0f + 0.0f is +0.0f).

#include <gtest/gtest.h>

#include <cstdio>
#include <sstream>
#include <string>

#include "tests/sim/lane_run.h"

namespace sim {
namespace {

// Env e of batch A and batch B get the same commands for even e; odd envs (their block-mates)
// drive in A and stand still in B, so which pairs a block must solve differs between A and B.
TEST(LanesTest, EnvBitsDoNotDependOnItsBlockMates) {
  for (const char* scenario : {"train", "eval_3L2M1H_4R"}) {
    const model::Model m = model::Compile(model::LoadScenario(scenario));
    constexpr int kEnvs = 32;
    BatchState sa(m, {.num_envs = kEnvs, .seed = 5}), sb(m, {.num_envs = kEnvs, .seed = 5});
    ResetAll(m, sa);
    ResetAll(m, sb);
    Actions aa(sa), ab(sb);
    std::vector<Pcg32> rng;
    for (int e = 0; e < kEnvs; ++e) rng.emplace_back(DeriveSeed(3, e));
    int compared = 0, steps_odd_differ = 0;
    for (int k = 0; k < 800; ++k) {
      testing::FillLaneActions(m, k, rng, aa);
      ab = aa;
      for (int e = 1; e < kEnvs; e += 2) {
        for (int i = 0; i < m.num_robots; ++i) ab.SetDiscrete(e, i, 0);
      }
      Step(m, sa, aa);
      Step(m, sb, ab);
      for (int e = 0; e < kEnvs; e += 2) {
        ASSERT_EQ(testing::EnvHash(sa, e), testing::EnvHash(sb, e))
            << scenario << ": env " << e << " differs at step " << k;
        ++compared;
      }
      bool odd_differ = false;
      for (int e = 1; e < kEnvs; e += 2) odd_differ |= testing::EnvHash(sa, e) != testing::EnvHash(sb, e);
      steps_odd_differ += odd_differ ? 1 : 0;
    }
    EXPECT_EQ(compared, 800 * kEnvs / 2);
    EXPECT_GT(steps_odd_differ, 700) << "the block-mates must actually behave differently";
  }
}

#ifdef TIHDP_OTHER_LANES_TOOL
std::string RunTool(const char* path) {
  std::string out;
  FILE* p = popen(path, "r");
  if (p == nullptr) return out;
  char buf[4096];
  std::size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, p)) > 0) out.append(buf, n);
  const int status = pclose(p);
  if (status != 0) out += "\n(exit status " + std::to_string(status) + ")\n";
  return out;
}

// The same long mixed run in this build and in sim_other_lanes, the simulator built with the
// other block width: every env's hash chain over every step must match.
TEST(LanesTest, SameBitsForEightAndSixteenLanes) {
  constexpr int kOther = kLanes == 8 ? 16 : 8;
  if (kOther == 16 && !__builtin_cpu_supports("avx512f")) {
    GTEST_SKIP() << "this CPU lacks AVX-512F: the 16-lane build (" TIHDP_OTHER_LANES_TOOL
                    ") cannot run here, so 8 vs 16 lanes is not checked on this machine";
  }
  std::string mine = "lanes " + std::to_string(kOther) + "\n";
  for (const testing::LaneCase& c : testing::LaneCases()) mine += testing::RunLaneCase(c);
  const std::string theirs = RunTool(TIHDP_OTHER_LANES_TOOL);
  std::istringstream a(mine), b(theirs);
  std::string la, lb;
  int lines = 0, differing = 0;
  std::string first;
  while (std::getline(a, la)) {
    if (!std::getline(b, lb)) lb = "(missing)";
    ++lines;
    if (la != lb) {
      if (differing++ == 0) first = "this build (" + std::to_string(kLanes) + " lanes): " + la +
                                    "\nother build: " + lb;
    }
  }
  EXPECT_EQ(differing, 0) << differing << " of " << lines << " env lines differ; first:\n"
                          << first;
  EXPECT_FALSE(std::getline(b, lb)) << "extra output from the other build: " << lb;
  EXPECT_GT(lines, 80);
}
#endif

}  // namespace
}  // namespace sim
