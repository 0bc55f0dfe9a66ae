#pragma once
// Building any team by name, the weight-aware oracle included: policy::MakeTeam builds the
// policies of policy/ and refuses teams that know weights, which live here.

#include <memory>
#include <string>
#include <string_view>

#include "policy/team_policy.h"

namespace analysis::optimality {

/// Empty if team `team_name` can run on `model`; otherwise why not, for a "not applicable"
/// cell (checked before any episode): the oracle plans for at most kMaxPlanRobots robots.
std::string NotApplicable(std::string_view team_name, const model::Model& model);

/// The team of `spec`: OracleTeam for "oracle", policy::MakeTeam for every other name.
/// Usable as analysis::RunOptions::make_team.
/// @throws std::invalid_argument as policy::MakeTeam, or "team 'oracle' is not applicable:
///   ..." (NotApplicable) for an oracle on too many robots.
std::unique_ptr<policy::TeamPolicy> MakeAnyTeam(const policy::TeamSpec& spec, const model::Model& model,
                                             int num_envs);

}  // namespace analysis::optimality
