#pragma once
// The interface every team of robots implements: the scripted teams, the learned TIHDP policies
// and the weight-aware oracle (analysis/optimality). It deliberately includes no libtorch headers, so callers
// (rollouts, evaluation, audits, falsifiers) see scripted and learned teams alike.

#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "model/model.h"
#include "policy/internals.h"
#include "policy/priority_layer.h"
#include "sim/actions.h"
#include "sim/batch_state.h"

// TeamSpec, the table of team names and MakeTeam: policy/team_spec.h.
#include "policy/team_spec.h"

namespace policy {

class TeamPolicy {
 public:
  virtual ~TeamPolicy() = default;

  /// Short name recorded in rollouts and tables ("greedy", "random", ...).
  virtual std::string name() const = 0;

  /// Called once the environments in `envs` have started new episodes (all environments
  /// after ResetAll; the ended ones after an auto-reset). Policies with per-robot memory
  /// (recurrent state, priorities, controller modes) reset it here, per environment. A
  /// stochastic policy seeds the env's stream here from state.episode_seed(env) (and its own
  /// seed), so an episode's actions depend on the episode, not on its batch or thread.
  virtual void OnEpisodeStart(const model::Model& model, const sim::BatchState& state,
                              std::span<const int> envs) = 0;

  /// Writes a command for every robot of environments [0, state.num_envs()) into `actions`.
  /// Reads only what the paper's robots observe: poses, velocities and goals, not weights.
  virtual void Act(const model::Model& model, const sim::BatchState& state,
                   sim::Actions& actions) = 0;

  /// The object robot `robot` of `env` works on after the last Act (TIHDP's l*_i, a
  /// scripted team's choice), or -1 for none.
  virtual int Target(int env, int robot) const = 0;

  /// Whether GetInternals reports more than the target (priorities, signals).
  virtual bool HasInternals() const { return false; }

  /// A team under the safety shield (policy/shielded_team.h): how often the shield acted over
  /// every Act so far. nullopt: no shield.
  virtual std::optional<ShieldCounts> Shielded() const { return std::nullopt; }

  /// Policy internals of one robot after the last Act, for rollouts and monitors.
  virtual void GetInternals(int env, int robot, policy::RobotInternals& out) const {
    out = policy::RobotInternals{};
    out.target = Target(env, robot);
  }
};

}  // namespace policy
