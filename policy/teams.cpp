#include <stdexcept>

#include "policy/greedy_team.h"
#include "policy/prioritized_team.h"
#include "policy/random_team.h"
#include "policy/team_policy.h"

namespace policy {

std::vector<std::string> TeamNames() { return {"greedy", "prioritized", "random"}; }

std::unique_ptr<TeamPolicy> MakeTeam(const std::string& name, const model::Model& model,
                                     int num_envs, const TeamOptions& options) {
  if (num_envs < 1) throw std::invalid_argument("MakeTeam: num_envs must be >= 1");
  if (name == "greedy") return std::make_unique<GreedyTeam>(model, num_envs);
  if (name == "prioritized") {
    return std::make_unique<PrioritizedTeam>(model, num_envs, options.priority);
  }
  if (name == "random") return std::make_unique<RandomTeam>(model, num_envs, options.seed);
  std::string known;
  for (const std::string& n : TeamNames()) known += (known.empty() ? "" : ", ") + n;
  throw std::invalid_argument("unknown team '" + name + "' (known: " + known + ")");
}

}  // namespace policy
