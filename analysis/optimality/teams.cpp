#include "analysis/optimality/teams.h"

#include <stdexcept>

#include "analysis/optimality/oracle_team.h"

namespace analysis::optimality {

std::unique_ptr<policy::TeamPolicy> MakeAnyTeam(const policy::TeamSpec& spec, const model::Model& model,
                                             int num_envs) {
  if (spec.name == "oracle") {
    policy::ValidateTeamSpec(spec);
    if (num_envs < 1) throw std::invalid_argument("MakeTeam: num_envs must be >= 1");
    return std::make_unique<OracleTeam>(model, num_envs);
  }
  return policy::MakeTeam(spec, model, num_envs);
}

}  // namespace analysis::optimality
