// `tihdp eval`: COR and TOCR of teams on scenarios, printed as the paper's Table III and
// written as a report (HTML, Markdown, JSON).

#include <cstdio>
#include <iostream>
#include <memory>

#include "analysis/run/runner.h"
#include "apps/commands.h"
#include "apps/interrupt.h"
#include "apps/progress.h"
#include "model/builtin_scenarios.h"
#include "model/error.h"
#include "reports/eval_report.h"
#include "reports/output.h"
#include "sim/rollout_producer.h"

namespace apps {
namespace {

constexpr const char* kPrefix = "tihdp eval: ";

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
  TeamArgs team_args;
  std::string command;
};

int RunEval(const EvalArgs& a) {
  // Every input and the output location are checked before the first episode: a typo or an
  // unwritable --out must not cost a whole run.
  std::vector<model::Model> models;
  try {
    for (const std::string& s : a.scenarios) models.push_back(model::Compile(model::LoadScenario(s)));
  } catch (const model::SpecError& e) {
    std::fprintf(stderr, "%s%s\n", kPrefix, e.what());
    return 2;
  }
  std::vector<policy::TeamSpec> specs;
  for (const std::string& t : a.teams) {
    std::optional<policy::TeamSpec> spec = MakeTeamSpec(a.team_args, t, a.seed, kPrefix);
    if (!spec) return 2;
    specs.push_back(std::move(*spec));
  }
  if (const std::string why = reports::CheckWritableDirectory(a.out); !why.empty()) {
    std::fprintf(stderr, "%s--out: %s\n", kPrefix, why.c_str());
    return 2;
  }
  const InterruptGuard interrupt;
  std::vector<reports::EvalRow> rows;
  try {
    for (const model::Model& m : models) {
      for (const policy::TeamSpec& spec : specs) {
        Progress bar(m.spec.name + " / " + spec.name, !a.quiet);
        analysis::RunOptions o = MakeRunOptions(a.episodes, a.seed, a.threads, a.batch);
        o.progress = [&bar, &interrupt](double f) {
          interrupt.ThrowIfInterrupted();
          bar.Update(f);
        };
        const analysis::RunResult r = analysis::RunEpisodes(m, spec, o);
        bar.Finish();
        reports::EvalRow row;
        row.scenario = m.spec.name;
        row.light = m.spec.objects.light;
        row.medium = m.spec.objects.medium;
        row.heavy = m.spec.objects.heavy;
        row.robots = m.num_robots;
        row.team = spec.name;
        row.team_description = policy::Describe(spec);
        row.metrics = analysis::ComputeMetrics(r.outcomes);
        row.wall_seconds = r.wall_seconds;
        row.layout_fallbacks = r.layout_fallbacks;
        rows.push_back(row);
      }
    }
  } catch (const Interrupted& e) {
    std::fprintf(stderr, "\n%s%s: stopped, no report written\n", kPrefix, e.what());
    return 128 + e.signal();
  }
  std::cout << reports::FormatTable3Text(rows);
  long long fallbacks = 0;
  for (const reports::EvalRow& r : rows) fallbacks += r.layout_fallbacks;
  std::cout << "\nlayout fallbacks: " << fallbacks << " of "
            << static_cast<long long>(rows.size()) * a.episodes
            << " episodes started from the reference layout\n";
  for (const reports::EvalRow& r : rows) {
    if (r.layout_fallbacks > 0) {
      std::cout << "  " << r.scenario << " / " << r.team << ": " << r.layout_fallbacks << "\n";
    }
  }
  reports::EvalMeta meta{a.command, a.seed, a.episodes, NowUtc(), sim::ThisProducer()};
  std::vector<std::string> paths;
  try {
    paths = reports::WriteEvalReport(a.out, rows, meta);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%scannot write the report (no file of it written): %s\n", kPrefix,
                 e.what());
    return 1;
  }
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
      ->transform(DecimalInRange(1, 1000000))
      ->capture_default_str();
  AddSeedOption(cmd, args->seed,
                "Random seed: episode k starts from (seed, k), whatever the batch and threads");
  cmd->add_option("-j,--threads", args->threads, "Simulator threads")
      ->transform(DecimalInRange(1, 256))
      ->capture_default_str();
  cmd->add_option("--batch", args->batch, "Environments stepped together")
      ->transform(DecimalInRange(1, 65536))
      ->capture_default_str();
  cmd->add_option("-o,--out", args->out, "Directory for report.html, report.md, results.json")
      ->capture_default_str();
  AddTeamOptions(cmd, args->team_args);
  cmd->add_flag("-q,--quiet", args->quiet, "No progress bar");
  cmd->callback([args, exit_code, &command_line]() {
    args->command = command_line;
    *exit_code = RunEval(*args);
  });
}

}  // namespace apps
