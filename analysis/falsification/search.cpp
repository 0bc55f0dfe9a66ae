#include "analysis/falsification/search.h"

#include <nlopt.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <exception>
#include <memory>
#include <stdexcept>

#include "sim/rng.h"

namespace analysis::falsification {
namespace {

/// What the optimizer sees for +-infinite robustness (a clearance with no pair, say).
constexpr double kValueCap = 1e6;
/// Penalty slope per metre of overlap for infeasible points.
constexpr double kPenaltySlope = 100.0;

void CheckOptions(const std::vector<double>& lower, const std::vector<double>& upper,
                  const SearchOptions& o) {
  if (o.budget < 1) {
    throw std::invalid_argument("budget must be at least 1 rollout (got " +
                                std::to_string(o.budget) + ")");
  }
  if (!(o.global_fraction > 0 && o.global_fraction <= 1)) {
    throw std::invalid_argument("global fraction must be in (0, 1]");
  }
  if (!(o.local_step > 0 && o.local_step <= 0.5)) {
    // BOBYQA needs the bounds at least two initial steps apart.
    throw std::invalid_argument("local step must be in (0, 0.5]");
  }
  if (o.population < 0) throw std::invalid_argument("population must be >= 0 (0: automatic)");
  if (o.population > 0 && o.population < static_cast<int>(lower.size()) + 2) {
    throw std::invalid_argument("population " + std::to_string(o.population) +
                                " is too small for " + std::to_string(lower.size()) +
                                " dimensions (at least n + 2, or 0 for automatic)");
  }
  if (o.max_rejections_per_rollout < 1) {
    throw std::invalid_argument("max rejections per rollout must be >= 1");
  }
  if (lower.size() != upper.size()) throw std::invalid_argument("bounds of different sizes");
  for (std::size_t k = 0; k < lower.size(); ++k) {
    if (!std::isfinite(lower[k]) || !std::isfinite(upper[k]) || !(lower[k] < upper[k])) {
      throw std::invalid_argument("dimension " + std::to_string(k) +
                                  ": bounds must be finite with lower < upper");
    }
  }
}

/// The algorithm called `name`, which must be derivative-free and of the wanted kind.
nlopt_algorithm Algorithm(const std::string& name, bool global) {
  const nlopt_algorithm a = nlopt_algorithm_from_string(name.c_str());
  const std::string prefix = global ? "GN_" : "LN_";
  // Methods that need a subsidiary optimizer (MLSL, AUGLAG) or constraints (AGS) are left out.
  auto usable = [&](const std::string& s) {
    return s.rfind(prefix, 0) == 0 && s.find("MLSL") == std::string::npos &&
           s.find("AUGLAG") == std::string::npos && s != "GN_AGS";
  };
  if (static_cast<int>(a) < 0 || !usable(name)) {
    std::string valid;
    for (int k = 0; k < NLOPT_NUM_ALGORITHMS; ++k) {
      const std::string s = nlopt_algorithm_to_string(static_cast<nlopt_algorithm>(k));
      if (usable(s)) {
        valid += (valid.empty() ? "" : ", ") + s;
      }
    }
    throw std::invalid_argument(std::string(global ? "global" : "local") + " algorithm '" + name +
                                "' is not a derivative-free " +
                                (global ? "global" : "local") + " NLopt method; valid: " + valid);
  }
  return a;
}

/// The state of one search, shared by its phases and the NLopt callback.
struct Run {
  const Objective& f;
  const SearchOptions& o;
  const SearchProgress& progress;
  SearchResult& r;
  /// Max value the optimizer has seen for a feasible point (after the cap).
  double max_seen = -std::numeric_limits<double>::infinity();
  bool done = false;  ///< A violation was found and stop_at_violation is set.

