// `tihdp check`: runs the runtime monitors (analysis/monitors.h) over rollout files or fresh
// rollouts of a team, prints a summary table, writes JSON (and JUnit XML on request), and exits
// 0 if every invariant held, 1 on a violation, 2 on bad input (an unreadable or corrupt file,
// an unknown team, scenario or monitor).

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>

#include "analysis/monitors/monitors.h"
#include "analysis/run/drive.h"
#include "apps/commands.h"
#include "apps/progress.h"
#include "model/builtin_scenarios.h"
#include "model/error.h"
#include "reports/check_report.h"
#include "reports/output.h"

namespace apps {
namespace {

struct CheckArgs {
  std::vector<std::string> files;
  std::string team;
  std::vector<std::string> policies;
  std::string scenario;
  int episodes = 8;
  std::uint64_t seed = 1;
  TeamArgs team_args;
  int threads = 1;
  int batch = 256;
  std::vector<std::string> monitors;
  bool list = false;
  std::string json = "out/check/check.json";
  std::string junit;
  int keep = 20;
  double simplex_tol = analysis::MonitorConfig{}.simplex_tol;
  double penetration_tol = analysis::MonitorConfig{}.penetration_tolerance_m;
  bool quiet = false;
  std::string command;
};

constexpr const char* kPrefix = "tihdp check: ";

void ListMonitors(const analysis::MonitorConfig& config) {
  for (const auto& m : analysis::MakeAllMonitors(config)) {
    std::string tags;
    for (const std::string& t : m->tags()) tags += (tags.empty() ? "" : ", ") + t;
    std::printf("%s %s [%s]\n    %s\n    tolerance: %s\n", std::string(m->id()).c_str(),
                std::string(m->name()).c_str(), tags.c_str(), std::string(m->description()).c_str(),
                m->tolerance().c_str());
  }
}

// Writes `text` to `path` atomically. @return false (with a message) on failure.
bool WriteText(const std::string& path, const std::string& text, const char* what) {
  try {
    reports::WriteFileAtomic(path, text);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%scannot write %s: %s\n", kPrefix, what, e.what());
    return false;
  }
  return true;
}

// One input through the monitors (analysis::Drive). What stops a trace after it began is in the
// check's error (the monitors' results cover the records before it); an input that cannot be
// opened or whose header or scenario is bad is a check with only that error.
analysis::RolloutCheck CheckTrace(const analysis::TraceSource& source, analysis::MonitorSuite& suite) {
  try {
    analysis::Drive(source, {&suite});
    return suite.Result();
  } catch (const analysis::trace::RolloutError& e) {
    analysis::RolloutCheck failed;
    failed.source = e.source();
    failed.error = e.what();
    return failed;
  } catch (const std::invalid_argument& e) {  // a fresh run that cannot start
    analysis::RolloutCheck failed;
    const auto* fresh = std::get_if<analysis::FreshRun>(&source);
    failed.source = fresh ? analysis::FreshSource(*fresh->model, fresh->team, fresh->options.seed) : "";
    failed.error = failed.source + ": " + e.what();
    return failed;
  }
}

int RunCheck(const CheckArgs& a) {
  analysis::MonitorConfig config;
  config.max_kept_violations = a.keep;
  config.simplex_tol = a.simplex_tol;
  config.penetration_tolerance_m = a.penetration_tol;
  if (a.list) {
    ListMonitors(config);
    return 0;
  }
  const bool fresh = !a.team.empty() || !a.scenario.empty() || !a.policies.empty();
  if (a.files.empty() && !fresh) {
    std::fprintf(stderr,
                 "%snothing to check: give rollout files, or --team/--policy/--scenario for "
                 "fresh rollouts (see --help)\n",
                 kPrefix);
    return 2;
  }
  std::unique_ptr<analysis::MonitorSuite> suite;
  try {
    suite = std::make_unique<analysis::MonitorSuite>(a.monitors, config);
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "%s--monitor: %s\n", kPrefix, e.what());
    return 2;
  }
  // Validate the fresh run's inputs before reading any file, so a typo fails fast.
  // The fresh teams: --team (greedy when only --scenario is given), then each --policy.
  model::Model model;
  std::vector<std::pair<policy::TeamSpec, std::string>> teams;  // spec, label
  if (fresh) {
    try {
      model = model::Compile(model::LoadScenario(a.scenario.empty() ? "train" : a.scenario));
    } catch (const model::SpecError& e) {
      std::fprintf(stderr, "%s%s\n", kPrefix, e.what());
      return 2;
    }
    if (!a.team.empty() || a.policies.empty()) {
      const std::string team = a.team.empty() ? "greedy" : a.team;
      std::optional<policy::TeamSpec> spec = MakeTeamSpec(a.team_args, team, a.seed, kPrefix);
      if (!spec) return 2;
      teams.emplace_back(*spec, team);
    }
    for (const std::string& file : a.policies) {
      const std::optional<PolicyTeam> t = MakePolicyTeam(a.team_args, file, a.seed, kPrefix);
      if (!t) return 2;
      const std::optional<std::string> why = PolicyApplicability(*t, model, kPrefix);
      if (!why) return 2;
      if (!why->empty()) {
        std::fprintf(stderr, "%spolicy file '%s': not applicable: %s\n", kPrefix, file.c_str(),
                     why->c_str());
        return 2;
      }
      teams.emplace_back(t->spec, t->label);
    }
  }

