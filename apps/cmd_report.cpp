// `tihdp report`: the whole audit of one team in one report a person reads, and an exit code a
// deployment gate reads. This file parses the flags, checks every input before any episode, and
// runs the pipeline (reports/report_pipeline.h: every team on every scenario feeding every
// analysis at once, the proofs, one falsification of the candidate); then it writes report.html
// (self-contained), report.md and report.json (reports/html/SCHEMA.md) all or nothing and
// prints the verdict per gate (analysis/gates/gates.h).
// Exit codes: 0 every gate passed, 1 a gate failed (or a run stopped), 2 bad input.

#include <algorithm>
#include <filesystem>
#include <iostream>
#include <memory>

#include "analysis/optimality/teams.h"
#include "analysis/proofs/priority_proofs.h"
#include "analysis/specifications/spec_file.h"
#include "apps/audit_inputs.h"
#include "model/builtin_scenarios.h"
#include "model/spec_yaml.h"
#include "reports/output.h"
#include "reports/report_document.h"
#include "reports/report_html.h"
#include "reports/report_pipeline.h"
#include "sim/provenance.h"

namespace apps {
namespace {

constexpr const char* kPrefix = "tihdp report: ";
constexpr const char* kShippedPolicy = "policies/tihdp/policy.pt";

struct ReportArgs {
  std::string policy;                 ///< Candidate policy file ("" with --team).
  std::string team;                   ///< Candidate scripted team.
  std::vector<std::string> baselines = {"greedy", "prioritized", "oracle"};
  std::vector<std::string> scenarios = {"eval_2L1M1H_3R", "eval_3L1M1H_3R", "eval_3L2M1H_3R",
                                        "eval_3L2M1H_4R"};
  int episodes = 128;
  std::uint64_t seed = 1;
  TeamArgs team_args;
  std::string specs = "default";
  std::string falsify_spec = "robot_clearance";
  int falsify_budget = 100;
  int proof_objects = analysis::ProofOptions{}.max_objects;
  int proof_robots = analysis::ProofOptions{}.max_robots;
  std::vector<std::string> training_logs;  ///< Default: policies/**/log.csv.
  std::string out = "out/report";
  std::string web_dir = reports::DefaultWebDir();
  int threads = 1;
  int batch = 256;
  bool quiet = false;
  std::string command;
  /// The performance gate's requirement (analysis::gates::PerformanceRequirement).
  bool no_baseline_requirement = false;
  std::optional<double> min_cor, min_tocr;
};

struct Team {
  policy::TeamSpec spec;
  std::string label;
  std::string method;
  bool candidate = false;
  std::optional<PolicyTeam> policy;
};

/// Training logs shipped under policies/ (run name = folder).
std::vector<std::string> DefaultTrainingLogs() {
  std::vector<std::string> logs;
  std::error_code ec;
  if (!std::filesystem::is_directory("policies", ec)) return logs;
  for (const auto& e : std::filesystem::recursive_directory_iterator("policies", ec)) {
    if (e.path().filename() == "log.csv") logs.push_back(e.path().string());
  }
  std::sort(logs.begin(), logs.end());
  return logs;
}

int RunReport(ReportArgs& a) {
  if (!a.policy.empty() && !a.team.empty()) {
    std::fprintf(stderr, "%sgive the audited team as --policy or --team, not both\n", kPrefix);
    return 2;
  }
  std::error_code ec;
  if (a.policy.empty() && a.team.empty()) {
    if (std::filesystem::is_regular_file(kShippedPolicy, ec)) {
      a.policy = kShippedPolicy;
    } else {
      a.team = "prioritized";
    }
  }
  std::vector<model::Model> models;
  try {
    for (const std::string& s : a.scenarios) models.push_back(model::Compile(model::LoadScenario(s)));
  } catch (const model::SpecError& e) {
    std::fprintf(stderr, "%s%s\n", kPrefix, e.what());
    return 2;
  }
  if (models.empty()) {
    std::fprintf(stderr, "%sgive at least one scenario\n", kPrefix);
    return 2;
  }
  // --baselines '' (the help's "for none") arrives as one empty name.
  std::erase_if(a.baselines, [](const std::string& b) { return b.empty(); });
  std::vector<Team> teams;
  for (const std::string& b : a.baselines) {
    std::optional<policy::TeamSpec> spec = MakeTeamSpec(a.team_args, b, a.seed, kPrefix);
    if (!spec) return 2;
    teams.push_back({*spec, b, "", false, std::nullopt});
  }
  if (!a.policy.empty()) {
    std::optional<PolicyTeam> p = MakePolicyTeam(a.team_args, a.policy, a.seed, kPrefix);
    if (!p) return 2;
    teams.push_back({p->spec, p->label, std::string(policy::ToString(p->info.config.method)), true, p});
  } else {
    std::optional<policy::TeamSpec> spec = MakeTeamSpec(a.team_args, a.team, a.seed, kPrefix);
    if (!spec) return 2;
    // A baseline of the same name is the candidate itself: one column.
    std::erase_if(teams, [&](const Team& t) { return t.label == a.team; });
    teams.push_back({*spec, a.team, "", true, std::nullopt});
  }
  const Team& candidate = teams.back();
  // A candidate policy that cannot run on a scenario is bad input before any episode (exit 2),
  // as in check, audit and falsify: an audit of a team that did not run proves nothing.
  if (candidate.policy) {
    for (const model::Model& m : models) {
      const std::optional<std::string> why = PolicyApplicability(*candidate.policy, m, kPrefix);
      if (!why) return 2;
      if (!why->empty()) {
        std::fprintf(stderr, "%spolicy file '%s' cannot run on scenario %s: %s\n", kPrefix,
                     candidate.spec.policy_file.c_str(), m.spec.name.c_str(), why->c_str());
        return 2;
      }
    }
  }
  analysis::specifications::SpecificationSet specs;
  try {
    specs = analysis::specifications::LoadSpecifications(a.specs);
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "%s%s\n", kPrefix, e.what());
    return 2;
  }
  if (a.falsify_budget > 0 &&
      std::none_of(specs.specs.begin(), specs.specs.end(),
                   [&](const auto& s) { return s.name == a.falsify_spec; })) {
    std::string names;
    for (const auto& s : specs.specs) names += (names.empty() ? "" : ", ") + s.name;
    std::fprintf(stderr, "%s--falsify-spec: no specification '%s' in %s (it has: %s)\n", kPrefix,
                 a.falsify_spec.c_str(), specs.source.c_str(), names.c_str());
    return 2;
  }
  if (a.falsify_budget > 0 && models[0].spec.initial) {
    std::fprintf(stderr,
                 "%s--falsify-budget: the first scenario, %s, has an explicit initial "
                 "configuration and no spawn region to search (put another scenario first, or "
                 "give --falsify-budget 0)\n",
                 kPrefix, models[0].spec.name.c_str());
    return 2;
  }
  if (const std::string why = reports::CheckWebDir(a.web_dir); !why.empty()) {
    std::fprintf(stderr, "%s%s\n", kPrefix, why.c_str());
    return 2;
  }
  if (const std::string why = reports::CheckWritableDirectory(a.out); !why.empty()) {
    std::fprintf(stderr, "%s--out: %s\n", kPrefix, why.c_str());
    return 2;
  }
  reports::ReportPlan plan;
  plan.models = std::move(models);
  plan.specs = specs;
  plan.run = MakeRunOptions(a.episodes, a.seed, a.threads, a.batch);
  plan.proofs.max_objects = a.proof_objects;
  plan.proofs.max_robots = a.proof_robots;
  plan.falsify_spec = a.falsify_spec;
  plan.falsify_budget = a.falsify_budget;
  plan.requirement.above_baselines = !a.no_baseline_requirement;
  plan.requirement.min_cor = a.min_cor;
  plan.requirement.min_tocr = a.min_tocr;
  plan.worst_case_file = a.out + "/worst_case.yaml";
  plan.meta = {a.command, NowUtc(), sim::ThisBuild().tool + " (" + sim::ThisBuild().commit + ")",
               a.episodes, a.seed};
  for (const Team& t : teams) {
    plan.teams.push_back({t.spec, t.label, t.method, t.candidate, t.policy.has_value()});
  }
  // Where a baseline cannot run (the oracle beyond its plan's robots): a not-applicable cell,
  // known before any episode. The candidate runs everywhere (checked above).
  for (const model::Model& m : plan.models) {
    std::vector<std::string>& row = plan.not_applicable.emplace_back();
    for (const Team& t : teams) {
      row.push_back(t.policy ? std::string() : analysis::optimality::NotApplicable(t.spec.name, m));
    }
  }
  try {
    const std::vector<std::string> logs = a.training_logs.empty() ? DefaultTrainingLogs() : a.training_logs;
    for (const std::string& log : logs) {
      const std::string run = std::filesystem::path(log).parent_path().filename().string();
      plan.curves.push_back(reports::ReadTrainingLog(log, run, run));
    }
  } catch (const std::runtime_error& e) {
    std::fprintf(stderr, "%s%s\n", kPrefix, e.what());
    return 2;
  }

