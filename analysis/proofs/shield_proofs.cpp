#include "analysis/proofs/shield_proofs.h"

#include <z3++.h>

#include <chrono>

namespace analysis {

const char* ToString(ShieldProperty p) {
  switch (p) {
    case ShieldProperty::kDistanceLemma: return "distance lemma";
    case ShieldProperty::kPairInvariance: return "pair invariance";
    case ShieldProperty::kWallInvariance: return "wall invariance";
    case ShieldProperty::kFullBudgetPairs: return "full budget per robot (seeded fault)";
  }
  return "?";
}

ShieldProofResult ProveShieldProperty(ShieldProperty property, unsigned timeout_ms) {
  const auto start = std::chrono::steady_clock::now();
  z3::context ctx;
  z3::solver s(ctx);
  z3::params params(ctx);
  params.set("timeout", timeout_ms);
  s.set(params);
  // Positions: x_i = 0, x_j = p. Displacements d_i, d_j. dist = |p| > 0, dist2 = |p + d_j - d_i|.
  const z3::expr px = ctx.real_const("px"), py = ctx.real_const("py");
  const z3::expr dix = ctx.real_const("dix"), diy = ctx.real_const("diy");
  const z3::expr djx = ctx.real_const("djx"), djy = ctx.real_const("djy");
  const z3::expr dist = ctx.real_const("dist"), dist2 = ctx.real_const("dist2");
  const z3::expr ai = ctx.real_const("ai"), aj = ctx.real_const("aj");
  s.add(dist > 0 && dist * dist == px * px + py * py);
  const z3::expr qx = px + djx - dix, qy = py + djy - diy;
  s.add(dist2 >= 0 && dist2 * dist2 == qx * qx + qy * qy);
  // Approach of i towards j: u . d_i <= ai, i.e. p . d_i <= ai |p|; of j towards i: -u . d_j <= aj.
  s.add(px * dix + py * diy <= ai * dist);
  s.add(-(px * djx + py * djy) <= aj * dist);
  s.add(ai >= 0 && aj >= 0);
  ShieldProofResult r;
  r.property = property;
  if (property == ShieldProperty::kDistanceLemma) {
    s.add(!(dist2 >= dist - ai - aj));
  } else {
    const z3::expr gamma = ctx.real_const("gamma"), c = ctx.real_const("c");  // c: radii + clearance
    s.add(gamma > 0 && gamma <= 1 && c >= 0);
    const z3::expr h = dist - c, h2 = dist2 - c;
    s.add(h >= 0);  // in the safe set
    if (property == ShieldProperty::kPairInvariance) {
      s.add(ai <= gamma * h / 2 && aj <= gamma * h / 2);
    } else if (property == ShieldProperty::kWallInvariance) {
      s.add(ai <= gamma * h && aj == 0);  // the wall does not move
    } else {
      s.add(ai <= gamma * h && aj <= gamma * h);
    }
    s.add(!(h2 >= (1 - gamma) * h));
  }
  const z3::check_result res = s.check();
  r.proved = res == z3::unsat;
  r.counterexample = res == z3::sat;
  if (r.counterexample) r.model = s.get_model().to_string();
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return r;
}

}  // namespace analysis
