#include "analysis/optimality/coalition.h"

#include <algorithm>
#include <charconv>
#include <chrono>
#include <cmath>
#include <exception>
#include <limits>
#include <stdexcept>
#include <string>

#include <CbcHeuristic.hpp>
#include <CbcModel.hpp>
#include <CoinError.hpp>
#include <CoinPackedMatrix.hpp>
#include <CoinPackedVector.hpp>
#include <OsiClpSolverInterface.hpp>

namespace analysis::optimality {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kMaxExhaustiveMaps = 2e7;

// The scaled objective (see LexWeight): when a better solution is found Cbc only looks for
// solutions better by this much (its default, 1e-5, would hide near-ties of distances), and
// Clp's dual tolerance (default 1e-7) bounds how far a node's LP value may be off. Together
// they set the resolution of the distance part: about 1e-7 of the largest usable distance
// (measured; with Clp's default dual tolerance the near-tie test fails).
constexpr double kCutoffIncrement = 1e-9;
constexpr double kDualTolerance = 1e-9;

using Clock = std::chrono::steady_clock;

double SecondsSince(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// The pairs and objects the program can use: object l is servable if 1 <= k_l <= N and at
// least k_l robots have a finite distance to it. Shared by both solvers so that they optimise
// over the same set and report the same objective.
struct Usable {
  std::vector<bool> servable;  // size M
  // Why W is exact (lexicographic) and well conditioned.
  //
  // Distances are divided by s = 2^(e-1), e from frexp(d_max) over usable pairs, so the scaled
  // distances d' = d / s lie in [0, 2); dividing by a power of two is exact, so the scaled
  // problem orders solutions exactly as the original one. Let Dsum' = sum over robots of the
  // robot's largest usable d'. Since a robot serves at most one object, every feasible x has
  // 0 <= D'(x) <= Dsum'. The scaled objective is f(x) = D'(x) - W' S(x), where S is the number
  // of served objects and W' is the smallest power of two >= 2 Dsum' + 1. If S(x) > S(z):
  //   f(x) - f(z) = D'(x) - D'(z) - W' (S(x) - S(z)) <= Dsum' - 0 - W' <= -(Dsum' + 1) < 0,
  // so one more served object always wins, and for equal S, f orders by D' (hence by D): the
  // minimiser of f is the lexicographic optimum. The margin between two levels of S is at
  // least 1 in scaled units, i.e. about 1e9 times Cbc's cutoff increment and 1e6 times its
  // integrality tolerance times W', so no tolerance can trade a served object for distance.
  // W' <= 4N + 2 keeps the coefficients within a factor ~8N of each other. In the caller's
  // units W = s W' (a power of two, so W * S is exact); the reported objective is D - W S.
  double scale = 1;     // s
  double weight = 1;    // W' (scaled units)
  double Weight() const { return scale * weight; }  // W in the caller's units (m)
};

Usable FindUsable(const CoalitionProblem& p) {
  const int n = static_cast<int>(p.distance.rows());
  const int m = static_cast<int>(p.distance.cols());
  Usable u;
  u.servable.assign(m, false);
  double d_max = 0;
  for (int l = 0; l < m; ++l) {
    const int k = p.robots_needed[l];
    if (k < 1 || k > n) continue;
    int finite = 0;
    for (int i = 0; i < n; ++i) finite += std::isfinite(p.distance(i, l)) ? 1 : 0;
    if (finite < k) continue;
    u.servable[l] = true;
    for (int i = 0; i < n; ++i) {
      if (std::isfinite(p.distance(i, l))) d_max = std::max(d_max, p.distance(i, l));
    }
  }
  if (d_max > 0) {
    int e = 0;
    std::frexp(d_max, &e);  // d_max = f 2^e, f in [0.5, 1): s = 2^(e-1) <= d_max < 2 s
    u.scale = std::ldexp(1.0, e - 1);
  }
  double d_sum = 0;
  for (int i = 0; i < n; ++i) {
    double row_max = 0;
    for (int l = 0; l < m; ++l) {
      if (u.servable[l] && std::isfinite(p.distance(i, l))) {
        row_max = std::max(row_max, p.distance(i, l) / u.scale);
      }
    }
    d_sum += row_max;
  }
  while (u.weight < 2 * d_sum + 1) u.weight *= 2;
  return u;
}

// Fills served / num_served / total_distance from robot_object (sum over robots in index
// order, the same in both solvers, so equal assignments give bit-equal totals). Returns an
// empty string, or why robot_object is not a feasible coalition assignment.
std::string Decode(const CoalitionProblem& p, const Usable& u, CoalitionResult& r) {
  const int n = static_cast<int>(p.distance.rows());
  const int m = static_cast<int>(p.distance.cols());
  std::vector<int> count(m, 0);
  r.total_distance = 0;
  for (int i = 0; i < n; ++i) {
    const int l = r.robot_object[i];
    if (l < 0) continue;
    if (l >= m || !u.servable[l] || !std::isfinite(p.distance(i, l))) {
      return "robot " + std::to_string(i) + " assigned to unusable object " + std::to_string(l);
    }
    ++count[l];
    r.total_distance += p.distance(i, l);
  }
  r.served.assign(m, false);
  r.num_served = 0;
  for (int l = 0; l < m; ++l) {
    if (count[l] == 0) continue;
    if (count[l] != p.robots_needed[l]) {
      return "object " + std::to_string(l) + " has " + std::to_string(count[l]) +
             " robots, needs " + std::to_string(p.robots_needed[l]);
    }
    r.served[l] = true;
    ++r.num_served;
  }
  return "";
}

// Rounds Cbc's columns (integral within its tolerance) into r.robot_object and decodes it;
// the y columns must agree with the robots (y_l = 1 exactly when l is served).
std::string DecodeColumns(const CoalitionProblem& p, const Usable& u,
                          const std::vector<int>& col_robot, const std::vector<int>& col_object,
                          const double* x, CoalitionResult& r) {
  const int num_cols = static_cast<int>(col_robot.size());
  for (int j = 0; j < num_cols; ++j) {
    if (col_robot[j] < 0 || x[j] <= 0.5) continue;
    if (r.robot_object[col_robot[j]] >= 0) {
      return "robot " + std::to_string(col_robot[j]) + " has two objects";
    }
    r.robot_object[col_robot[j]] = col_object[j];
  }
  const std::string bad = Decode(p, u, r);
  if (!bad.empty()) return bad;
  for (int j = 0; j < num_cols; ++j) {
    if (col_robot[j] < 0 && (x[j] > 0.5) != r.served[col_object[j]]) {
      return "y of object " + std::to_string(col_object[j]) + " is " + std::to_string(x[j]) +
             " but the object is " + (r.served[col_object[j]] ? "served" : "not served");
    }
  }
  return "";
}

CoalitionResult IdleResult(const CoalitionProblem& p) {
  CoalitionResult r;
  r.robot_object.assign(p.distance.rows(), -1);
  r.served.assign(p.distance.cols(), false);
  return r;
}

// D - W S in the caller's units (W * 0 is not evaluated: W overflows to +inf only when
// distances approach DBL_MAX, and the all-idle objective must stay 0 then).
double Objective(const Usable& u, const CoalitionResult& r) {
  return r.num_served == 0 ? r.total_distance : r.total_distance - u.Weight() * r.num_served;
}

// Shortest text that reads back as v ("0.1", "-inf", "nan").
std::string Str(double v) {
  char buf[64];
  const auto res = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, res.ptr);
}

}  // namespace

