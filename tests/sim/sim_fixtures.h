#pragma once
// Helpers for simulator tests: scenarios built in code and explicit configurations.

#include <cmath>
#include <vector>

#include "model/model.h"
#include "tests/common/model_fixtures.h"
#include "sim/actions.h"
#include "sim/batch_state.h"
#include "sim/rng.h"
#include "sim/step.h"

namespace sim::testing {

using tihdp_testing::MakeModel;

/// Configuration with robots and objects at the given poses; goals far along +x.
inline Configuration MakeConfig(const model::Model& m, std::vector<std::vector<double>> robots,
                                std::vector<std::vector<double>> objects,
                                std::vector<model::WeightClass> classes) {
  Configuration c;
  for (const auto& r : robots) {
    c.robot_x.push_back(r[0]);
    c.robot_y.push_back(r[1]);
    c.robot_theta.push_back(r[2]);
  }
  for (const auto& o : objects) {
    c.object_x.push_back(o[0]);
    c.object_y.push_back(o[1]);
    c.goal_x.push_back(o.size() > 2 ? o[2] : 3.5);
    c.goal_y.push_back(o.size() > 3 ? o[3] : o[1]);
  }
  c.classes = std::move(classes);
  (void)m;
  return c;
}

/// Runs `steps` control steps with every robot of env 0 commanded (v, omega).
inline void Drive(const model::Model& m, BatchState& s, int steps, float v, float omega) {
  Actions a(s);
  for (int i = 0; i < m.num_robots; ++i) a.SetContinuous(0, i, v, omega);
  for (int k = 0; k < steps; ++k) Step(m, s, a, nullptr, {.auto_reset = false});
}

/// Random discrete actions for every robot of every env, drawn from per-env generators.
class RandomActions {
 public:
  RandomActions(int envs, std::uint64_t seed) {
    for (int e = 0; e < envs; ++e) rng_.emplace_back(DeriveSeed(seed, e));
  }
  void Fill(const BatchState& s, Actions& a) {
    for (int e = 0; e < s.num_envs(); ++e) {
      for (int i = 0; i < s.num_robots(); ++i) {
        a.SetDiscrete(e, i, static_cast<int>(rng_[e].Below(kNumDiscreteActions)));
      }
    }
  }

 private:
  std::vector<Pcg32> rng_;
};

}  // namespace sim::testing
