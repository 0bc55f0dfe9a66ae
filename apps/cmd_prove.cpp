// `tihdp prove`: Z3 proofs that the priority layer's invariants I1-I3 are inductive for the
// projected variant, and replayed counterexamples for the paper's equations as written.

#include <cstdio>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "analysis/proofs/priority_proofs.h"
#include "analysis/proofs/shield_proofs.h"
#include "apps/commands.h"
#include "reports/output.h"
#include "reports/proof_report.h"

namespace apps {
namespace {

struct ProveArgs {
  int max_objects = 8;
  int max_robots = 6;
  unsigned timeout_ms = 30000;
  std::string variant = "both";
  std::string json;
  bool control = false;
  bool quiet = false;
};

int RunProve(const ProveArgs& a) {
  analysis::ProofOptions o;
  o.max_objects = a.max_objects;
  o.max_robots = a.max_robots;
  o.timeout_ms = a.timeout_ms;
  o.include_control = a.control;
  o.variants.clear();
  if (a.variant != "paper") o.variants.push_back(policy::PriorityVariant::kProjected);
  if (a.variant != "projected") o.variants.push_back(policy::PriorityVariant::kPaper);
  // Open the JSON file before hours of solving, so a bad path fails at once (exit 2).
  if (!a.json.empty()) {
    if (const std::string why = reports::CheckWritable(a.json); !why.empty()) {
      std::fprintf(stderr, "tihdp prove: --json: %s\n", why.c_str());
      return 2;
    }
  }
  if (!a.quiet) {
    // One line per size on stderr: short enough for CI logs, and it shows where time goes.
    o.progress = [](const analysis::ProofProgress& p) {
      std::fprintf(stderr, "[%3d/%3d] %-9s M=%d N=%d  %8.1f ms\n", p.done, p.total,
                   std::string(policy::ToString(p.variant)).c_str(), p.num_objects,
                   p.num_robots, p.size_ms);
    };
  }
  const analysis::ProofReport report = analysis::ProvePriorityInvariants(o);
  std::cout << reports::FormatProofReportText(report);
  // The safety shield's invariance argument (analysis/proofs/shield_proofs.h): the three
  // properties proved, the seeded fault refuted.
  bool shield_ok = true;
  std::cout << "\nsafety shield (policy/shield.h), over the reals:\n";
  for (const analysis::ShieldProperty p :
       {analysis::ShieldProperty::kDistanceLemma, analysis::ShieldProperty::kPairInvariance,
        analysis::ShieldProperty::kWallInvariance, analysis::ShieldProperty::kFullBudgetPairs}) {
    const analysis::ShieldProofResult r = analysis::ProveShieldProperty(p, a.timeout_ms);
    const bool expect_proved = p != analysis::ShieldProperty::kFullBudgetPairs;
    const bool ok = expect_proved ? r.proved : r.counterexample;
    shield_ok = shield_ok && ok;
    std::printf("  %-40s %-15s %s (%.2f s)\n", analysis::ToString(p),
                r.proved ? "proved" : r.counterexample ? "counterexample" : "unknown",
                ok ? "as expected" : "NOT as expected", r.seconds);
  }
  std::fflush(stdout);
  if (!a.json.empty()) {
    try {
      reports::WriteFileAtomic(a.json, reports::FormatProofReportJson(report));
    } catch (const std::exception& e) {
      std::fprintf(stderr, "tihdp prove: --json: %s\n", e.what());
      return 2;
    }
    std::cout << "\nJSON: " << a.json << "\n";
  }
  return analysis::IsExpectedState(report) && shield_ok ? 0 : 1;
}

}  // namespace

void AddProveCommand(CLI::App& app, const std::string&, int* exit_code) {
  auto args = std::make_shared<ProveArgs>();
  CLI::App* cmd = app.add_subcommand(
      "prove",
      "Z3 proofs about one priority update: I1-I3 inductive for the projected variant (k_phi in "
      "(0,1) free), replayed counterexamples for the paper variant.\nExit 0 when projected is "
      "proved and every paper size has a counterexample confirmed in C++, 1 otherwise.");
  cmd->add_option("--max-objects", args->max_objects, "Check every M in 1..max")
      ->transform(DecimalInRange(1, 16))
      ->capture_default_str();
  cmd->add_option("--max-robots", args->max_robots, "Check every N in 1..max")
      ->transform(DecimalInRange(1, 16))
      ->capture_default_str();
  cmd->add_option("--timeout-ms", args->timeout_ms,
                  "Z3 timeout per query (a timeout is 'unknown', exit 1)")
      ->transform(DecimalInRange(1, 3600000))
      ->capture_default_str();
  cmd->add_option("--variant", args->variant, "Which variant(s) to check")
      ->check(CLI::IsMember({"paper", "projected", "both"}))
      ->capture_default_str();
  cmd->add_option("--json", args->json, "Also write the report as JSON to this file");
  cmd->add_flag("--control", args->control,
                "Also run a deliberately false property (phi <= 1/2), which must be refuted: a "
                "check that the harness can fail");
  cmd->add_flag("-q,--quiet", args->quiet, "No progress lines");
  cmd->callback([args, exit_code]() { *exit_code = RunProve(*args); });
}

}  // namespace apps