void ValidateCoalitionProblem(const CoalitionProblem& problem) {
  const Eigen::Index m = problem.distance.cols();
  if (static_cast<Eigen::Index>(problem.robots_needed.size()) != m) {
    throw std::invalid_argument("CoalitionProblem: robots_needed has " +
                                std::to_string(problem.robots_needed.size()) +
                                " entries but distance has " + std::to_string(m) +
                                " columns (one per object)");
  }
  for (Eigen::Index i = 0; i < problem.distance.rows(); ++i) {
    for (Eigen::Index l = 0; l < m; ++l) {
      const double d = problem.distance(i, l);
      if (std::isnan(d) || d < 0) {
        throw std::invalid_argument("CoalitionProblem: distance of robot " + std::to_string(i) +
                                    " to object " + std::to_string(l) + " is " + Str(d) +
                                    " (must be >= 0, or +inf to forbid the pair)");
      }
    }
  }
}

CoalitionResult SolveCoalitionIlp(const CoalitionProblem& problem,
                                  const CoalitionOptions& options) {
  ValidateCoalitionProblem(problem);
  if (!(options.time_limit_s > 0)) {
    throw std::invalid_argument("CoalitionOptions: time_limit_s is " + Str(options.time_limit_s) +
                                " (must be > 0)");
  }
  if (options.max_nodes < 0 || options.max_nodes > std::numeric_limits<int>::max()) {
    throw std::invalid_argument("CoalitionOptions: max_nodes is " +
                                std::to_string(options.max_nodes) + " (must be in [0, " +
                                std::to_string(std::numeric_limits<int>::max()) + "])");
  }
  const auto t0 = Clock::now();
  const int n = static_cast<int>(problem.distance.rows());
  const int m = static_cast<int>(problem.distance.cols());
  const Usable u = FindUsable(problem);
  CoalitionResult r = IdleResult(problem);
  r.info.solver = "cbc";

  // Columns: per servable object, y_l then x_il for the robots with a finite distance.
  // Forbidden pairs and unservable objects get no column at all.
  std::vector<int> col_robot, col_object;
  std::vector<double> obj;
  for (int l = 0; l < m; ++l) {
    if (!u.servable[l]) continue;
    col_robot.push_back(-1);
    col_object.push_back(l);
    obj.push_back(-u.weight);
    for (int i = 0; i < n; ++i) {
      if (!std::isfinite(problem.distance(i, l))) continue;
      col_robot.push_back(i);
      col_object.push_back(l);
      obj.push_back(problem.distance(i, l) / u.scale);
    }
  }
  const int num_cols = static_cast<int>(obj.size());
  if (num_cols == 0) {
    // No object can be served: all idle is the (trivially proven) optimum, not infeasibility.
    r.info.status = SolveStatus::kOptimal;
    r.info.seconds = SecondsSince(t0);
    return r;
  }

  // Rows: sum_l x_il <= 1 per robot; sum_i x_il - k_l y_l = 0 per servable object.
  CoinPackedMatrix matrix(false, 0, 0);
  matrix.setDimensions(0, num_cols);
  std::vector<double> row_lb, row_ub;
  for (int i = 0; i < n; ++i) {
    CoinPackedVector row;
    for (int j = 0; j < num_cols; ++j) {
      if (col_robot[j] == i) row.insert(j, 1.0);
    }
    if (row.getNumElements() == 0) continue;
    matrix.appendRow(row);
    row_lb.push_back(-COIN_DBL_MAX);
    row_ub.push_back(1.0);
  }
  for (int j = 0; j < num_cols;) {  // columns of one object are contiguous, y_l first
    const int l = col_object[j];
    CoinPackedVector row;
    row.insert(j, -static_cast<double>(problem.robots_needed[l]));
    for (++j; j < num_cols && col_object[j] == l; ++j) row.insert(j, 1.0);
    matrix.appendRow(row);
    row_lb.push_back(0.0);
    row_ub.push_back(0.0);
  }
  const std::vector<double> col_lb(num_cols, 0.0), col_ub(num_cols, 1.0);

  try {
    OsiClpSolverInterface lp;
    // Cbc's log level does not reach Clp: an lp.initialSolve() here would print Clp0006I...
    // lines even with CbcModel::setLogLevel(0) (checked). branchAndBound alone happens to
    // quieten its clone, but silence the Osi handler and Clp's own explicitly anyway.
    lp.messageHandler()->setLogLevel(0);
    lp.setLogLevel(0);
    lp.loadProblem(matrix, col_lb.data(), col_ub.data(), obj.data(), row_lb.data(),
                   row_ub.data());
    for (int j = 0; j < num_cols; ++j) lp.setInteger(j);
    lp.setDblParam(OsiDualTolerance, kDualTolerance);

    CbcModel model(lp);  // clones lp: silence the clone too
    model.setLogLevel(0);
    model.messageHandler()->setLogLevel(0);
    model.solver()->messageHandler()->setLogLevel(0);
    if (auto* clp = dynamic_cast<OsiClpSolverInterface*>(model.solver())) clp->setLogLevel(0);
    model.setUseElapsedTime(true);  // the limit is wall time, as reported in info.seconds
    model.setMaximumSeconds(std::min(options.time_limit_s, 1e100));
    model.setMaximumNodes(static_cast<int>(options.max_nodes));
    model.setCutoffIncrement(kCutoffIncrement);
    model.setAllowableGap(1e-10);
    model.setAllowableFractionGap(0.0);
    CbcRounding rounding(model);
    model.addHeuristic(&rounding);
    model.branchAndBound();

    r.info.nodes = model.getNodeCount();
    const double* x = model.bestSolution();
    if (model.isAbandoned()) {
      r.info.status = SolveStatus::kError;
      r.info.message = "Cbc abandoned the search (numerical difficulties)";
    } else if (model.isProvenOptimal() && x != nullptr) {
      r.info.status = SolveStatus::kOptimal;
    } else if (model.status() == 0 && x == nullptr) {
      // All idle is always feasible, so a proof of infeasibility is a solver failure.
      r.info.status = SolveStatus::kError;
      r.info.message = "Cbc reported the coalition program infeasible (all idle is feasible)";
    } else if (model.status() == 1) {
      r.info.status = x != nullptr ? SolveStatus::kFeasible : SolveStatus::kNoSolution;
      if (x == nullptr) {
        const std::string limit =
            model.isNodeLimitReached() ? "node limit " + std::to_string(options.max_nodes)
                                       : "time limit " + Str(options.time_limit_s) + " s";
        r.info.message = "Cbc stopped (" + limit + ") before finding a solution";
      }
    } else {
      r.info.status = SolveStatus::kError;
      r.info.message = "Cbc ended with status " + std::to_string(model.status()) +
                       ", secondary status " + std::to_string(model.secondaryStatus());
    }
    if (x != nullptr && (r.info.status == SolveStatus::kOptimal ||
                         r.info.status == SolveStatus::kFeasible)) {
      const std::string bad = DecodeColumns(problem, u, col_robot, col_object, x, r);
      if (!bad.empty()) {
        r.info.status = SolveStatus::kError;
        r.info.message = "Cbc's solution is not a coalition assignment: " + bad;
      }
    }
    const double bound = model.getBestPossibleObjValue();
    r.info.bound = std::abs(bound) < 1e50 ? bound * u.scale : -kInf;
  } catch (const CoinError& e) {
    r = IdleResult(problem);
    r.info.solver = "cbc";
    r.info.status = SolveStatus::kError;
    r.info.message = "Cbc: " + e.className() + "::" + e.methodName() + ": " + e.message();
  } catch (const std::exception& e) {
    r = IdleResult(problem);
    r.info.solver = "cbc";
    r.info.status = SolveStatus::kError;
    r.info.message = std::string("Cbc: ") + e.what();
  }

  if (r.info.status == SolveStatus::kOptimal || r.info.status == SolveStatus::kFeasible) {
    r.info.objective = Objective(u, r);
    if (r.info.status == SolveStatus::kOptimal) {
      r.info.bound = r.info.objective;
      r.info.gap = 0;
    } else {
      r.info.bound = std::min(r.info.bound, r.info.objective);
      r.info.gap = (r.info.objective - r.info.bound) / std::max(std::abs(r.info.objective), 1e-9);
    }
  } else {
    // No solution returned: all robots idle in robot_object, objective and gap +inf.
    const SolveInfo info = r.info;
    r = IdleResult(problem);
    r.info = info;
    r.info.objective = kInf;
    r.info.gap = kInf;
  }
  r.info.seconds = SecondsSince(t0);
  return r;
}

