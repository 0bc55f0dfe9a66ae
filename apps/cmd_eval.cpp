// `tihdp eval`: COR and TOCR of teams on scenarios, printed as the paper's Table III and
// written as a report (HTML, Markdown, JSON).

#include <cstdio>
#include <iostream>
#include <memory>

#include "analysis/run/runner.h"
#include "apps/commands.h"
#include "apps/progress.h"
#include "model/builtin_scenarios.h"
#include "model/error.h"
#include "reports/eval_report.h"

namespace apps {
namespace {

struct EvalArgs {
  std::vector<std::string> scenarios = {"eval_2L1M1H_3R", "eval_3L1M1H_3R", "eval_3L2M1H_3R",
                                        "eval_3L2M1H_4R"};
  std::vector<std::string> teams = {"greedy", "prioritized", "random"};
  int episodes = 128;
  std::uint64_t seed = 1;
  int threads = DefaultThreads();
  int batch = 256;
  std::string out = "out/eval";
  bool quiet = false;
  PriorityArgs priority;
  std::string command;
};

int RunEval(const EvalArgs& a) {
  std::vector<model::Model> models;
  try {
    for (const std::string& s : a.scenarios) models.push_back(model::Compile(model::LoadScenario(s)));
  } catch (const model::SpecError& e) {
    std::fprintf(stderr, "tihdp eval: %s\n", e.what());
    return 2;
  }
  for (const std::string& t : a.teams) {
    const auto names = policy::TeamNames();
    if (std::find(names.begin(), names.end(), t) == names.end()) {
      std::string known;
      for (const auto& n : names) known += (known.empty() ? "" : ", ") + n;
      std::fprintf(stderr, "tihdp eval: --team: unknown team '%s' (known: %s)\n", t.c_str(),
                   known.c_str());
      return 2;
    }
  }
  std::vector<reports::EvalRow> rows;
  for (const model::Model& m : models) {
    for (const std::string& team : a.teams) {
      Progress bar(m.spec.name + " / " + team, !a.quiet);
      analysis::RunOptions o =
          MakeRunOptions(a.episodes, a.seed, a.threads, a.batch, a.priority);
      o.progress = [&bar](double f) { bar.Update(f); };
      const analysis::RunResult r = analysis::RunEpisodes(m, team, o);
      bar.Finish();
      reports::EvalRow row;
      row.scenario = m.spec.name;
      row.light = m.spec.objects.light;
      row.medium = m.spec.objects.medium;
      row.heavy = m.spec.objects.heavy;
      row.robots = m.num_robots;
      row.team = team;
      row.metrics = analysis::ComputeMetrics(r.outcomes);
      row.wall_seconds = r.wall_seconds;
      rows.push_back(row);
    }
  }
  std::cout << reports::FormatTable3Text(rows);
  reports::EvalMeta meta{a.command, a.seed, a.episodes, NowUtc()};
  const auto paths = reports::WriteEvalReport(a.out, rows, meta);
  std::cout << "\nreport: " << paths[0] << "\n";
  for (std::size_t i = 1; i < paths.size(); ++i) std::cout << "        " << paths[i] << "\n";
  return 0;
}

}  // namespace

void AddEvalCommand(CLI::App& app, const std::string& command_line, int* exit_code) {
  auto args = std::make_shared<EvalArgs>();
  CLI::App* cmd = app.add_subcommand(
      "eval", "Evaluate teams on scenarios: COR and TOCR with 95% intervals (paper Table III)");
  cmd->add_option("-s,--scenario", args->scenarios,
                  "Scenario names or YAML files (repeatable; default: the paper's four "
                  "evaluation scenarios)");
  cmd->add_option("-t,--team", args->teams, "Teams to evaluate (repeatable)")
      ->capture_default_str();
  cmd->add_option("-n,--episodes", args->episodes, "Episodes per scenario and team")
      ->check(CLI::Range(1, 1000000))
      ->capture_default_str();
  cmd->add_option("--seed", args->seed, "Random seed (same seed, same episodes)")
      ->capture_default_str();
  cmd->add_option("-j,--threads", args->threads, "Simulator threads")
      ->check(CLI::Range(1, 256))
      ->capture_default_str();
  cmd->add_option("--batch", args->batch, "Environments stepped together")
      ->check(CLI::Range(1, 65536))
      ->capture_default_str();
  cmd->add_option("-o,--out", args->out, "Directory for report.html, report.md, results.json")
      ->capture_default_str();
  AddPriorityOptions(cmd, args->priority);
  cmd->add_flag("-q,--quiet", args->quiet, "No progress bar");
  cmd->callback([args, exit_code, &command_line]() {
    args->command = command_line;
    *exit_code = RunEval(*args);
  });
}

}  // namespace apps
