#pragma once
// The one entry point that feeds observers a trace (analysis/trace/observer.h), from fresh
// episodes of a team or from a recorded file: monitors, audits, the specification checker, the
// optimality gap and the report all run through it, so a fresh run and its written file give
// them identical input, and a file is streamed record by record (memory flat in episodes).

#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "analysis/run/runner.h"
#include "analysis/trace/feed.h"
#include "analysis/trace/observer.h"
#include "model/model.h"
#include "policy/team_spec.h"

namespace analysis {

/// Fresh episodes of `team` on `*model` (RunEpisodes). `model` must outlive the Drive call.
struct FreshRun {
  const model::Model* model = nullptr;
  policy::TeamSpec team;
  RunOptions options;  ///< options.observer must be null: Drive supplies it.
};

/// A recorded trace file (analysis/trace/jsonl.h), streamed.
struct RecordedTrace {
  std::string path;
  trace::FeedOptions feed;
};

using TraceSource = std::variant<FreshRun, RecordedTrace>;

struct DriveResult {
  std::string source;                ///< FreshSource(...) or the path.
  trace::RolloutHeader header;       ///< The trace's header (the real team spec).
  trace::TraceEnd end;               ///< Warnings, and why it stopped early (if it did).
  std::optional<RunResult> run;      ///< A fresh run that finished: its outcomes.
};

/// Feeds every observer in `observers` (in that order) one trace from `source`.
/// Errors after the trace began do not throw: they end the trace (every observer's EndTrace sees
/// them) and come back in DriveResult::end (trace::ThrowIfFailed rethrows): for a file a
/// corrupt or rejected record (TraceError::kBadInput), for a fresh run whatever stopped it
/// (kRunStopped).
/// @throws std::invalid_argument before anything is observed: bad run options, an invalid team
///   spec or a team that cannot be built, a null observer, a FreshRun without a model or with
///   options.observer set; trace::RolloutError: a file that cannot be opened, a bad header, or a
///   scenario that does not compile or does not match its header (trace::CompileTraceScenario).
DriveResult Drive(const TraceSource& source, const std::vector<trace::TraceObserver*>& observers);

}  // namespace analysis
