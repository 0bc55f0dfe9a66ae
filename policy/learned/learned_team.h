#pragma once
// A trained policy file as a TeamPolicy (torch-free interface): the same layers as in training
// (policy/learned/hierarchy.h), the higher layer's LSTM state kept per robot and reset per
// environment when its episode starts. `check`, `rollout`, `eval` and every audit run on it
// unchanged.
//
// The task-allocation (higher) layer takes its most likely action: its outputs are decisions
// (which object, request, respond), and imitation trained it to reproduce the scripted layer's
// deterministic ones. The robot-control (lower) layer samples its command from the actor's
// probabilities, as PPO trained it: its nine discrete commands stand for a continuous steering
// command, and a sampled mixture of them carries the small heading corrections that the most
// likely one drops (the scripted push controller's continuous commands rounded to the nine
// delivered 0.08-0.17 of the objects on `train` against 0.63, imitation.h). The draws come from
// per-episode streams seeded from (TeamSpec::seed, the episode's seed) (policy/learned/sampling.h),
// so an episode acts the same in any batch and on any thread. What sampling is worth against the
// most likely command, per Table III row: policies/README.md.
#include <memory>

#include "model/model.h"
#include "policy/team_policy.h"
#include "policy/team_spec.h"

namespace policy {

/// Builds the team of `spec.policy` (loaded once, shared; its weights are copied) or, if that
/// is null, of the file `spec.policy_file` (read here), for `model` and batches of up to
/// `num_envs`.
/// spec.priority gives k_phi and communication (a TIHDP policy run with communication off is
/// the "w/o com" ablation of a policy trained with it).
/// @throws std::invalid_argument "policy file 'P': ..." if the file cannot be read or does not
///   match this build, or "not applicable: ..." (NotApplicable, policy/learned/policy_file.h)
///   for a two-layered-global policy on another N or M.
std::unique_ptr<TeamPolicy> MakeLearnedTeam(const TeamSpec& spec, const model::Model& model,
                                            int num_envs);

}  // namespace policy