namespace {

// Depth-first enumeration of robot -> {idle, object} maps, robot 0 first, each robot trying
// idle and then the objects in index order; choices that can never be part of a feasible map
// (unusable pair, object already full) are pruned. A map replaces the best only if strictly
// better, so ties go to the first map in that lexicographic order.
struct Enumeration {
  const CoalitionProblem& p;
  const Usable& u;
  int n, m;
  std::vector<int> current, count, best;
  int best_served = -1;
  double best_distance = kInf;
  long long maps = 0;

  void Visit(int i) {
    if (i == n) {
      ++maps;
      int served = 0;
      for (int l = 0; l < m; ++l) {
        if (count[l] != 0 && count[l] != p.robots_needed[l]) return;
        served += count[l] != 0 ? 1 : 0;
      }
      double distance = 0;  // index order, as Decode
      for (int r = 0; r < n; ++r) {
        if (current[r] >= 0) distance += p.distance(r, current[r]);
      }
      if (served > best_served || (served == best_served && distance < best_distance)) {
        best_served = served;
        best_distance = distance;
        best = current;
      }
      return;
    }
    current[i] = -1;
    Visit(i + 1);
    for (int l = 0; l < m; ++l) {
      if (!u.servable[l] || !std::isfinite(p.distance(i, l)) ||
          count[l] >= p.robots_needed[l]) {
        continue;
      }
      current[i] = l;
      ++count[l];
      Visit(i + 1);
      --count[l];
    }
    current[i] = -1;
  }
};

}  // namespace

