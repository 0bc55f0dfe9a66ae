#pragma once
// A trained policy file as a TeamPolicy (torch-free interface): the same layers as in training
// (policy/learned/hierarchy.h), the actors taking their most likely action (deterministic), the
// higher layer's LSTM state kept per robot and reset per environment when its episode starts.
// `check`, `rollout`, `eval` and every audit run on it unchanged.
#include <memory>

#include "model/model.h"
#include "policy/team_policy.h"
#include "policy/team_spec.h"

namespace policy {

/// Builds the team of `spec.policy_file` for `model` and batches of up to `num_envs`.
/// spec.priority gives k_phi and communication (a TIHDP policy run with communication off is
/// the "w/o com" ablation of a policy trained with it).
/// @throws std::invalid_argument "policy file 'P': ..." if the file cannot be read or does not
///   match this build, or "not applicable: ..." (NotApplicable, policy/learned/policy_file.h)
///   for a two-layered-global policy on another N or M.
std::unique_ptr<TeamPolicy> MakeLearnedTeam(const TeamSpec& spec, const model::Model& model,
                                            int num_envs);

}  // namespace policy
