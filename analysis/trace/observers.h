#pragma once
// Observers that several analyses share: one trace feeding many observers, the recording of
// chosen episodes (e.g. for trajectory plots), and writing a trace to a JSON Lines file.

#include <iosfwd>
#include <memory>
#include <set>
#include <vector>

#include "analysis/trace/jsonl.h"
#include "analysis/trace/observer.h"
#include "analysis/trace/rollout.h"

namespace analysis::trace {

/// Forwards every call to each observer, in the order given. Observers are not owned.
class FanOut final : public TraceObserver {
 public:
  /// @throws std::invalid_argument for a null observer.
  explicit FanOut(std::vector<TraceObserver*> observers);
  void BeginTrace(const RolloutHeader& header, const model::Model& model,
                  const std::string& source) override;
  void BeginEpisode(const EpisodeInfo& info, std::int64_t line) override;
  void Step(int env, int episode, const StepRecord& step, std::int64_t line) override;
  void EndEpisode(int env, int episode, int steps, std::int64_t line) override;
  void EndTrace(const TraceEnd& end) override;

 private:
  std::vector<TraceObserver*> observers_;
};

/// Keeps the records of the episodes whose index is in `episodes`, every `stride`-th step
/// (t % stride == 0) and the last one. Memory: the chosen episodes only.
class EpisodeRecorder final : public TraceObserver {
 public:
  /// @throws std::invalid_argument if stride < 1.
  EpisodeRecorder(std::set<int> episodes, int stride = 1);
  void BeginEpisode(const EpisodeInfo& info, std::int64_t line) override;
  void Step(int env, int episode, const StepRecord& step, std::int64_t line) override;
  void EndEpisode(int env, int episode, int steps, std::int64_t line) override;
  /// The recorded episodes, in episode order (complete: EndEpisode was seen).
  std::vector<Episode> Episodes() const;

 private:
  std::set<int> wanted_;
  int stride_;
  std::vector<Episode> episodes_;
  std::vector<StepRecord> last_;  ///< Per recorded episode: its latest record.
};

/// Writes the trace it observes to `out` as a rollout file (analysis/trace/jsonl.h): the
/// header at BeginTrace, each record as it comes, flushed at the end.
class TraceWriter final : public TraceObserver {
 public:
  /// @param out  must outlive the writer.
  explicit TraceWriter(std::ostream& out);
  ~TraceWriter() override;
  /// @throws std::invalid_argument / std::runtime_error as RolloutWriter does.
  void BeginTrace(const RolloutHeader& header, const model::Model& model,
                  const std::string& source) override;
  void BeginEpisode(const EpisodeInfo& info, std::int64_t line) override;
  void Step(int env, int episode, const StepRecord& step, std::int64_t line) override;
  void EndEpisode(int env, int episode, int steps, std::int64_t line) override;
  /// Flushes. @throws std::runtime_error if the stream failed.
  void EndTrace(const TraceEnd& end) override;

 private:
  std::ostream& out_;
  std::unique_ptr<RolloutWriter> writer_;
};

}  // namespace analysis::trace
