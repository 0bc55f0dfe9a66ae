// `tihdp rollout`: run episodes of a team on a scenario and write every step to a rollout
// file (analysis/trace/format.md).

#include <cstdio>
#include <iostream>
#include <memory>

#include "analysis/run/runner.h"
#include "apps/commands.h"
#include "apps/interrupt.h"
#include "apps/progress.h"
#include "model/builtin_scenarios.h"
#include "model/error.h"
#include "reports/output.h"
#include "analysis/trace/observers.h"

namespace apps {
namespace {

constexpr const char* kPrefix = "tihdp rollout: ";

struct RolloutArgs {
  std::string scenario = "train";
  std::string team = "greedy";
  bool team_given = false;
  std::vector<std::string> policies;
  int episodes = 1;
  std::uint64_t seed = 1;
  int threads = 1;
  std::string out;
  bool quiet = false;
  TeamArgs team_args;
};

int RunRollout(const RolloutArgs& a) {
  model::Model m;
  try {
    m = model::Compile(model::LoadScenario(a.scenario));
  } catch (const model::SpecError& e) {
    std::fprintf(stderr, "%s%s\n", kPrefix, e.what());
    return 2;
  }
  // The team: -t, or the learned team of --policy (one: a rollout file records one team).
  if (a.policies.size() > 1 || (a.team_given && !a.policies.empty())) {
    std::fprintf(stderr, "%sa rollout records one team: give -t TEAM or one --policy FILE\n",
                 kPrefix);
    return 2;
  }
  std::optional<policy::TeamSpec> spec;
  std::string name = a.team;  // for the default file name and the progress bar
  if (a.policies.empty()) {
    spec = MakeTeamSpec(a.team_args, a.team, a.seed, kPrefix);
    if (!spec) return 2;
  } else {
    const std::optional<PolicyTeam> t = MakePolicyTeam(a.team_args, a.policies[0], a.seed, kPrefix);
    if (!t) return 2;
    const std::optional<std::string> why = PolicyApplicability(*t, m, kPrefix);
    if (!why) return 2;
    if (!why->empty()) {
      std::fprintf(stderr, "%spolicy file '%s': not applicable: %s\n", kPrefix,
                   a.policies[0].c_str(), why->c_str());
      return 2;
    }
    spec = t->spec;
    name = "learned-" + std::string(policy::ToString(t->info.config.method));
  }
  const std::string path = a.out.empty() ? "out/rollouts/" + m.spec.name + "-" + name +
                                               "-seed" + std::to_string(a.seed) + ".jsonl"
                                         : a.out;
  if (const std::string why = reports::CheckWritable(path); !why.empty()) {
    std::fprintf(stderr, "%s--out: %s\n", kPrefix, why.c_str());
    return 2;
  }
  // The file is streamed to a hidden temporary and renamed at the end: an interrupted or
  // failed run leaves nothing under either name (the temporary is removed on the way out).
  const InterruptGuard interrupt;
  try {
    reports::StreamedFile file(path);
    analysis::trace::TraceWriter writer(file.stream());
    Progress bar("rollout " + m.spec.name + " / " + name, !a.quiet);
    analysis::RunOptions o =
        MakeRunOptions(a.episodes, a.seed, a.threads, analysis::RunOptions{}.max_batch);
    o.observer = &writer;
    o.progress = [&bar, &interrupt](double f) {
      interrupt.ThrowIfInterrupted();
      bar.Update(f);
    };
    const analysis::RunResult r = analysis::RunEpisodes(m, *spec, o);
    bar.Finish();
    file.Commit();
    const analysis::TransportMetrics metrics = analysis::ComputeMetrics(r.outcomes);
    std::printf("%d episode(s) of %s on %s: COR %.3f, TOCR %.3f, layout fallbacks %lld",
                metrics.episodes, policy::Describe(*spec).c_str(), m.spec.name.c_str(),
                metrics.cor.value, metrics.tocr.value, r.layout_fallbacks);
    if (r.shield) {
      std::printf(", shield interventions %.2f %% of robot-steps (%lld fallback)",
                  100.0 * r.shield->rate(), r.shield->fallback);
    }
    std::printf("\n");
  } catch (const Interrupted& e) {
    std::fprintf(stderr, "\n%s%s: stopped, no rollout written (%s not created)\n", kPrefix,
                 e.what(), path.c_str());
    return 128 + e.signal();
  } catch (const std::runtime_error& e) {
    std::fprintf(stderr, "%s%s\n", kPrefix, e.what());
    return 1;
  }
  std::printf("rollout: %s\n", path.c_str());
  return 0;
}

}  // namespace

void AddRolloutCommand(CLI::App& app, const std::string&, int* exit_code) {
  auto args = std::make_shared<RolloutArgs>();
  CLI::App* cmd = app.add_subcommand(
      "rollout", "Run episodes of a team on a scenario and record every step to a JSONL file");
  cmd->add_option("-s,--scenario", args->scenario, "Scenario name or YAML file")
      ->delimiter(',')  // "-s a,b" is two scenarios, as "-s a -s b" (at most 1)
      ->capture_default_str();
  CLI::Option* team =
      cmd->add_option("-t,--team", args->team, "Team policy")->delimiter(',')->capture_default_str();
  AddPolicyOption(cmd, args->policies,
                  "Record the learned team of this trained policy file instead of -t (the "
                  "header records team 'learned' and the file)");
  cmd->add_option("-n,--episodes", args->episodes, "Episodes to record")
      ->transform(DecimalInRange(1, 100000))
      ->capture_default_str();
  AddSeedOption(cmd, args->seed, "Random seed (episode k starts from (seed, k))");
  cmd->add_option("-j,--threads", args->threads, "Simulator threads")
      ->transform(DecimalInRange(1, 256))
      ->capture_default_str();
  cmd->add_option("-o,--out", args->out,
                  "Output file (default out/rollouts/<scenario>-<team>-seed<seed>.jsonl; "
                  "<team> is learned-<method> for --policy)");
  AddTeamOptions(cmd, args->team_args);
  cmd->add_flag("-q,--quiet", args->quiet, "No progress bar");
  cmd->callback([args, exit_code, team]() {
    args->team_given = team->count() > 0;
    *exit_code = RunRollout(*args);
  });
}

}  // namespace apps
