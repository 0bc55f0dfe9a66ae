// The table of known teams, and building a team from its spec (policy/team_spec.h).

#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "policy/greedy_team.h"
#include "policy/learned/loaded_policy.h"
#include "policy/learned/learned_team.h"
#include "policy/prioritized_team.h"
#include "policy/random_team.h"
#include "policy/shielded_team.h"
#include "policy/team_policy.h"
#include "policy/team_spec.h"

namespace policy {
namespace {

constexpr TeamKind kTeams[] = {
    {.name = "greedy",
     .description = "each robot pushes the nearest undelivered object (scripted)"},
    {.name = "oracle",
     .description = "knows the weights: follows the optimal time-extended plan (a ceiling)",
     .knows_weights = true},
    {.name = "prioritized",
     .description = "scripted higher layer + TIHDP priority layer + push controller",
     .priority_layer = true},
    {.name = "learned",
     .description = "a trained policy file (tihdp train; --policy FILE); its robot control "
                    "samples its commands from the team seed",
     .priority_layer = true,
     .stochastic = true,
     .needs_policy_file = true},
    {.name = "random",
     .description = "uniform random discrete actions",
     .stochastic = true},
};

std::string Known() {
  std::string known;
  for (const TeamKind& k : kTeams) known += (known.empty() ? "" : ", ") + std::string(k.name);
  return known;
}

std::string Num(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.9g", x);
  return buf;
}

}  // namespace

std::span<const TeamKind> TeamKinds() { return kTeams; }

std::vector<std::string> TeamNames() {
  std::vector<std::string> names;
  for (const TeamKind& k : kTeams) names.emplace_back(k.name);
  return names;
}

const TeamKind* FindTeamKind(std::string_view name) {
  for (const TeamKind& k : kTeams) {
    if (k.name == name) return &k;
  }
  return nullptr;
}

void ValidateTeamSpec(const TeamSpec& spec) {
  const TeamKind* kind = FindTeamKind(spec.name);
  if (kind == nullptr) {
    throw std::invalid_argument("team '" + spec.name + "': unknown team (known: " + Known() + ")");
  }
  const double k = spec.priority.k_phi;
  // Written so that NaN fails too: k_phi = 0 freezes the priorities, 1 forgets them at once.
  if (!(k > 0.0 && k < 1.0)) {
    throw std::invalid_argument("k_phi = " + Num(k) +
                                ": must lie in (0, 1) (the priority layer's time constant, "
                                "Table II: 0.1)");
  }
  if (kind->needs_policy_file && spec.policy_file.empty()) {
    throw std::invalid_argument("team '" + spec.name + "': needs a policy file");
  }
  if (!kind->needs_policy_file && !spec.policy_file.empty()) {
    throw std::invalid_argument("team '" + spec.name + "' is scripted and takes no policy file (got '" +
                                spec.policy_file + "')");
  }
  if (spec.policy != nullptr && spec.policy->file() != spec.policy_file) {
    throw std::invalid_argument("team '" + spec.name + "': policy file '" + spec.policy_file +
                                "', but the loaded policy is '" + spec.policy->file() + "'");
  }
  if (spec.shield.enabled) ValidateShieldConfig(spec.shield);
}

std::unique_ptr<TeamPolicy> WithShield(const TeamSpec& spec, const model::Model& model,
                                       std::unique_ptr<TeamPolicy> team) {
  if (!spec.shield.enabled) return team;
  return std::make_unique<ShieldedTeam>(model, spec.shield, std::move(team));
}

std::unique_ptr<TeamPolicy> MakeTeam(const TeamSpec& spec, const model::Model& model,
                                     int num_envs) {
  ValidateTeamSpec(spec);
  if (num_envs < 1) throw std::invalid_argument("MakeTeam: num_envs must be >= 1");
  if (spec.name == "greedy") {
    return WithShield(spec, model, std::make_unique<GreedyTeam>(model, num_envs));
  }
  if (spec.name == "prioritized") {
    return WithShield(spec, model,
                      std::make_unique<PrioritizedTeam>(model, num_envs, spec.priority));
  }
  if (spec.name == "random") {
    return WithShield(spec, model, std::make_unique<RandomTeam>(model, num_envs, spec.seed));
  }
  if (spec.name == "learned") return WithShield(spec, model, MakeLearnedTeam(spec, model, num_envs));
  if (FindTeamKind(spec.name)->knows_weights) {
    throw std::invalid_argument("team '" + spec.name +
                                "' knows the true weights and is built by the optimality audit "
                                "(analysis::optimality::MakeAnyTeam), not by policy::MakeTeam");
  }
  // A name in the table without a constructor here is a programming error.
  throw std::logic_error("MakeTeam: no constructor for team '" + spec.name + "'");
}

std::string Describe(const TeamSpec& spec) {
  std::string s = spec.name;
  const TeamKind* kind = FindTeamKind(spec.name);
  if (kind != nullptr && kind->priority_layer) {
    s += " (" + std::string(ToString(spec.priority.variant)) + ", k_phi " +
         Num(spec.priority.k_phi) + ", communication " +
         (spec.priority.communication ? "on" : "off") + ")";
  }
  if (!spec.policy_file.empty()) s += " from " + spec.policy_file;
  if (spec.shield.enabled) s += " + " + DescribeShield(spec.shield);
  return s;
}

}  // namespace policy
