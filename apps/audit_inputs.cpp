#include "apps/audit_inputs.h"

#include <filesystem>
#include <iostream>

#include "model/builtin_scenarios.h"
#include "reports/output.h"

namespace apps {

void AddAuditInputOptions(CLI::App* cmd, AuditInputArgs& args, const std::string& default_teams) {
  cmd->add_option("--rollouts", args.rollouts, "Recorded rollout files to audit (JSON Lines)")
      ->allow_extra_args(false)
      ->delimiter(',');
  cmd->add_option("-t,--team", args.teams,
                  "Teams to run fresh (repeatable or a comma list; default " + default_teams +
                      " unless --policy or only --rollouts is given)")
      ->allow_extra_args(false)
      ->delimiter(',');
  AddPolicyOption(cmd, args.policies, "Trained policy files to run fresh (repeatable or a comma list)");
  cmd->add_option("-s,--scenario", args.scenarios,
                  "Scenarios of the fresh runs (names or YAML files; default eval_2L1M1H_3R)")
      ->allow_extra_args(false)
      ->delimiter(',');
  cmd->add_option("-n,--episodes", args.episodes, "Fresh episodes per team and scenario")
      ->transform(DecimalInRange(1, 1000000))
      ->capture_default_str();
  AddSeedOption(cmd, args.seed, "Random seed of the fresh runs");
  AddTeamOptions(cmd, args.team_args);
  cmd->add_option("-j,--threads", args.threads, "Simulator threads")
      ->transform(DecimalInRange(1, 256))
      ->capture_default_str();
  cmd->add_option("--batch", args.batch, "Environments stepped together")
      ->transform(DecimalInRange(1, 65536))
      ->capture_default_str();
  cmd->add_flag("-q,--quiet", args.quiet, "No progress bar");
}

std::optional<AuditInputs> ResolveAuditInputs(const AuditInputArgs& a,
                                              const std::vector<std::string>& default_teams,
                                              const char* prefix) {
  AuditInputs in;
  std::vector<std::string> scenario_names = a.scenarios;
  std::vector<std::string> team_names = a.teams;
  if (a.rollouts.empty() || !a.teams.empty() || !a.policies.empty() || !a.scenarios.empty()) {
    if (scenario_names.empty()) scenario_names = {"eval_2L1M1H_3R"};
    if (team_names.empty() && a.policies.empty()) team_names = default_teams;
  }
  try {
    for (const std::string& s : scenario_names) in.models.push_back(model::Compile(model::LoadScenario(s)));
  } catch (const model::SpecError& e) {
    std::fprintf(stderr, "%s%s\n", prefix, e.what());
    return std::nullopt;
  }
  for (const std::string& t : team_names) {
    std::optional<policy::TeamSpec> spec = MakeTeamSpec(a.team_args, t, a.seed, prefix);
    if (!spec) return std::nullopt;
    in.teams.emplace_back(*spec, t);
  }
  for (const std::string& file : a.policies) {
    std::optional<PolicyTeam> team = MakePolicyTeam(a.team_args, file, a.seed, prefix);
    if (!team) return std::nullopt;
    for (const model::Model& m : in.models) {
      const std::optional<std::string> why = PolicyApplicability(*team, m, prefix);
      if (!why) return std::nullopt;
      if (!why->empty()) {
        std::fprintf(stderr, "%spolicy file '%s': not applicable to %s: %s\n", prefix, file.c_str(),
                     m.spec.name.c_str(), why->c_str());
        return std::nullopt;
      }
    }
    in.teams.emplace_back(team->spec, team->label);
  }
  for (const std::string& path : a.rollouts) {
    std::error_code ec;
    if (!std::filesystem::is_regular_file(path, ec)) {
      std::fprintf(stderr, "%s%s: not a readable rollout file\n", prefix, path.c_str());
      return std::nullopt;
    }
  }
  in.rollouts = a.rollouts;
  return in;
}

std::optional<int> GuardRun(const char* prefix, const std::function<void()>& work) {
  try {
    work();
  } catch (const Interrupted& e) {
    std::fprintf(stderr, "\n%sinterrupted: nothing written\n", prefix);
    return 128 + e.signal();
  } catch (const analysis::trace::RolloutError& e) {
    std::fprintf(stderr, "%s%s\n", prefix, e.what());
    return 2;
  } catch (const model::SpecError& e) {
    std::fprintf(stderr, "%s%s\n", prefix, e.what());
    return 2;
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "%s%s\n", prefix, e.what());
    return 2;
  } catch (const std::exception& e) {  // a run that stopped (e.g. the simulator's NaN guard)
    std::fprintf(stderr, "%sthe run stopped: %s\n", prefix, e.what());
    return 1;
  }
  return std::nullopt;
}

bool WriteAuditJson(const std::string& path, const std::string& text, const char* prefix) {
  if (path.empty()) return true;
  try {
    reports::WriteFileAtomic(path, text);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s%s\n", prefix, e.what());
    return false;
  }
  std::cout << "json: " << path << "\n";
  return true;
}

}  // namespace apps
