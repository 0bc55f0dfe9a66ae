// `tihdp falsify`: searches a scenario's spawn region for the start that violates a safety
// specification (analysis/falsification): NLopt's global method then local refinement, and
// uniform random search with the same budget beside it. Writes the worst case as a scenario
// with an explicit initial configuration that replays exactly, a summary and JSON.
// Exit codes: 0 no violation found, 1 a violation found (or a run that stopped), 2 bad input.

#include <filesystem>
#include <iostream>
#include <memory>

#include "analysis/falsification/falsifier.h"
#include "analysis/specifications/spec_file.h"
#include "apps/audit_inputs.h"
#include "model/spec_yaml.h"
#include "reports/falsification_report.h"
#include "reports/output.h"

namespace apps {
namespace {

constexpr const char* kPrefix = "tihdp falsify: ";

struct FalsifyArgs {
  AuditInputArgs in;           ///< teams, policies, scenarios, seed, team flags, threads, quiet
  std::string specs = "default";
  std::string spec = "robot_clearance";
  int budget = 200;
  std::string global = analysis::falsification::SearchOptions{}.global_algorithm;
  std::string local = analysis::falsification::SearchOptions{}.local_algorithm;
  double global_fraction = analysis::falsification::SearchOptions{}.global_fraction;
  int population = 0;
  double local_step = analysis::falsification::SearchOptions{}.local_step;
  double mass_perturbation = 0;
  std::string method = "both";
  bool stop_at_violation = false;
  std::string out;             ///< Worst-case scenario file; default out/falsify/NAME.yaml.
  std::string json = "out/falsify/falsification.json";
  std::string command;
};

/// `s` as one shell word (single-quoted when it holds anything but safe characters).
std::string ShellWord(const std::string& s) {
  const bool safe = !s.empty() && s.find_first_not_of(
      "abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_-./=:,+") == std::string::npos;
  if (safe) return s;
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

std::string Slug(std::string s) {
  for (char& c : s) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                    c == '-' || c == '_' || c == '.';
    if (!ok) c = '_';
  }
  return s;
}

/// The `tihdp audit specs` line that reruns the worst case (same team flags, seed, specs).
std::string ReplayCommand(const FalsifyArgs& a, const analysis::falsification::FalsificationReport& r) {
  std::string cmd = "tihdp audit specs";
  if (!a.in.policies.empty()) {
    cmd += " --policy " + ShellWord(a.in.policies[0]);
  } else {
    cmd += " -t " + (a.in.teams.empty() ? std::string("greedy") : a.in.teams[0]);
  }
  const TeamArgs& t = a.in.team_args;
  if (t.variant != TeamArgs{}.variant) cmd += " --variant " + t.variant;
  if (t.no_com) cmd += " --no-com";
  if (t.shield) cmd += " --shield";  // the replay runs the team the search attacked
  if (t.k_phi_option != nullptr && t.k_phi_option->count() > 0) {
    cmd += " --k-phi " + t.k_phi_option->as<std::string>();
  }
  return cmd + " -s " + ShellWord(a.out) + " -n 1 --seed " + std::to_string(r.seed) + " --specs " +
         ShellWord(a.specs);
}

int RunFalsify(FalsifyArgs& a) {
  namespace fal = analysis::falsification;
  if (a.in.teams.size() + a.in.policies.size() > 1 || a.in.scenarios.size() > 1) {
    std::fprintf(stderr, "%sgive one team (--team or --policy) and one scenario\n", kPrefix);
    return 2;
  }
  const std::optional<AuditInputs> in = ResolveAuditInputs(a.in, {"greedy"}, kPrefix);
  if (!in) return 2;
  analysis::specifications::SpecificationSet specs;
  try {
    specs = analysis::specifications::LoadSpecifications(a.specs);
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "%s%s\n", kPrefix, e.what());
    return 2;
  }
  const model::Model& m = in->models.at(0);
  const auto& [team, label] = in->teams.at(0);
  if (a.out.empty()) {
    a.out = "out/falsify/" + Slug(m.spec.name + "-" + label + "-" + a.spec) + "-worst.yaml";
  }
  for (const std::string* path : {&a.out, &a.json}) {
    if (path->empty()) continue;
    if (const std::string why = reports::CheckWritable(*path); !why.empty()) {
      std::fprintf(stderr, "%s%s: %s\n", kPrefix, path == &a.out ? "--out" : "--json", why.c_str());
      return 2;
    }
  }
  fal::FalsifyOptions o;
  o.spec = a.spec;
  o.search.budget = a.budget;
  o.search.seed = a.in.seed;
  o.search.global_algorithm = a.global;
  o.search.local_algorithm = a.local;
  o.search.global_fraction = a.global_fraction;
  o.search.population = a.population;
  o.search.local_step = a.local_step;
  o.search.stop_at_violation = a.stop_at_violation;
  o.space.mass_perturbation = a.mass_perturbation;
  o.run_optimizer = a.method != "random";
  o.run_random = a.method != "optimizer";
  const analysis::RunOptions run = MakeRunOptions(1, a.in.seed, a.in.threads, a.in.batch);

