#pragma once
// The deployment gates and the verdict: logic, not formatting. `tihdp report` and the audits'
// exit codes judge with these, the report only prints them. Each gate judges the audited team
// (the candidate) on the evidence given for it, says in one line what was checked and what was
// found, and fails on any finding and when it has nothing to judge (no evidence is not a pass):
//
//   invariants      every runtime monitor result without a violation, a read error or an
//                   input without step records; and the Z3 proofs of the priority layer in
//                   their expected state (projected proved, paper refuted). Why: the
//                   priority layer's normalization is what the paper's allocation relies on.
//   collisions      every collision audit clean (CollisionReport::clean: no warning or critical
//                   event, FCL and the simulator agree, FCL never threw, a whole trace with
//                   frames). Why: a contact the simulator should not allow is a crash on a robot.
//   specifications  no (episode, specification) violated in the runs, every check whole and
//                   with results, no violating start found by the falsifier, and every worst
//                   case replaying to the robustness it was found with. Why: a falsifier's find
//                   is a counterexample even when the sampled episodes missed it; a worst case
//                   that does not replay is not evidence. The default specifications are
//                   safety only (analysis/specifications/default_specs.yaml).
//   performance     on every scenario the candidate ran: by default its COR interval lies
//                   above the best scripted baseline's (lower end above that upper end), and
//                   the lower ends of its COR / TOCR intervals reach the floors a user set.
//                   Why: a safe team that does nothing passes every safety gate; a deployment
//                   must also be worth it, judged with the same episodes' uncertainty.

#include <optional>
#include <string>
#include <vector>

#include "analysis/collisions/audit.h"
#include "analysis/falsification/falsifier.h"
#include "analysis/monitors/monitors.h"
#include "analysis/proofs/priority_proofs.h"
#include "analysis/run/metrics.h"
#include "analysis/specifications/checker.h"

namespace analysis::gates {

struct Gate {
  std::string name;     ///< "invariants", "collisions", "specifications", "performance".
  bool pass = false;
  std::string summary;  ///< One line: what was checked and what was found.
};

struct Verdict {
  std::vector<Gate> gates;  ///< In the order judged.
  bool pass = false;        ///< Every gate passed (false without gates).
  int exit_code() const { return pass ? 0 : 1; }
};

/// One team's transport result on one scenario (Table III's cell).
struct PerformanceCell {
  std::string scenario, team;
  Interval cor, tocr;
};

/// What the performance gate asks of the candidate, per scenario.
struct PerformanceRequirement {
  /// Its COR interval above the best scripted baseline's (cor.lo > best baseline's cor.hi);
  /// a scenario without a baseline then fails ("nothing to compare with").
  bool above_baselines = true;
  std::optional<double> min_cor;   ///< Lower end of its COR interval at least this.
  std::optional<double> min_tocr;  ///< Lower end of its TOCR interval at least this.
};

/// The evidence about the candidate (not owned: the pointers must outlive the call).
struct Evidence {
  std::string candidate;  ///< Its name in summaries.
  std::vector<const RolloutCheck*> monitors;
  const ProofReport* proofs = nullptr;  ///< nullptr: not run.
  std::vector<const collisions::CollisionReport*> collisions;
  std::vector<const specifications::SpecReport*> specs;
  std::vector<const falsification::FalsificationReport*> falsification;
  std::vector<PerformanceCell> performance;  ///< The candidate's cells.
  std::vector<PerformanceCell> baselines;    ///< The scripted teams' cells.
  PerformanceRequirement requirement;
};

Gate InvariantsGate(const Evidence& e);
Gate CollisionsGate(const Evidence& e);
Gate SpecificationsGate(const Evidence& e);
Gate PerformanceGate(const Evidence& e);

/// The four gates, in that order, and whether all passed.
Verdict Judge(const Evidence& e);

}  // namespace analysis::gates
