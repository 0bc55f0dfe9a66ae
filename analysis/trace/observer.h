#pragma once
// The one interface through which every analysis reads a trace: monitors, audits, the
// specification checker, the optimality gap, recorders and file writers are all observers, fed
// record by record by one driver, from a fresh run (analysis/run/drive.h) or from a recorded
// file (analysis/trace/feed.h), so that both give them identical input and memory stays flat in
// the number of episodes.
//
// Order of calls for one trace: BeginTrace, then BeginEpisode / Step / EndEpisode in stream
// order (episodes of a batch interleave: step t of every environment, then t + 1), then
// EndTrace, always, also when the input stopped early. An observer may take another trace after
// EndTrace.

#include <cstdint>
#include <exception>
#include <string>
#include <vector>

#include "analysis/trace/rollout.h"
#include "model/model.h"

namespace analysis::trace {

/// Why a trace ended before its input did.
enum class TraceError {
  kNone,        ///< It did not: the trace is whole.
  kBadInput,    ///< A corrupt record or one that does not fit the scenario (exit code 2).
  kRunStopped,  ///< A fresh run stopped half-way (the simulator's non-finite guard, a team
                ///< that threw, a NaN command): a finding about the team (exit code 1).
};

/// How a trace ended.
struct TraceEnd {
  /// Reader warnings: a truncated last line, episodes without their end record.
  std::vector<std::string> warnings;
  TraceError error_kind = TraceError::kNone;
  /// "<source>:<line>: <reason>" or "<source>: the run stopped: <reason>"; empty if whole.
  std::string error;
  /// What stopped it, for callers that turn a stop into an exit code: a RolloutError for bad
  /// input (located at its line), the run's own exception for a run that stopped.
  std::exception_ptr failure;
  long long episodes = 0;  ///< Episodes begun.
  long long steps = 0;     ///< Step records fed.
};

/// Rethrows TraceEnd::failure, if any.
inline void ThrowIfFailed(const TraceEnd& end) {
  if (end.failure) std::rethrow_exception(end.failure);
}

/// Receives one trace at a time. `line` is the record's 1-based line in its file, 0 for a
/// fresh run. The header and the model are valid from BeginTrace until EndTrace returns;
/// an observer that needs them later copies what it needs.
class TraceObserver {
 public:
  virtual ~TraceObserver() = default;
  /// A trace starts. `model` is the compiled scenario the trace ran on (for a file: compiled
  /// once from its header's scenario_yaml and checked against the header's sizes); `source`
  /// names the input in messages (the path, or "fresh:TEAM@SCENARIO/seedS").
  virtual void BeginTrace(const RolloutHeader& header, const model::Model& model,
                          const std::string& source) {
    (void)header, (void)model, (void)source;
  }
  virtual void BeginEpisode(const EpisodeInfo& info, std::int64_t line) = 0;
  virtual void Step(int env, int episode, const StepRecord& step, std::int64_t line) = 0;
  /// `steps`: the number of step records the episode holds.
  virtual void EndEpisode(int env, int episode, int steps, std::int64_t line) = 0;
  virtual void EndTrace(const TraceEnd& end) { (void)end; }
};

}  // namespace analysis::trace
