#pragma once
// Building any team by name, the weight-aware oracle included: policy::MakeTeam builds the
// policies of policy/ and refuses teams that know weights, which live here.

#include <memory>

#include "policy/team_policy.h"

namespace analysis::optimality {

/// The team of `spec`: OracleTeam for "oracle", policy::MakeTeam for every other name.
/// Usable as analysis::RunOptions::make_team.
/// @throws std::invalid_argument as policy::MakeTeam.
std::unique_ptr<policy::TeamPolicy> MakeAnyTeam(const policy::TeamSpec& spec, const model::Model& model,
                                             int num_envs);

}  // namespace analysis::optimality
