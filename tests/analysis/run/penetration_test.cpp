// End-to-end physics test: the penetration bound of monitor P4 (1 cm) holds for every shipped
// scenario and every scripted team over many episodes, and for a crowded team of 8 robots.
//
// Robots of the scripted teams drive into each other, into objects they push together and into
// walls; these are the contacts in which the sequential-impulse solver was seen to leave 10.8 mm
// (prioritized, eval_3L2M1H_4R) and 12.6 mm (greedy, 8 robots) of overlap. The episodes are
// the ones `tihdp check -t TEAM -s SCENARIO -n 64` runs (seed 1: episode k starts from
// analysis::EpisodeSeed(1, k), as in every run).

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <string>
#include <vector>

#include "model/builtin_scenarios.h"
#include "analysis/run/runner.h"
#include "model/model.h"
#include "policy/team_policy.h"
#include "policy/team_spec.h"
#include "sim/rng.h"
#include "sim/step.h"
#include "sim/tolerances.h"

namespace {

constexpr double kPenetrationBoundM = sim::kMaxPenetrationM;  // P4's and the audit's bound.

/// Deepest overlap of any two discs or a disc and a wall in env e, from the positions.
double DeepestOverlap(const model::Model& m, const sim::BatchState& s, int e) {
  const int N = m.num_robots, B = m.num_bodies;
  auto x = [&](int b) { return b < N ? s.robot_x(e, b) : s.object_x(e, b - N); };
  auto y = [&](int b) { return b < N ? s.robot_y(e, b) : s.object_y(e, b - N); };
  auto r = [&](int b) { return double{b < N ? m.robot_radius_m : m.object_radius_m}; };
  const double L = m.arena_half_extent_m;
  double deepest = 0;
  for (int a = 0; a < B; ++a) {
    deepest = std::max({deepest, std::abs(x(a)) + r(a) - L, std::abs(y(a)) + r(a) - L});
    for (int b = a + 1; b < B; ++b) {
      deepest = std::max(deepest, r(a) + r(b) - std::hypot(x(b) - x(a), y(b) - y(a)));
    }
  }
  return deepest;
}

struct RunExtremes {
  double deepest_overlap_m = 0;
  double fastest_robot_mps = 0;
};

/// Extremes over `episodes` full episodes of `team` (as `tihdp check --seed run_seed`).
RunExtremes ExtremesOfRun(const model::Model& m, const std::string& team, int episodes,
                          std::uint64_t run_seed = 1) {
  sim::BatchState state(m, {.num_envs = episodes, .seed = analysis::EpisodeSeed(run_seed, 0)});
  for (int e = 0; e < episodes; ++e) {
    sim::ResetEnvWithSeed(m, state, e, analysis::EpisodeSeed(run_seed, e));
  }
  policy::TeamSpec spec;
  spec.name = team;
  spec.seed = run_seed;
  auto policy = policy::MakeTeam(spec, m, episodes);
  std::vector<int> all(episodes);
  std::iota(all.begin(), all.end(), 0);
  policy->OnEpisodeStart(m, state, all);
  sim::Actions actions(state);
  RunExtremes x;
  for (int t = 0; t < m.episode_steps; ++t) {
    policy->Act(m, state, actions);
    sim::Step(m, state, actions, nullptr, {.auto_reset = false});
    for (int e = 0; e < episodes; ++e) {
      x.deepest_overlap_m = std::max({x.deepest_overlap_m, DeepestOverlap(m, state, e),
                                      double{state.max_penetration(e)}});
      for (int i = 0; i < m.num_robots; ++i) {
        x.fastest_robot_mps = std::max<double>(
            x.fastest_robot_mps, std::hypot(state.robot_vx(e, i), state.robot_vy(e, i)));
      }
    }
  }
  return x;
}

/// Contacts may shove a robot faster than its motors drive it, but not faster than two bodies
/// close (2 v_max) plus the push-out speed: anything above means the solver launched it
/// (measured up to 0.87 m/s with 8 greedy robots, 5.5 m/s when robots were launched).
double ShoveLimit(const model::Model& m) {
  return 2.0 * m.max_speed_mps + m.max_correction_speed_mps;
}

TEST(PenetrationTest, EveryShippedScenarioAndTeamStaysWithinTheMonitorBound) {
  for (const std::string& scenario : model::BuiltinScenarioNames()) {
    const model::Model m = model::Compile(model::LoadScenario(scenario));
    for (const std::string team : {"greedy", "prioritized", "random"}) {
      const RunExtremes x = ExtremesOfRun(m, team, 64);
      const double deepest = x.deepest_overlap_m;
      EXPECT_LE(deepest, kPenetrationBoundM) << team << " on " << scenario;
      EXPECT_LE(x.fastest_robot_mps, ShoveLimit(m)) << team << " on " << scenario;
      RecordProperty(team + "_" + scenario + "_max_overlap_m", std::to_string(deepest));
      std::printf("  %-12s %-22s deepest overlap %.5f m\n", team.c_str(), scenario.c_str(),
                  deepest);
    }
  }
}

TEST(PenetrationTest, EightGreedyRobotsStayWithinTheMonitorBound) {
  model::ScenarioSpec spec = model::LoadScenario("train");
  spec.robots.count = 8;
  const model::Model m = model::Compile(spec);
  for (const std::string team : {"greedy", "prioritized"}) {
    const RunExtremes x = ExtremesOfRun(m, team, 64);
    const double deepest = x.deepest_overlap_m;
    EXPECT_LE(deepest, kPenetrationBoundM) << team << " with 8 robots";
    EXPECT_LE(x.fastest_robot_mps, ShoveLimit(m)) << team << " with 8 robots";
    std::printf("  %-12s %-22s deepest overlap %.5f m\n", team.c_str(), "train, 8 robots",
                deepest);
  }
}

TEST(PenetrationTest, RobotsPressedSideOnAreNotLaunched) {
  // Run seed 44 has prioritized robots pressed side by side while turning; with the true
  // effective mass of a side-on robot (it cannot slide sideways, so it is infinite along such
  // a normal) the solver launched one at 2.5e8 m/s there (solver.cpp, InvMassAlong; seeds 46,
  // 75, 97 and 116 of the first 120 do the same). Seed 10 showed it before episodes were
  // seeded per episode index.
  const model::Model m = model::Compile(model::LoadScenario("train"));
  const RunExtremes x = ExtremesOfRun(m, "prioritized", 64, 44);
  EXPECT_LE(x.fastest_robot_mps, ShoveLimit(m));
  EXPECT_LE(x.deepest_overlap_m, kPenetrationBoundM);
  std::printf("  fastest robot %.3f m/s (limit %.3f)\n", x.fastest_robot_mps, ShoveLimit(m));
}

}  // namespace
