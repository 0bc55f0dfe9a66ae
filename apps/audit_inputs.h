#pragma once
// What every `tihdp audit ...` subcommand audits: recorded rollout files (--rollouts), fresh
// runs of teams (-t) and policy files (--policy) on scenarios (-s), with the run flags. One set
// of flags and checks for all audits, so that they take and reject input the same way.

#include <CLI/CLI.hpp>

#include <cstdint>
#include <cstdio>
#include <functional>
#include <memory>
#include <type_traits>
#include <optional>
#include <string>
#include <utility>
#include <stdexcept>
#include <variant>
#include <vector>

#include "apps/commands.h"
#include "apps/interrupt.h"
#include "apps/progress.h"
#include "analysis/run/drive.h"
#include "analysis/trace/jsonl.h"
#include "model/error.h"

namespace apps {

struct AuditInputArgs {
  std::vector<std::string> rollouts;
  std::vector<std::string> teams;
  std::vector<std::string> policies;
  std::vector<std::string> scenarios;
  int episodes = 128;
  std::uint64_t seed = 1;
  TeamArgs team_args;
  int threads = 1;
  int batch = 256;
  bool quiet = false;
};

/// Registers --rollouts, -t, --policy, -s, -n, --seed, the team flags, -j, --batch, -q.
/// `default_teams` is what runs when neither -t nor --policy is given and -s is, or when only
/// no input at all is given.
void AddAuditInputOptions(CLI::App* cmd, AuditInputArgs& args, const std::string& default_teams);

struct AuditInputs {
  std::vector<std::string> rollouts;
  std::vector<model::Model> models;
  std::vector<std::pair<policy::TeamSpec, std::string>> teams;  ///< Spec and label.
};

/// Checks every input before any work: scenarios compile, team names and policy files are
/// valid and apply to every scenario, rollout files exist. Default scenario eval_2L1M1H_3R.
/// @return nullopt after printing "<prefix><reason>" (the caller exits 2).
std::optional<AuditInputs> ResolveAuditInputs(const AuditInputArgs& args,
                                              const std::vector<std::string>& default_teams,
                                              const char* prefix);

/// Runs `work` and maps what it throws to an exit code, printing "<prefix><reason>": nullopt if
/// it returned; 128 + signal for Ctrl-C ("interrupted: nothing written"); 2 for bad input (a
/// corrupt rollout, a bad scenario, an invalid argument or record); 1 for any other failure, a
/// run that stopped ("the run stopped: <reason>", e.g. the simulator's non-finite guard). The
/// one mapping every command that runs episodes shares.
std::optional<int> GuardRun(const char* prefix, const std::function<void()>& work);

/// Drives a fresh observer from `make()` over every rollout file and every fresh run of every
/// (scenario, team) (analysis::Drive), with a progress bar and Ctrl-C, and collects each
/// observer's Result(). A trace that stopped is an exit code: bad input (a corrupt rollout, a
/// bad scenario, an invalid record, named with its file) prints "<prefix><reason>" and gives
/// 2, a run that stopped "<prefix>the run stopped: <reason>" and 1; a trace without a single
/// step record gives 2 (no evidence is not a pass). @return the results, or the exit code.
template <typename Observer>
auto RunAudit(const AuditInputArgs& args, const AuditInputs& in, const char* prefix,
              const std::string& what, const std::function<std::unique_ptr<Observer>()>& make)
    -> std::variant<std::vector<std::decay_t<decltype(make()->Result())>>, int> {
  using Result = std::decay_t<decltype(make()->Result())>;
  const InterruptGuard interrupt;
  std::vector<Result> results;
  const auto drive = [&](const analysis::TraceSource& source) {
    const std::unique_ptr<Observer> observer = make();
    const analysis::DriveResult r = analysis::Drive(source, {observer.get()});
    analysis::trace::ThrowIfFailed(r.end);
    if (r.end.steps == 0) {
      throw analysis::trace::RolloutError(
          r.source, 0, "holds no step records: nothing to audit (no evidence is not a pass)");
    }
    results.push_back(observer->Result());
  };
  const std::optional<int> failed = GuardRun(prefix, [&] {
    for (const std::string& path : in.rollouts) {
      if (!args.quiet) std::fprintf(stderr, "%s %s ...\n", what.c_str(), path.c_str());
      drive(analysis::RecordedTrace{path, {}});
      interrupt.ThrowIfInterrupted();
    }
    for (const model::Model& m : in.models) {
      for (const auto& [spec, label] : in.teams) {
        Progress bar(what + " " + label + " on " + m.spec.name, !args.quiet);
        analysis::RunOptions o = MakeRunOptions(args.episodes, args.seed, args.threads, args.batch);
        o.progress = [&bar, &interrupt](double f) {
          interrupt.ThrowIfInterrupted();
          bar.Update(f);
        };
        drive(analysis::FreshRun{&m, spec, o});
        bar.Finish();
      }
    }
  });
  if (failed) return *failed;
  return results;
}

/// Writes `text` to `path` atomically and prints "json: PATH"; "" skips. @return false after
/// printing "<prefix><reason>" on failure.
bool WriteAuditJson(const std::string& path, const std::string& text, const char* prefix);

}  // namespace apps