  const InterruptGuard interrupt;
  Progress bar("falsify " + label + " on " + m.spec.name, !a.in.quiet);
  fal::FalsificationReport rep;
  const std::optional<int> failed = GuardRun(kPrefix, [&] {
    rep = fal::Falsify(m, team, specs, o, run, [&](int done, int total) {
      interrupt.ThrowIfInterrupted();
      bar.Update(static_cast<double>(done) / total);
    });
    bar.Finish();
    rep.spec_source = a.specs;  // what the user gave ("default" or a path): the replay names it
  });
  if (failed) return *failed;
  try {
    reports::WriteFileAtomic(a.out, model::SaveSpecToString(rep.worst_case));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s--out: %s\n", kPrefix, e.what());
    return 2;
  }
  const std::string replay = ReplayCommand(a, rep);
  std::cout << reports::FormatFalsificationSummary(rep, a.out, replay);
  if (!WriteAuditJson(a.json, reports::FalsificationToJson(rep, a.out, replay, {a.command, NowUtc()}),
                      kPrefix)) {
    return 2;
  }
  if (rep.replay_robustness != rep.worst_robustness) {
    std::fprintf(stderr, "%sthe worst case did not replay exactly (%.17g vs %.17g)\n", kPrefix,
                 rep.replay_robustness, rep.worst_robustness);
    return 1;
  }
  return rep.violated() ? 1 : 0;
}

}  // namespace

void AddFalsifyCommand(CLI::App& app, const std::string& command_line, int* exit_code) {
  auto args = std::make_shared<FalsifyArgs>();
  CLI::App* cmd = app.add_subcommand(
      "falsify",
      "Search a scenario's spawn region (ring phases, robot and object offsets, headings, the "
      "classes' placement; optionally class masses) for the start that minimizes a safety "
      "specification's robustness over one episode: an NLopt global method, then local "
      "refinement, and uniform random search with the same budget beside it. The worst case "
      "is written as a scenario with an explicit initial configuration that replays exactly.\n"
      "Examples:\n"
      "  tihdp falsify --team greedy --scenario eval_3L2M1H_4R --spec robot_clearance\n"
      "  tihdp falsify --policy policies/tihdp/policy.pt --scenario eval_2L1M1H_3R --budget 500\n"
      "  tihdp falsify -t greedy --specs my_specs.yaml --spec wall --mass-perturbation 0.2\n"
      "Exit codes: 0 no violation found within the budget, 1 a violation found (or a run that "
      "stopped), 2 bad input.");
  cmd->add_option("-t,--team", args->in.teams, "The team (default greedy unless --policy)")
      ->allow_extra_args(false)
      ->delimiter(',');
  AddPolicyOption(cmd, args->in.policies, "A trained policy file instead of --team");
  cmd->add_option("-s,--scenario", args->in.scenarios,
                  "Scenario (name or YAML file; default eval_2L1M1H_3R)")
      ->allow_extra_args(false)
      ->delimiter(',');
  cmd->add_option("--specs", args->specs, "Specification file, or 'default'")->capture_default_str();
  cmd->add_option("--spec", args->spec, "The specification to falsify (its name in --specs)")
      ->capture_default_str();
  cmd->add_option("--budget", args->budget, "Rollouts per search method")
      ->transform(DecimalInRange(1, 1000000))
      ->capture_default_str();
  AddSeedOption(cmd, args->in.seed, "Seed of the searches and of every rollout");
  cmd->add_option("--global", args->global,
                  "NLopt global method (GN_CRS2_LM, GN_ISRES, GN_DIRECT_L, GN_ESCH, ...)")
      ->capture_default_str();
  cmd->add_option("--local", args->local, "NLopt local method (LN_BOBYQA, LN_COBYLA, LN_SBPLX, ...)")
      ->capture_default_str();
  cmd->add_option("--global-fraction", args->global_fraction,
                  "Share of the budget for the first global phase, in (0, 1]")
      ->check(CLI::Range(1e-9, 1.0))
      ->capture_default_str();
  cmd->add_option("--population", args->population,
                  "Population of the global method (0: max(2 (n + 1), 16) for n dimensions)")
      ->transform(DecimalInRange(0, 100000))
      ->capture_default_str();
  cmd->add_option("--local-step", args->local_step,
                  "Initial step of the local method, as a share of each dimension's range")
      ->check(CLI::Range(1e-9, 0.5))
      ->capture_default_str();
  cmd->add_option("--mass-perturbation", args->mass_perturbation,
                  "Also search class masses scaled within [1 - f, 1 + f], f in [0, 0.9]")
      ->check(CLI::Range(0.0, 0.9))
      ->capture_default_str();
  cmd->add_option("--method", args->method,
                  "Searches to run: both (the optimizer, then uniform random search with the same "
                  "budget as the yardstick), optimizer, or random")
      ->check(CLI::IsMember({"both", "optimizer", "random"}))
      ->capture_default_str();
  cmd->add_flag("--stop-at-violation", args->stop_at_violation,
                "Stop each search at its first violation");
  cmd->add_option("--out", args->out,
                  "Write the worst case here (default out/falsify/SCENARIO-TEAM-SPEC-worst.yaml)");
  cmd->add_option("--json", args->json, "Write the results as JSON here ('' to skip)")
      ->capture_default_str();
  AddTeamOptions(cmd, args->in.team_args);
  cmd->add_option("-j,--threads", args->in.threads, "Simulator threads")
      ->transform(DecimalInRange(1, 256))
      ->capture_default_str();
  cmd->add_flag("-q,--quiet", args->in.quiet, "No progress bar");
  cmd->callback([args, exit_code, &command_line]() {
    args->command = command_line;
    *exit_code = RunFalsify(*args);
  });
}

}  // namespace apps
