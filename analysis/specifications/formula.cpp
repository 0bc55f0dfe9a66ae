#include "analysis/specifications/formula.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <limits>

namespace analysis::specifications {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr int kMaxDepth = 64;          // nesting of operators and parentheses
constexpr std::size_t kMaxLength = 4096;
// Sample times are multiples of the control period in floating point (0.1 * 400 need not be
// exactly 40): window bounds are compared with this slack (s), far below any control period.
constexpr double kTimeSlack = 1e-9;

// ---------------------------------------------------------------------------------------------
// Lexer.

enum class Tok { kEnd, kIdent, kNumber, kLParen, kRParen, kLBracket, kRBracket, kComma,
                 kLess, kLessEqual, kGreater, kGreaterEqual, kNot, kAnd, kOr, kImplies };

struct Token {
  Tok kind = Tok::kEnd;
  std::string text;
  int col = 1;
  double number = 0;
};

std::string Shown(std::string_view s) {
  std::string out;
  for (char ch : s.substr(0, 40)) {
    const auto c = static_cast<unsigned char>(ch);
    out += (c < 0x20 || c == 0x7f) ? '?' : ch;
  }
  if (s.size() > 40) out += "...";
  return out;
}

std::string Describe(const Token& t) {
  return t.kind == Tok::kEnd ? std::string("end of formula") : "'" + Shown(t.text) + "'";
}

bool IsIdentStart(char c) { return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || c == '_'; }
bool IsIdentChar(char c) { return IsIdentStart(c) || (c >= '0' && c <= '9'); }
bool IsDigit(char c) { return c >= '0' && c <= '9'; }

std::vector<Token> Lex(std::string_view s) {
  std::vector<Token> out;
  std::size_t i = 0;
  while (i < s.size()) {
    const char c = s[i];
    if (c == ' ' || c == '\t' || c == '\n' || c == '\r') {
      ++i;
      continue;
    }
    Token t;
    t.col = static_cast<int>(i) + 1;
    auto sym = [&](Tok k, std::size_t n) {
      t.kind = k;
      t.text = std::string(s.substr(i, n));
      i += n;
    };
    const char next = i + 1 < s.size() ? s[i + 1] : '\0';
    if (IsIdentStart(c)) {
      std::size_t j = i;
      while (j < s.size() && IsIdentChar(s[j])) ++j;
      t.kind = Tok::kIdent;
      t.text = std::string(s.substr(i, j - i));
      i = j;
    } else if (IsDigit(c) || c == '.' || ((c == '-' || c == '+') && (IsDigit(next) || next == '.'))) {
      std::size_t j = i + ((c == '-' || c == '+') ? 1 : 0);
      while (j < s.size() && (IsDigit(s[j]) || s[j] == '.')) ++j;
      if (j < s.size() && (s[j] == 'e' || s[j] == 'E')) {
        std::size_t k = j + 1;
        if (k < s.size() && (s[k] == '-' || s[k] == '+')) ++k;
        if (k < s.size() && IsDigit(s[k])) {
          j = k;
          while (j < s.size() && IsDigit(s[j])) ++j;
        }
      }
      while (j < s.size() && IsIdentChar(s[j])) ++j;  // "0.05m": one bad token, not two
      t.text = std::string(s.substr(i, j - i));
      const char* first = t.text.data() + (t.text[0] == '+' ? 1 : 0);
      const char* last = t.text.data() + t.text.size();
      const auto [end, ec] = std::from_chars(first, last, t.number);
      if (ec != std::errc() || end != last || !std::isfinite(t.number)) {
        throw FormulaError(t.col, "malformed number '" + Shown(t.text) + "'");
      }
      t.kind = Tok::kNumber;
      i = j;
    } else if (c == '(') { sym(Tok::kLParen, 1);
    } else if (c == ')') { sym(Tok::kRParen, 1);
    } else if (c == '[') { sym(Tok::kLBracket, 1);
    } else if (c == ']') { sym(Tok::kRBracket, 1);
    } else if (c == ',') { sym(Tok::kComma, 1);
    } else if (c == '<' && next == '=') { sym(Tok::kLessEqual, 2);
    } else if (c == '<') { sym(Tok::kLess, 1);
    } else if (c == '>' && next == '=') { sym(Tok::kGreaterEqual, 2);
    } else if (c == '>') { sym(Tok::kGreater, 1);
    } else if (c == '-' && next == '>') { sym(Tok::kImplies, 2);
    } else if (c == '&' && next == '&') { sym(Tok::kAnd, 2);
    } else if (c == '|' && next == '|') { sym(Tok::kOr, 2);
    } else if (c == '!') { sym(Tok::kNot, 1);
    } else {
      throw FormulaError(t.col, "unexpected character '" + Shown(s.substr(i, 1)) + "'");
    }
    if (t.kind == Tok::kIdent) {
      if (t.text == "not") t.kind = Tok::kNot;
      if (t.text == "and") t.kind = Tok::kAnd;
      if (t.text == "or") t.kind = Tok::kOr;
      if (t.text == "implies") t.kind = Tok::kImplies;
    }
    out.push_back(std::move(t));
  }
  Token end;
  end.col = static_cast<int>(s.size()) + 1;
  out.push_back(end);
  return out;
}

// ---------------------------------------------------------------------------------------------
// Recursive-descent parser (grammar in formula.h).

class Parser {
 public:
  explicit Parser(std::vector<Token> tokens) : tokens_(std::move(tokens)) {}

