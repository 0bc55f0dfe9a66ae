#pragma once
// Feeding observers from a recorded trace: a stream or file in the JSON Lines format, streamed
// record by record (memory stays flat in the number of episodes), or a rollout held in memory.
// The fresh-run half of the one entry point is analysis/run/drive.h.

#include <cstdint>
#include <functional>
#include <iosfwd>
#include <string>

#include "analysis/trace/jsonl.h"
#include "analysis/trace/observer.h"
#include "model/model.h"

namespace analysis::trace {

struct FeedOptions {
  /// Called with the fraction of the input read, in [0, 1] (streams of known size only).
  std::function<void(double)> progress;
  RolloutReaderOptions reader;
};

/// The scenario a trace ran on: the header's scenario_yaml compiled, and checked against the
/// header's own sizes and geometry (N, M, control period, radii, arena), which a trace must
/// agree on with its scenario.
/// @throws RolloutError "<source>:1: header: ..." if scenario_yaml is empty, does not compile
///   (the scenario's own error inside), or disagrees with the header (naming the field).
model::Model CompileTraceScenario(const RolloutHeader& header, const std::string& source);

/// Streams a trace from `in` into `observer`: reads and checks the header, compiles its
/// scenario (CompileTraceScenario), then BeginTrace, every record, EndTrace. A truncated last
/// line or an episode without its end record becomes a warning of TraceEnd. A corrupt record,
/// or an observer rejecting a record with std::invalid_argument, ends the trace there with
/// TraceEnd::error ("<source>:<line>: <reason>", kind kBadInput): EndTrace is still called, with
/// everything before the problem observed.
/// @param total_bytes  size of the input for progress (0: unknown).
/// @throws RolloutError before BeginTrace: no header, a bad header, a scenario that does not
///   compile or does not match. Nothing is observed then.
TraceEnd FeedStream(std::istream& in, const std::string& source, TraceObserver& observer,
                    const FeedOptions& options = {}, std::uintmax_t total_bytes = 0);

/// FeedStream on the file at `path` (used as the source name).
/// @throws RolloutError (line 0) if the path is a directory or cannot be opened, and as
///   FeedStream.
TraceEnd FeedFile(const std::string& path, TraceObserver& observer,
                  const FeedOptions& options = {});

/// Feeds a rollout held in memory, episode after episode (EndEpisode only for complete ones),
/// on `model`, its warnings included in TraceEnd. Observer errors end it as in FeedStream.
TraceEnd FeedRollout(const Rollout& rollout, const model::Model& model, const std::string& source,
                     TraceObserver& observer);

}  // namespace analysis::trace
