// Z3 encoding of one update of the dynamic task-priority layer, and the proof driver
// (see priority_proofs.h). Checks on concrete doubles and the report formats live in
// priority_proofs_check.cpp and priority_proofs_format.cpp.
//
// The encoding, and why it is sound
// ---------------------------------
// Inputs, per query of N robots and M objects: two delivery masks D (before the step) and D'
// (after it, unrelated to D); per robot the priorities phi_i, the target t_i before the update,
// cbar_i in {-1,0,1}^M (two Booleans, not both true), alpha_i, beta_i in {0,1} (Booleans;
// communication is on, so sigma_i = beta_i); and k_phi in (0, 1).
//
// 1. k stays free without k * phi. The update is phi'_l = (1 - k) phi_l + k q_l with the
//    integer q_l = cbar_l + sigma * sum_j d_j^l. Divide by k > 0 and write lambda = (1 - k) / k:
//        phi'_l / k = lambda * phi_l + q_l = psi_l + q_l,   psi := lambda * phi.
//    The solver gets one real lambda > 0 (shared by all robots, as k is) and, per robot, reals
//    psi_l >= 0, 0 on objects delivered before, sum_l psi_l = lambda when some object was
//    undelivered before (psi = 0 otherwise, as phi = 0 then). This is a bijection, not a
//    relaxation: from a model, k = 1 / (1 + lambda) lies in (0, 1) and phi = psi / lambda is on
//    the simplex; from any concrete (phi, k), psi = lambda * phi satisfies the constraints. As
//    lambda ranges over (0, inf), k ranges over all of (0, 1). The pre-state's argmax and its
//    tie-break are invariant under the positive factor lambda, so they are stated on psi.
// 2. The update is computed on r_l := phi'_l / k = psi_l + q_l (0 for objects delivered after).
//    Clamping commutes with the positive factor (max(k r, 0) = k max(r, 0)), and so does the
//    projected variant's branch on the sign of the sum; the normalization phi = phi' / S is
//    unchanged when phi' and S are both divided by k. So the output phi_l equals num_l / den
//    with num_l, den linear in the inputs:
//      kPaper      num_l = r_l, den = sum_m r_m (which may be zero or negative);
//      kProjected  every object delivered: num = 0, den = 1 (the code writes 0 directly);
//                  sum of clamped r > 0:   num_l = max(r_l, 0) (0 if delivered), den = that sum;
//                  otherwise:              num_l = 1 if l is undelivered (0 else),
//                                          den = the number of undelivered objects.
// 3. Statements about phi are turned into statements about (num, den) by exact algebra:
//    phi_l >= 0  <=> (den > 0 and num_l >= 0) or (den < 0 and num_l <= 0);
//    phi_a > phi_b <=> (den > 0 and num_a > num_b) or (den < 0 and num_a < num_b);
//    sum_l phi_l = 1 <=> sum_l num_l = den (den != 0); phi_l = 0 <=> num_l = 0 and den != 0.
//    den = 0 means the code divides by zero: every phi_l is then NaN or +-inf (not finite), so
//    the target loop skips it and every property that talks about a value fails.
// 4. The target after the update is ArgmaxTarget's loop, unrolled: best = -1; for l in order:
//    if l is eligible and finite and (no best yet or phi_l > phi_best) then best = l. Eligible is
//    "undelivered after" in kProjected and every object in kPaper. The property I3 is then the
//    declarative statement (undelivered, >= every undelivered entry, > those of lower index), so
//    the proof checks the code's loop against the specification, not the loop against itself.
//
// Every step is an equivalence, so the query "pre-state invariants and update and not P" is
// satisfiable exactly when a concrete input violates P: unsat proves P for all k in (0, 1), and
// a model is a genuine counterexample. Everything is linear real arithmetic with Booleans
// (no nlsat). What is not modelled: IEEE rounding. The proof is over exact reals; a counterexample
// is replayed in doubles through policy::UpdatePriorities and only counts as confirmed there.
// So that rounding cannot lose the violation (a sum that cancels to exactly 0, a tie), the
// witness search first asks for k = 1/2 or 1/4 and phi on a dyadic grid, where doubles compute
// the update exactly. CompareEncodingWithLayer evaluates the encoding on concrete inputs, so
// tests can check it against the code (and mutations of it are caught there and by the replay).