  Formula Run(std::string_view text) {
    formula_.text = std::string(text);
    if (Peek().kind == Tok::kEnd) throw FormulaError(1, "empty formula");
    Implies();
    if (Peek().kind != Tok::kEnd) {
      throw FormulaError(Peek().col, "unexpected " + Describe(Peek()) + " after a complete formula");
    }
    return std::move(formula_);
  }

 private:
  const Token& Peek() const { return tokens_[pos_]; }
  const Token& Take() { return tokens_[pos_ < tokens_.size() - 1 ? pos_++ : pos_]; }
  bool IsWord(const char* w) const { return Peek().kind == Tok::kIdent && Peek().text == w; }

  int Add(Node n) {
    formula_.nodes.push_back(n);
    return static_cast<int>(formula_.nodes.size()) - 1;
  }

  struct Depth {
    explicit Depth(Parser& p) : p_(p) {
      if (++p_.depth_ > kMaxDepth) {
        throw FormulaError(p_.Peek().col, "formula nested deeper than " + std::to_string(kMaxDepth) +
                                              " levels");
      }
    }
    ~Depth() { --p_.depth_; }
    Parser& p_;
  };

  int Implies() {
    Depth d(*this);
    const int left = Or();
    if (Peek().kind != Tok::kImplies) return left;
    Take();
    const int right = Implies();
    return Add({.op = Op::kImplies, .left = left, .right = right});
  }
  int Or() {
    int left = And();
    while (Peek().kind == Tok::kOr) {
      Take();
      const int right = And();
      left = Add({.op = Op::kOr, .left = left, .right = right});
    }
    return left;
  }
  int And() {
    int left = Until();
    while (Peek().kind == Tok::kAnd) {
      Take();
      const int right = Until();
      left = Add({.op = Op::kAnd, .left = left, .right = right});
    }
    return left;
  }
  int Until() {
    const int left = Unary();
    if (!IsWord("until")) return left;
    Take();
    Node n{.op = Op::kUntil};
    Interval(n);
    n.left = left;
    n.right = Unary();
    return Add(n);
  }
  int Unary() {
    Depth d(*this);
    const Token& t = Peek();
    if (t.kind == Tok::kNot) {
      Take();
      const int operand = Unary();
      return Add({.op = Op::kNot, .left = operand});
    }
    if (IsWord("always") || IsWord("G") || IsWord("eventually") || IsWord("F")) {
      Node n{.op = (t.text == "always" || t.text == "G") ? Op::kAlways : Op::kEventually};
      Take();
      Interval(n);
      n.left = Unary();
      return Add(n);
    }
    if (t.kind == Tok::kLParen) {
      const int open_col = t.col;
      Take();
      const int inner = Implies();
      if (Peek().kind != Tok::kRParen) {
        throw FormulaError(Peek().col, "expected ')' to close '(' at col " + std::to_string(open_col) +
                                           ", got " + Describe(Peek()));
      }
      Take();
      return inner;
    }
    return Atom();
  }
  void Interval(Node& n) {
    if (Peek().kind != Tok::kLBracket) return;
    const int open_col = Take().col;
    const Token a = Take();
    if (a.kind != Tok::kNumber) {
      throw FormulaError(a.col, "expected the interval's lower bound (seconds), got " + Describe(a));
    }
    if (Peek().kind != Tok::kComma) {
      throw FormulaError(Peek().col, "expected ',' in the interval, got " + Describe(Peek()));
    }
    Take();
    const Token b = Take();
    double bv = b.number;
    if (b.kind == Tok::kIdent && b.text == "inf") {
      bv = kInf;
    } else if (b.kind != Tok::kNumber) {
      throw FormulaError(b.col, "expected the interval's upper bound (seconds or inf), got " + Describe(b));
    }
    if (Peek().kind != Tok::kRBracket) {
      throw FormulaError(Peek().col, "expected ']' to close '[' at col " + std::to_string(open_col) +
                                         ", got " + Describe(Peek()));
    }
    Take();
    if (a.number < 0) {
      throw FormulaError(a.col, "interval lower bound " + a.text + " s is negative");
    }
    if (bv < a.number) {
      throw FormulaError(open_col, "interval [" + a.text + ", " + b.text +
                                       "]: the lower bound exceeds the upper bound");
    }
    n.a_s = a.number;
    n.b_s = bv;
  }
  int Atom() {
    const Token name = Take();
    if (name.kind != Tok::kIdent) {
      throw FormulaError(name.col, "expected a signal, 'not', 'always', 'eventually' or '(', got " +
                                       Describe(name));
    }
    Node n{.op = Op::kAtom};
    if (!SignalByName(name.text, &n.signal)) {
      throw FormulaError(name.col, "unknown signal '" + Shown(name.text) + "' (known: " +
                                       KnownSignals() + ")");
    }
    const Token cmp = Take();
    switch (cmp.kind) {
      case Tok::kLess: n.cmp = Cmp::kLess; break;
      case Tok::kLessEqual: n.cmp = Cmp::kLessEqual; break;
      case Tok::kGreater: n.cmp = Cmp::kGreater; break;
      case Tok::kGreaterEqual: n.cmp = Cmp::kGreaterEqual; break;
      default:
        throw FormulaError(cmp.col, "expected a comparison (<, <=, >, >=) after '" + name.text +
                                        "', got " + Describe(cmp));
    }
    const Token value = Take();
    if (value.kind != Tok::kNumber) {
      throw FormulaError(value.col, "expected a number after '" + cmp.text + "', got " + Describe(value));
    }
    n.constant = value.number;
    return Add(n);
  }

