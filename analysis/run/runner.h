#pragma once
// Running whole episodes of a team on a scenario: the loop behind `tihdp eval` and
// `tihdp rollout`. Analysis steps the simulator only through the same TeamPolicy + sim API
// that everyone uses.

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "analysis/run/metrics.h"
#include "model/model.h"
#include "policy/team_policy.h"
#include "policy/team_spec.h"
#include "sim/rollout_io.h"

namespace analysis {

/// Receives a run's records in memory, exactly as a rollout writer would get them (the same
/// EpisodeInfo, the same StepRecords with internals, the same step count at the end): analyses
/// of fresh runs and of rollout files then see identical input.
class RunObserver {
 public:
  virtual ~RunObserver() = default;
  virtual void BeginEpisode(const sim::EpisodeInfo& info) = 0;
  virtual void Step(int env, int episode, const sim::StepRecord& step) = 0;
  virtual void EndEpisode(int env, int episode, int steps) = 0;
};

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
  /// If set, every step of every episode is written here (episode, step, episode_end).
  sim::RolloutWriter* writer = nullptr;
  /// If set, receives every record as `writer` would (both may be set).
  RunObserver* observer = nullptr;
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
};

/// Runs `options.episodes` full episodes of the team `team` (built once, policy::MakeTeam).
/// Episode k is environment k % B of batch k / B (B = min(episodes, max_batch)) and starts from
/// episode seed sim::DeriveSeed(options.seed, k), so results depend only on (scenario, team,
/// seed, episode index): not on the batch size, the thread count or how the work is split.
/// @throws std::invalid_argument for bad options or an invalid team spec.
RunResult RunEpisodes(const model::Model& model, const policy::TeamSpec& team,
                      const RunOptions& options);

/// RunEpisodes with `observer` receiving every record (the fresh-run half of every analysis
/// built on RunObserver). @throws std::invalid_argument if options.observer is already set,
/// and as RunEpisodes.
RunResult RunObserved(const model::Model& model, const policy::TeamSpec& team, RunOptions options,
                      RunObserver& observer);

/// Feeds every record of `rollout` to `observer` as a run would, episode after episode
/// (EndEpisode only for the complete ones): the one replay of a recorded rollout that every
/// analysis built on RunObserver shares.
void FeedRollout(const sim::Rollout& rollout, RunObserver& observer);

/// The scenario `rollout` was recorded on, compiled from its header's YAML.
/// @throws model::SpecError naming "<source> (header)".
model::Model CompileRolloutScenario(const sim::Rollout& rollout, const std::string& source);

/// The seed episode `episode` of a run with seed `run_seed` starts from.
std::uint64_t EpisodeSeed(std::uint64_t run_seed, int episode);

}  // namespace analysis
