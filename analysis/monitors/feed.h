#pragma once
// Feeding a MonitorSuite (analysis/monitors/monitors.h): from a stream, from a rollout file, and
// from a fresh run checked live. The monitors themselves know nothing about where records come
// from; this is the only part of the monitors room that runs episodes (through the run room's
// public RunEpisodes, as every caller does).

#include <cstdint>
#include <functional>
#include <iosfwd>
#include <string>

#include "analysis/monitors/monitors.h"
#include "analysis/run/runner.h"

namespace analysis {

/// Progress callback: fraction of the input done, in [0, 1].
using CheckProgress = std::function<void(double)>;

/// Streams a rollout through `suite` with sim::RolloutReader. A truncated last line or an
/// incomplete episode is checked up to its last complete record and reported in warnings. A
/// corrupt record stops the check: RolloutCheck::error holds the RolloutError message and the
/// results cover the records before it. Never throws RolloutError.
/// @param total_bytes  size of the input for progress (0: unknown, no progress).
RolloutCheck CheckRolloutStream(std::istream& in, const std::string& source, MonitorSuite& suite,
                                const CheckProgress& progress = {}, std::uintmax_t total_bytes = 0);

/// CheckRolloutStream on the file at `path`; a file that cannot be opened gives an error.
RolloutCheck CheckRolloutFile(const std::string& path, MonitorSuite& suite,
                              const CheckProgress& progress = {});

/// Runs fresh episodes of `team` (analysis::RunEpisodes) and checks every record live: the
/// run's writer feeds an in-memory pipe that is drained through RolloutReader into `suite`
/// after every control step, so records are checked as they are produced (and exactly as a
/// file of the same run would be), in bounded memory.
/// @param options  as for RunEpisodes; options.writer must be null (the check supplies one).
/// A run that stops half-way (the simulator's non-finite guard, a team emitting a NaN command)
/// is reported in RolloutCheck::error, with the results of the records produced before it.
/// @param run  if given, receives RunEpisodes' result.
/// @throws std::invalid_argument for an invalid team spec, bad options or a non-null writer.
RolloutCheck CheckFreshRollouts(const model::Model& model, const policy::TeamSpec& team,
                                const RunOptions& options, MonitorSuite& suite,
                                RunResult* run = nullptr);

}  // namespace analysis
