// Block width: an environment's bits depend neither on the other environments of its vector
// block nor on the block width (8 or 16 lanes). The solver skips a disc pair or wall for a
// whole block when no lane is near it and runs it masked otherwise, so a lane whose pair is
// far must come out of the masked pass exactly as if the pair had been skipped (signed zeros
// included: -0.0f + 0.0f is +0.0f).

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <sstream>
#include <string>

#include "tests/sim/lane_run.h"
#include "tests/sim/sim_fixtures.h"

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
      for (int e = 1; e < kEnvs; e += 2) {
        odd_differ |= testing::EnvHash(sa, e) != testing::EnvHash(sb, e);
      }
      steps_odd_differ += odd_differ ? 1 : 0;
    }
    EXPECT_EQ(compared, 800 * kEnvs / 2);
    EXPECT_GT(steps_odd_differ, 700) << "the block-mates must actually behave differently";
  }
}

// A robot exactly touching an object (separation +0.0f, so the deepest penetration seen is
// -(+0) = -0.0f) keeps that -0.0f when a block-mate has a contact that this env does not (a
// later pair, or a wall): that contact is solved masked for this env, and skipped when no
// lane of the block needs it.
TEST(LanesTest, ExactTouchKeepsItsPenetrationBitsWhateverTheBlockMates) {
  const model::Model m = testing::MakeModel(2, 1, 0, 0);
  const auto light = {model::WeightClass::kLight};
  const double touch = static_cast<double>(m.robot_radius_m + m.object_radius_m);  // float sum
  // Pairs are visited (r0, r1), (r0, o), (r1, o), then the walls.
  const Configuration touching = testing::MakeConfig(m, {{0, 0, 0}, {-2, -2, 0}},
                                                     {{touch, 0, 3.5, 0}}, light);
  const Configuration apart = testing::MakeConfig(m, {{-2, 0, 0}, {0, -2, 0}}, {{2, 2, 3.5, 2}},
                                                  light);
  const Configuration r1_at_object = testing::MakeConfig(
      m, {{-2, 0, 0}, {2, 2 - touch - 0.01, 1.57}}, {{2, 2, 3.5, 2}}, light);
  const double near_wall = m.arena_half_extent_m - m.robot_radius_m - 0.01;
  const Configuration r0_at_wall = testing::MakeConfig(m, {{near_wall, 0, 0}, {0, -2, 0}},
                                                       {{2, 2, 3.5, 2}}, light);
  auto run = [&](const Configuration& mate) {
    BatchState s(m, {.num_envs = 2, .seed = 1});
    ResetAll(m, s);
    SetConfiguration(m, s, 0, touching);
    SetConfiguration(m, s, 1, mate);
    Actions a(s);  // everyone stops: the touching pair stays exactly touching
    Step(m, s, a);
    return s;
  };
  const BatchState alone = run(apart);
  ASSERT_TRUE(std::signbit(alone.max_penetration(0)) && alone.max_penetration(0) == 0.0f)
      << "the fixture must touch exactly: max penetration " << alone.max_penetration(0);
  for (const Configuration* mate : {&r1_at_object, &r0_at_wall}) {
    const BatchState with = run(*mate);
    EXPECT_EQ(testing::EnvHash(alone, 0), testing::EnvHash(with, 0))
        << (mate == &r0_at_wall ? "wall" : "later pair");
    EXPECT_TRUE(std::signbit(with.max_penetration(0)));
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
