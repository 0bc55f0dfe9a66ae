#pragma once
// Imitation of the scripted prioritized team's task allocation (TrainConfig::
// imitation_iterations), a curriculum start for the TIHDP methods: during the first iterations
// of a run the scripted higher layer chooses the higher actions, the learned higher actor
// learns to reproduce them by maximum likelihood, and the learned lower layer pushes the
// targets they give and learns by PPO as usual; both critics learn the returns. Torch-free.
//
// The scripted team is the paper's three layers with rules in place of the two networks
// (policy/prioritized_team.h), so its higher actions exist in the learned action space:
// c_k = its command for the object in the learned layer's slot k (Hierarchy::slots; an object
// the scripted layer does not see counts as -1), alpha and beta as it sets them (masked without
// communication). Only its push controller is not imitated: its continuous commands, rounded
// to the nine discrete actions, delivered 0.08-0.17 of the objects on `train` (against 0.63
// continuous), since the rounding drops its small heading corrections. The scripted layer
// watches the objects move under the learned pushes (stall, request, abandon) as it would
// under its own; its stall test is its push controller's push mode, which learned robots often
// do not meet (they push from other angles), so they rarely request help or give up a heavy
// object. A teacher that counted any contact as pushing did worse: training COR 0.22 against
// 0.45 after 175 iterations on `train` (it requested and gave up while robots lined up); one
// that also counted a robot driving into its target (in contact, heading within 60 degrees,
// forward command) did not help either: warm-started from policies/tihdp_imitation, 0.602
// against 0.621 over the same 58 iterations' layouts.
#include <span>

#include "model/model.h"
#include "policy/learned/hierarchy.h"
#include "policy/prioritized_team.h"
#include "sim/actions.h"
#include "sim/batch_state.h"

namespace policy {

class Teacher {
 public:
  /// For `method` kTihdp (with communication) or kTihdpNoCom (without), with the run's k_phi
  /// (projected priority variant, as the learned layers run it).
  /// @throws std::invalid_argument for another method.
  Teacher(const model::Model& model, Method method, double k_phi, const sim::BatchState& state);

  void Reset(const model::Model& model, const sim::BatchState& state, std::span<const int> envs);

  /// One control step of the scripted higher and priority layers on `state`. `hier` must
  /// have built its higher rows for this state (BuildHigher) and not yet applied them. Fills,
  /// per row env * N + robot, `higher` [(E*N) x (K + 2)] with the labels of the higher
  /// outputs (1 for c = +1, alpha = 1, beta = 1), which Hierarchy::Apply takes as actions.
  void Act(const model::Model& model, const sim::BatchState& state, const Hierarchy& hier,
           std::span<int> higher);

  /// The scripted team's target of the last Act (to compare with the learned hierarchy's).
  int target(int env, int robot) const { return team_.Target(env, robot); }

 private:
  PrioritizedTeam team_;
  sim::Actions unused_;  // the scripted push commands, which the learned lower layer replaces
  policy::RobotInternals internals_;
};

}  // namespace policy
