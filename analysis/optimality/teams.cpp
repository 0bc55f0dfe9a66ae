#include "analysis/optimality/teams.h"

#include <stdexcept>

#include "analysis/optimality/oracle_team.h"

namespace analysis::optimality {

std::string NotApplicable(std::string_view team_name, const model::Model& model) {
  if (team_name != "oracle" || model.num_robots <= kMaxPlanRobots) return "";
  return "the oracle's time-extended plan takes at most " + std::to_string(kMaxPlanRobots) +
         " robots; scenario '" + model.spec.name + "' has N = " + std::to_string(model.num_robots);
}

std::unique_ptr<policy::TeamPolicy> MakeAnyTeam(const policy::TeamSpec& spec, const model::Model& model,
                                             int num_envs) {
  if (spec.name == "oracle") {
    policy::ValidateTeamSpec(spec);
    if (num_envs < 1) throw std::invalid_argument("MakeTeam: num_envs must be >= 1");
    if (const std::string why = NotApplicable(spec.name, model); !why.empty()) {
      throw std::invalid_argument("team 'oracle' is not applicable: " + why);
    }
    return policy::WithShield(spec, model, std::make_unique<OracleTeam>(model, num_envs));
  }
  return policy::MakeTeam(spec, model, num_envs);
}

}  // namespace analysis::optimality
