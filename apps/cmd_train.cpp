// `tihdp train`: MAPPO training of a learned team (policy/learned/trainer.h) into a run folder
// (policy/learned/run_folder.h), resumable after SIGINT/SIGTERM, a crash or SIGKILL.

#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>

#include "apps/commands.h"
#include "apps/interrupt.h"
#include "apps/train_progress.h"
#include "model/builtin_scenarios.h"
#include "model/error.h"
#include "model/spec_yaml.h"
#include "policy/learned/run_folder.h"
#include "policy/learned/train_config.h"
#include "policy/learned/trainer.h"
#include "reports/output.h"

namespace apps {
namespace {

constexpr const char* kPrefix = "tihdp train: ";
constexpr long long kMaxEnvSteps = policy::kMaxTotalEnvSteps;  // 1e15

struct TrainArgs {
  std::string method = std::string(policy::ToString(policy::TrainConfig{}.method));
  std::string scenario = "train";
  std::string out;
  bool resume = false;
  std::string config_file;
  long long env_steps = policy::TrainConfig{}.total_env_steps;
  int envs = policy::TrainConfig{}.num_envs;
  std::uint64_t seed = policy::TrainConfig{}.seed;
  int threads = policy::TrainConfig{}.sim_threads;
  int torch_threads = policy::TrainConfig{}.torch_threads;
  std::string init_lower;
  std::string init_from;
  int imitate = 0;
  bool shield = false;
  bool quiet = false;
  // Which flags the command line gave: they override the config file, and on --resume they
  // must agree with the run (except --env-steps, which sets a new budget).
  bool given_method = false, given_scenario = false, given_env_steps = false, given_envs = false,
       given_seed = false, given_threads = false, given_torch_threads = false,
       given_init_lower = false, given_imitate = false,
       given_init_from = false, given_shield = false;
};

/// A run ready to train: new or resumed.
struct Session {
  policy::RunFolder folder;
  policy::TrainConfig config;  // As in train_config.json; total_env_steps is the budget.
  std::unique_ptr<policy::Trainer> trainer;
  std::string scenario_name;
  policy::CorEstimate estimate;
  policy::BestCor best;
};

int BadInput(const std::string& message) {
  std::fprintf(stderr, "%s%s\n", kPrefix, message.c_str());
  return 2;
}

std::string MethodNames() {
  std::string s;
  for (policy::Method m : {policy::Method::kTihdp, policy::Method::kTihdpNoCom,
                           policy::Method::kLocal, policy::Method::kGlobal}) {
    s += (s.empty() ? "" : ", ") + std::string(policy::ToString(m));
  }
  return s;
}

std::string ResumeCommand(const policy::RunFolder& f) {
  return "tihdp train --resume --out " + ShellQuote(f.dir.string());
}

/// The memory this process may still take, in bytes: MemAvailable of /proc/meminfo (what the
/// kernel can give without swapping), else the free physical pages; 0 if neither is known.
double AvailableMemoryBytes() {
  std::ifstream in("/proc/meminfo");
  for (std::string key; in >> key;) {
    double kb = 0;
    if (key == "MemAvailable:" && in >> kb) return kb * 1024.0;
    in.ignore(1 << 20, '\n');
  }
  const long pages = sysconf(_SC_AVPHYS_PAGES), page = sysconf(_SC_PAGESIZE);
  return pages > 0 && page > 0 ? double(pages) * double(page) : 0.0;
}

/// Bad input (exit 2) if the run would need more memory than the machine has available
/// (policy::EstimateTrainingBytes), before anything is allocated or written.
std::optional<int> CheckMemory(const policy::TrainConfig& c, const model::Model& m) {
  const std::string why = policy::MemoryProblem(c, m, AvailableMemoryBytes());
  if (why.empty()) return std::nullopt;
  return BadInput(why);
}

/// The config of a new run: defaults, then --config, then the flags given.
/// @return an exit code if the input is bad.
std::optional<int> MakeNewConfig(const TrainArgs& a, policy::TrainConfig* c) {
  if (!a.config_file.empty()) {
    try {
      *c = policy::ReadTrainConfigJson(policy::ReadTextFile(a.config_file), a.config_file);
    } catch (const std::exception& e) {
      return BadInput(std::string("--config: ") + e.what());
    }
  }
  try {
    if (a.given_method) c->method = policy::ParseMethod(a.method);
  } catch (const std::invalid_argument& e) {
    return BadInput("--method '" + a.method + "': " + e.what());
  }
  if (a.given_env_steps) c->total_env_steps = a.env_steps;
  if (a.given_envs) c->num_envs = a.envs;
  if (a.given_seed) c->seed = a.seed;
  if (a.given_threads) c->sim_threads = a.threads;
  if (a.given_torch_threads) c->torch_threads = a.torch_threads;
  if (a.given_init_lower) {
    if (a.init_lower.empty()) {
      return BadInput("--init-lower: empty file name (leave the flag out for fresh weights)");
    }
    c->init_lower_from = a.init_lower;
  }
  if (a.given_init_from) {
    if (a.init_from.empty()) {
      return BadInput("--init-from: empty file name (leave the flag out for fresh weights)");
    }
    c->init_from = a.init_from;
  }
  if (a.given_imitate) c->imitation_iterations = a.imitate;
  if (a.given_shield) c->shield = a.shield;
  try {
    policy::ValidateTrainConfig(*c);
  } catch (const std::invalid_argument& e) {
    return BadInput(std::string("bad training configuration") +
                    (a.config_file.empty() ? "" : " (" + a.config_file + " and flags)") + ": " +
                    e.what());
  }
  return std::nullopt;
}

std::optional<int> PrepareNewRun(const TrainArgs& a, Session* s) {
  if (const std::string why = policy::NewRunFolderProblem(s->folder.dir); !why.empty()) {
    return BadInput("--out " + a.out + ": " + why);
  }
  if (std::optional<int> rc = MakeNewConfig(a, &s->config)) return rc;
  model::Model m;
  try {
    m = model::Compile(model::LoadScenario(a.scenario));
  } catch (const model::SpecError& e) {
    return BadInput(std::string("--scenario: ") + e.what());
  }
  if (std::optional<int> rc = CheckMemory(s->config, m)) return rc;
  std::error_code ec;
  const bool existed = std::filesystem::exists(s->folder.dir, ec);
  if (const std::string why = reports::CheckWritableDirectory(a.out); !why.empty()) {
    return BadInput("--out: " + why);
  }
  try {
    s->trainer = policy::MakeTrainer(m, s->config);
  } catch (const std::invalid_argument& e) {
    if (!existed) std::filesystem::remove(s->folder.dir, ec);  // The probe's empty folder.
    return BadInput("cannot train " + std::string(policy::ToString(s->config.method)) + " on " +
                    m.spec.name + ": " + e.what());
  } catch (const std::runtime_error& e) {  // e.g. the torch backend cannot be loaded
    if (!existed) std::filesystem::remove(s->folder.dir, ec);
    std::fprintf(stderr, "%s%s\n", kPrefix, e.what());
    return 1;
  }
  s->scenario_name = m.spec.name;
  try {
    reports::WriteFileAtomic(s->folder.Config(), policy::TrainConfigToJson(s->config));
    reports::WriteFileAtomic(s->folder.Scenario(), model::SaveSpecToString(m.spec));
    reports::WriteFileAtomic(s->folder.Log(), policy::IterationLogCsvHeader() + "\n");
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s%s\n", kPrefix, e.what());
    return 1;
  }
  std::fprintf(
      stderr, "%snew run in %s: %s on %s, %d envs x %d steps per iteration, %lld env-steps\n",
      kPrefix, a.out.c_str(), std::string(policy::ToString(s->config.method)).c_str(),
      m.spec.name.c_str(), s->config.num_envs, m.episode_steps, s->config.total_env_steps);
  return std::nullopt;
}

/// A flag given on --resume must agree with the run's value.
template <typename T>
std::optional<int> CheckSame(bool given, const char* flag, const T& flag_value, const char* field,
                             const T& run_value, const policy::RunFolder& f) {
  if (!given || flag_value == run_value) return std::nullopt;
  std::ostringstream msg;
  msg << flag << " " << flag_value << " does not match the run's " << field << " " << run_value
      << " (" << f.Config() << "); a resumed run keeps its configuration (start a new run in "
      << "another --out to change it)";
  return BadInput(msg.str());
}

/// The flags that a resume does not take, and those that must agree with the run.
std::optional<int> CheckResumeFlags(const TrainArgs& a, const policy::StoredRun& run,
                                    const policy::RunFolder& f) {
  const policy::TrainConfig& c = run.config;
  const std::string run_method(policy::ToString(c.method));
  if (auto rc = CheckSame(a.given_method, "--method", a.method, "method", run_method, f)) return rc;
  if (auto rc = CheckSame(a.given_envs, "--envs", a.envs, "num_envs", c.num_envs, f)) return rc;
  if (auto rc = CheckSame(a.given_seed, "--seed", a.seed, "seed", c.seed, f)) return rc;
  if (auto rc =
          CheckSame(a.given_threads, "--threads", a.threads, "sim_threads", c.sim_threads, f)) {
    return rc;
  }
  if (auto rc = CheckSame(a.given_torch_threads, "--torch-threads", a.torch_threads,
                          "torch_threads", c.torch_threads, f)) {
    return rc;
  }
  if (a.given_shield && !c.shield) {  // a flag: given means on
    return BadInput("--shield does not match the run's shield false (" + f.Config() +
                    "); a resumed run keeps its configuration (start a new run in another --out "
                    "to change it)");
  }
  if (a.given_scenario) {
    try {
      const model::ScenarioSpec given = model::LoadScenario(a.scenario);
      if (model::SaveSpecToString(given) != model::SaveSpecToString(run.model.spec)) {
        return BadInput("--scenario " + a.scenario + ": scenario '" + given.name +
                        "' does not match the run's scenario '" + run.model.spec.name + "' (" +
                        f.Scenario() + ")");
      }
    } catch (const model::SpecError& e) {
      return BadInput(std::string("--scenario: ") + e.what());
    }
  }
  return std::nullopt;
}

/// Reads and checks the run (policy::ReadRunFolder), applies the flags, continues the trainer
/// (policy::ResumeRun) and only then writes: the raised budget and the trimmed log.
std::optional<int> PrepareResume(const TrainArgs& a, Session* s) {
  const policy::RunFolder& f = s->folder;
  if (!a.config_file.empty()) {
    return BadInput("--config cannot be combined with --resume: a resumed run keeps " + f.Config());
  }
  if (a.given_imitate) {
    return BadInput("--imitate cannot be combined with --resume: the run's train_config.json "
                    "keeps its imitation_iterations");
  }
  if (a.given_init_lower || a.given_init_from) {
    return BadInput(std::string(a.given_init_lower ? "--init-lower" : "--init-from") +
                    " cannot be combined with --resume: a resumed run takes its weights from " +
                    f.Checkpoint());
  }
  policy::StoredRun run;
  policy::ResumedRun r;
  try {
    run = policy::ReadRunFolder(f);
    if (std::optional<int> rc = CheckResumeFlags(a, run, f)) return rc;
    const long long old_budget = run.config.total_env_steps;
    if (a.given_env_steps) run.config.total_env_steps = a.env_steps;
    if (std::optional<int> rc = CheckMemory(run.config, run.model)) return rc;
    r = policy::ResumeRun(f, run);
    if (run.config.total_env_steps != old_budget) {
      reports::WriteFileAtomic(f.Config(), policy::TrainConfigToJson(run.config));
    }
    if (r.log.rewrite) reports::WriteFileAtomic(f.Log(), r.log.text);
  } catch (const policy::RunFolderError& e) {
    return BadInput(std::string("--resume: ") + e.what());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s%s\n", kPrefix, e.what());
    return 1;
  }
  const int at = r.trainer->iteration();
  if (r.log.dropped > 0) {
    std::fprintf(stderr, "%s%s: dropped %d row(s) not covered by the checkpoint (iteration %d)\n",
                 kPrefix, f.Log().c_str(), r.log.dropped, at);
  }
  if (!r.replayed) {
    std::fprintf(stderr,
                 "%swarning: log.csv has no iteration/episodes/cor columns: the COR "
                 "estimate starts afresh\n",
                 kPrefix);
  }
  s->config = run.config;
  s->scenario_name = run.model.spec.name;
  s->trainer = std::move(r.trainer);
  s->estimate = r.estimate;
  s->best = r.best;
  const policy::TrainConfig& c = s->config;
  if (s->trainer->env_steps() >= c.total_env_steps) {
    std::printf(
        "%s is finished: %lld of %lld env-steps done in %d iterations; nothing to do "
        "(raise the budget with --env-steps to train further)\n",
        a.out.c_str(), s->trainer->env_steps(), c.total_env_steps, at);
    return 0;
  }
  std::fprintf(stderr, "%sresuming %s at iteration %d (%lld of %lld env-steps)\n", kPrefix,
               a.out.c_str(), at, s->trainer->env_steps(), c.total_env_steps);
  return std::nullopt;
}

void PrintCor(const char* label, const policy::CorEstimate& e) {
  if (e.episodes() > 0) {
    std::printf("%s%.3f (%d episodes ended in the last %d iterations)\n", label, e.value(),
                e.episodes(), e.window());
  } else {
    // Imitation iterations never enter the estimate: their episodes ran the scripted allocation.
    std::printf("%s- (no episode of the learned policy ended in the last %d iterations; "
                "imitation iterations do not count)\n",
                label, e.window());
  }
}

/// Iterations until the budget or a signal. Each iteration appends its log row (flushed)
/// before any file that depends on it is replaced, so log.csv never lags behind checkpoint.pt.
int Train(const TrainArgs& a, Session& s) {
  policy::Trainer& trainer = *s.trainer;
  const policy::RunFolder& f = s.folder;
  const long long total = s.config.total_env_steps;
  int checkpointed = trainer.iteration();
  const InterruptGuard interrupt;
  try {
    std::ofstream log(f.Log(), std::ios::app | std::ios::binary);
    if (!log) throw std::runtime_error(f.Log() + ": cannot be opened for appending");
    TrainProgress progress(!a.quiet, trainer.env_steps(), total);
    // policy.pt is always the policy that runs the next iteration's episodes: the COR of an
    // iteration belongs to it, not to the policy after that iteration's update.
    trainer.SavePolicy(f.Policy());
    while (trainer.env_steps() < total && interrupt.signal() == 0) {
      const policy::IterationLog l = trainer.RunIteration();
      log << policy::IterationLogCsvRow(l) << '\n';
      log.flush();
      if (!log) throw std::runtime_error(f.Log() + ": cannot append (disk full?)");
      // An imitation iteration's episodes were the scripted team's: its COR says nothing of
      // the learned policy (ReplayLog skips those rows too).
      if (!l.imitation) {
        s.estimate.Add(l.episodes, l.cor);
        if (s.best.Offer(s.estimate, l.iteration)) {
          // The policy that ran this iteration's episodes (saved before its update).
          reports::WriteFileAtomic(f.BestPolicy(), policy::ReadTextFile(f.Policy()));
        }
      }
      trainer.SavePolicy(f.Policy());
      if (l.iteration % s.config.checkpoint_every == 0) {
        trainer.SaveCheckpoint(f.Checkpoint());
        checkpointed = l.iteration;
      }
      std::string note;
      if (l.imitation) {
        char buf[160];
        std::snprintf(buf, sizeof buf,
                      "imitating the prioritized allocation (COR %.3f, target agreement %.3f, "
                      "higher NLL %.3f)",
                      l.cor, l.teacher_agreement, l.policy_loss[0]);
        note = buf;
      }
      progress.Iteration(l.iteration, l.env_steps, s.estimate, note);
    }
    progress.Finish();
    if (checkpointed != trainer.iteration() || !std::filesystem::exists(f.Checkpoint())) {
      trainer.SaveCheckpoint(f.Checkpoint());
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "\n%serror after %d iterations: %s\n", kPrefix, trainer.iteration(),
                 e.what());
    if (std::filesystem::exists(f.Checkpoint())) {
      std::fprintf(stderr, "%sthe last checkpoint (iteration %d) is kept; continue with: %s\n",
                   kPrefix, checkpointed, ResumeCommand(f).c_str());
    } else {
      std::fprintf(stderr,
                   "%sno checkpoint was written yet, so there is nothing to resume (remove %s "
                   "and start it again)\n",
                   kPrefix, f.dir.string().c_str());
    }
    return 1;
  }
  if (const int sig = interrupt.signal(); sig != 0) {
    std::fprintf(stderr,
                 "%sinterrupted by %s: stopped after iteration %d (%lld of %lld "
                 "env-steps), checkpoint and policy saved in %s\n%scontinue with: %s\n",
                 kPrefix, SignalName(sig), trainer.iteration(), trainer.env_steps(), total,
                 f.dir.string().c_str(), kPrefix, ResumeCommand(f).c_str());
    return 128 + sig;
  }
  std::printf("run: %s (%s on %s, %d iterations, %lld env-steps)\n", f.dir.string().c_str(),
              std::string(policy::ToString(s.config.method)).c_str(), s.scenario_name.c_str(),
              trainer.iteration(), trainer.env_steps());
  PrintCor("final COR estimate: ", s.estimate);
  if (s.best.iteration > 0) {
    std::printf("best policy: %s (after iteration %d, COR estimate %.3f)\n", f.BestPolicy().c_str(),
                s.best.iteration, s.best.cor);
  } else {
    std::printf(
        "best policy: none yet (no COR estimate rested on %d episodes, one per "
        "environment)\n",
        s.best.min_episodes);
  }
  std::printf("policy: %s\nevaluate: tihdp eval -t greedy,prioritized --policy %s -o %s\n", f.Policy().c_str(),
              ShellQuote(f.Policy()).c_str(), ShellQuote((f.dir / "eval").string()).c_str());
  return 0;
}

int RunTrain(const TrainArgs& a) {
  if (!policy::KeepFreedMemoryForReuse()) {
    std::fprintf(stderr,
                 "tihdp train: warning: the allocator refused to keep freed memory for reuse; "
                 "training works but its update runs slower\n");
  }
  Session s;
  s.folder.dir = a.out;
  s.best.min_episodes = 1;
  const std::optional<int> rc = a.resume ? PrepareResume(a, &s) : PrepareNewRun(a, &s);
  if (rc) return *rc;
  s.best.min_episodes = s.config.num_envs;
  return Train(a, s);
}

}  // namespace

void AddTrainCommand(CLI::App& app, int* exit_code) {
  auto args = std::make_shared<TrainArgs>();
  const policy::TrainConfig d;
  CLI::App* cmd = app.add_subcommand(
      "train",
      "Train a learned team with MAPPO into a run folder (log.csv, checkpoint.pt, policy.pt, "
      "best_policy.pt); resumable with --resume");
  cmd->add_option("-m,--method", args->method, "Method: " + MethodNames())->capture_default_str();
  cmd->add_option("-s,--scenario", args->scenario,
                  "Scenario name or YAML file to train on (on --resume: must be the run's)")
      ->delimiter(',')  // "-s a,b" is two scenarios, as "-s a -s b" (at most 1)
      ->capture_default_str();
  cmd->add_option("-o,--out", args->out,
                  "Run folder, e.g. runs/NAME: must not exist or be empty, unless --resume")
      ->required();
  cmd->add_flag("--resume", args->resume,
                "Continue the run in --out from its checkpoint.pt and train_config.json");
  cmd->add_option("--config", args->config_file,
                  "TrainConfig JSON file (policy/learned/train_config.h; missing keys keep their "
                  "defaults); the flags below override its fields. Not with --resume");
  cmd->add_option("--env-steps", args->env_steps,
                  "Budget: total env-steps (one environment advanced one control step); stops "
                  "at the first iteration that reaches it. On --resume it may raise the budget")
      ->transform(DecimalInRange(1, kMaxEnvSteps))
      ->capture_default_str();
  cmd->add_option("--envs", args->envs, "Environments stepped together (num_envs)")
      ->transform(DecimalInRange(1, 65536))
      ->capture_default_str();
  AddSeedOption(cmd, args->seed, "Seed of layouts, initial weights and action sampling");
  cmd->add_option("-j,--threads", args->threads, "Simulator threads (sim_threads)")
      ->transform(DecimalInRange(1, 256))
      ->capture_default_str();
  cmd->add_option("--torch-threads", args->torch_threads,
                  "Update threads: 1 updates the two layers one after the other, n >= 2 side by "
                  "side with n / 2 torch intra-op threads each (same results)")
      ->transform(DecimalInRange(1, 256))
      ->capture_default_str();
  cmd->add_option("--init-lower", args->init_lower,
                  "Policy file whose robot-control (lower) actor starts this run's "
                  "(init_lower_from: a curriculum, e.g. a lower layer trained on one robot and "
                  "one object); same actor sizes required. Not with --resume");
  cmd->add_option("--init-from", args->init_from,
                  "Training checkpoint (another run's checkpoint.pt) whose networks, optimizers "
                  "and value normalizers start this run, which counts from iteration 0 with its "
                  "own seed (init_from: a warm start, e.g. to imitate another teacher); same "
                  "scenario, method, network sizes and obs required; with --init-lower, that "
                  "file's lower actor replaces the checkpoint's. Not with --resume");
  cmd->add_option("--imitate", args->imitate,
                  "Iterations, from the start, in which the scripted prioritized team's higher "
                  "layer allocates the tasks and the higher actor learns its actions by maximum "
                  "likelihood before PPO; the lower layer learns by PPO throughout "
                  "(imitation_iterations; tihdp and tihdp-nocom only). Not with --resume")
      ->transform(DecimalInRange(0, 1000000))
      ->capture_default_str();
  cmd->add_flag("--shield", args->shield,
                "Train under the safety shield (policy/shield.h; TrainConfig::shield): the "
                "environment runs the shielded commands, the actors learn from what they chose");
  cmd->add_flag("-q,--quiet", args->quiet, "No progress lines");
  cmd->footer(
      "Defaults are TrainConfig's (policy/learned/train_config.h); an iteration is one episode "
      "of every environment; PPO and network settings come from --config only (epochs " +
      std::to_string(d.epochs) + ", checkpoint_every " + std::to_string(d.checkpoint_every) +
      "). SIGINT/SIGTERM finish the current iteration, save checkpoint.pt and policy.pt and "
      "exit 130/143; a second signal stops at once. Exit codes: 0 ok (or a finished run "
      "resumed), 1 failure, 2 bad input.");
  cmd->callback([args, cmd, exit_code]() {
    TrainArgs& a = *args;
    a.given_method = cmd->count("--method") > 0;
    a.given_scenario = cmd->count("--scenario") > 0;
    a.given_env_steps = cmd->count("--env-steps") > 0;
    a.given_envs = cmd->count("--envs") > 0;
    a.given_seed = cmd->count("--seed") > 0;
    a.given_threads = cmd->count("--threads") > 0;
    a.given_torch_threads = cmd->count("--torch-threads") > 0;
    a.given_init_lower = cmd->count("--init-lower") > 0;
    a.given_imitate = cmd->count("--imitate") > 0;
    a.given_init_from = cmd->count("--init-from") > 0;
    a.given_shield = cmd->count("--shield") > 0;
    *exit_code = RunTrain(a);
  });
}

}  // namespace apps
