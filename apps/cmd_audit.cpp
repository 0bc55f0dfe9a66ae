// `tihdp audit`: audits that need more than the monitors. `audit optimality` compares the
// allocation of teams (scripted, learned, the oracle) with the optimal coalition assignment
// when weights are known (analysis/optimality/gap.h), on fresh runs or recorded rollouts, prints
// a summary and writes JSON for reports. Exit codes: 0 done, 2 bad input.

#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>

#include "analysis/optimality/gap.h"
#include "apps/commands.h"
#include "apps/interrupt.h"
#include "apps/progress.h"
#include "model/builtin_scenarios.h"
#include "model/error.h"
#include "reports/optimality_report.h"
#include "reports/output.h"
#include "sim/rollout_io.h"

namespace apps {
namespace {

constexpr const char* kPrefix = "tihdp audit optimality: ";

struct OptimalityArgs {
  std::vector<std::string> rollouts;
  std::vector<std::string> teams;
  std::vector<std::string> policies;
  std::vector<std::string> scenarios;
  int episodes = 128;
  std::uint64_t seed = 1;
  TeamArgs team_args;
  int threads = 1;
  int batch = 256;
  int decision_period = analysis::optimality::GapOptions{}.decision_period_steps;
  double ilp_time_limit = analysis::optimality::CoalitionOptions{}.time_limit_s;
  std::string json = "out/audit/optimality.json";
  bool quiet = false;
  std::string command;
};

int RunOptimality(const OptimalityArgs& a) {
  analysis::optimality::GapOptions gap;
  gap.decision_period_steps = a.decision_period;
  gap.ilp.time_limit_s = a.ilp_time_limit;
  // Inputs are checked before the first episode: a typo must not cost a run.
  std::vector<std::string> scenario_names = a.scenarios;
  std::vector<std::string> team_names = a.teams;
  if (a.rollouts.empty() || !a.teams.empty() || !a.policies.empty() || !a.scenarios.empty()) {
    if (scenario_names.empty()) scenario_names = {"eval_2L1M1H_3R"};
    if (team_names.empty() && a.policies.empty()) team_names = {"greedy", "prioritized", "oracle"};
  }
  std::vector<model::Model> models;
  try {
    for (const std::string& s : scenario_names) models.push_back(model::Compile(model::LoadScenario(s)));
  } catch (const model::SpecError& e) {
    std::fprintf(stderr, "%s%s\n", kPrefix, e.what());
    return 2;
  }
  std::vector<std::pair<policy::TeamSpec, std::string>> teams;  // spec, label
  for (const std::string& t : team_names) {
    std::optional<policy::TeamSpec> spec = MakeTeamSpec(a.team_args, t, a.seed, kPrefix);
    if (!spec) return 2;
    teams.emplace_back(*spec, t);
  }
  for (const std::string& file : a.policies) {
    std::optional<PolicyTeam> team = MakePolicyTeam(a.team_args, file, a.seed, kPrefix);
    if (!team) return 2;
    for (const model::Model& m : models) {
      const std::optional<std::string> why = PolicyApplicability(*team, m, kPrefix);
      if (!why) return 2;
      if (!why->empty()) {
        std::fprintf(stderr, "%spolicy file '%s': not applicable to %s: %s\n", kPrefix, file.c_str(),
                     m.spec.name.c_str(), why->c_str());
        return 2;
      }
    }
    teams.emplace_back(team->spec, team->label);
  }
  for (const std::string& path : a.rollouts) {
    std::error_code ec;
    if (!std::filesystem::is_regular_file(path, ec)) {
      std::fprintf(stderr, "%s%s: not a readable rollout file\n", kPrefix, path.c_str());
      return 2;
    }
  }
  if (!a.json.empty()) {
    if (const std::string why = reports::CheckWritable(a.json); !why.empty()) {
      std::fprintf(stderr, "%s--json: %s\n", kPrefix, why.c_str());
      return 2;
    }
  }
  const InterruptGuard interrupt;
  std::vector<analysis::optimality::GapReport> results;
  try {
    for (const std::string& path : a.rollouts) {
      if (!a.quiet) std::fprintf(stderr, "audit %s ...\n", path.c_str());
      results.push_back(analysis::optimality::AnalyzeRolloutFile(path, gap));
    }
    for (const model::Model& m : models) {
      for (const auto& [spec, label] : teams) {
        Progress bar("optimality " + label + " on " + m.spec.name, !a.quiet);
        analysis::RunOptions o = MakeRunOptions(a.episodes, a.seed, a.threads, a.batch);
        o.progress = [&bar, &interrupt](double f) {
          interrupt.ThrowIfInterrupted();
          bar.Update(f);
        };
        results.push_back(analysis::optimality::AnalyzeTeam(m, spec, o, gap));
        bar.Finish();
      }
    }
  } catch (const Interrupted& e) {
    std::fprintf(stderr, "%sinterrupted: nothing written\n", kPrefix);
    return 128 + e.signal();
  } catch (const sim::RolloutError& e) {
    std::fprintf(stderr, "%s%s\n", kPrefix, e.what());
    return 2;
  } catch (const model::SpecError& e) {
    std::fprintf(stderr, "%s%s\n", kPrefix, e.what());
    return 2;
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "%s%s\n", kPrefix, e.what());
    return 2;
  }
  std::cout << reports::FormatGapSummary(results);
  if (!a.json.empty()) {
    try {
      reports::WriteFileAtomic(a.json, reports::GapReportsToJson(results, {a.command, NowUtc()}));
    } catch (const std::exception& e) {
      std::fprintf(stderr, "%s%s\n", kPrefix, e.what());
      return 2;
    }
    std::cout << "json: " << a.json << "\n";
  }
  return 0;
}

void AddOptimality(CLI::App* audit, const std::string& command_line, int* exit_code) {
  auto args = std::make_shared<OptimalityArgs>();
  CLI::App* cmd = audit->add_subcommand(
      "optimality",
      "Compare teams' allocations with the optimal coalition assignment when weights are known "
      "(Cbc), step by step, and their deliveries with the oracle's time-extended plan.\n"
      "Examples:\n"
      "  tihdp audit optimality                       # greedy, prioritized, oracle on "
      "eval_2L1M1H_3R\n"
      "  tihdp audit optimality -t greedy -s eval_3L2M1H_4R -n 128\n"
      "  tihdp audit optimality --policy policies/tihdp/policy.pt -s eval_3L1M1H_3R\n"
      "  tihdp audit optimality --rollouts out/rollouts/train-greedy-seed1.jsonl\n"
      "Exit codes: 0 done, 2 bad input.");
  cmd->add_option("--rollouts", args->rollouts, "Recorded rollout files to audit (JSON Lines)")
      ->allow_extra_args(false)
      ->delimiter(',');
  cmd->add_option("-t,--team", args->teams,
                  "Teams to run fresh (repeatable or a comma list; default greedy, prioritized, "
                  "oracle unless --policy or only --rollouts is given)")
      ->allow_extra_args(false)
      ->delimiter(',');
  AddPolicyOption(cmd, args->policies, "Trained policy files to run fresh (repeatable or a comma list)");
  cmd->add_option("-s,--scenario", args->scenarios,
                  "Scenarios of the fresh runs (names or YAML files; default eval_2L1M1H_3R)")
      ->allow_extra_args(false)
      ->delimiter(',');
  cmd->add_option("-n,--episodes", args->episodes, "Fresh episodes per team and scenario")
      ->transform(DecimalInRange(1, 1000000))
      ->capture_default_str();
  AddSeedOption(cmd, args->seed, "Random seed of the fresh runs");
  AddTeamOptions(cmd, args->team_args);
  cmd->add_option("-j,--threads", args->threads, "Simulator threads")
      ->transform(DecimalInRange(1, 256))
      ->capture_default_str();
  cmd->add_option("--batch", args->batch, "Environments stepped together")
      ->transform(DecimalInRange(1, 65536))
      ->capture_default_str();
  cmd->add_option("--decision-period", args->decision_period,
                  "Compare the allocation every this many control steps")
      ->transform(DecimalInRange(1, 100000))
      ->capture_default_str();
  cmd->add_option("--ilp-time-limit", args->ilp_time_limit,
                  "Cbc time limit per decision (s); a decision that hits it is reported with "
                  "its bound and gap")
      ->check(FiniteTolerance(/*positive=*/true))
      ->capture_default_str();
  cmd->add_option("--json", args->json, "Write the results as JSON here ('' to skip)")
      ->capture_default_str();
  cmd->add_flag("-q,--quiet", args->quiet, "No progress bar");
  cmd->callback([args, exit_code, &command_line]() {
    args->command = command_line;
    *exit_code = RunOptimality(*args);
  });
}

}  // namespace

void AddAuditCommand(CLI::App& app, const std::string& command_line, int* exit_code) {
  CLI::App* audit = app.add_subcommand(
      "audit", "Audits of teams and rollouts: optimality of the allocation (more to come)");
  audit->require_subcommand(1);
  AddOptimality(audit, command_line, exit_code);
}

}  // namespace apps