CoalitionResult SolveCoalitionExhaustive(const CoalitionProblem& problem) {
  ValidateCoalitionProblem(problem);
  const int n = static_cast<int>(problem.distance.rows());
  const int m = static_cast<int>(problem.distance.cols());
  const double maps = std::pow(static_cast<double>(m) + 1, n);
  if (maps > kMaxExhaustiveMaps) {
    throw std::invalid_argument("SolveCoalitionExhaustive: (M+1)^N = " + std::to_string(m + 1) +
                                "^" + std::to_string(n) + " = " + Str(maps) +
                                " maps exceed the limit of 2e7");
  }
  const auto t0 = Clock::now();
  const Usable u = FindUsable(problem);
  Enumeration e{problem, u, n, m, std::vector<int>(n, -1), std::vector<int>(m, 0), {}};
  e.Visit(0);
  CoalitionResult r = IdleResult(problem);
  r.robot_object = e.best;  // the all-idle map is always feasible, so best is set
  const std::string bad = Decode(problem, u, r);
  if (!bad.empty()) throw std::logic_error("SolveCoalitionExhaustive: " + bad);
  r.info.solver = "enumeration";
  r.info.status = SolveStatus::kOptimal;
  r.info.objective = Objective(u, r);
  r.info.bound = r.info.objective;
  r.info.nodes = e.maps;
  r.info.seconds = SecondsSince(t0);
  return r;
}

}  // namespace analysis::optimality
