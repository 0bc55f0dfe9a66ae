#pragma once
// Running whole episodes of a team on a scenario: the loop behind `tihdp eval`, `tihdp rollout`
// and every fresh-run analysis (through analysis/run/drive.h). Analysis steps the simulator
// only through the same TeamPolicy + sim API that everyone uses.

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "analysis/run/metrics.h"
#include "model/model.h"
#include "policy/team_policy.h"
#include "policy/team_spec.h"
#include "analysis/trace/observer.h"

namespace analysis {

/// Builds the team of a spec (policy::MakeTeam's signature). Layers above policy/ that define
/// teams of their own (the weight-aware oracle of analysis/optimality) pass theirs.
using TeamFactory = std::function<std::unique_ptr<policy::TeamPolicy>(
    const policy::TeamSpec& spec, const model::Model& model, int num_envs)>;

struct RunOptions {
  int episodes = 128;          ///< Episodes to run (the paper evaluates 128).
  /// Episode k is laid out from sim::DeriveSeed(seed, k), and stochastic teams draw its actions
  /// from that episode seed too: same seed, same episodes, for any thread count and batch size.
  std::uint64_t seed = 1;
  int num_threads = 1;         ///< Threads for the simulator.
  int max_batch = 256;         ///< Environments stepped together.
  /// If set, observes the run as a trace (analysis/trace/observer.h): BeginTrace with the
  /// run's header, every record, EndTrace, also when the run stops half-way. A file writer is
  /// one (analysis::trace::TraceWriter); several: analysis::trace::FanOut.
  trace::TraceObserver* observer = nullptr;
  /// Builds the team; empty: policy::MakeTeam.
  TeamFactory make_team;
  /// Called with the fraction done, at most once per control step.
  std::function<void(double)> progress;
};

struct RunResult {
  std::vector<EpisodeOutcome> outcomes;    ///< One per episode, in episode order.
  std::vector<std::uint64_t> episode_seeds;
  long long env_steps = 0;
  double wall_seconds = 0;
  /// Episodes whose random layout fell back to the reference layout (sim::BatchState::
  /// layout_fallbacks): a scenario too crowded for its spawn area shows here.
  long long layout_fallbacks = 0;
  /// A shielded team: how often its shield acted in the episodes' control steps (the extra
  /// Act on each terminal state that recording makes is not counted). nullopt: no shield.
  std::optional<policy::ShieldCounts> shield;
};

/// Runs `options.episodes` full episodes of the team `team` (built once, policy::MakeTeam).
/// Episode k is environment k % B of batch k / B (B = min(episodes, max_batch)) and starts from
/// episode seed sim::DeriveSeed(options.seed, k), so results depend only on (scenario, team,
/// seed, episode index): not on the batch size, the thread count or how the work is split.
/// @throws std::invalid_argument for bad options or an invalid team spec (before anything is
///   observed); whatever stops the run half-way (the simulator's non-finite guard, a team or
///   an observer that throws), after ending the observer's trace with that error
///   (TraceError::kRunStopped).
RunResult RunEpisodes(const model::Model& model, const policy::TeamSpec& team,
                      const RunOptions& options);

/// The name a fresh run has in messages and reports: "fresh:TEAM@SCENARIO/seedS".
std::string FreshSource(const model::Model& model, const policy::TeamSpec& team,
                        std::uint64_t seed);

/// The seed episode `episode` of a run with seed `run_seed` starts from.
std::uint64_t EpisodeSeed(std::uint64_t run_seed, int episode);

}  // namespace analysis
