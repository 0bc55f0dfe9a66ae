#pragma once
// Falsification of a safety specification: the spawn configuration (search_space.h) that
// minimizes one specification's robustness (analysis/specifications) over one episode of a
// team, found by NLopt (search.h), with uniform random search on the same budget beside it.
//
// Every rollout runs the scenario with an explicit initial configuration (model/spec.h,
// InitialSpec) through analysis::RunEpisodes, one episode with the run seed: the worst case
// written out is that same scenario, so `tihdp audit specs --scenario WORST.yaml -n 1 --seed S`
// replays it bit for bit.

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "analysis/falsification/search.h"
#include "analysis/falsification/search_space.h"
#include "analysis/run/runner.h"
#include "analysis/specifications/spec_file.h"
#include "model/model.h"
#include "policy/team_spec.h"

namespace analysis::falsification {

struct FalsifyOptions {
  std::string spec;              ///< Name of the specification in the set; "" if it has one.
  SearchOptions search;          ///< Budget, seed (also the run seed of every rollout), methods.
  SearchSpaceOptions space;
  bool run_optimizer = true;     ///< Run the NLopt search.
  bool run_random = true;        ///< Run random search with the same budget (the yardstick).
};

struct FalsificationReport {
  std::string scenario;
  std::string team;  ///< The team's name, with " + shield" when it runs under the shield.
  std::string spec;
  std::string formula;
  std::string spec_source;
  std::uint64_t seed = 1;
  int budget = 0;
  std::vector<Dimension> dimensions;
  std::optional<SearchResult> optimizer;
  std::optional<SearchResult> random;
  /// The lowest robustness of both searches and the scenario that replays it.
  double worst_robustness = 0;
  std::string worst_method;
  model::ScenarioSpec worst_case;
  /// The worst case replayed from its own YAML text (SaveSpecToString -> LoadSpecFromString):
  /// equal to worst_robustness bit for bit, or the report says it is not.
  double replay_robustness = 0;
  bool violated() const { return worst_robustness < 0; }
};

/// Searches the spawn region of `model` for the configuration that minimizes specification
/// `options.spec` of `specs` over one episode of `team`. `run` supplies how the team is built
/// (make_team) and the simulator's threads; its episodes, seed, writer, observer and progress
/// are set here. `progress` gets (rollouts done, total over both searches).
/// At least one of the two searches must run.
/// @throws std::invalid_argument for bad options, an unknown specification name (naming the
///   valid ones), a scenario with an explicit initial configuration; whatever a rollout throws.
FalsificationReport Falsify(const model::Model& model, const policy::TeamSpec& team,
                            const specifications::SpecificationSet& specs,
                            const FalsifyOptions& options, const RunOptions& run,
                            const std::function<void(int, int)>& progress = {});

/// The robustness of specification `spec_index` of `specs` over episode 0 of `team` on the
/// scenario `spec` (seed `seed`): one rollout, as the falsifier evaluates it.
double EpisodeRobustness(const model::ScenarioSpec& spec, const policy::TeamSpec& team,
                         const specifications::SpecificationSet& specs, int spec_index,
                         std::uint64_t seed, const RunOptions& run);

}  // namespace analysis::falsification
