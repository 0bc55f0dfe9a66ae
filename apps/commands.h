#pragma once
// Subcommands of the `tihdp` program. Each Add* registers one subcommand on `app`; when it
// runs, it stores its exit code in `*exit_code` (0 ok, 1 a finding/failure, 2 bad input,
// 128 + N when stopped by signal N).

#include <CLI/CLI.hpp>

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "analysis/run/runner.h"
#include "model/model.h"
#include "policy/learned/policy_file.h"
#include "policy/team_spec.h"
#include "reports/eval_report.h"

namespace apps {

/// `command_line` is the whole invocation, recorded in reports; it must outlive `app`.
void AddEvalCommand(CLI::App& app, const std::string& command_line, int* exit_code);
void AddRolloutCommand(CLI::App& app, const std::string& command_line, int* exit_code);
void AddScenarioCommand(CLI::App& app, int* exit_code);
void AddCheckCommand(CLI::App& app, const std::string& command_line, int* exit_code);
void AddProveCommand(CLI::App& app, const std::string& command_line, int* exit_code);
void AddTrainCommand(CLI::App& app, int* exit_code);
void AddAuditCommand(CLI::App& app, const std::string& command_line, int* exit_code);
void AddFalsifyCommand(CLI::App& app, const std::string& command_line, int* exit_code);
void AddReportCommand(CLI::App& app, const std::string& command_line, int* exit_code);

/// The team-spec flags of every command that runs teams: --variant, --no-com, --k-phi (the
/// team name and seed come from each command's own --team and --seed).
struct TeamArgs {
  std::string variant = "projected";
  bool no_com = false;
  bool shield = false;  ///< --shield: every team under policy/shield.h.
  double k_phi = policy::PriorityConfig{}.k_phi;
  /// The --k-phi option once AddTeamOptions ran: a learned team takes the k_phi it was trained
  /// with unless --k-phi is given.
  const CLI::Option* k_phi_option = nullptr;
  /// The spec of team `name`, unvalidated (see MakeTeamSpec).
  policy::TeamSpec Spec(const std::string& name, std::uint64_t seed) const;
};
void AddTeamOptions(CLI::App* cmd, TeamArgs& args);

/// The validated spec of team `name`, or nullopt after printing "<prefix><reason>" to stderr
/// (the caller exits 2). The one place the command line checks team names and k_phi.
std::optional<policy::TeamSpec> MakeTeamSpec(const TeamArgs& args, const std::string& name,
                                             std::uint64_t seed, const char* prefix);

/// --policy FILE: a trained policy file, repeatable or a comma list (--policy a.pt,b.pt); one
/// value per occurrence, so a positional argument after it is not taken as a second file.
void AddPolicyOption(CLI::App* cmd, std::vector<std::string>& files, const std::string& help);

/// A learned team given by --policy: its spec {name: learned, policy_file: file, policy: the file
/// loaded once (policy::LoadPolicy), the priority
/// flags of `args`, k_phi the policy's own unless --k-phi is given}, the policy's description and the column label "METHOD (FILE)" (with
/// " --no-com" after the method when a TIHDP policy runs with communication off).
struct PolicyTeam {
  policy::TeamSpec spec;
  policy::PolicyInfo info;
  std::string label;
};
/// The label of a learned team in tables and progress bars (see PolicyTeam).
std::string PolicyLabel(const policy::PolicyInfo& info, const policy::TeamSpec& spec);
/// The validated learned team of `file`, or nullopt after printing "<prefix><reason>" naming the
/// file (an unreadable or corrupt file, a bad k_phi); the caller exits 2.
std::optional<PolicyTeam> MakePolicyTeam(const TeamArgs& args, const std::string& file,
                                         std::uint64_t seed, const char* prefix);
/// Builds the team of `team` on `model` once, before any episode: "" if it runs there, the
/// reason (NotApplicable) if it does not, or nullopt after printing "<prefix>policy file 'F':
/// <reason>" for any other failure (the caller exits 2).
std::optional<std::string> PolicyApplicability(const PolicyTeam& team, const model::Model& model,
                                               const char* prefix);

/// --seed: exactly a decimal 64-bit unsigned integer ("-1", "2^64" and beyond, "1e3", "+1" and
/// " 1" are rejected, exit 2), instead of CLI11's conversion, which wraps negatives and
/// saturates overflow.
CLI::Option* AddSeedOption(CLI::App* cmd, std::uint64_t& seed, const std::string& help);
/// Parses a seed as AddSeedOption does. @return false if `text` is not one.
bool ParseSeed(const std::string& text, std::uint64_t* seed);

/// A validator for tolerances: a finite number >= 0 (> 0 if `positive`); NaN and infinities are
/// rejected with the value in the message.
CLI::Validator FiniteTolerance(bool positive);
/// A decimal integer in [lo, hi], rewritten to its canonical form before CLI11 converts it
/// (CLI11 reads a leading 0 as octal: "-n 010" would run 8 episodes). Use with transform().
CLI::Validator DecimalInRange(long long lo, long long hi);

/// RunOptions from the flags every episode-running command has; teams are built by
/// analysis::optimality::MakeAnyTeam (every policy/ team, and the oracle).
analysis::RunOptions MakeRunOptions(int episodes, std::uint64_t seed, int threads, int batch);

// EvalRowFor (the Table III row of a team before it runs): reports/eval_report.h.

/// Default simulator threads: the machine's cores, at least 1.
int DefaultThreads();

/// The command line as one string, for reports.
std::string JoinArgs(int argc, char** argv);

/// Current UTC time, ISO 8601.
std::string NowUtc();

}  // namespace apps