#include "analysis/proofs/priority_proofs.h"

#include <z3++.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace analysis {
namespace {

using policy::PriorityVariant;
using Clock = std::chrono::steady_clock;
using Exprs = std::vector<z3::expr>;

double MsSince(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

z3::expr AndAll(z3::context& ctx, const Exprs& xs) {
  z3::expr_vector v(ctx);
  for (const z3::expr& x : xs) v.push_back(x);
  return xs.empty() ? ctx.bool_val(true) : z3::mk_and(v);
}

z3::expr OrAll(z3::context& ctx, const Exprs& xs) {
  z3::expr_vector v(ctx);
  for (const z3::expr& x : xs) v.push_back(x);
  return xs.empty() ? ctx.bool_val(false) : z3::mk_or(v);
}

z3::expr SumAll(z3::context& ctx, const Exprs& xs) {
  z3::expr s = ctx.real_val(0);
  for (const z3::expr& x : xs) s = s + x;
  return s;
}

// Comparisons of phi_a = num_a / den and phi_b = num_b / den (one robot, one denominator).
z3::expr PhiGt(const z3::expr& a, const z3::expr& b, const z3::expr& den) {
  return (den > 0 && a > b) || (den < 0 && a < b);
}
z3::expr PhiGe(const z3::expr& a, const z3::expr& b, const z3::expr& den) {
  return (den > 0 && a >= b) || (den < 0 && a <= b);
}
z3::expr PhiNonneg(const z3::expr& a, const z3::expr& den) {
  return (den > 0 && a >= 0) || (den < 0 && a <= 0);
}
z3::expr PhiZero(const z3::expr& a, const z3::expr& den) { return den != 0 && a == 0; }
// phi <= 1/2  <=>  2 num <= den (den > 0), 2 num >= den (den < 0).
z3::expr PhiAtMostHalf(const z3::expr& a, const z3::expr& den) {
  return (den > 0 && 2 * a <= den) || (den < 0 && 2 * a >= den);
}

std::string Name(const char* base, int i, int l = -1) {
  std::string s = std::string(base) + "_" + std::to_string(i);
  return l < 0 ? s : s + "_" + std::to_string(l);
}

/// A solver for these queries. Z3 4.8.12's older simplex-based arithmetic solver
/// (arith.solver = 2) decides them about twice as fast as the default (6) at M = 8, N = 6; both
/// are complete decision procedures for linear real arithmetic, so the choice changes speed,
/// never the answer. A Z3 that no longer knows the setting keeps its default.
z3::solver MakeSolver(z3::context& ctx, unsigned timeout_ms) {
  z3::solver solver(ctx);
  try {
    solver.set("arith.solver", 2u);
  } catch (const z3::exception&) {
  }
  solver.set("timeout", timeout_ms);
  return solver;
}

/// The symbolic update of one environment: inputs, the pre-state invariants as constraints, and
/// the output in (num, den) form (see the file comment, points 1-4).
struct Step {
  explicit Step(z3::context& c) : ctx(c), lambda(c.real_const("lambda")), any_after(c) {}

  z3::context& ctx;
  int N = 0;
  int M = 0;
  z3::expr lambda;  ///< (1 - k) / k > 0.
  Exprs del_before, del_after;                ///< M Booleans.
  Exprs psi, pre_target, cpos, cneg;          ///< N x M: reals, one-hot Booleans, cbar = +1/-1.
  Exprs alpha, beta;                          ///< N Booleans.
  Exprs num;                                  ///< N x M, output numerators.
  Exprs den;                                  ///< N, output denominators.
  Exprs post_target;                          ///< N, the unrolled ArgmaxTarget (real -1..M-1).
  z3::expr any_after;                         ///< Some object undelivered after the step.
  Exprs assumptions;                          ///< Pre-state invariants and input domains.

  const z3::expr& At(const Exprs& v, int i, int l) const { return v[i * M + l]; }
};

Step Encode(z3::context& ctx, PriorityVariant variant, int M, int N) {
  Step s(ctx);
  s.N = N;
  s.M = M;
  Exprs und_before, und_after;
  for (int l = 0; l < M; ++l) {
    s.del_before.push_back(ctx.bool_const(Name("Dbefore", l).c_str()));
    s.del_after.push_back(ctx.bool_const(Name("Dafter", l).c_str()));
    und_before.push_back(!s.del_before[l]);
    und_after.push_back(!s.del_after[l]);
  }
  const z3::expr any_before = OrAll(ctx, und_before);
  s.any_after = OrAll(ctx, und_after);
  s.assumptions.push_back(s.lambda > 0);

  // Pre-state: I1-I3 w.r.t. D, stated on psi = lambda * phi.
  for (int i = 0; i < N; ++i) {
    s.alpha.push_back(ctx.bool_const(Name("alpha", i).c_str()));
    s.beta.push_back(ctx.bool_const(Name("beta", i).c_str()));
    Exprs row, one_hot;
    for (int l = 0; l < M; ++l) {
      s.psi.push_back(ctx.real_const(Name("psi", i, l).c_str()));
      s.pre_target.push_back(ctx.bool_const(Name("T", i, l).c_str()));
      s.cpos.push_back(ctx.bool_const(Name("cplus", i, l).c_str()));
      s.cneg.push_back(ctx.bool_const(Name("cminus", i, l).c_str()));
      const z3::expr& p = s.psi.back();
      s.assumptions.push_back(p >= 0);
      s.assumptions.push_back(z3::implies(s.del_before[l], p == 0));  // I2 before
      s.assumptions.push_back(!(s.cpos.back() && s.cneg.back()));
      row.push_back(p);
      one_hot.push_back(s.pre_target.back());
    }
    // I1 before: on the simplex (scaled by lambda) when something is undelivered; psi = 0
    // otherwise follows from I2.
    s.assumptions.push_back(z3::implies(any_before, SumAll(ctx, row) == s.lambda));
    // I3 before: exactly one target when something is undelivered, none otherwise; it is an
    // undelivered argmax with the lowest-index tie-break.
    s.assumptions.push_back(any_before == OrAll(ctx, one_hot));
    for (int t = 0; t < M; ++t) {
      Exprs spec = {!s.del_before[t]};
      for (int m = 0; m < M; ++m) {
        if (m == t) continue;
        spec.push_back(!(one_hot[t] && one_hot[m]));
        const z3::expr better = m < t ? row[t] > row[m] : row[t] >= row[m];
        spec.push_back(z3::implies(!s.del_before[m], better));
      }
      s.assumptions.push_back(z3::implies(one_hot[t], AndAll(ctx, spec)));
    }
  }

  // Requests: sum_j d_j^l, d_j^l = alpha_j and l = t_j (the target before the update).
  Exprs requests;
  for (int l = 0; l < M; ++l) {
    Exprs terms;
    for (int j = 0; j < N; ++j) {
      terms.push_back(z3::ite(s.alpha[j] && s.At(s.pre_target, j, l), ctx.real_val(1),
                              ctx.real_val(0)));
    }
    requests.push_back(SumAll(ctx, terms));
  }
  z3::expr undelivered_after = ctx.real_val(0);
  for (int l = 0; l < M; ++l) {
    undelivered_after = undelivered_after + z3::ite(s.del_after[l], ctx.real_val(0),
                                                    ctx.real_val(1));
  }

  for (int i = 0; i < N; ++i) {
    // r_l = phi'_l / k.
    Exprs r, clamped;
    for (int l = 0; l < M; ++l) {
      const z3::expr cbar = z3::ite(s.At(s.cpos, i, l), ctx.real_val(1),
                                    z3::ite(s.At(s.cneg, i, l), ctx.real_val(-1), ctx.real_val(0)));
      const z3::expr q = cbar + z3::ite(s.beta[i], requests[l], ctx.real_val(0));
      r.push_back(z3::ite(s.del_after[l], ctx.real_val(0), s.At(s.psi, i, l) + q));
      clamped.push_back(z3::ite(r.back() > 0, r.back(), ctx.real_val(0)));
    }
    z3::expr den = ctx.real_val(0);
    Exprs eligible;
    if (variant == PriorityVariant::kPaper) {
      for (int l = 0; l < M; ++l) s.num.push_back(r[l]);
      den = SumAll(ctx, r);
      eligible.assign(M, ctx.bool_val(true));
    } else {
      const z3::expr sum = SumAll(ctx, clamped);
      for (int l = 0; l < M; ++l) {
        s.num.push_back(z3::ite(!s.any_after || s.del_after[l], ctx.real_val(0),
                                z3::ite(sum > 0, clamped[l], ctx.real_val(1))));
        eligible.push_back(!s.del_after[l]);
      }
      den = z3::ite(!s.any_after, ctx.real_val(1), z3::ite(sum > 0, sum, undelivered_after));
    }
    s.den.push_back(den);
    // ArgmaxTarget, unrolled. "Finite" is den != 0 for every entry of the row at once.
    z3::expr best = ctx.real_val(-1);
    z3::expr best_num = ctx.real_val(0);
    z3::expr has = ctx.bool_val(false);
    for (int l = 0; l < M; ++l) {
      const z3::expr& n = s.num[i * M + l];
      const z3::expr take = eligible[l] && den != 0 && (!has || PhiGt(n, best_num, den));
      best = z3::ite(take, ctx.real_val(l), best);
      best_num = z3::ite(take, n, best_num);
      has = has || take;
    }
    s.post_target.push_back(best);
  }
  return s;
}

/// `property` for robot i after the step, w.r.t. the mask after (D').
z3::expr Holds(const Step& s, ProofProperty property, int i) {
  z3::context& ctx = s.ctx;
  const z3::expr& den = s.den[i];
  const z3::expr& target = s.post_target[i];
  Exprs all;
  switch (property) {
    case ProofProperty::kI1Simplex: {
      Exprs simplex = {den != 0}, zero = {target == -1};
      Exprs nums;
      for (int l = 0; l < s.M; ++l) {
        simplex.push_back(PhiNonneg(s.At(s.num, i, l), den));
        zero.push_back(PhiZero(s.At(s.num, i, l), den));
        nums.push_back(s.At(s.num, i, l));
      }
      simplex.push_back(SumAll(ctx, nums) == den);
      return z3::ite(s.any_after, AndAll(ctx, simplex), AndAll(ctx, zero));
    }
    case ProofProperty::kI2Delivered:
      for (int l = 0; l < s.M; ++l) {
        all.push_back(z3::implies(s.del_after[l], PhiZero(s.At(s.num, i, l), den)));
      }
      return AndAll(ctx, all);
    case ProofProperty::kI3Target: {
      Exprs choices;
      for (int t = 0; t < s.M; ++t) {
        Exprs spec = {target == t, !s.del_after[t]};
        for (int m = 0; m < s.M; ++m) {
          const z3::expr& nt = s.At(s.num, i, t);
          const z3::expr& nm = s.At(s.num, i, m);
          const z3::expr better = m < t ? PhiGt(nt, nm, den) : PhiGe(nt, nm, den);
          spec.push_back(z3::implies(!s.del_after[m], better));
        }
        choices.push_back(AndAll(ctx, spec));
      }
      return z3::ite(s.any_after, OrAll(ctx, choices), target == -1);
    }
    case ProofProperty::kControlFalse:
      for (int l = 0; l < s.M; ++l) all.push_back(PhiAtMostHalf(s.At(s.num, i, l), den));
      return AndAll(ctx, all);
  }
  throw std::logic_error("Holds: unknown property");
}

/// A rational numeral "p/q" or "p" as the nearest double (via long double; the replay decides
/// whether the rounding kept the violation).
double RationalToDouble(const std::string& s) {
  const std::size_t slash = s.find('/');
  const long double p = std::strtold(s.substr(0, slash).c_str(), nullptr);
  if (slash == std::string::npos) return static_cast<double>(p);
  const long double q = std::strtold(s.substr(slash + 1).c_str(), nullptr);
  return static_cast<double>(p / q);
}

std::string NumeralString(const z3::model& model, const z3::expr& e) {
  const z3::expr v = model.eval(e, true);
  std::string s;
  if (!v.is_numeral(s)) throw std::logic_error("model value is not a numeral: " + v.to_string());
  return s;
}

bool IsTrue(const z3::model& model, const z3::expr& e) { return model.eval(e, true).is_true(); }

/// Runs the C++ layer on the counterexample's input and checks the pre-state and the violation.
void Replay(PriorityVariant variant, ProofProperty property, ProofCounterexample& cex) {
  const policy::PriorityInput& in = cex.input;
  const int N = in.num_robots, M = in.num_objects;
  cex.pre_state_valid = true;
  for (ProofProperty p : {ProofProperty::kI1Simplex, ProofProperty::kI2Delivered,
                          ProofProperty::kI3Target}) {
    if (!CheckPriorityProperty(p, N, M, in.phi, in.target, cex.delivered_before).empty()) {
      cex.pre_state_valid = false;
    }
  }
  policy::PriorityConfig config;
  config.variant = variant;
  config.k_phi = cex.k_phi;
  config.communication = true;
  try {
    cex.output = policy::UpdatePriorities(config, in);
  } catch (const std::exception& e) {
    cex.confirmed = false;
    cex.violation.clear();
    cex.witness += std::string(" (UpdatePriorities threw: ") + e.what() + ")";
    return;
  }
  cex.violation = CheckPriorityProperty(property, N, M, cex.output.phi, cex.output.target,
                                        in.delivered);
  cex.confirmed = cex.pre_state_valid && !cex.violation.empty();
}

ProofCounterexample FromModel(const Step& s, const z3::model& model, PriorityVariant variant,
                              ProofProperty property, std::string witness) {
  ProofCounterexample cex;
  cex.witness = std::move(witness);
  const int N = s.N, M = s.M;
  z3::context& ctx = s.ctx;
  cex.k_exact = NumeralString(model, ctx.real_val(1) / (1 + s.lambda));
  cex.k_phi = RationalToDouble(cex.k_exact);
  policy::PriorityInput& in = cex.input;
  in.num_robots = N;
  in.num_objects = M;
  for (int l = 0; l < M; ++l) {
    cex.delivered_before.push_back(IsTrue(model, s.del_before[l]) ? 1 : 0);
    in.delivered.push_back(IsTrue(model, s.del_after[l]) ? 1 : 0);
  }
  for (int i = 0; i < N; ++i) {
    in.alpha.push_back(IsTrue(model, s.alpha[i]) ? 1 : 0);
    in.beta.push_back(IsTrue(model, s.beta[i]) ? 1 : 0);
    int target = -1;
    for (int l = 0; l < M; ++l) {
      // phi = psi / lambda (psi = 0 when everything was delivered, so this is 0 then).
      cex.phi_exact.push_back(NumeralString(model, s.At(s.psi, i, l) / s.lambda));
      in.phi.push_back(RationalToDouble(cex.phi_exact.back()));
      in.cbar.push_back(IsTrue(model, s.At(s.cpos, i, l))   ? 1
                        : IsTrue(model, s.At(s.cneg, i, l)) ? -1
                                                            : 0);
      if (IsTrue(model, s.At(s.pre_target, i, l))) target = l;
    }
    in.target.push_back(target);
  }
  Replay(variant, property, cex);
  return cex;
}

/// True if every value of the witness is a dyadic rational p / 2^e with e <= 20: then the
/// replay's doubles compute (1 - k) phi + k q and its sums exactly, as in the model.
bool IsDyadic(const ProofCounterexample& cex) {
  auto dyadic = [](const std::string& s) {
    const std::size_t slash = s.find('/');
    if (slash == std::string::npos) return true;
    const std::string q = s.substr(slash + 1);
    if (q.size() > 7) return false;
    const long d = std::stol(q);
    return d > 0 && (d & (d - 1)) == 0 && d <= (1L << 20);
  };
  if (!dyadic(cex.k_exact)) return false;
  for (const std::string& p : cex.phi_exact) {
    if (!dyadic(p)) return false;
  }
  return true;
}

/// "k = kn / kd and every phi_i^l on the grid {0, 1/G, ..., 1}": with lambda a constant this is
/// a disjunction of G + 1 equalities per entry (psi = lambda * phi), which keeps the query in
/// linear real arithmetic (no integer variables, which made Z3 much slower here).
z3::expr DyadicGrid(const Step& s, int kn, int kd, int grid) {
  z3::context& ctx = s.ctx;
  const z3::expr lambda = ctx.real_val(kd - kn) / ctx.real_val(kn);  // (1 - k) / k
  Exprs all = {s.lambda == lambda};
  for (const z3::expr& psi : s.psi) {
    Exprs points;
    for (int n = 0; n <= grid; ++n) points.push_back(psi * grid == lambda * n);
    all.push_back(OrAll(ctx, points));
  }
  return AndAll(ctx, all);
}

/// Picks a readable counterexample whose doubles keep the violation (any model of the main
/// query is a counterexample already; this only chooses among them). Preferences, in order:
///   1. an undelivered object after the step, masks unchanged by it, every sum nonzero (so the
///      violation is a finite wrong value rather than 0/0; only asked for I1 and the control,
///      as I2 and I3 can only fail through a zero sum, see below),
///   2. undelivered object and masks unchanged, 3. an undelivered object (all delivered gives
///      0/0 in kPaper: true but uninformative), 4. no preference (the main query itself).
/// Within a preference, values whose doubles are exact come first: k = 1/2 with phi on the
/// grid 1/4, then 1/16, then k = 1/4 with 1/16 (dyadic rationals: (1 - k) phi + k q and its
/// sums are then computed without rounding, so the replay mirrors the exact model); then any
/// model the replay confirms. The first confirmed witness is taken.
/// Why I2/I3 skip preference 1: with a nonzero sum, delivered entries are 0 / sum = 0 (I2), and
/// the row sums to 1 with delivered entries 0, so the maximum is an undelivered entry > 0 and
/// the paper's argmax over all objects picks the undelivered argmax (I3). Asking for it would
/// only make Z3 prove that (seconds at M = 8, N = 6) before moving on.
ProofCounterexample FindWitness(const Step& s, z3::solver& solver, PriorityVariant variant,
                                ProofProperty property, const z3::model& main_model,
                                std::string* note) {
  z3::context& ctx = s.ctx;
  Exprs same_masks, finite;
  for (int l = 0; l < s.M; ++l) same_masks.push_back(s.del_before[l] == s.del_after[l]);
  for (int i = 0; i < s.N; ++i) finite.push_back(s.den[i] != 0);
  const z3::expr same = AndAll(ctx, same_masks), sums = AndAll(ctx, finite);
  const bool finite_possible =
      property == ProofProperty::kI1Simplex || property == ProofProperty::kControlFalse;
  std::vector<std::pair<std::string, z3::expr>> levels;
  if (finite_possible) {
    levels.emplace_back("undelivered object, masks unchanged, nonzero sums",
                        s.any_after && same && sums);
  }
  levels.emplace_back("undelivered object, masks unchanged", s.any_after && same);
  levels.emplace_back("undelivered object", s.any_after);
  levels.emplace_back("none", ctx.bool_val(true));
  struct Shape {
    int kn, kd, grid;  // grid 0: no constraint
  };
  const Shape shapes[] = {{1, 2, 4}, {1, 2, 16}, {1, 4, 16}, {0, 0, 0}};
  std::optional<ProofCounterexample> fallback;
  for (const auto& [what, constraint] : levels) {
    solver.push();
    solver.add(constraint);
    for (const Shape& shape : shapes) {
      solver.push();
      std::string how = "solver model";
      if (shape.grid > 0) {
        solver.add(DyadicGrid(s, shape.kn, shape.kd, shape.grid));
        how = "k = " + std::to_string(shape.kn) + "/" + std::to_string(shape.kd) +
              " and phi on the grid 1/" + std::to_string(shape.grid) + " asked for";
      }
      const bool sat = solver.check() == z3::sat;
      std::optional<ProofCounterexample> cex;
      if (sat) cex = FromModel(s, solver.get_model(), variant, property, how);
      solver.pop();
      if (!cex) continue;
      if (cex->confirmed) {
        solver.pop();
        *note = "witness preference: " + what + (IsDyadic(*cex) ? "; exact in doubles" : "");
        return std::move(*cex);
      }
      if (!fallback) fallback = std::move(cex);
    }
    solver.pop();
  }
  *note = "no witness was confirmed by the replay";
  if (!fallback) fallback = FromModel(s, main_model, variant, property, "solver model");
  return std::move(*fallback);
}

/// The exact rational value of a double, through its exact decimal expansion (glibc prints
/// every digit on request; 800 significant digits cover any double).
z3::expr ExactReal(z3::context& ctx, double x) {
  char buf[1200];
  std::snprintf(buf, sizeof buf, "%.800g", x);
  std::string s = buf;
  const std::size_t e = s.find_first_of("eE");
  if (e == std::string::npos) return ctx.real_val(s.c_str());
  // Z3 does not parse exponents: scale by 10^exponent explicitly.
  const int exponent = std::stoi(s.substr(e + 1));
  z3::expr v = ctx.real_val(s.substr(0, e).c_str());
  const z3::expr ten = ctx.real_val(10);
  for (int k = 0; k < std::abs(exponent); ++k) v = exponent > 0 ? v * ten : v / ten;
  return v;
}

void Validate(const char* function, int num_objects, int num_robots) {
  if (num_objects < 1 || num_robots < 1) {
    throw std::invalid_argument(std::string(function) +
                                ": need at least one object and one robot (got M = " +
                                std::to_string(num_objects) + ", N = " +
                                std::to_string(num_robots) + ")");
  }
}

}  // namespace

ProofResult ProvePriorityProperty(ProofProperty property, PriorityVariant variant,
                                  int num_objects, int num_robots, unsigned timeout_ms) {
  Validate("ProvePriorityProperty", num_objects, num_robots);
  ProofResult result;
  result.property = property;
  result.variant = variant;
  result.num_objects = num_objects;
  result.num_robots = num_robots;

  z3::context ctx;
  const Step s = Encode(ctx, variant, num_objects, num_robots);
  z3::solver solver = MakeSolver(ctx, timeout_ms);
  for (const z3::expr& a : s.assumptions) solver.add(a);
  Exprs violated;
  for (int i = 0; i < num_robots; ++i) violated.push_back(!Holds(s, property, i));
  solver.push();
  solver.add(OrAll(ctx, violated));  // some robot violates the property after the step

  const Clock::time_point t0 = Clock::now();
  const z3::check_result r = solver.check();
  result.solver_ms = MsSince(t0);
  if (r == z3::unsat) {
    // Guard against a vacuous proof: the pre-state constraints alone must have a model.
    solver.pop();
    const z3::check_result pre = solver.check();
    result.outcome = pre == z3::sat ? ProofOutcome::kProved : ProofOutcome::kUnknown;
    result.note = pre == z3::sat ? "" : "vacuous: the pre-state constraints have no model";
    return result;
  }
  if (r == z3::unknown) {
    result.outcome = ProofOutcome::kUnknown;
    result.note = "solver: " + solver.reason_unknown();
    return result;
  }

  result.outcome = ProofOutcome::kCounterexample;
  const Clock::time_point t1 = Clock::now();
  const z3::model main_model = solver.get_model();
  result.counterexample = FindWitness(s, solver, variant, property, main_model, &result.note);
  result.witness_ms = MsSince(t1);
  return result;
}

std::string CompareEncodingWithLayer(const policy::PriorityConfig& config,
                                     const policy::PriorityInput& in,
                                     const std::vector<unsigned char>& delivered_before) {
  if (!config.communication) {
    throw std::invalid_argument("CompareEncodingWithLayer: the encoding assumes communication on");
  }
  const policy::PriorityOutput out = policy::UpdatePriorities(config, in);  // validates `in`
  const int N = in.num_robots, M = in.num_objects;
  Validate("CompareEncodingWithLayer", M, N);
  if (delivered_before.size() != static_cast<std::size_t>(M)) {
    throw std::invalid_argument("CompareEncodingWithLayer: delivered_before has " +
                                std::to_string(delivered_before.size()) + " entries, expected " +
                                std::to_string(M));
  }
  z3::context ctx;
  const Step s = Encode(ctx, config.variant, M, N);
  z3::solver solver = MakeSolver(ctx, 60000);
  for (const z3::expr& a : s.assumptions) solver.add(a);
  const z3::expr k = ExactReal(ctx, config.k_phi);
  const z3::expr lambda = (1 - k) / k;
  solver.add(s.lambda == lambda);
  for (int l = 0; l < M; ++l) {
    solver.add(s.del_before[l] == ctx.bool_val(delivered_before[l] != 0));
    solver.add(s.del_after[l] == ctx.bool_val(in.delivered[l] != 0));
  }
  for (int i = 0; i < N; ++i) {
    solver.add(s.alpha[i] == ctx.bool_val(in.alpha[i] == 1));
    solver.add(s.beta[i] == ctx.bool_val(in.beta[i] == 1));
    for (int l = 0; l < M; ++l) {
      const std::size_t il = static_cast<std::size_t>(i) * M + l;
      solver.add(s.psi[il] == lambda * ExactReal(ctx, in.phi[il]));
      solver.add(s.pre_target[il] == ctx.bool_val(in.target[i] == l));
      solver.add(s.cpos[il] == ctx.bool_val(in.cbar[il] == 1));
      solver.add(s.cneg[il] == ctx.bool_val(in.cbar[il] == -1));
    }
  }
  if (solver.check() != z3::sat) {
    return "the encoding has no model for this input: the pre-state does not satisfy I1-I3 "
           "exactly (w.r.t. delivered_before), or the encoding is wrong";
  }
  const z3::model model = solver.get_model();
  for (int i = 0; i < N; ++i) {
    const std::string robot = "robot " + std::to_string(i) + ": ";
    const double den = RationalToDouble(NumeralString(model, s.den[i]));
    for (int l = 0; l < M; ++l) {
      const double cpp = out.phi[static_cast<std::size_t>(i) * M + l];
      if (den == 0) {
        if (std::isfinite(cpp)) {
          return robot + "encoding divides by 0 but C++ phi[" + std::to_string(l) + "] = " +
                 std::to_string(cpp);
        }
        continue;
      }
      const double enc = RationalToDouble(NumeralString(model, s.At(s.num, i, l) / s.den[i]));
      if (!(std::fabs(enc - cpp) <= 1e-12 * std::max(1.0, std::fabs(enc)))) {
        return robot + "phi[" + std::to_string(l) + "]: encoding " + std::to_string(enc) +
               ", C++ " + std::to_string(cpp);
      }
    }
    const int target = static_cast<int>(std::lround(
        RationalToDouble(NumeralString(model, s.post_target[i]))));
    if (target != out.target[i]) {
      return robot + "target: encoding " + std::to_string(target) + ", C++ " +
             std::to_string(out.target[i]);
    }
  }
  return "";
}

ProofReport ProvePriorityInvariants(const ProofOptions& options) {
  if (options.max_objects < 1 || options.max_robots < 1) {
    throw std::invalid_argument("ProvePriorityInvariants: max_objects and max_robots must be at "
                                "least 1 (got " + std::to_string(options.max_objects) + ", " +
                                std::to_string(options.max_robots) + ")");
  }
  if (options.variants.empty()) {
    throw std::invalid_argument("ProvePriorityInvariants: no variant to check");
  }
  ProofReport report;
  report.z3_version = Z3_get_full_version();
  report.options = options;
  report.options.progress = nullptr;
  std::vector<ProofProperty> properties = {ProofProperty::kI1Simplex,
                                           ProofProperty::kI2Delivered, ProofProperty::kI3Target};
  if (options.include_control) properties.push_back(ProofProperty::kControlFalse);
  const Clock::time_point t0 = Clock::now();
  ProofProgress progress;
  progress.total =
      static_cast<int>(options.variants.size()) * options.max_objects * options.max_robots;
  for (PriorityVariant variant : options.variants) {
    for (int m = 1; m <= options.max_objects; ++m) {
      for (int n = 1; n <= options.max_robots; ++n) {
        double size_ms = 0;
        for (ProofProperty p : properties) {
          report.results.push_back(ProvePriorityProperty(p, variant, m, n, options.timeout_ms));
          size_ms += report.results.back().solver_ms + report.results.back().witness_ms;
        }
        progress.variant = variant;
        progress.num_objects = m;
        progress.num_robots = n;
        progress.done += 1;
        progress.size_ms = size_ms;
        if (options.progress) options.progress(progress);
      }
    }
  }
  report.total_ms = MsSince(t0);
  return report;
}

}  // namespace analysis