  /// Evaluates x; records a rollout. False (and *penalty set) for an infeasible point.
  bool Evaluate(const std::vector<double>& x, double* out) {
    const Evaluation e = f(x);
    if (!e.feasible) {
      ++r.rejected;
      if (r.rejected > o.max_rejections_per_rollout * (r.rollouts + 1)) {
        throw std::runtime_error(
            "the search space is almost all infeasible: " + std::to_string(r.rejected) +
            " points had overlapping bodies for " + std::to_string(r.rollouts) + " rollouts");
      }
      const double base = std::isfinite(max_seen) ? max_seen : 0.0;
      *out = base + 1.0 + kPenaltySlope * std::max(0.0, e.infeasibility);
      return false;
    }
    if (std::isnan(e.value)) {
      throw std::logic_error("the objective returned NaN at rollout " +
                             std::to_string(r.rollouts + 1));
    }
    ++r.rollouts;
    r.values.push_back(e.value);
    if (r.best_x.empty() || e.value < r.best_value) {
      r.best_value = e.value;
      r.best_x = x;
    }
    r.best_so_far.push_back(r.best_value);
    if (e.value < 0 && !r.first_violation) r.first_violation = r.rollouts;
    *out = std::clamp(e.value, -kValueCap, kValueCap);
    max_seen = std::max(max_seen, *out);
    if (e.value < 0 && o.stop_at_violation) done = true;
    if (progress) progress(r.rollouts, o.budget);
    return true;
  }
};

/// One NLopt run, its callback's data.
struct Phase {
  Run* run = nullptr;
  nlopt_opt opt = nullptr;
  int cap = 0;                      ///< Stop when run->r.rollouts reaches this.
  std::exception_ptr error;
  const std::vector<double>* lower = nullptr;
  const std::vector<double>* upper = nullptr;
};

double Callback(unsigned n, const double* x, double* /*grad*/, void* data) {
  Phase& p = *static_cast<Phase*>(data);
  // After an error or a stop, NLopt may still call (CRS2 fills its population without checking
  // for a forced stop): no further rollout.
  if (p.error || nlopt_get_force_stop(p.opt) != 0) return HUGE_VAL;
  try {
    if (p.run->r.rollouts >= p.cap || p.run->done) {
      nlopt_force_stop(p.opt);
      return HUGE_VAL;
    }
    std::vector<double> v(x, x + n);
    for (unsigned k = 0; k < n; ++k) v[k] = std::clamp(v[k], (*p.lower)[k], (*p.upper)[k]);
    double out = 0;
    p.run->Evaluate(v, &out);
    if (p.run->done) nlopt_force_stop(p.opt);
    return out;
  } catch (...) {
    p.error = std::current_exception();
    nlopt_force_stop(p.opt);
    return HUGE_VAL;
  }
}

std::string ResultName(nlopt_result r) {
  switch (r) {
    case NLOPT_SUCCESS: return "success";
    case NLOPT_STOPVAL_REACHED: return "stop value reached";
    case NLOPT_FTOL_REACHED: return "converged (ftol)";
    case NLOPT_XTOL_REACHED: return "converged (xtol)";
    case NLOPT_MAXEVAL_REACHED: return "evaluation limit";
    case NLOPT_MAXTIME_REACHED: return "time limit";
    case NLOPT_FORCED_STOP: return "budget spent";
    case NLOPT_ROUNDOFF_LIMITED: return "roundoff limited";
    case NLOPT_OUT_OF_MEMORY: return "out of memory";
    case NLOPT_INVALID_ARGS: return "invalid arguments";
    default: return "failure";
  }
}

using OptPtr = std::unique_ptr<std::remove_pointer_t<nlopt_opt>, decltype(&nlopt_destroy)>;

/// Runs `alg` from x (updated) until the run has `cap` rollouts or the method ends.
/// @return "NAME: K rollouts, <how it ended>".
std::string RunPhase(Run& run, nlopt_algorithm alg, bool global, std::vector<double>& x, int cap,
                     const std::vector<double>& lower, const std::vector<double>& upper,
                     std::uint64_t seed) {
  const unsigned n = static_cast<unsigned>(x.size());
  OptPtr opt(nlopt_create(alg, n), &nlopt_destroy);
  if (!opt) throw std::runtime_error("nlopt_create failed");
  Phase p;
  p.run = &run;
  p.opt = opt.get();
  p.cap = cap;
  p.lower = &lower;
  p.upper = &upper;
  nlopt_set_lower_bounds(opt.get(), lower.data());
  nlopt_set_upper_bounds(opt.get(), upper.data());
  nlopt_set_min_objective(opt.get(), &Callback, &p);
  const int left = cap - run.r.rollouts;
  nlopt_set_maxeval(opt.get(), std::max(1, left) * (run.o.max_rejections_per_rollout + 1));
  nlopt_set_xtol_rel(opt.get(), 1e-9);
  if (global) {
    const int pop = run.o.population > 0 ? run.o.population
                                          : std::max(2 * (static_cast<int>(n) + 1), 16);
    nlopt_set_population(opt.get(), static_cast<unsigned>(pop));
  } else {
    std::vector<double> step(n);
    for (unsigned k = 0; k < n; ++k) step[k] = run.o.local_step * (upper[k] - lower[k]);
    nlopt_set_initial_step(opt.get(), step.data());
  }
  nlopt_srand(static_cast<unsigned long>(seed));
  const int before = run.r.rollouts;
  double fmin = 0;
  const nlopt_result res = nlopt_optimize(opt.get(), x.data(), &fmin);
  if (p.error) std::rethrow_exception(p.error);
  std::string name = nlopt_algorithm_to_string(alg);
  if (res < 0 && res != NLOPT_FORCED_STOP) {
    const char* why = nlopt_get_errmsg(opt.get());
    throw std::invalid_argument(name + " failed (" + ResultName(res) + ")" +
                                (why != nullptr ? std::string(": ") + why : std::string()));
  }
  const bool populated = alg == NLOPT_GN_CRS2_LM || alg == NLOPT_GN_ISRES || alg == NLOPT_GN_ESCH;
  if (global && populated) {
    name += " (population " + std::to_string(nlopt_get_population(opt.get())) + ")";
  }
  std::string how = ResultName(res);
  if (res == NLOPT_FORCED_STOP && run.done) how = "violation found";
  return name + ": " + std::to_string(run.r.rollouts - before) + " rollouts, " + how;
}

double Seconds(std::chrono::steady_clock::time_point since) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - since).count();
}

}  // namespace

