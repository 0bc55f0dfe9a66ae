#include "analysis/gates/gates.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <set>
#include <sstream>

namespace analysis::gates {
namespace {

std::string Count(long long n, const std::string& what) {
  return std::to_string(n) + " " + what + (n == 1 ? "" : "s");
}

std::string Metres(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4f m", x);
  return buf;
}

}  // namespace

Gate InvariantsGate(const Evidence& e) {
  Gate g{"invariants", false, ""};
  long long violations = 0, empty = 0;
  std::string errors;
  std::set<std::string> monitors;
  for (const RolloutCheck* c : e.monitors) {
    for (const MonitorResult& m : c->monitors) {
      monitors.insert(m.id);
      violations += m.violations;
    }
    if (!c->error.empty()) errors += " " + c->error;
    if (c->error.empty() && c->steps == 0) ++empty;
  }
  std::vector<std::string> problems;
  const bool proofs_ok = e.proofs != nullptr && IsExpectedState(*e.proofs, &problems);
  int proved = 0, refuted = 0, unknown = 0;
  if (e.proofs != nullptr) {
    for (const ProofResult& r : e.proofs->results) {
      (r.outcome == ProofOutcome::kProved    ? proved
       : r.outcome == ProofOutcome::kUnknown ? unknown
                                             : refuted) += 1;
    }
  }
  const bool inputs = !e.monitors.empty();
  g.pass = inputs && violations == 0 && errors.empty() && empty == 0 && proofs_ok;
  std::ostringstream s;
  if (!inputs) {
    s << "monitors not run";
  } else {
    s << Count(static_cast<long long>(monitors.size()), "monitor") << " on " << e.candidate << ", "
      << Count(violations, "violation");
    if (!errors.empty()) s << "; read errors:" << errors;
    if (empty > 0) s << "; " << Count(empty, "input") << " without step records";
  }
  if (e.proofs != nullptr) {
    s << "; proofs: " << proved << " proved, " << refuted << " counterexamples, " << unknown
      << " unknown ("
      << (proofs_ok ? "as expected: projected proved, paper refuted"
                    : "NOT as expected" + (problems.empty() ? std::string() : ": " + problems.front()))
      << ")";
  } else {
    s << "; proofs not run";
  }
  g.summary = s.str();
  return g;
}

Gate CollisionsGate(const Evidence& e) {
  Gate g{"collisions", false, ""};
  bool clean = true;
  long long episodes = 0, warnings = 0, critical = 0, disagreements = 0, fcl = 0;
  std::string errors;
  double min_rr = INFINITY;
  for (const collisions::CollisionReport* c : e.collisions) {
    clean = clean && c->clean();
    episodes += c->summary.episodes;
    warnings += c->summary.by_severity[static_cast<int>(collisions::Severity::kWarning)];
    critical += c->summary.by_severity[static_cast<int>(collisions::Severity::kCritical)];
    disagreements += c->cross_check.over_tolerance;
    fcl += static_cast<long long>(c->fcl_errors.size());
    if (!c->error.empty()) errors += " " + c->error;
    min_rr = std::min(min_rr, c->summary.min_clearance_m[static_cast<int>(collisions::PairClass::kRobotRobot)]);
  }
  g.pass = !e.collisions.empty() && clean;
  std::ostringstream s;
  if (e.collisions.empty()) {
    s << "not run";
  } else {
    s << e.candidate << ": " << Count(warnings, "warning") << ", " << Count(critical, "critical event")
      << " over " << Count(episodes, "episode") << "; smallest robot-robot clearance "
      << (std::isfinite(min_rr) ? Metres(min_rr) : std::string("none in range"));
    if (disagreements > 0) s << "; " << Count(disagreements, "FCL/simulator disagreement");
    if (fcl > 0) s << "; " << Count(fcl, "FCL error");
    if (!errors.empty()) s << "; stopped:" << errors;
    if (episodes == 0) s << "; no frames audited";
  }
  g.summary = s.str();
  return g;
}

Gate SpecificationsGate(const Evidence& e) {
  Gate g{"specifications", false, ""};
  int violations = 0;
  bool whole = true;
  std::set<std::string> violated;
  for (const specifications::SpecReport* r : e.specs) {
    violations += r->total_violations();
    whole = whole && r->error.empty() && !r->results.empty();
    for (const specifications::SpecSummary& s : r->specs) {
      if (s.violations > 0) violated.insert(s.name);
    }
  }
  int falsified = 0, not_replayed = 0;
  for (const falsification::FalsificationReport* f : e.falsification) {
    if (f->violated()) {
      ++falsified;
      violated.insert(f->spec);
    }
    // A worst case that does not replay to the same robustness is a finding of its own.
    if (f->replay_robustness != f->worst_robustness) ++not_replayed;
  }
  g.pass = !e.specs.empty() && whole && violations == 0 && falsified == 0 && not_replayed == 0;
  std::ostringstream s;
  if (e.specs.empty()) {
    s << "not run";
  } else {
    s << e.candidate << ": " << Count(violations, "(episode, specification) violation");
    if (!violated.empty()) {
      s << " (";
      bool first = true;
      for (const std::string& v : violated) s << (first ? "" : ", ") << v, first = false;
      s << ")";
    }
    if (!whole) s << "; a check stopped early or had no episodes";
    s << "; falsification: " << falsified << " of " << e.falsification.size()
      << " searches found a violating start";
    if (not_replayed > 0) s << ", " << not_replayed << " worst case(s) did NOT replay exactly";
  }
  g.summary = s.str();
  return g;
}

Gate PerformanceGate(const Evidence& e) {
  Gate g{"performance", false, ""};
  const PerformanceRequirement& r = e.requirement;
  std::ostringstream s;
  if (e.performance.empty()) {
    g.summary = "not run";
    return g;
  }
  if (!r.above_baselines && !r.min_cor && !r.min_tocr) {
    g.summary = "no requirement set";
    return g;
  }
  char buf[256];
  std::vector<std::string> failed;
  for (const PerformanceCell& c : e.performance) {
    if (r.above_baselines) {
      const PerformanceCell* best = nullptr;
      for (const PerformanceCell& b : e.baselines) {
        if (b.scenario == c.scenario && (best == nullptr || b.cor.value > best->cor.value)) best = &b;
      }
      if (best == nullptr) {
        failed.push_back(c.scenario + ": no scripted baseline to compare with");
      } else if (!(c.cor.lo > best->cor.hi)) {
        std::snprintf(buf, sizeof buf, ": COR [%.3f, %.3f] not above %s's [%.3f, %.3f]",
                      c.cor.lo, c.cor.hi, best->team.c_str(), best->cor.lo, best->cor.hi);
        failed.push_back(c.scenario + buf);
      }
    }
    if (r.min_cor && !(c.cor.lo >= *r.min_cor)) {
      std::snprintf(buf, sizeof buf, ": COR lower end %.3f below the floor %.3f", c.cor.lo, *r.min_cor);
      failed.push_back(c.scenario + buf);
    }
    if (r.min_tocr && !(c.tocr.lo >= *r.min_tocr)) {
      std::snprintf(buf, sizeof buf, ": TOCR lower end %.3f below the floor %.3f", c.tocr.lo,
                    *r.min_tocr);
      failed.push_back(c.scenario + buf);
    }
  }
  g.pass = failed.empty();
  s << e.candidate << " on " << Count(static_cast<long long>(e.performance.size()), "scenario")
    << " against";
  if (r.above_baselines) s << " the best scripted baseline's COR interval";
  if (r.min_cor) s << (r.above_baselines ? "," : "") << " COR floor " << *r.min_cor;
  if (r.min_tocr) s << (r.above_baselines || r.min_cor ? "," : "") << " TOCR floor " << *r.min_tocr;
  if (failed.empty()) {
    s << ": met everywhere";
  } else {
    s << ": " << Count(static_cast<long long>(failed.size()), "shortfall") << " (" << failed.front();
    if (failed.size() > 1) s << "; ...";
    s << ")";
  }
  g.summary = s.str();
  return g;
}

Verdict Judge(const Evidence& e) {
  Verdict v;
  v.gates = {InvariantsGate(e), CollisionsGate(e), SpecificationsGate(e), PerformanceGate(e)};
  v.pass = !v.gates.empty();
  for (const Gate& g : v.gates) v.pass = v.pass && g.pass;
  return v;
}

}  // namespace analysis::gates
