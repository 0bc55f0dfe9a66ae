#pragma once
// What every `tihdp audit ...` subcommand audits: recorded rollout files (--rollouts), fresh
// runs of teams (-t) and policy files (--policy) on scenarios (-s), with the run flags. One set
// of flags and checks for all audits, so that they take and reject input the same way.

#include <CLI/CLI.hpp>

#include <cstdint>
#include <cstdio>
#include <functional>
#include <optional>
#include <string>
#include <utility>
#include <stdexcept>
#include <variant>
#include <vector>

#include "apps/commands.h"
#include "apps/interrupt.h"
#include "apps/progress.h"
#include "model/error.h"
#include "sim/rollout_io.h"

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

/// Runs `file(path)` for every rollout and `fresh(model, spec, options)` for every (scenario,
/// team), with a progress bar and Ctrl-C; bad input (a corrupt rollout, a bad scenario, an
/// invalid record, named with its file) prints "<prefix><reason>". @return the results, or the
/// exit code: 2 bad input, 1 a run that stopped ("<prefix>the run stopped: <reason>"),
/// 128 + signal.
template <typename Result>
std::variant<std::vector<Result>, int> RunAudit(
    const AuditInputArgs& args, const AuditInputs& in, const char* prefix, const std::string& what,
    const std::function<Result(const std::string&)>& file,
    const std::function<Result(const model::Model&, const policy::TeamSpec&, analysis::RunOptions)>& fresh) {
  const InterruptGuard interrupt;
  std::vector<Result> results;
  const std::optional<int> failed = GuardRun(prefix, [&] {
    for (const std::string& path : in.rollouts) {
      if (!args.quiet) std::fprintf(stderr, "%s %s ...\n", what.c_str(), path.c_str());
      try {
        results.push_back(file(path));
      } catch (const std::invalid_argument& e) {  // a malformed record: name the file
        const std::string why = e.what();
        throw std::invalid_argument(why.rfind(path, 0) == 0 ? why : path + ": " + why);
      }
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
        results.push_back(fresh(m, spec, o));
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
