#pragma once
// Subcommands of the `tihdp` program. Each Add* registers one subcommand on `app`; when it
// runs, it stores its exit code in `*exit_code` (0 ok, 1 a finding/failure, 2 bad input).

#include <CLI/CLI.hpp>

#include "analysis/run/runner.h"
#include "policy/priority_layer.h"

namespace apps {

/// `command_line` is the whole invocation, recorded in reports; it must outlive `app`.
void AddEvalCommand(CLI::App& app, const std::string& command_line, int* exit_code);
void AddRolloutCommand(CLI::App& app, const std::string& command_line, int* exit_code);
void AddScenarioCommand(CLI::App& app, int* exit_code);
void AddCheckCommand(CLI::App& app, const std::string& command_line, int* exit_code);
void AddProveCommand(CLI::App& app, const std::string& command_line, int* exit_code);

/// --variant and --no-com, for commands that run teams with a priority layer.
struct PriorityArgs {
  std::string variant = "projected";
  bool no_com = false;
  policy::PriorityConfig Config() const;
};
void AddPriorityOptions(CLI::App* cmd, PriorityArgs& args);

/// RunOptions from the flags every episode-running command has.
analysis::RunOptions MakeRunOptions(int episodes, std::uint64_t seed, int threads, int batch,
                                    const PriorityArgs& priority);

/// Default simulator threads: the machine's cores, at least 1.
int DefaultThreads();

/// The command line as one string, for reports.
std::string JoinArgs(int argc, char** argv);

/// Current UTC time, ISO 8601.
std::string NowUtc();

}  // namespace apps
