// `tihdp audit`: audits of teams and rollouts (apps/audit_inputs.h says what they read).
//   optimality   the allocation against the optimal coalition assignment when weights are
//                known (analysis/optimality/gap.h); exit 0 done, 2 bad input.
// A fresh run that stops (the simulator's non-finite guard) exits 1 in every subcommand.
//   collisions   the FCL collision audit (analysis/collisions/audit.h); exit 1 on a contact,
//                penetration, tunnelling pass, cross-check disagreement or FCL error.
//   specs        STL safety specifications (analysis/specifications); exit 1 on a violation.
// Every subcommand prints a summary and writes JSON for reports.

#include <iostream>
#include <memory>

#include "analysis/collisions/audit.h"
#include "analysis/gates/gates.h"
#include "analysis/optimality/gap.h"
#include "analysis/specifications/checker.h"
#include "analysis/specifications/spec_file.h"
#include "apps/audit_inputs.h"
#include "model/builtin_scenarios.h"
#include "reports/optimality_report.h"
#include "reports/output.h"
#include "reports/safety_report.h"

namespace apps {
namespace {

struct OptimalityArgs {
  AuditInputArgs in;
  int decision_period = analysis::optimality::GapOptions{}.decision_period_steps;
  double ilp_time_limit = analysis::optimality::CoalitionOptions{}.time_limit_s;
  std::string json = "out/audit/optimality.json";
  std::string command;
};

struct CollisionArgs {
  AuditInputArgs in;
  std::string footprint = "disc";
  bool no_ccd = false;
  double penetration_tol = analysis::collisions::CollisionOptions{}.penetration_tolerance_m;
  double near_miss = analysis::collisions::CollisionOptions{}.near_miss_m;
  std::string json = "out/audit/collisions.json";
  std::string command;
};

struct SpecArgs {
  AuditInputArgs in;
  std::string spec = "default";
  std::string json = "out/audit/specifications.json";
  std::string command;
};

// The JSON's place is checked before any work, like every other input.
bool JsonWritable(const std::string& path, const char* prefix) {
  if (path.empty()) return true;
  if (const std::string why = reports::CheckWritable(path); !why.empty()) {
    std::fprintf(stderr, "%s--json: %s\n", prefix, why.c_str());
    return false;
  }
  return true;
}

int RunOptimality(const OptimalityArgs& a) {
  constexpr const char* kPrefix = "tihdp audit optimality: ";
  namespace opt = analysis::optimality;
  opt::GapOptions gap;
  gap.decision_period_steps = a.decision_period;
  gap.ilp.time_limit_s = a.ilp_time_limit;
  const std::optional<AuditInputs> in = ResolveAuditInputs(a.in, {"greedy", "prioritized", "oracle"}, kPrefix);
  if (!in || !JsonWritable(a.json, kPrefix)) return 2;
  auto run = RunAudit<opt::GapAnalyzer>(a.in, *in, kPrefix, "optimality", [&] {
    return std::make_unique<opt::GapAnalyzer>(gap);
  });
  if (const int* rc = std::get_if<int>(&run)) return *rc;
  const auto& results = std::get<std::vector<opt::GapReport>>(run);
  std::cout << reports::FormatGapSummary(results);
  return WriteAuditJson(a.json, reports::GapReportsToJson(results, {a.command, NowUtc()}), kPrefix) ? 0 : 2;
}

int RunCollisions(const CollisionArgs& a) {
  constexpr const char* kPrefix = "tihdp audit collisions: ";
  namespace col = analysis::collisions;
  col::CollisionOptions options;
  options.footprint = a.footprint == "box" ? col::Footprint::kBox : col::Footprint::kDisc;
  options.ccd = !a.no_ccd;
  options.penetration_tolerance_m = a.penetration_tol;
  options.near_miss_m = a.near_miss;
  if (!(a.near_miss > options.contact_tolerance_m && a.near_miss <= options.broadphase_margin_m)) {
    std::fprintf(stderr, "%s--near-miss %g: must lie in (%g, %g] m (above the contact tolerance, "
                 "within the broadphase margin)\n", kPrefix, a.near_miss, options.contact_tolerance_m,
                 options.broadphase_margin_m);
    return 2;
  }
  const std::optional<AuditInputs> in = ResolveAuditInputs(a.in, {"greedy", "prioritized", "oracle"}, kPrefix);
  if (!in || !JsonWritable(a.json, kPrefix)) return 2;
  auto run = RunAudit<col::CollisionAuditor>(a.in, *in, kPrefix, "collisions", [&] {
    return std::make_unique<col::CollisionAuditor>(options);
  });
  if (const int* rc = std::get_if<int>(&run)) return *rc;
  const auto& results = std::get<std::vector<col::CollisionReport>>(run);
  std::cout << reports::FormatCollisionSummary(results);
  if (!WriteAuditJson(a.json, reports::CollisionReportsToJson(results, {a.command, NowUtc()}), kPrefix)) {
    return 2;
  }
  // The exit code is the report's collisions gate on the same evidence.
  analysis::gates::Evidence evidence;
  for (const col::CollisionReport& r : results) evidence.collisions.push_back(&r);
  return analysis::gates::CollisionsGate(evidence).pass ? 0 : 1;
}

int RunSpecs(const SpecArgs& a) {
  constexpr const char* kPrefix = "tihdp audit specs: ";
  namespace spec = analysis::specifications;
  spec::SpecificationSet specs;
  try {
    specs = spec::LoadSpecifications(a.spec);
  } catch (const std::invalid_argument& e) {  // SpecFileError: file:line: field: reason
    std::fprintf(stderr, "%s%s\n", kPrefix, e.what());
    return 2;
  }
  const std::optional<AuditInputs> in = ResolveAuditInputs(a.in, {"greedy", "prioritized", "oracle"}, kPrefix);
  if (!in || !JsonWritable(a.json, kPrefix)) return 2;
  auto run = RunAudit<spec::SpecificationChecker>(a.in, *in, kPrefix, "specs", [&] {
    return std::make_unique<spec::SpecificationChecker>(specs);
  });
  if (const int* rc = std::get_if<int>(&run)) return *rc;
  const auto& results = std::get<std::vector<spec::SpecReport>>(run);
  std::cout << reports::FormatSpecSummary(results);
  if (!WriteAuditJson(a.json, reports::SpecReportsToJson(results, {a.command, NowUtc()}), kPrefix)) return 2;
  // The exit code is the report's specifications gate on the same evidence.
  analysis::gates::Evidence evidence;
  for (const spec::SpecReport& r : results) evidence.specs.push_back(&r);
  return analysis::gates::SpecificationsGate(evidence).pass ? 0 : 1;
}

void AddOptimality(CLI::App* audit, const std::string& command_line, int* exit_code) {
  auto args = std::make_shared<OptimalityArgs>();
  CLI::App* cmd = audit->add_subcommand(
      "optimality",
      "Compare teams' allocations with the optimal coalition assignment when weights are known "
      "(Cbc), step by step, and their deliveries with the oracle's time-extended plan.\n"
      "Examples:\n"
      "  tihdp audit optimality                       # greedy, prioritized, oracle on "
      "eval_2L1M1H_3R\n"
      "  tihdp audit optimality -t greedy -s eval_3L2M1H_4R -n 128\n"
      "  tihdp audit optimality --policy policies/tihdp/policy.pt -s eval_3L1M1H_3R\n"
      "  tihdp audit optimality --rollouts out/rollouts/train-greedy-seed1.jsonl\n"
      "Exit codes: 0 done, 1 a run stopped (non-finite state), 2 bad input.");
  AddAuditInputOptions(cmd, args->in, "greedy, prioritized, oracle");
  cmd->add_option("--decision-period", args->decision_period,
                  "Compare the allocation every this many control steps")
      ->transform(DecimalInRange(1, 100000))
      ->capture_default_str();
  cmd->add_option("--ilp-time-limit", args->ilp_time_limit,
                  "Cbc time limit per decision (s); a decision that hits it is reported with "
                  "its bound and gap")
      ->check(FiniteTolerance(/*positive=*/true))
      ->capture_default_str();
  cmd->add_option("--json", args->json, "Write the results as JSON here ('' to skip)")
      ->capture_default_str();
  cmd->callback([args, exit_code, &command_line]() {
    args->command = command_line;
    *exit_code = RunOptimality(*args);
  });
}

void AddCollisions(CLI::App* audit, const std::string& command_line, int* exit_code) {
  auto args = std::make_shared<CollisionArgs>();
  CLI::App* cmd = audit->add_subcommand(
      "collisions",
      "Audit rollouts for collisions with FCL: robot-robot, robot vs objects other than its "
      "target, object-object and wall contacts, leaving the arena, penetration, tunnelling "
      "between frames (continuous collision), near misses, minimum clearances, and FCL's "
      "distances cross-checked against the simulator's.\n"
      "Examples:\n"
      "  tihdp audit collisions -t greedy -s eval_3L2M1H_4R -n 128\n"
      "  tihdp audit collisions --rollouts out/r.jsonl --footprint box\n"
      "Exit codes: 0 clean, 1 a contact, penetration, tunnelling pass, disagreement, FCL "
      "error or a run that stopped, 2 bad input.");
  AddAuditInputOptions(cmd, args->in, "greedy, prioritized, oracle");
  cmd->add_option("--footprint", args->footprint,
                  "Robot geometry: the simulator's disc, or the Waffle Pi footprint box (stricter)")
      ->check(CLI::IsMember({"disc", "box"}))
      ->capture_default_str();
  cmd->add_flag("--no-ccd", args->no_ccd, "Check frames only (no continuous collision between them)");
  cmd->add_option("--penetration-tol", args->penetration_tol, "Overlap (m) beyond which a contact is a penetration")
      ->check(FiniteTolerance(/*positive=*/false))
      ->capture_default_str();
  cmd->add_option("--near-miss", args->near_miss, "Clearance (m) below which a pass is a near miss")
      ->check(FiniteTolerance(/*positive=*/false))
      ->capture_default_str();
  cmd->add_option("--json", args->json, "Write the results as JSON here ('' to skip)")
      ->capture_default_str();
  cmd->callback([args, exit_code, &command_line]() {
    args->command = command_line;
    *exit_code = RunCollisions(*args);
  });
}

void AddSpecs(CLI::App* audit, const std::string& command_line, int* exit_code) {
  auto args = std::make_shared<SpecArgs>();
  CLI::App* cmd = audit->add_subcommand(
      "specs",
      "Check safety specifications (signal temporal logic with quantitative robustness, a YAML "
      "file; 'default' is analysis/specifications/default_specs.yaml) on rollouts: robustness per "
      "episode and specification, negative = violated, with its time.\n"
      "Examples:\n"
      "  tihdp audit specs -t greedy -s eval_3L2M1H_4R\n"
      "  tihdp audit specs --specs my_specs.yaml --rollouts out/r.jsonl\n"
      "Exit codes: 0 every specification held, 1 a violation or a run that stopped, 2 bad input.");
  AddAuditInputOptions(cmd, args->in, "greedy, prioritized, oracle");
  // One spelling across commands: --specs is the file (falsify, report), --spec a name in it.
  cmd->add_option("--specs", args->spec, "Specification file, or 'default'")->capture_default_str();
  cmd->add_option("--json", args->json, "Write the results as JSON here ('' to skip)")
      ->capture_default_str();
  cmd->callback([args, exit_code, &command_line]() {
    args->command = command_line;
    *exit_code = RunSpecs(*args);
  });
}

}  // namespace

void AddAuditCommand(CLI::App& app, const std::string& command_line, int* exit_code) {
  CLI::App* audit = app.add_subcommand(
      "audit", "Audits of teams and rollouts: optimality of the allocation, collisions (FCL), "
               "safety specifications (STL)");
  audit->require_subcommand(1);
  AddOptimality(audit, command_line, exit_code);
  AddCollisions(audit, command_line, exit_code);
  AddSpecs(audit, command_line, exit_code);
}

}  // namespace apps