  const InterruptGuard interrupt;
  std::unique_ptr<Progress> bar;
  reports::ReportHooks hooks;
  hooks.begin = [&](const std::string& stage) { bar = std::make_unique<Progress>(stage, !a.quiet); };
  hooks.progress = [&](double f) {
    interrupt.ThrowIfInterrupted();
    if (bar) bar->Update(f);
  };
  hooks.end = [&] {
    if (bar) bar->Finish();
    bar.reset();
  };
  hooks.note = [&](const std::string& note) {
    if (!a.quiet) std::fprintf(stderr, "%s\n", note.c_str());
  };
  reports::ReportInputs in;
  const std::optional<int> failed = GuardRun(kPrefix, [&] { in = reports::RunReportPipeline(plan, hooks); });
  if (failed) return *failed;

  const reports::Verdict verdict = reports::ComputeVerdict(in);
  std::vector<std::string> paths;
  try {
    const std::string json = reports::ReportToJson(in, verdict);
    reports::OutputSet files;
    files.Add(a.out + "/report.html", reports::AssembleReportHtml(json, a.web_dir));
    files.Add(a.out + "/report.md", reports::ReportToMarkdown(in, verdict));
    files.Add(a.out + "/report.json", json);
    for (const reports::ReportFalsification& f : in.falsification) {
      files.Add(f.worst_case_file, model::SaveSpecToString(f.report.worst_case));
    }
    paths = files.Commit();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%scannot write the report (no file of it written): %s\n", kPrefix, e.what());
    return 2;
  }
  std::vector<reports::EvalRow> rows;
  for (const reports::ReportCell& c : in.cells) rows.push_back(c.row);
  std::cout << reports::FormatTable3Text(rows) << "\n";
  for (const reports::Gate& g : verdict.gates) {
    std::cout << "gate " << reports::Pad(g.name, 15) << (g.pass ? "pass  " : "FAIL  ") << g.summary << "\n";
  }
  std::cout << "verdict: " << (verdict.pass ? "PASS" : "FAIL") << " (audited team: " << in.candidate
            << "; exit " << verdict.exit_code() << ")\n";
  std::cout << "report: " << std::filesystem::absolute(paths[0]).string() << "\n";
  for (std::size_t i = 1; i < paths.size(); ++i) std::cout << "        " << paths[i] << "\n";
  return verdict.exit_code();
}

}  // namespace

