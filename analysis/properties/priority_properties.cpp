#include "analysis/properties/priority_properties.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <ostream>
#include <sstream>
#include <stdexcept>

namespace analysis::properties {
namespace {

using policy::PriorityOutput;
using policy::PriorityVariant;

constexpr double kInf = std::numeric_limits<double>::infinity();

// Full precision, so a value printed in a message reads back bit-exactly.
std::string Num(double x) {
  std::ostringstream os;
  os.precision(17);
  os << x;
  return os.str();
}

std::string RowText(std::span<const double> row) {
  std::string s = "{";
  for (std::size_t l = 0; l < row.size(); ++l) s += (l ? ", " : "") + Num(row[l]);
  return s + "}";
}

std::span<const double> RowOf(const std::vector<double>& v, int i, int M) {
  return {v.data() + static_cast<std::size_t>(i) * M, static_cast<std::size_t>(M)};
}

std::string Describe(const PriorityOutput& out, int N, int M) {
  std::string s = "phi_raw={";
  for (int i = 0; i < N && out.phi_raw.size() == static_cast<std::size_t>(N) * M; ++i) {
    s += (i ? ", " : "") + RowText(RowOf(out.phi_raw, i, M));
  }
  s += "}, phi={";
  for (int i = 0; i < N && out.phi.size() == static_cast<std::size_t>(N) * M; ++i) {
    s += (i ? ", " : "") + RowText(RowOf(out.phi, i, M));
  }
  s += "}, target={";
  for (std::size_t i = 0; i < out.target.size(); ++i) {
    s += (i ? ", " : "") + std::to_string(out.target[i]);
  }
  s += "}, requests={";
  for (std::size_t l = 0; l < out.requests.size(); ++l) {
    s += (l ? ", " : "") + std::to_string(out.requests[l]);
  }
  return s + "}";
}

std::string Robot(int i) { return "robot " + std::to_string(i) + ": "; }
std::string At(int i, int l) { return "phi[" + std::to_string(i) + "][" + std::to_string(l) + "]"; }

// Distance of q to the nearest integer.
double IntegerDistance(double q) { return std::abs(q - std::round(q)); }

bool Near(double a, double b) {
  return std::abs(a - b) <= kEquivarianceTolerance * std::max(std::abs(a), std::abs(b)) + 1e-300;
}

// NaN-aware bitwise-value equality for the exactly equivariant quantities.
bool Same(double a, double b) { return (std::isnan(a) && std::isnan(b)) || a == b; }

UpdateCase Permute(const UpdateCase& c, const std::vector<int>& perm) {
  UpdateCase p = c;
  const int N = c.state.num_robots, M = c.state.num_objects;
  for (int i = 0; i < N; ++i) {
    for (int l = 0; l < M; ++l) {
      const std::size_t from = static_cast<std::size_t>(i) * M + l;
      const std::size_t to = static_cast<std::size_t>(i) * M + perm[l];
      p.state.phi[to] = c.state.phi[from];
      p.step.cbar[to] = c.step.cbar[from];
    }
    p.state.target[i] = c.state.target[i] < 0 ? c.state.target[i] : perm[c.state.target[i]];
  }
  for (int l = 0; l < M; ++l) {
    p.state.delivered[perm[l]] = c.state.delivered[l];
    p.step.delivered[perm[l]] = c.step.delivered[l];
  }
  return p;
}

}  // namespace

std::string_view ToString(Invariant inv) {
  switch (inv) {
    case Invariant::kI1Simplex:
      return "I1 simplex";
    case Invariant::kI2Delivered:
      return "I2 delivered";
    case Invariant::kI3Target:
      return "I3 target";
    case Invariant::kI4Finite:
      return "I4 finite";
  }
  return "?";
}

std::optional<std::string> CheckInvariant(Invariant inv, const PriorityOutput& out, int N, int M,
                                          std::span<const unsigned char> delivered) {
  const std::size_t nm = static_cast<std::size_t>(N) * M;
  if (out.phi.size() != nm || out.phi_raw.size() != nm ||
      out.target.size() != static_cast<std::size_t>(N) ||
      delivered.size() != static_cast<std::size_t>(M)) {
    return "output sizes do not match N = " + std::to_string(N) + ", M = " + std::to_string(M);
  }
  int undelivered = 0;
  for (unsigned char d : delivered) undelivered += d == 0;
  for (int i = 0; i < N; ++i) {
    const auto row = RowOf(out.phi, i, M);
    const auto raw = RowOf(out.phi_raw, i, M);
    const int target = out.target[i];
    switch (inv) {
      case Invariant::kI1Simplex: {
        if (undelivered == 0) {
          for (int l = 0; l < M; ++l) {
            if (!(row[l] == 0))
              return Robot(i) + "every object delivered but " + At(i, l) + " = " + Num(row[l]);
          }
          if (target != -1)
            return Robot(i) + "every object delivered but target = " + std::to_string(target);
          break;
        }
        double sum = 0;
        for (int l = 0; l < M; ++l) {
          if (!(row[l] >= 0)) return Robot(i) + At(i, l) + " = " + Num(row[l]) + " is not >= 0";
          sum += row[l];
        }
        if (!(std::abs(sum - 1) <= kSimplexTolerance)) {
          return Robot(i) + "sum_l phi = " + Num(sum) + ", off 1 by more than " +
                 Num(kSimplexTolerance) + " (phi = " + RowText(row) + ")";
        }
        break;
      }
      case Invariant::kI2Delivered:
        for (int l = 0; l < M; ++l) {
          if (delivered[l] && !(row[l] == 0)) {
            return Robot(i) + "object " + std::to_string(l) + " is delivered but " + At(i, l) +
                   " = " + Num(row[l]);
          }
        }
        break;
      case Invariant::kI3Target: {
        if (undelivered == 0) {
          if (target != -1)
            return Robot(i) + "every object delivered but target = " + std::to_string(target);
          break;
        }
        const int expected = ReferenceArgmax(row, delivered);
        if (expected < 0) {
          return Robot(i) + "target = " + std::to_string(target) +
                 " but no undelivered object has a finite "
                 "priority (phi = " +
                 RowText(row) + ")";
        }
        if (target != expected) {
          std::string what = target < 0 || target >= M
                                 ? std::string("none")
                                 : std::to_string(target) +
                                       (delivered[target] ? " (delivered)" : "") +
                                       " with phi = " + Num(row[target]);
          return Robot(i) + "target = " + what +
                 ", but the lowest-index argmax over the undelivered objects is " +
                 std::to_string(expected) + " with phi = " + Num(row[expected]) +
                 " (phi = " + RowText(row) + ")";
        }
        break;
      }
      case Invariant::kI4Finite:
        for (int l = 0; l < M; ++l) {
          if (!std::isfinite(raw[l]))
            return Robot(i) + "phi'[" + std::to_string(i) + "][" + std::to_string(l) +
                   "] = " + Num(raw[l]);
          if (!std::isfinite(row[l])) return Robot(i) + At(i, l) + " = " + Num(row[l]);
        }
        break;
    }
  }
  return std::nullopt;
}

PriorityOutput AsOutput(const PriorityState& s) {
  PriorityOutput o;
  o.phi = s.phi;
  o.phi_raw = s.phi;
  o.target = s.target;
  o.requests.assign(s.num_objects, 0);
  return o;
}

PriorityOutput Run(const UpdateCase& c) {
  return policy::UpdatePriorities(c.config, ToInput(c.state, c.step));
}

PriorityState NextState(const PriorityState& before, const PriorityOutput& out,
                        const std::vector<unsigned char>& delivered) {
  return PriorityState{before.num_robots, before.num_objects, out.phi, out.target, delivered};
}

int CommandResponseSteps(double k, double x0) {
  if (x0 > 0.5) return 0;
  const double a = k / (1 - k);
  return static_cast<int>(std::floor((0.5 - x0) / a)) + 1;
}

double CommandTieDistance(double k, double x0) {
  if (x0 > 0.5) return kInf;
  return IntegerDistance((0.5 - x0) * (1 - k) / k);
}

int RequestResponseSteps(double k, double x0, double y0, bool object_wins_ties) {
  if (x0 > y0 || (x0 == y0 && object_wins_ties)) return 0;
  return static_cast<int>(std::floor(std::log1p(y0 - x0) / -std::log1p(-k))) + 1;
}

double RequestTieDistance(double k, double x0, double y0) {
  if (x0 >= y0) return kInf;
  return IntegerDistance(std::log1p(y0 - x0) / -std::log1p(-k));
}

void ProjectedUpdatePreserves(Invariant inv) {
  const UpdateCase c = *GenValidUpdate(PriorityVariant::kProjected);
  const int N = c.state.num_robots, M = c.state.num_objects;
  const PriorityOutput out = Run(c);
  if (inv == Invariant::kI1Simplex) {
    // Coverage of the interesting branches (printed by RapidCheck as a distribution).
    UpdateCase paper = c;
    paper.config.variant = PriorityVariant::kPaper;
    const PriorityOutput unclamped = Run(paper);
    bool reentered = false, newly = false, clamped = false, fallback = false, all = true;
    for (int l = 0; l < M; ++l) {
      reentered |= c.state.delivered[l] && !c.step.delivered[l];
      newly |= !c.state.delivered[l] && c.step.delivered[l];
      all &= c.step.delivered[l] != 0;
    }
    for (int i = 0; i < N; ++i) {
      double sum = 0;
      for (int l = 0; l < M; ++l) {
        clamped |=
            !c.step.delivered[l] && unclamped.phi_raw[static_cast<std::size_t>(i) * M + l] < 0;
        sum += out.phi_raw[static_cast<std::size_t>(i) * M + l];
      }
      fallback |= !all && sum == 0;
    }
    RC_CLASSIFY(reentered, "object re-entered");
    RC_CLASSIFY(newly, "object delivered");
    RC_CLASSIFY(all, "all delivered");
    RC_CLASSIFY(clamped, "clamped");
    RC_CLASSIFY(fallback, "uniform fallback");
  }
  if (auto v = CheckInvariant(inv, out, N, M, c.step.delivered)) {
    RC_FAIL(std::string(ToString(inv)) + " violated: " + *v + "\n  output: " + Describe(out, N, M));
  }
}

void ProjectedTrajectoryPreserves(Invariant inv) {
  const TrajectoryCase c = *GenTrajectory(PriorityVariant::kProjected, 30);
  const int N = c.start.num_robots, M = c.start.num_objects;
  if (auto v = CheckInvariant(inv, AsOutput(c.start), N, M, c.start.delivered)) {
    RC_FAIL("start state violates " + std::string(ToString(inv)) + ": " + *v);
  }
  PriorityState s = c.start;
  for (std::size_t t = 0; t < c.steps.size(); ++t) {
    const PriorityOutput out = policy::UpdatePriorities(c.config, ToInput(s, c.steps[t]));
    if (auto v = CheckInvariant(inv, out, N, M, c.steps[t].delivered)) {
      RC_FAIL(std::string(ToString(inv)) + " violated after step " + std::to_string(t + 1) + ": " +
              *v + "\n  output: " + Describe(out, N, M));
    }
    s = NextState(s, out, c.steps[t].delivered);
  }
}

void ProjectedRestoresInvariants() {
  const UpdateCase c = *GenArbitraryUpdate(PriorityVariant::kProjected);
  const PriorityOutput out = Run(c);
  for (Invariant inv : kAllInvariants) {
    if (auto v =
            CheckInvariant(inv, out, c.state.num_robots, c.state.num_objects, c.step.delivered)) {
      RC_FAIL(std::string(ToString(inv)) + " violated: " + *v +
              "\n  output: " + Describe(out, c.state.num_robots, c.state.num_objects));
    }
  }
}

void RejectsNonFinite() {
  const PoisonedCase p = *GenPoisonedCase();
  UpdateCase c = p.base;
  std::vector<std::string> expected = {"UpdatePriorities: "};
  if (p.poison_index < 0) {
    c.config.k_phi = p.poison;
    expected.push_back("k_phi must lie in (0, 1)");
  } else {
    c.state.phi[p.poison_index] = p.poison;
    expected.push_back("phi[" + std::to_string(p.poison_index) + "] is not finite");
  }
  expected.push_back(std::to_string(p.poison));  // the offending value: nan, -nan, inf, -inf
  try {
    const PriorityOutput out = Run(c);
    RC_FAIL("accepted a non-finite input; output: " +
            Describe(out, c.state.num_robots, c.state.num_objects));
  } catch (const std::invalid_argument& e) {
    const std::string msg = e.what();
    for (const std::string& part : expected) {
      if (msg.find(part) == std::string::npos) {
        RC_FAIL("message '" + msg + "' does not contain '" + part + "'");
      }
    }
  }
}

void PermutationEquivariance(PriorityVariant variant) {
  const bool arbitrary = variant == PriorityVariant::kPaper || *rc::gen::arbitrary<bool>();
  const PermutationCase pc = *GenPermutationCase(variant, arbitrary);
  const UpdateCase& c = pc.base;
  const auto& perm = pc.perm;
  const int N = c.state.num_robots, M = c.state.num_objects;
  const PriorityOutput out = Run(c);
  const PriorityOutput outp = Run(Permute(c, perm));
  for (int l = 0; l < M; ++l) {
    if (outp.requests[perm[l]] != out.requests[l]) {
      RC_FAIL("requests of object " + std::to_string(l) + " (renamed " + std::to_string(perm[l]) +
              ") differ: " + std::to_string(out.requests[l]) + " vs " +
              std::to_string(outp.requests[perm[l]]));
    }
  }
  bool tie = false;
  for (int i = 0; i < N; ++i) {
    for (int l = 0; l < M; ++l) {
      const std::size_t a = static_cast<std::size_t>(i) * M + l,
                        b = static_cast<std::size_t>(i) * M + perm[l];
      if (!Same(out.phi_raw[a], outp.phi_raw[b])) {
        RC_FAIL("phi' of " + Robot(i) + "object " + std::to_string(l) + ": " + Num(out.phi_raw[a]) +
                " vs renamed " + Num(outp.phi_raw[b]));
      }
      if (variant == PriorityVariant::kProjected && !Near(out.phi[a], outp.phi[b])) {
        RC_FAIL("phi of " + Robot(i) + "object " + std::to_string(l) + ": " + Num(out.phi[a]) +
                " vs renamed " + Num(outp.phi[b]));
      }
    }
    if (variant != PriorityVariant::kProjected) continue;
    const int t = out.target[i], tp = outp.target[i];
    if (t < 0 || tp < 0) {
      RC_ASSERT(t == tp);
      continue;
    }
    const auto row = RowOf(out.phi, i, M);
    const auto rowp = RowOf(outp.phi, i, M);
    double second = -kInf;
    for (int l = 0; l < M; ++l) {
      if (l != t && !c.step.delivered[l]) second = std::max(second, row[l]);
    }
    if (!Near(row[t], second)) {
      if (tp != perm[t]) {
        RC_FAIL(Robot(i) + "unique argmax " + std::to_string(t) + " renamed to " +
                std::to_string(perm[t]) + " but the renamed update picks " + std::to_string(tp));
      }
    } else {
      tie = true;  // tie-breaking by lowest index is not invariant under renaming
      if (!Near(rowp[perm[t]], rowp[tp])) {
        RC_FAIL(Robot(i) + "renamed old target " + std::to_string(perm[t]) + " (phi " +
                Num(rowp[perm[t]]) + ") is not near the new maximum " + Num(rowp[tp]));
      }
    }
  }
  RC_CLASSIFY(tie, "argmax tie");
}

void CheckResponse(const ResponseCase& c) {
  if (auto f = ResponseFailure(c)) RC_FAIL(*f);
}

std::optional<std::string> ResponseFailure(const ResponseCase& c) {
  const int T = c.expected_steps, horizon = T + 3, M = c.start.num_objects;
  PriorityState s = c.start;
  std::vector<int> targets = {s.target[c.robot]};
  std::vector<std::string> rows = {RowText(RowOf(s.phi, c.robot, M))};
  for (int t = 1; t <= horizon; ++t) {
    const PriorityOutput out = policy::UpdatePriorities(c.config, ToInput(s, c.held));
    s = NextState(s, out, c.held.delivered);
    targets.push_back(s.target[c.robot]);
    rows.push_back(RowText(RowOf(s.phi, c.robot, M)));
  }
  auto trace = [&] {
    std::string text =
        "\n  robot " + std::to_string(c.robot) + " over steps 0.." + std::to_string(horizon) + ":";
    for (int t = 0; t <= horizon; ++t) {
      text += "\n    step " + std::to_string(t) + ": target " + std::to_string(targets[t]) +
              ", phi " + rows[t];
    }
    return text;
  };
  for (int t = T; t <= horizon; ++t) {
    if (targets[t] != c.object) {
      return "target at step " + std::to_string(t) + " is " + std::to_string(targets[t]) +
             ", expected " + std::to_string(c.object) + " from step T = " + std::to_string(T) +
             trace();
    }
  }
  if (c.tight && T > 0 && targets[T - 1] == c.object) {
    return "target is already " + std::to_string(c.object) +
           " at step T - 1 = " + std::to_string(T - 1) + ": the closed form is not tight" + trace();
  }
  return std::nullopt;
}

void CommandResponsivenessTight() { CheckResponse(*GenCommandResponseTwoSupport()); }
void CommandResponsivenessBound() { CheckResponse(*GenCommandResponseAnyStart()); }
void CommandResponsivenessUniform() { CheckResponse(*GenCommandResponseUniform()); }
void RequestResponsiveness() { CheckResponse(*GenRequestResponse()); }

void MapCommandsMatchesDefinition() {
  const NeighbourCommands n = *GenNeighbourCommands();
  const std::vector<int> cbar = policy::MapCommands(n.num_objects, n.ids, n.c);
  std::vector<int> expected(n.num_objects, 0);
  for (std::size_t k = 0; k < n.ids.size(); ++k) {
    if (n.ids[k] >= 0) expected[n.ids[k]] = n.c[k];
  }
  RC_ASSERT(cbar == expected);
}

std::string_view ToString(PaperFlaw flaw) {
  switch (flaw) {
    case PaperFlaw::kAny:
      return "any";
    case PaperFlaw::kNegativePriority:
      return "negative priority";
    case PaperFlaw::kNegativeNormalizer:
      return "negative normalizer";
    case PaperFlaw::kZeroNormalizer:
      return "zero normalizer";
    case PaperFlaw::kDeliveredTarget:
      return "delivered target";
  }
  return "?";
}

std::ostream& operator<<(std::ostream& os, const CounterexampleReport& r) {
  os << "paper variant, " << ToString(r.invariant) << " (" << ToString(r.flaw) << "): ";
  if (!r.found) {
    return os << "no counterexample in " << r.tests << " cases (seed " << r.seed << ")";
  }
  const int N = r.input.state.num_robots, M = r.input.state.num_objects;
  return os << "counterexample after " << r.tests << " cases and " << r.shrinks << " shrinks (seed "
            << r.seed << ")\n  input: " << r.input << "\n  output: " << Describe(r.output, N, M)
            << "\n  violation: " << r.violation;
}

namespace {

bool AllFinite(const PriorityOutput& out) {
  return std::all_of(out.phi.begin(), out.phi.end(), [](double x) { return std::isfinite(x); });
}

// Whether the output of `c` shows `flaw` (the invariant is checked separately).
bool HasFlaw(PaperFlaw flaw, const UpdateCase& c, const PriorityOutput& out) {
  const int N = c.state.num_robots, M = c.state.num_objects;
  auto row_sum = [&](int i) {
    double s = 0;
    for (int l = 0; l < M; ++l) s += out.phi_raw[static_cast<std::size_t>(i) * M + l];
    return s;
  };
  switch (flaw) {
    case PaperFlaw::kAny:
      return true;
    case PaperFlaw::kNegativePriority:
      return AllFinite(out) &&
             std::any_of(out.phi.begin(), out.phi.end(), [](double x) { return x < 0; });
    case PaperFlaw::kNegativeNormalizer:
      for (int i = 0; i < N; ++i) {
        if (row_sum(i) < 0 && AllFinite(out)) return true;
      }
      return false;
    case PaperFlaw::kZeroNormalizer:
      for (int i = 0; i < N; ++i) {
        if (row_sum(i) == 0) return true;
      }
      return false;
    case PaperFlaw::kDeliveredTarget:
      for (int i = 0; i < N; ++i) {
        if (out.target[i] >= 0 && c.step.delivered[out.target[i]]) return true;
      }
      return false;
  }
  return false;
}

}  // namespace

CounterexampleReport FindPaperCounterexample(Invariant inv, PaperFlaw flaw, std::uint64_t seed,
                                             int max_tests) {
  // Why a fixed-seed loop over the public Gen/Shrinkable API rather than rc::check on the
  // negated property: rc::check takes its seed and test count from RC_PARAMS, so a user's
  // RC_PARAMS="max_success=5" could make "the flaw is found" flaky, and it reports the
  // counterexample only as text. Here the search is reproducible bit for bit, the budget is
  // ours, and the shrunk input comes back typed, ready to be replayed and printed.
  constexpr int kMaxShrinks = 10000;
  CounterexampleReport r;
  r.invariant = inv;
  r.flaw = flaw;
  r.seed = seed;
  const rc::Gen<UpdateCase> gen = flaw == PaperFlaw::kDeliveredTarget
                                      ? GenArbitraryUpdate(PriorityVariant::kPaper)
                                      : GenValidUpdate(PriorityVariant::kPaper);
  auto violation = [inv, flaw](const UpdateCase& c) -> std::optional<std::string> {
    const PriorityOutput out = Run(c);
    if (!HasFlaw(flaw, c, out)) return std::nullopt;
    return CheckInvariant(inv, out, c.state.num_robots, c.state.num_objects, c.step.delivered);
  };
  rc::Random random(seed);
  for (int t = 0; t < max_tests; ++t) {
    // Sizes sweep 0..100 like rc::check's, so small cases come first.
    rc::Shrinkable<UpdateCase> s = gen(random.split(), t % (rc::kNominalSize + 1));
    if (!violation(s.value())) continue;
    r.found = true;
    r.tests = t + 1;
    for (bool progress = true; progress && r.shrinks < kMaxShrinks;) {
      progress = false;
      rc::Seq<rc::Shrinkable<UpdateCase>> candidates = s.shrinks();
      while (rc::Maybe<rc::Shrinkable<UpdateCase>> next = candidates.next()) {
        if (violation(next->value())) {
          s = *next;
          ++r.shrinks;
          progress = true;
          break;
        }
      }
    }
    r.input = s.value();
    r.output = Run(r.input);
    r.violation = *violation(r.input);
    return r;
  }
  r.tests = max_tests;
  return r;
}

}  // namespace analysis::properties
