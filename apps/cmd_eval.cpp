// `tihdp eval`: COR and TOCR of teams on scenarios, printed as the paper's Table III and
// written as a report (HTML, Markdown, JSON).

#include <cstdio>
#include <iostream>
#include <memory>

#include "analysis/optimality/teams.h"
#include "analysis/run/runner.h"
#include "apps/commands.h"
#include "apps/interrupt.h"
#include "apps/progress.h"
#include "model/builtin_scenarios.h"
#include "model/error.h"
#include "reports/eval_report.h"
#include "reports/output.h"
#include "sim/provenance.h"

namespace apps {
namespace {

constexpr const char* kPrefix = "tihdp eval: ";

struct EvalArgs {
  std::vector<std::string> scenarios = {"eval_2L1M1H_3R", "eval_3L1M1H_3R", "eval_3L2M1H_3R",
                                        "eval_3L2M1H_4R"};
  std::vector<std::string> teams = {"greedy", "prioritized", "random", "oracle"};
  bool teams_given = false;  // -t given: else the default teams run only without --policy
  std::vector<std::string> policies;
  int episodes = 128;
  std::uint64_t seed = 1;
  int threads = DefaultThreads();
  int batch = 256;
  std::string out = "out/eval";
  bool quiet = false;
  TeamArgs team_args;
  std::string command;
};

// A column of the table: a team, and for a learned one its label, method and, per scenario,
// why it cannot run there ("" if it can).
struct Column {
  policy::TeamSpec spec;
  std::string label;
  std::string method;
  std::vector<std::string> not_applicable;
};

int RunEval(const EvalArgs& a) {
  // Every input and the output location are checked before the first episode: a typo or an
  // unwritable --out must not cost a whole run.
  std::vector<model::Model> models;
  try {
    for (const std::string& s : a.scenarios)
      models.push_back(model::Compile(model::LoadScenario(s)));
  } catch (const model::SpecError& e) {
    std::fprintf(stderr, "%s%s\n", kPrefix, e.what());
    return 2;
  }
  // The columns: the -t teams, then one per --policy file.
  std::vector<Column> columns;
  if (a.teams_given || a.policies.empty()) {
    for (const std::string& t : a.teams) {
      std::optional<policy::TeamSpec> spec = MakeTeamSpec(a.team_args, t, a.seed, kPrefix);
      if (!spec) return 2;
      Column c{*spec, "", "", {}};
      // A team that cannot run on a scenario (the oracle beyond its plan's robots) is a "–"
      // cell with its reason, known before any episode.
      for (const model::Model& m : models) {
        c.not_applicable.push_back(analysis::optimality::NotApplicable(t, m));
      }
      columns.push_back(std::move(c));
    }
  }
  for (const std::string& file : a.policies) {
    for (const Column& c : columns) {
      if (c.spec.policy_file == file) {
        std::fprintf(stderr, "%s--policy '%s' given twice\n", kPrefix, file.c_str());
        return 2;
      }
    }
    std::optional<PolicyTeam> team = MakePolicyTeam(a.team_args, file, a.seed, kPrefix);
    if (!team) return 2;
    Column c{team->spec, team->label, std::string(policy::ToString(team->info.config.method)), {}};
    for (const model::Model& m : models) {
      std::optional<std::string> why = PolicyApplicability(*team, m, kPrefix);
      if (!why) return 2;
      c.not_applicable.push_back(std::move(*why));
    }
    columns.push_back(std::move(c));
  }
  if (const std::string why = reports::CheckWritableDirectory(a.out); !why.empty()) {
    std::fprintf(stderr, "%s--out: %s\n", kPrefix, why.c_str());
    return 2;
  }
  const InterruptGuard interrupt;
  std::vector<reports::EvalRow> rows;
  try {
    for (std::size_t mi = 0; mi < models.size(); ++mi) {
      const model::Model& m = models[mi];
      for (const Column& c : columns) {
        reports::EvalRow row = reports::EvalRowFor(m, c.spec, c.label, c.method);
        if (!c.not_applicable.empty() && !c.not_applicable[mi].empty()) {
          row.not_applicable = c.not_applicable[mi];  // a "–" cell: nothing runs
          rows.push_back(row);
          continue;
        }
        Progress bar(m.spec.name + " / " + row.Column(), !a.quiet);
        analysis::RunOptions o = MakeRunOptions(a.episodes, a.seed, a.threads, a.batch);
        o.progress = [&bar, &interrupt](double f) {
          interrupt.ThrowIfInterrupted();
          bar.Update(f);
        };
        const analysis::RunResult r = analysis::RunEpisodes(m, c.spec, o);
        bar.Finish();
        row.metrics = analysis::ComputeMetrics(r.outcomes);
        row.wall_seconds = r.wall_seconds;
        row.layout_fallbacks = r.layout_fallbacks;
        row.shield = r.shield;
        rows.push_back(row);
      }
    }
  } catch (const Interrupted& e) {
    std::fprintf(stderr, "\n%s%s: stopped, no report written\n", kPrefix, e.what());
    return 128 + e.signal();
  }
  std::cout << reports::FormatTable3Text(rows);
  long long fallbacks = 0, run = 0;
  for (const reports::EvalRow& r : rows) {
    fallbacks += r.layout_fallbacks;
    run += r.not_applicable.empty();
  }
  std::cout << "\nlayout fallbacks: " << fallbacks << " of " << run * a.episodes
            << " episodes started from the reference layout\n";
  for (const reports::EvalRow& r : rows) {
    if (r.layout_fallbacks > 0) {
      std::cout << "  " << r.scenario << " / " << r.Column() << ": " << r.layout_fallbacks << "\n";
    }
  }
  reports::EvalMeta meta{a.command, a.seed, a.episodes, NowUtc(), sim::ThisBuild()};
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
                  "Scenario names or YAML files (repeatable or a comma list; default: the "
                  "paper's four evaluation scenarios)")
      ->allow_extra_args(false)
      ->delimiter(',');
  CLI::Option* team = cmd->add_option("-t,--team", args->teams,
                                      "Teams to evaluate (repeatable or a comma list; the "
                                      "default runs only when no --policy is given)")
                          ->delimiter(',')
                          ->capture_default_str();
  AddPolicyOption(cmd, args->policies,
                  "Trained policy file to evaluate beside the -t teams (repeatable or a comma "
                  "list); its column is labelled 'METHOD (FILE)', e.g. 'tihdp (runs/a/policy.pt)'"
                  ", 'tihdp --no-com (...)' under --no-com. A cell where the policy cannot run "
                  "(two-layered global on another N or M) shows \u2013 and the reason is listed "
                  "under the table");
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
  cmd->callback([args, exit_code, &command_line, team]() {
    args->command = command_line;
    args->teams_given = team->count() > 0;
    *exit_code = RunEval(*args);
  });
}

}  // namespace apps