void AddReportCommand(CLI::App& app, const std::string& command_line, int* exit_code) {
  auto args = std::make_shared<ReportArgs>();
  CLI::App* cmd = app.add_subcommand(
      "report",
      "Audit one team end to end and write a report a person reads in a browser "
      "(report.html, self-contained, opens offline; report.md; report.json): Table III beside "
      "the baselines and the oracle's ceiling, learning curves, trajectories with task "
      "priorities and a replay, optimality gaps, collisions, specification robustness, the "
      "worst case falsification found, runtime monitors and proofs, and a verdict per gate "
      "(invariants, collisions, safety specifications, performance) that the exit code "
      "follows.\n"
      "The audited team is --policy FILE or --team T; default: the shipped policy " +
          std::string(kShippedPolicy) + " if present, else prioritized.\n"
      "Examples:\n"
      "  tihdp report\n"
      "  tihdp report --team oracle -s eval_2L1M1H_3R -n 32 --out out/oracle-report\n"
      "Exit codes: 0 every gate passed, 1 a gate failed or a run stopped, 2 bad input.");
  // One audited team; "a,b" is two, as "--team a --team b" is (both refused: at most 1).
  cmd->add_option("--policy", args->policy, "The audited team: a trained policy file")
      ->delimiter(',');
  cmd->add_option("-t,--team", args->team, "The audited team: a scripted team")->delimiter(',');
  cmd->add_option("--baselines", args->baselines, "Teams run beside it for context ('' for none)")
      ->delimiter(',')
      ->capture_default_str();
  cmd->add_option("-s,--scenario", args->scenarios, "Scenarios (names or YAML files)")
      ->delimiter(',')
      ->capture_default_str();
  cmd->add_option("-n,--episodes", args->episodes, "Episodes per scenario and team")
      ->transform(DecimalInRange(1, 1000000))
      ->capture_default_str();
  AddSeedOption(cmd, args->seed, "Random seed of every run");
  AddTeamOptions(cmd, args->team_args);
  cmd->add_option("--specs", args->specs,
                  "Safety specification file, or 'default' (safety only: robot clearance, impact "
                  "speed, walls, non-target contact)")
      ->capture_default_str();
  cmd->add_flag("--no-baseline-requirement", args->no_baseline_requirement,
                "Performance gate: do not require the audited team's COR interval above the "
                "best scripted baseline's on every scenario (the default requirement); without "
                "--min-cor or --min-tocr the gate then has no requirement, and fails");
  cmd->add_option("--min-cor", args->min_cor,
                  "Performance gate: the lower end of the audited team's COR interval must reach "
                  "this on every scenario")
      ->check(CLI::Range(0.0, 1.0));
  cmd->add_option("--min-tocr", args->min_tocr,
                  "Performance gate: the lower end of its TOCR interval must reach this on every "
                  "scenario")
      ->check(CLI::Range(0.0, 1.0));
  cmd->add_option("--falsify-spec", args->falsify_spec, "Specification the falsifier attacks")
      ->capture_default_str();
  cmd->add_option("--falsify-budget", args->falsify_budget,
                  "Rollouts per falsification method (0: no falsification)")
      ->transform(DecimalInRange(0, 1000000))
      ->capture_default_str();
  cmd->add_option("--proof-max-objects", args->proof_objects, "Proofs for every M in 1..max")
      ->transform(DecimalInRange(1, 12))
      ->capture_default_str();
  cmd->add_option("--proof-max-robots", args->proof_robots, "Proofs for every N in 1..max")
      ->transform(DecimalInRange(1, 8))
      ->capture_default_str();
  cmd->add_option("--training-log", args->training_logs,
                  "Training logs (log.csv) for the learning curves (default: policies/**/log.csv)")
      ->delimiter(',');
  cmd->add_option("--out", args->out, "Folder of the report")->capture_default_str();
  cmd->add_option("--web-dir", args->web_dir,
                  "Folder of the page and its pinned Vega builds (scripts/setup_web.sh)")
      ->capture_default_str();
  cmd->add_option("-j,--threads", args->threads, "Simulator threads")
      ->transform(DecimalInRange(1, 256))
      ->capture_default_str();
  cmd->add_option("--batch", args->batch, "Environments stepped together")
      ->transform(DecimalInRange(1, 65536))
      ->capture_default_str();
  cmd->add_flag("-q,--quiet", args->quiet, "No progress bars");
  cmd->callback([args, exit_code, &command_line]() {
    args->command = command_line;
    *exit_code = RunReport(*args);
  });
}

}  // namespace apps
