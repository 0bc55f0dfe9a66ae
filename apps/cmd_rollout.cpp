// `tihdp rollout`: run episodes of a team on a scenario and write every step to a rollout
// file (sim/rollout_format.md).

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>

#include "analysis/run/runner.h"
#include "apps/commands.h"
#include "apps/progress.h"
#include "model/builtin_scenarios.h"
#include "model/error.h"
#include "sim/record.h"

namespace apps {
namespace {

struct RolloutArgs {
  std::string scenario = "train";
  std::string team = "greedy";
  int episodes = 1;
  std::uint64_t seed = 1;
  int threads = 1;
  std::string out;
  bool quiet = false;
  PriorityArgs priority;
};

int RunRollout(const RolloutArgs& a) {
  model::Model m;
  try {
    m = model::Compile(model::LoadScenario(a.scenario));
  } catch (const model::SpecError& e) {
    std::fprintf(stderr, "tihdp rollout: %s\n", e.what());
    return 2;
  }
  try {
    (void)policy::MakeTeam(a.team, m, 1);
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "tihdp rollout: --team: %s\n", e.what());
    return 2;
  }
  const std::string path = a.out.empty() ? "out/rollouts/" + m.spec.name + "-" + a.team +
                                               "-seed" + std::to_string(a.seed) + ".jsonl"
                                         : a.out;
  const std::filesystem::path parent = std::filesystem::path(path).parent_path();
  std::error_code ec;
  if (!parent.empty()) std::filesystem::create_directories(parent, ec);
  if (ec) {
    std::fprintf(stderr, "tihdp rollout: %s: cannot create directory: %s\n",
                 parent.c_str(), ec.message().c_str());
    return 2;
  }
  // Stream into a temporary file and rename at the end: an interrupted run never leaves a
  // file that looks complete under the final name.
  const std::string tmp = path + ".tmp";
  {
    std::ofstream file(tmp, std::ios::binary | std::ios::trunc);
    if (!file) {
      std::fprintf(stderr, "tihdp rollout: %s: cannot open for writing\n", tmp.c_str());
      return 2;
    }
    sim::RolloutHeader header = sim::MakeRolloutHeader(m);
    header.team = a.team;
    header.seed = a.seed;
    if (a.team == "prioritized") header.priority_variant = a.priority.variant;
    sim::RolloutWriter writer(file, header);
    Progress bar("rollout " + m.spec.name + " / " + a.team, !a.quiet);
    analysis::RunOptions o = MakeRunOptions(a.episodes, a.seed, a.threads,
                                            analysis::RunOptions{}.max_batch, a.priority);
    o.writer = &writer;
    o.progress = [&bar](double f) { bar.Update(f); };
    const analysis::RunResult r = analysis::RunEpisodes(m, a.team, o);
    bar.Finish();
    writer.Flush();
    const analysis::TransportMetrics metrics = analysis::ComputeMetrics(r.outcomes);
    std::printf("%d episode(s) of %s on %s: COR %.3f, TOCR %.3f\n", metrics.episodes,
                a.team.c_str(), m.spec.name.c_str(), metrics.cor.value, metrics.tocr.value);
  }
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::fprintf(stderr, "tihdp rollout: %s: cannot rename: %s\n", path.c_str(),
                 ec.message().c_str());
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
      ->capture_default_str();
  cmd->add_option("-t,--team", args->team, "Team policy")->capture_default_str();
  cmd->add_option("-n,--episodes", args->episodes, "Episodes to record")
      ->check(CLI::Range(1, 100000))
      ->capture_default_str();
  cmd->add_option("--seed", args->seed, "Random seed")->capture_default_str();
  cmd->add_option("-j,--threads", args->threads, "Simulator threads")
      ->check(CLI::Range(1, 256))
      ->capture_default_str();
  cmd->add_option("-o,--out", args->out,
                  "Output file (default out/rollouts/<scenario>-<team>-seed<seed>.jsonl)");
  AddPriorityOptions(cmd, args->priority);
  cmd->add_flag("-q,--quiet", args->quiet, "No progress bar");
  cmd->callback([args, exit_code]() { *exit_code = RunRollout(*args); });
}

}  // namespace apps