  std::vector<Token> tokens_;
  std::size_t pos_ = 0;
  int depth_ = 0;
  Formula formula_;
};

std::string Number(double v) {
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

std::string Window(const Node& n) {
  if (n.a_s == 0 && std::isinf(n.b_s)) return "";
  return "[" + Number(n.a_s) + ", " + Number(n.b_s) + "]";
}

std::string Print(const Formula& f, int id) {
  const Node& n = f.nodes[static_cast<std::size_t>(id)];
  static constexpr const char* kCmp[] = {"<", "<=", ">", ">="};
  switch (n.op) {
    case Op::kAtom:
      return "(" + std::string(SignalName(n.signal)) + " " + kCmp[static_cast<int>(n.cmp)] + " " +
             Number(n.constant) + ")";
    case Op::kNot: return "(not " + Print(f, n.left) + ")";
    case Op::kAnd: return "(" + Print(f, n.left) + " and " + Print(f, n.right) + ")";
    case Op::kOr: return "(" + Print(f, n.left) + " or " + Print(f, n.right) + ")";
    case Op::kImplies: return "(" + Print(f, n.left) + " implies " + Print(f, n.right) + ")";
    case Op::kAlways: return "(always" + Window(n) + " " + Print(f, n.left) + ")";
    case Op::kEventually: return "(eventually" + Window(n) + " " + Print(f, n.left) + ")";
    case Op::kUntil:
      return "(" + Print(f, n.left) + " until" + Window(n) + " " + Print(f, n.right) + ")";
  }
  return "";
}

/// Samples j with t_j - t_k in [a, b]: [lo, hi), possibly empty.
std::pair<int, int> WindowOf(const Trace& trace, int k, const Node& n) {
  const auto& t = trace.time_s;
  const double from = t[static_cast<std::size_t>(k)] + n.a_s - kTimeSlack;
  const double to = t[static_cast<std::size_t>(k)] + n.b_s + kTimeSlack;
  const int lo = static_cast<int>(std::lower_bound(t.begin() + k, t.end(), from) - t.begin());
  const int hi = static_cast<int>(std::upper_bound(t.begin() + lo, t.end(), to) - t.begin());
  return {lo, hi};
}

std::vector<std::vector<double>> AllSignals(const Formula& f, const Trace& trace) {
  if (f.nodes.empty()) throw std::invalid_argument("robustness of an empty formula");
  if (trace.size() == 0 || trace.samples.size() != trace.time_s.size()) {
    throw std::invalid_argument("robustness on an empty trace (" + std::to_string(trace.size()) +
                                " samples)");
  }
  const int T = trace.size();
  std::vector<std::vector<double>> rho(f.nodes.size());
  for (std::size_t id = 0; id < f.nodes.size(); ++id) {
    const Node& n = f.nodes[id];
    std::vector<double>& out = rho[id];
    out.resize(static_cast<std::size_t>(T));
    const std::vector<double>* p = n.left >= 0 ? &rho[static_cast<std::size_t>(n.left)] : nullptr;
    const std::vector<double>* q = n.right >= 0 ? &rho[static_cast<std::size_t>(n.right)] : nullptr;
    for (int k = 0; k < T; ++k) {
      const auto K = static_cast<std::size_t>(k);
      double v = 0;
      switch (n.op) {
        case Op::kAtom: {
          const double x = trace.samples[K][static_cast<std::size_t>(n.signal)];
          v = (n.cmp == Cmp::kGreater || n.cmp == Cmp::kGreaterEqual) ? x - n.constant : n.constant - x;
          break;
        }
        case Op::kNot: v = -(*p)[K]; break;
        case Op::kAnd: v = std::min((*p)[K], (*q)[K]); break;
        case Op::kOr: v = std::max((*p)[K], (*q)[K]); break;
        case Op::kImplies: v = std::max(-(*p)[K], (*q)[K]); break;
        case Op::kAlways:
        case Op::kEventually: {
          const auto [lo, hi] = WindowOf(trace, k, n);
          const bool always = n.op == Op::kAlways;
          v = always ? kInf : -kInf;
          for (int j = lo; j < hi; ++j) {
            const double r = (*p)[static_cast<std::size_t>(j)];
            v = always ? std::min(v, r) : std::max(v, r);
          }
          break;
        }
        case Op::kUntil: {
          const auto [lo, hi] = WindowOf(trace, k, n);
          double hold = kInf;  // min of rho(p, i) over k <= i < j
          for (int i = k; i < lo; ++i) hold = std::min(hold, (*p)[static_cast<std::size_t>(i)]);
          v = -kInf;
          for (int j = lo; j < hi; ++j) {
            v = std::max(v, std::min((*q)[static_cast<std::size_t>(j)], hold));
            hold = std::min(hold, (*p)[static_cast<std::size_t>(j)]);
          }
          break;
        }
      }
      out[K] = v;
    }
  }
  return rho;
}

}  // namespace

FormulaError::FormulaError(int column, const std::string& reason)
    : std::invalid_argument("col " + std::to_string(column) + ": " + reason),
      column_(column),
      reason_(reason) {}

Formula ParseFormula(std::string_view text) {
  if (text.size() > kMaxLength) {
    throw FormulaError(1, "formula longer than " + std::to_string(kMaxLength) + " characters");
  }
  return Parser(Lex(text)).Run(text);
}

std::string ToString(const Formula& formula) {
  return formula.nodes.empty() ? std::string() : Print(formula, formula.root());
}

std::vector<double> RobustnessSignal(const Formula& formula, const Trace& trace) {
  return AllSignals(formula, trace).back();
}

double Robustness(const Formula& formula, const Trace& trace) {
  return RobustnessSignal(formula, trace)[0];
}

Evaluation Evaluate(const Formula& formula, const Trace& trace) {
  const std::vector<std::vector<double>> rho = AllSignals(formula, trace);
  Evaluation e;
  e.robustness = rho.back()[0];
  e.violated = e.robustness < 0;
  if (!e.violated) return e;
  const Node& root = formula.nodes.back();
  const auto& t = trace.time_s;
  if (root.op == Op::kAlways) {
    const auto [lo, hi] = WindowOf(trace, 0, root);
    const std::vector<double>& p = rho[static_cast<std::size_t>(root.left)];
    int worst = lo;
    for (int j = lo; j < hi; ++j) {
      const auto J = static_cast<std::size_t>(j);
      if (std::isnan(e.when.first_s) && p[J] < 0) e.when.first_s = t[J];
      if (p[J] < p[static_cast<std::size_t>(worst)]) worst = j;
    }
    e.when.worst_s = t[static_cast<std::size_t>(worst)];
  } else if (root.op == Op::kEventually || root.op == Op::kUntil) {
    const auto [lo, hi] = WindowOf(trace, 0, root);
    const double deadline = hi > lo ? t[static_cast<std::size_t>(hi - 1)] : t.back();
    e.when.first_s = e.when.worst_s = deadline;
  } else {
    e.when.first_s = e.when.worst_s = t[0];
  }
  return e;
}

}  // namespace analysis::specifications
