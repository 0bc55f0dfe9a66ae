#pragma once
// Black-box minimization of a rollout's robustness over a box, with a budget counted in
// rollouts: NLopt's derivative-free global methods followed by local refinement, and uniform
// random search with the same budget as the yardstick.
//
// The objective tells for each point whether it is feasible; an infeasible point (bodies that
// overlap in the spawn layout) costs no rollout: random search rejects it and draws again, as
// the random layout does, and the optimizer sees a penalty above everything it has seen,
// growing with the overlap, so that it is led back into the feasible region.
//
// NLopt's stochastic methods draw from NLopt's own generator (global, or thread-local when NLopt
// is built with thread-local storage); it is seeded (nlopt_srand) before every run, so a search
// is repeatable for a given seed as long as no other thread runs NLopt at the same time.

#include <cstdint>
#include <functional>
#include <limits>
#include <optional>
#include <string>
#include <vector>

namespace analysis::falsification {

/// What one objective call returns.
struct Evaluation {
  bool feasible = true;
  double value = 0;       ///< Robustness (feasible points; may be +-infinity, never NaN).
  double infeasibility = 0;  ///< > 0 for infeasible points: how far from feasible.
};

/// Evaluates point x (a rollout for feasible points). Exceptions propagate out of the search.
using Objective = std::function<Evaluation(const std::vector<double>& x)>;

struct SearchOptions {
  int budget = 200;             ///< Rollouts (feasible evaluations), >= 1.
  std::uint64_t seed = 1;       ///< Seeds NLopt's generator and the random search.
    /// NLopt global method: GN_CRS2_LM (controlled random search with local mutation),
  /// GN_ISRES (evolution strategy), GN_ESCH, GN_DIRECT_L, ... (nlopt_algorithm_from_string; the
  /// methods that need a subsidiary optimizer, MLSL and AUGLAG, are refused).
  std::string global_algorithm = "GN_CRS2_LM";
  /// NLopt local derivative-free method for the refinement: LN_BOBYQA, LN_COBYLA,
  /// LN_NELDERMEAD, LN_SBPLX.
  std::string local_algorithm = "LN_BOBYQA";
  /// Share of the budget spent in the global phase before the first local refinement, in (0, 1].
  double global_fraction = 0.5;
  /// Population of the global method (CRS2, ISRES, ESCH), 0 or at least n + 2; 0:
  /// max(2 (n + 1), 16) for a search space of n dimensions
  /// (NLopt's own default, 10 (n + 1) for CRS2 and 20 (n + 1) for ISRES, would spend a small
  /// budget on the initial population alone).
  int population = 0;
  /// Initial step of the local method as a share of each dimension's range, in (0, 0.5]
  /// (BOBYQA needs the bounds two steps apart).
  double local_step = 0.1;
  /// Stop at the first point with robustness < 0 (the rollouts to the first violation are
  /// counted either way).
  bool stop_at_violation = false;
  /// Infeasible points tolerated per rollout before the search gives up (a spawn region that
  /// is almost all overlap); >= 1.
  int max_rejections_per_rollout = 50;
};

struct SearchResult {
  std::string method;           ///< "optimizer" or "random".
  std::string detail;           ///< E.g. "GN_CRS2_LM then LN_BOBYQA".
  int rollouts = 0;             ///< Feasible evaluations made.
  int rejected = 0;             ///< Infeasible points (no rollout).
  /// 1-based rollout at which robustness first went below 0; nullopt if never.
  std::optional<int> first_violation;
  double best_value = std::numeric_limits<double>::infinity();  ///< Min robustness found.
  std::vector<double> best_x;   ///< Its point (empty if no feasible point was evaluated).
  std::vector<double> values;   ///< Robustness of every rollout, in order.
  std::vector<double> best_so_far;  ///< Running minimum of `values`.
  std::vector<std::string> phases;  ///< The NLopt runs made and how each ended.
  double seconds = 0;
};

/// Called after every rollout with (rollouts done, budget).
using SearchProgress = std::function<void(int, int)>;

/// The global-then-local NLopt search. Phases: the global method for global_fraction of the
/// budget, then the local method from the best point; whenever the local method converges with
/// budget left, the global method runs again (a new seed) for half of what is left, and the
/// local method from the new best point, until the budget is spent.
/// @throws std::invalid_argument for bad options or bounds (an unknown algorithm names the
///   valid ones); whatever the objective throws.
SearchResult OptimizerSearch(const Objective& f, const std::vector<double>& lower,
                             const std::vector<double>& upper, const SearchOptions& options,
                             const SearchProgress& progress = {});

/// Uniform random search in the box with the same budget (infeasible draws are rejected
/// without a rollout, up to max_rejections_per_rollout per rollout).
SearchResult RandomSearch(const Objective& f, const std::vector<double>& lower,
                          const std::vector<double>& upper, const SearchOptions& options,
                          const SearchProgress& progress = {});

}  // namespace analysis::falsification
