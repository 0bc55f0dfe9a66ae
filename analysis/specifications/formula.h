#pragma once
// Signal temporal logic over the signals of signals.h, with quantitative robustness
// (Donzé & Maler, "Robust satisfaction of temporal logic over real-valued signals", 2010),
// evaluated on a discrete trace: one sample per control step.
//
// Syntax (keywords are lower case; symbols as alternatives):
//   formula   := implies
//   implies   := or [ ("implies" | "->") implies ]          right associative
//   or        := and { ("or" | "||") and }
//   and       := until { ("and" | "&&") until }
//   until     := unary [ "until" [interval] unary ]
//   unary     := ("not" | "!") unary
//              | ("always" | "G") [interval] unary
//              | ("eventually" | "F") [interval] unary
//              | "(" formula ")" | atom
//   atom      := signal ("<" | "<=" | ">" | ">=") number
//   interval  := "[" number "," (number | "inf") "]"        seconds, relative, 0 <= a <= b
// Without an interval a temporal operator covers the rest of the episode ([0, inf]).
//
// Robustness rho(phi, k) at sample k (t_k its time):
//   x >= c, x > c: x_k - c;   x <= c, x < c: c - x_k   (strictness does not change the value)
//   not p: -rho(p);  p and q: min;  p or q: max;  p implies q: max(-rho(p), rho(q))
//   always[a,b] p:     min of rho(p, j) over samples j with t_j - t_k in [a, b]
//   eventually[a,b] p: max of the same
//   p until[a,b] q:    max over such j of min(rho(q, j), min_{k <= i < j} rho(p, i))
// A window holding no sample (past the end of the episode) gives +inf for always and -inf for
// eventually and until: nothing can be observed to hold there. A trace is judged as recorded;
// an episode cut short is not extrapolated. rho > 0: satisfied robustly; rho < 0: violated.

#include <limits>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "analysis/specifications/signals.h"

namespace analysis::specifications {

/// A formula string that does not parse. what() reads "col <c>: <reason>"; column() is 1-based
/// in the formula text.
class FormulaError : public std::invalid_argument {
 public:
  FormulaError(int column, const std::string& reason);
  int column() const { return column_; }
  const std::string& reason() const { return reason_; }

 private:
  int column_;
  std::string reason_;
};

enum class Op { kAtom, kNot, kAnd, kOr, kImplies, kAlways, kEventually, kUntil };
enum class Cmp { kLess, kLessEqual, kGreater, kGreaterEqual };

struct Node {
  Op op = Op::kAtom;
  Signal signal = Signal::kTime;  ///< Atoms.
  Cmp cmp = Cmp::kGreaterEqual;   ///< Atoms.
  double constant = 0;            ///< Atoms.
  double a_s = 0;                 ///< Temporal operators: window [a, b] in seconds.
  double b_s = std::numeric_limits<double>::infinity();
  int left = -1;                  ///< Operand (unary), left operand (binary).
  int right = -1;                 ///< Right operand (binary).
};

/// A parsed formula: nodes, children before parents, the root last.
struct Formula {
  std::string text;               ///< As written.
  std::vector<Node> nodes;
  int root() const { return static_cast<int>(nodes.size()) - 1; }
};

/// Parses `text`. @throws FormulaError naming the column and the offending token.
Formula ParseFormula(std::string_view text);

/// The formula in canonical, fully parenthesised form (round-trips through ParseFormula).
std::string ToString(const Formula& formula);

/// rho(formula, k) for every sample k of `trace`.
/// @pre formula has a root; trace has at least one sample.
/// @throws std::invalid_argument if the trace is empty or the formula has no nodes.
std::vector<double> RobustnessSignal(const Formula& formula, const Trace& trace);

/// rho(formula, 0): the robustness of the episode. Cost O(nodes * T * window) at most.
/// @throws std::invalid_argument as RobustnessSignal.
double Robustness(const Formula& formula, const Trace& trace);

/// Where a violation shows. For a root `always[a,b] p` (the usual safety form): the first time
/// in the window where rho(p) < 0 (`first_s`) and the time of the minimum (`worst_s`). For a root
/// `eventually[a,b] p` or `until`: the end of the window clipped to the trace (the deadline
/// passed without p), both fields. Any other root: t = 0 (the formula is judged there).
/// NaN in both if rho(formula, 0) >= 0.
struct ViolationTime {
  double first_s = std::numeric_limits<double>::quiet_NaN();
  double worst_s = std::numeric_limits<double>::quiet_NaN();
};

struct Evaluation {
  double robustness = 0;  ///< rho(formula, 0).
  bool violated = false;  ///< robustness < 0.
  ViolationTime when;
};

/// Robustness, verdict and violation time of `formula` on `trace`.
/// @throws std::invalid_argument as RobustnessSignal.
Evaluation Evaluate(const Formula& formula, const Trace& trace);

}  // namespace analysis::specifications
