#pragma once
// The long mixed run that the 8- and 16-lane builds must agree on bit for bit, env by env.
// Used in-process by lanes_test.cpp and, compiled with the other block width, by the
// sim_other_lanes tool (tests/sim/other_lanes_main.cpp) whose output that test compares.

#include <cstdint>
#include <sstream>
#include <string>
#include <vector>

#include "model/builtin_scenarios.h"
#include "model/model.h"
#include "sim/rng.h"
#include "sim/step.h"
#include "tests/sim/env_hash.h"

namespace sim::testing {

struct LaneCase {
  const char* scenario;
  int envs;  // not a multiple of 16: the two widths pad differently
  int steps;
  int threads;
};

// Several episodes each (auto-reset), contacts, walls, motors at their limits, and bodies
// coming to rest and staying there (denormals, signed zeros).
inline const std::vector<LaneCase>& LaneCases() {
  static const std::vector<LaneCase> cases = {
      {"train", 37, 1000, 2},
      {"vmas_transport_like", 29, 900, 1},
      {"eval_3L2M1H_4R", 21, 900, 2},
  };
  return cases;
}

// Env e's command at step k: four behaviours by e % 4, drawn from a per-env generator so
// that they do not depend on the block width or on the batch.
inline void FillLaneActions(const model::Model& m, int step, std::vector<Pcg32>& rng,
                            Actions& a) {
  for (int e = 0; e < static_cast<int>(rng.size()); ++e) {
    for (int i = 0; i < m.num_robots; ++i) {
      Pcg32& g = rng[e];
      const int phase = step % 150;
      switch (e % 4) {
        case 0:  // random discrete actions, each held for a few steps
          if (step % 5 == 0) a.SetDiscrete(e, i, static_cast<int>(g.Below(kNumDiscreteActions)));
          break;
        case 1:  // move for a while, then stop for good
          a.SetDiscrete(e, i, step < 60 ? static_cast<int>(g.Below(kNumDiscreteActions)) : 0);
          break;
        case 2:  // continuous commands beyond the limits, then rest, repeatedly
          if (phase < 50) {
            a.SetContinuous(e, i, static_cast<float>(g.Uniform(-0.6, 0.6)),
                            static_cast<float>(g.Uniform(-4.0, 4.0)));
          } else {
            a.SetContinuous(e, i, 0.0f, 0.0f);
          }
          break;
        default:  // full speed ahead, then full reverse, then rest
          a.SetDiscrete(e, i, phase < 40 ? 3 : phase < 70 ? 6 : 0);
          break;
      }
    }
  }
}

/// One line per env: "<scenario> <env> <hash chain over every step>".
inline std::string RunLaneCase(const LaneCase& c) {
  const model::Model m = model::Compile(model::LoadScenario(c.scenario));
  BatchState s(m, {.num_envs = c.envs, .seed = 17});
  ResetAll(m, s);
  Actions a(s);
  std::vector<Pcg32> rng;
  for (int e = 0; e < c.envs; ++e) rng.emplace_back(DeriveSeed(23, e));
  ThreadPool pool(c.threads);
  std::vector<EnvHasher> chain(c.envs);
  for (int k = 0; k < c.steps; ++k) {
    FillLaneActions(m, k, rng, a);
    Step(m, s, a, &pool);
    for (int e = 0; e < c.envs; ++e) chain[e].Add(EnvHash(s, e));
  }
  std::ostringstream out;
  for (int e = 0; e < c.envs; ++e) {
    out << c.scenario << ' ' << e << ' ' << std::hex << chain[e].value() << std::dec << '\n';
  }
  return out.str();
}

}  // namespace sim::testing
