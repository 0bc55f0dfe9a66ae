#pragma once
// One description of a team, from the command line to the rollout header (MuJoCo's mjSpec for
// teams): which team, its seed, its priority-layer settings, and (for learned teams) the policy
// file it loads. A spec is validated once (ValidateTeamSpec), built
// into a team once (MakeTeam), and recorded whole in every rollout it produces (the trace
// header, analysis/trace/rollout.h, holds the spec itself), so that a file tells exactly which
// team acted, a `--no-com` run included.
//
// The known teams are one table (TeamKinds): names are checked there and nowhere else.

#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "model/model.h"
#include "policy/priority_layer.h"
#include "policy/shield.h"

namespace policy {

class TeamPolicy;
class LoadedPolicy;  // policy/learned/loaded_policy.h

struct TeamSpec {
  std::string name = "greedy";  ///< One of TeamNames().
  /// Base of the team's own randomness. Stochastic teams draw each episode's stream from
  /// (seed, the episode's seed), so an episode acts the same in any batch and on any thread.
  std::uint64_t seed = 1;
  /// For teams with TIHDP's priority layer (TeamKind::priority_layer): variant, k_phi in
  /// (0, 1) (Table II: 0.1), communication on/off. Validated for every team: a bad --k-phi is
  /// an error whatever the team.
  PriorityConfig priority;
  /// A trained policy to load (learned teams); empty for scripted teams.
  std::string policy_file;
  /// policy_file (as given: the name rollouts record), loaded once (policy::LoadPolicy):
  /// MakeTeam builds from it and does not open the file again. Null: MakeTeam loads
  /// `policy_file` itself (once per team built). Set only together with policy_file, to the
  /// policy loaded from it.
  std::shared_ptr<const LoadedPolicy> policy;
  /// The safety shield under the team (policy/shield.h); any team, off by default.
  ShieldConfig shield;
};

/// What the toolkit knows about a team name.
struct TeamKind {
  std::string_view name;
  std::string_view description;     ///< One line, for --help.
  bool priority_layer = false;      ///< Runs policy::UpdatePriorities (records phi, alpha, beta).
  bool stochastic = false;          ///< Draws random numbers while it acts.
  bool needs_policy_file = false;   ///< Learned: TeamSpec::policy_file is required.
  /// Reads the true weights (the oracle): not a policy the paper's robots could run, a ceiling
  /// for the others. Built by the layer that defines it (analysis::optimality::MakeAnyTeam), not
  /// by policy::MakeTeam.
  bool knows_weights = false;
};

/// Every team, in name order.
std::span<const TeamKind> TeamKinds();
/// The names of TeamKinds(), in order.
std::vector<std::string> TeamNames();
/// The kind named `name`, or nullptr.
const TeamKind* FindTeamKind(std::string_view name);

/// Checks a spec: a known name, k_phi finite and in (0, 1), a policy file exactly when the team
/// needs one, and a loaded policy (TeamSpec::policy) only from that file.
/// @throws std::invalid_argument naming the field and the value, e.g.
///   "team 'oracle': unknown team (known: greedy, prioritized, random)" or
///   "k_phi = 1.5: must lie in (0, 1) (the priority layer's time constant, Table II)".
void ValidateTeamSpec(const TeamSpec& spec);

/// Builds the team of a spec for `model` and batches of at most `num_envs` environments. A
/// learned team is built from spec.policy when it is set (no file is opened), else from
/// spec.policy_file. With spec.shield.enabled, the team runs under the shield (WithShield).
/// @throws std::invalid_argument as ValidateTeamSpec, if num_envs < 1, or for a team that
///   knows weights (TeamKind::knows_weights: analysis::optimality::MakeAnyTeam builds those).
std::unique_ptr<TeamPolicy> MakeTeam(const TeamSpec& spec, const model::Model& model,
                                     int num_envs);

/// `team` under the shield of spec.shield when it is enabled (policy/shielded_team.h), else
/// `team` itself: the one place a shield is put under a team, scripted, learned or the oracle.
std::unique_ptr<TeamPolicy> WithShield(const TeamSpec& spec, const model::Model& model,
                                       std::unique_ptr<TeamPolicy> team);

/// One line for terminals and reports: "prioritized (projected, k_phi 0.1, communication off)",
/// with " + shield (gamma 0.5, sensing 1 m)" under a shield.
std::string Describe(const TeamSpec& spec);

}  // namespace policy
