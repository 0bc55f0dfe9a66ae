#pragma once
// Rollout files: a versioned, streamable JSON Lines format (specified in analysis/trace/format.md).
//
// A file is one header line followed by episode / step / episode_end records, which may be
// interleaved across environments, each on its own '\n'-terminated line. The writer emits whole
// lines, so a reader following a growing file sees complete records plus at most one partial
// last line, which it leaves buffered. Every reader entry point throws only RolloutError, with
// the source name and the 1-based line of the offending record.
//
// The JSON library stays out of this header (pimpl): it is included by the simulator, the
// recorders and every analysis pass.

#include <cstddef>
#include <cstdint>
#include <iosfwd>
#include <memory>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "analysis/trace/rollout.h"

namespace analysis::trace {

/// Value of the header's "format" field.
inline constexpr std::string_view kRolloutFormatName = "tihdp-rollout";
/// Bounds on the header's num_robots / num_objects. They keep a hostile header from sizing
/// allocations, and are far above any scenario this toolkit runs.
inline constexpr int kMaxRolloutRobots = 4096;
inline constexpr int kMaxRolloutObjects = 4096;
/// Bound on the length of RobotInternals::c (K <= M in the paper, but a padded observation may
/// carry more commands than objects, so it is not tied to num_objects).
inline constexpr int kMaxRolloutPriorityCommands = 4096;

/// A corrupt or unreadable rollout. what() is "<source>:<line>: <reason>"; line is 1-based, or 0
/// when the problem is not tied to a line (e.g. the file cannot be opened).
class RolloutError : public std::runtime_error {
 public:
  RolloutError(std::string source, std::int64_t line, std::string reason);
  const std::string& source() const { return source_; }
  std::int64_t line() const { return line_; }
  const std::string& reason() const { return reason_; }

 private:
  std::string source_;
  std::int64_t line_;
  std::string reason_;
};

/// Limits the reader enforces on hostile input. The defaults suit every real rollout.
struct RolloutReaderOptions {
  /// Longest accepted line, without its '\n'. A step line costs about 20 bytes per number, so
  /// 64 MiB holds some 3 million numbers: 1000 robots x 1000 objects with priorities fit.
  std::size_t max_line_bytes = std::size_t{64} << 20;
  /// Deepest accepted bracket nesting; version 2 records need 4. Checked before parsing, so a
  /// line of 100000 '[' costs a scan, not a 100000-level document.
  int max_nesting_depth = 16;
};

/// One record of a rollout stream, as RolloutReader yields it.
struct RolloutRecord {
  enum class Kind { kEpisodeBegin, kStep, kEpisodeEnd };
  Kind kind = Kind::kStep;
  std::int64_t line = 0;  ///< 1-based line of the record in its source.
  int env = 0;            ///< Environment index (all kinds).
  int episode = 0;        ///< Episode index (all kinds).
  /// Index of this (env, episode) in order of first appearance in the stream, 0-based. It is the
  /// index ReadRollout gives the episode in Rollout::episodes.
  int episode_ordinal = 0;
  EpisodeInfo info;  ///< kEpisodeBegin only.
  StepRecord step;   ///< kStep only.
  int steps = 0;     ///< kEpisodeEnd only: number of step records the episode holds.
};

/// Streaming reader. The constructor reads and validates the header; Next() then yields one
/// validated record per call. Cross-record rules (a step belongs to a started episode, t
/// increases within an episode, no duplicate starts or ends, the end's step count matches) are
/// checked here, so streaming consumers get the same guarantees as ReadRollout.
///
/// To follow a file that is still being written, call Next() again after it returned false: a
/// partial last line stays buffered and completes when more bytes arrive. The reader reads the
/// stream's buffer directly (rdbuf()), ahead of the record it returns.
class RolloutReader {
 public:
  /// @param in  stream positioned at the start of the header line; must outlive the reader.
  /// @param source_name  name used in errors and warnings (usually the path).
  /// @throws RolloutError if the header line is missing, incomplete, or invalid.
  RolloutReader(std::istream& in, std::string source_name, RolloutReaderOptions options = {});
  ~RolloutReader();
  RolloutReader(RolloutReader&&) noexcept;
  RolloutReader& operator=(RolloutReader&&) noexcept;
  RolloutReader(const RolloutReader&) = delete;
  RolloutReader& operator=(const RolloutReader&) = delete;