SearchResult OptimizerSearch(const Objective& f, const std::vector<double>& lower,
                             const std::vector<double>& upper, const SearchOptions& o,
                             const SearchProgress& progress) {
  CheckOptions(lower, upper, o);
  const nlopt_algorithm global = Algorithm(o.global_algorithm, true);
  nlopt_algorithm local = Algorithm(o.local_algorithm, false);
  // BOBYQA's quadratic model needs at least two variables.
  if (lower.size() < 2 && local == NLOPT_LN_BOBYQA) local = NLOPT_LN_COBYLA;
  const auto start = std::chrono::steady_clock::now();
  SearchResult r;
  r.method = "optimizer";
  r.detail = o.global_algorithm + " then " + nlopt_algorithm_to_string(local);
  Run run{f, o, progress, r};
  if (lower.empty()) {  // nothing to search: the one configuration
    double out = 0;
    run.Evaluate({}, &out);
    r.phases.push_back("no dimensions: 1 rollout");
    r.seconds = Seconds(start);
    return r;
  }
  std::vector<double> x(lower.size());
  for (std::size_t k = 0; k < x.size(); ++k) x[k] = (lower[k] + upper[k]) / 2;
  const int first_cap = std::max(1, static_cast<int>(std::lround(o.budget * o.global_fraction)));
  std::uint64_t seed = o.seed;
  r.phases.push_back(RunPhase(run, global, true, x, first_cap, lower, upper, seed));
  int idle = 0;
  while (r.rollouts < o.budget && !run.done && idle < 2) {
    const int before = r.rollouts;
    if (!r.best_x.empty()) x = r.best_x;
    r.phases.push_back(RunPhase(run, local, false, x, o.budget, lower, upper, seed));
    if (r.rollouts < o.budget && !run.done) {
      const int cap = r.rollouts + std::max(1, (o.budget - r.rollouts) / 2);
      r.phases.push_back(RunPhase(run, global, true, x, cap, lower, upper, ++seed));
    }
    idle = r.rollouts == before ? idle + 1 : 0;
  }
  r.seconds = Seconds(start);
  return r;
}

SearchResult RandomSearch(const Objective& f, const std::vector<double>& lower,
                          const std::vector<double>& upper, const SearchOptions& o,
                          const SearchProgress& progress) {
  CheckOptions(lower, upper, o);
  const auto start = std::chrono::steady_clock::now();
  SearchResult r;
  r.method = "random";
  r.detail = "uniform in the box, infeasible draws rejected";
  Run run{f, o, progress, r};
  sim::Pcg32 rng(o.seed ^ 0x9e3779b97f4a7c15ull);
  std::vector<double> x(lower.size());
  // Without dimensions there is one configuration: one rollout says all.
  const int budget = lower.empty() ? 1 : o.budget;
  while (r.rollouts < budget && !run.done) {
    for (std::size_t k = 0; k < x.size(); ++k) x[k] = rng.Uniform(lower[k], upper[k]);
    double out = 0;
    run.Evaluate(x, &out);
  }
  r.phases.push_back("random: " + std::to_string(r.rollouts) + " rollouts, " +
                     std::to_string(r.rejected) + " draws rejected");
  r.seconds = Seconds(start);
  return r;
}

}  // namespace analysis::falsification
