#pragma once
// Observers of a run's record stream (runner.h, RunObserver) that several analyses share: one
// run feeding many observers, and the recording of chosen episodes (e.g. for trajectory plots).

#include <set>
#include <vector>

#include "analysis/run/runner.h"
#include "sim/rollout.h"

namespace analysis {

/// Forwards every record to each observer, in the order given. Observers are not owned.
class FanOut final : public RunObserver {
 public:
  explicit FanOut(std::vector<RunObserver*> observers);
  void BeginEpisode(const sim::EpisodeInfo& info) override;
  void Step(int env, int episode, const sim::StepRecord& step) override;
  void EndEpisode(int env, int episode, int steps) override;

 private:
  std::vector<RunObserver*> observers_;
};

/// Keeps the records of the episodes whose index is in `episodes`, every `stride`-th step
/// (t % stride == 0) and the last one.
class EpisodeRecorder final : public RunObserver {
 public:
  /// @throws std::invalid_argument if stride < 1.
  EpisodeRecorder(std::set<int> episodes, int stride = 1);
  void BeginEpisode(const sim::EpisodeInfo& info) override;
  void Step(int env, int episode, const sim::StepRecord& step) override;
  void EndEpisode(int env, int episode, int steps) override;
  /// The recorded episodes, in episode order (complete: EndEpisode was seen).
  std::vector<sim::Episode> Episodes() const;

 private:
  std::set<int> wanted_;
  int stride_;
  std::vector<sim::Episode> episodes_;
  std::vector<sim::StepRecord> last_;  ///< Per recorded episode: its latest record.
};

}  // namespace analysis