  const RolloutHeader& header() const;
  const std::string& source_name() const;

  /// Reads the next complete line into `*out` (reusing its vectors' capacity).
  /// @return false when no complete line is available (end of input for now).
  /// @throws RolloutError on a corrupt record or an over-long line; the reader must not be used
  ///   after that.
  bool Next(RolloutRecord* out);

  /// Number of complete lines consumed so far (the header is line 1).
  std::int64_t lines_read() const;
  /// True if bytes after the last complete line are buffered (a truncated or growing file).
  bool has_partial_line() const;
  /// Warnings that hold if the input ends now: the partial last line (if any) as
  /// "<source>:<line>: truncated: last line incomplete, ignored", then one warning per episode
  /// without an episode_end record, in order of first appearance.
  std::vector<std::string> EndOfInputWarnings() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Reads a whole rollout, grouping records into Episodes keyed by (env, episode) in order of
/// first appearance. A last line without its '\n' is ignored with a warning; episodes without an
/// episode_end record get complete = false and a warning.
/// @throws RolloutError on corrupt input (the only exception that escapes).
Rollout ReadRollout(std::istream& in, const std::string& source_name,
                    const RolloutReaderOptions& options = {});

/// ReadRollout on the file at `path` (used as the source name).
/// @throws RolloutError if the file cannot be opened (line 0) or is corrupt.
Rollout ReadRolloutFile(const std::string& path, const RolloutReaderOptions& options = {});

/// Incremental writer: one line per call, in the order of the calls. It enforces the rules the
/// reader checks, so whatever it writes reads back; the stream is flushed after the header and
/// after each episode end (a follower sees finished episodes promptly) and on Flush().
class RolloutWriter {
 public:
  /// Writes the header line.
  /// @throws std::invalid_argument if header.version != kRolloutFormatVersion, num_robots or
  ///   num_objects is out of [0, kMaxRolloutRobots/Objects], or a string is not valid UTF-8.
  /// @throws std::runtime_error if the stream fails.
  RolloutWriter(std::ostream& out, const RolloutHeader& header);
  ~RolloutWriter();
  RolloutWriter(RolloutWriter&&) noexcept;
  RolloutWriter& operator=(RolloutWriter&&) noexcept;
  RolloutWriter(const RolloutWriter&) = delete;
  RolloutWriter& operator=(const RolloutWriter&) = delete;

  /// Starts episode (info.env, info.episode).
  /// @throws std::invalid_argument on negative indices, per-object vectors whose size is not
  ///   num_objects, invalid UTF-8 in a class name, or a (env, episode) already started.
  void BeginEpisode(const EpisodeInfo& info);
  /// Appends a step to a started, not yet ended episode.
  /// @throws std::invalid_argument if the episode is not open, step.t is negative or does not
  ///   exceed the previous step's t, or a vector has the wrong size (robots: N, objects: M,
  ///   internals: 0 or N, priority: 0 or M, c: at most kMaxRolloutPriorityCommands).
  void WriteStep(int env, int episode, const StepRecord& step);
  /// Marks the episode complete.
  /// @throws std::invalid_argument if the episode is not open or `steps` differs from the number
  ///   of WriteStep calls made for it.
  void EndEpisode(int env, int episode, int steps);
  /// @throws std::runtime_error if the stream fails.
  void Flush();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Writes a whole rollout (episodes one after another; episode_end only for complete ones).
/// @throws std::invalid_argument / std::runtime_error as RolloutWriter does.
void WriteRollout(std::ostream& out, const Rollout& rollout);

// Writing a whole rollout to a file atomically: WriteRollout into a string, then
// reports::WriteFileAtomic (reports/output.h), the one atomic writer of the toolkit.

/// True if the two rollouts hold the same header and episodes, comparing doubles bit for bit
/// except that any NaN equals any NaN (the format does not keep NaN payloads or signs).
/// Warnings are not compared. On a difference, `*why` (if given) names the first one.
bool SameRolloutData(const Rollout& a, const Rollout& b, std::string* why = nullptr);

}  // namespace analysis::trace