  std::vector<analysis::RolloutCheck> checks;
  for (const std::string& path : a.files) {
    Progress bar("check " + std::filesystem::path(path).filename().string(), !a.quiet);
    analysis::trace::FeedOptions feed;
    feed.progress = [&bar](double f) { bar.Update(f); };
    checks.push_back(CheckTrace(analysis::RecordedTrace{path, feed}, *suite));
    bar.Finish();
    if (!checks.back().error.empty())
      std::fprintf(stderr, "%s%s\n", kPrefix, checks.back().error.c_str());
  }
  for (const auto& [spec, label] : teams) {
    analysis::RunOptions o =
        MakeRunOptions(a.episodes, a.seed, a.threads, a.batch);
    Progress bar("check " + label + " on " + model.spec.name, !a.quiet);
    o.progress = [&bar](double f) { bar.Update(f); };
    checks.push_back(CheckTrace(analysis::FreshRun{&model, spec, o}, *suite));
    bar.Finish();
    if (!checks.back().error.empty())
      std::fprintf(stderr, "%s%s\n", kPrefix, checks.back().error.c_str());
  }

  std::cout << reports::FormatCheckSummary(checks);
  const reports::CheckMeta meta{a.command, NowUtc()};
  bool written = true;
  if (!a.json.empty()) {
    written = WriteText(a.json, reports::CheckResultsToJson(checks, meta), "JSON") && written;
    if (written) std::cout << "json: " << a.json << "\n";
  }
  if (!a.junit.empty()) {
    const bool ok = WriteText(a.junit, reports::CheckResultsToJUnit(checks, meta), "JUnit XML");
    if (ok) std::cout << "junit: " << a.junit << "\n";
    written = written && ok;
  }
  switch (reports::Verdict(checks)) {
    case reports::CheckVerdict::kBadInput: return 2;
    case reports::CheckVerdict::kViolated: return 1;
    case reports::CheckVerdict::kPassed: return written ? 0 : 2;
  }
  return 2;
}

}  // namespace

void AddCheckCommand(CLI::App& app, const std::string& command_line, int* exit_code) {
  auto args = std::make_shared<CheckArgs>();
  CLI::App* cmd = app.add_subcommand(
      "check",
      "Run the runtime monitors (priority-layer invariants I1-I5, physics P1-P5, task T1-T2, "
      "the shield's invariant S1) "
      "on rollout files or on fresh rollouts of a team.\n"
      "Examples:\n"
      "  tihdp check out/rollouts/train-greedy-seed1.jsonl\n"
      "  tihdp check --team prioritized --scenario train -n 16 --variant paper --junit "
      "out/check/junit.xml\n"
      "  tihdp check run.jsonl --monitor I1 --monitor physics\n"
      "  tihdp check --policy runs/tihdp-1/policy.pt -s eval_3L2M1H_4R -n 4\n"
      "Exit codes: 0 every invariant held, 1 a violation, 2 bad input.");
  cmd->add_option("files", args->files, "Rollout files (JSON Lines, analysis/trace/format.md)");
  cmd->add_option("-t,--team", args->team,
                  "Check fresh rollouts of this team (default greedy when --scenario is given "
                  "without --policy)")
      ->delimiter(',');  // "-t a,b" is two teams, as "-t a -t b" (at most 1)
  AddPolicyOption(cmd, args->policies,
                  "Check fresh rollouts of this trained policy file too (repeatable or a comma "
                  "list); a policy that cannot run on the scenario is bad input");
  cmd->add_option("-s,--scenario", args->scenario,
                  "Scenario name or YAML file of the fresh rollouts (default train)")
      ->delimiter(',');  // "-s a,b" is two scenarios, as "-s a -s b" (at most 1)
  cmd->add_option("-n,--episodes", args->episodes, "Fresh episodes to run")
      ->transform(DecimalInRange(1, 1000000))
      ->capture_default_str();
  AddSeedOption(cmd, args->seed, "Random seed of the fresh rollouts");
  AddTeamOptions(cmd, args->team_args);
  cmd->add_option("-j,--threads", args->threads, "Simulator threads")
      ->transform(DecimalInRange(1, 256))
      ->capture_default_str();
  cmd->add_option("--batch", args->batch, "Environments stepped together")
      ->transform(DecimalInRange(1, 65536))
      ->capture_default_str();
  // One value per occurrence (or a comma list): a greedy vector option would take the rollout
  // file after `-m I1` as a second monitor name.
  cmd->add_option("-m,--monitor", args->monitors,
                  "Monitors to run: an id (I1), a name (simplex) or a tag (priority, physics, "
                  "task); repeatable or comma-separated (-m I1,P2); default all. "
                  "--list-monitors shows them")
      ->allow_extra_args(false)
      ->delimiter(',');
  cmd->add_flag("--list-monitors", args->list, "List the monitors and their tolerances, then exit");
  cmd->add_option("--json", args->json, "Write the results as JSON here ('' to skip)")
      ->capture_default_str();
  cmd->add_option("--junit", args->junit,
                  "Write JUnit XML here: one testcase per monitor per input");
  cmd->add_option("--keep", args->keep, "Violations kept (and reported) per monitor and input")
      ->transform(DecimalInRange(0, 1000000))
      ->capture_default_str();
  cmd->add_option("--simplex-tol", args->simplex_tol, "I1: allowed |sum phi - 1|")
      ->check(FiniteTolerance(/*positive=*/true))
      ->capture_default_str();
  cmd->add_option("--penetration-tol", args->penetration_tol, "P4: allowed overlap (m)")
      ->check(FiniteTolerance(/*positive=*/false))
      ->capture_default_str();
  cmd->add_flag("-q,--quiet", args->quiet, "No progress bar");
  cmd->callback([args, exit_code, &command_line]() {
    args->command = command_line;
    *exit_code = RunCheck(*args);
  });
}

}  // namespace apps
