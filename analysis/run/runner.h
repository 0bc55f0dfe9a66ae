#pragma once
// Running whole episodes of a team on a scenario: the loop behind `tihdp eval` and
// `tihdp rollout`. Analysis steps the simulator only through the same TeamPolicy + sim API
// that everyone uses.

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "analysis/run/metrics.h"
#include "model/model.h"
#include "policy/team_policy.h"
#include "sim/rollout_io.h"

namespace analysis {

struct RunOptions {
  int episodes = 128;          ///< Episodes to run (the paper evaluates 128).
  std::uint64_t seed = 1;      ///< Same seed, same episodes, any thread count.
  int num_threads = 1;         ///< Threads for the simulator.
  int max_batch = 256;         ///< Environments stepped together.
  /// Priority layer settings for teams that have one (variant, k_phi, communication).
  policy::PriorityConfig priority;
  /// If set, every step of every episode is written here (episode, step, episode_end).
  sim::RolloutWriter* writer = nullptr;
  /// Called with the fraction done, at most once per control step.
  std::function<void(double)> progress;
};

struct RunResult {
  std::vector<EpisodeOutcome> outcomes;    ///< One per episode, in episode order.
  std::vector<std::uint64_t> episode_seeds;
  long long env_steps = 0;
  double wall_seconds = 0;
};

/// Runs `options.episodes` full episodes of the team named `team` (see policy::MakeTeam).
/// Episode k is environment k % B of batch k / B (B = min(episodes, max_batch)); batch b uses
/// seed sim::DeriveSeed(seed, b), so results depend only on (scenario, team, seed, max_batch).
/// @throws std::invalid_argument for bad options or an unknown team.
RunResult RunEpisodes(const model::Model& model, const std::string& team,
                      const RunOptions& options);

}  // namespace analysis
