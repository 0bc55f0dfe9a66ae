#pragma once
// The run folder of `tihdp train` (runs/NAME/) and the bookkeeping around the Trainer: which
// files a run holds, log.csv truncation on resume, the COR estimate that picks
// best_policy.pt, and the per-iteration progress line. No torch, no Trainer: the pieces here
// are unit-tested on their own (tests/apps/train_run_test.cpp).
//
// A run folder holds:
//   train_config.json  the whole TrainConfig (written before the first iteration; rewritten
//                      when a resume raises the budget)
//   scenario.yaml      the scenario trained on, every field (model::SaveSpecToString)
//   log.csv            one row per iteration (policy::IterationLogCsvHeader/Row), flushed
//   checkpoint.pt      the full training state (every checkpoint_every iterations and at the end)
//   policy.pt          the policy after the latest iteration (the one the next iteration runs)
//   best_policy.pt     the policy that ran the iteration with the best COR estimate
//                      (CorEstimate): policy.pt as it was before that iteration's update

#include <cmath>
#include <deque>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace apps {

/// The file names of a run folder.
struct RunFolder {
  std::filesystem::path dir;
  std::string Config() const { return (dir / "train_config.json").string(); }
  std::string Scenario() const { return (dir / "scenario.yaml").string(); }
  std::string Log() const { return (dir / "log.csv").string(); }
  std::string Checkpoint() const { return (dir / "checkpoint.pt").string(); }
  std::string Policy() const { return (dir / "policy.pt").string(); }
  std::string BestPolicy() const { return (dir / "best_policy.pt").string(); }
};

/// Why a new run may not start in `dir`: empty if `dir` does not exist or is an empty
/// directory, else the reason: "exists and is not a directory", "holds a run (continue it with
/// --resume ...)" (it has a checkpoint), "holds a run that stopped before its first checkpoint,
/// so there is nothing to resume (remove DIR ...)", or "exists and is not empty ...".
std::string NewRunFolderProblem(const std::filesystem::path& dir);

/// The whole text of a file. @throws std::runtime_error "<path>: <reason>".
std::string ReadTextFile(const std::string& path);

/// What TruncateLog kept.
struct LogTruncation {
  std::vector<std::string> rows;  ///< The data rows kept, in order, without newlines.
  int dropped = 0;                ///< Lines removed (after the checkpoint's iteration).
  bool created = false;           ///< The file did not exist and was created with the header.
};

/// Makes log.csv agree with a checkpoint taken after iteration `last_iteration`. Its rows of
/// iterations 1..last_iteration (the iteration is the column named "iteration", else the
/// first) must all be there, in order, whole (the header's number of fields) and readable (an
/// integer iteration and "episodes", a finite "cor"): they are the checkpoint's history. The
/// rows after them (written after the checkpoint, the last possibly cut short) are dropped and
/// the file rewritten atomically. A missing file is created with `header` when
/// last_iteration is 0.
/// @throws std::invalid_argument "<path>:<line>: <reason>; ..." if the header is not `header`
///   (a log of another version), a row of 1..last_iteration is cut short, garbled, missing or
///   repeated, the log ends before last_iteration, or the file is missing and
///   last_iteration > 0; nothing is rewritten then. std::runtime_error on I/O errors.
LogTruncation TruncateLog(const std::string& path, const std::string& header, int last_iteration);

/// The COR estimate of `tihdp train`: the mean COR of the episodes that ended in the last
/// `window` iterations, each iteration weighted by its number of ended episodes (an iteration
/// where none ended adds nothing). It smooths the per-iteration COR, which rests on few
/// episodes (64 envs x 100 steps / 400-step episodes: ~16 per iteration).
class CorEstimate {
 public:
  explicit CorEstimate(int window = 10);
  /// Adds an iteration's `episodes` ended episodes and their mean `cor`.
  void Add(int episodes, double cor);
  /// Episodes in the window.
  int episodes() const { return episodes_; }
  /// The estimate; NaN if no episode is in the window.
  double value() const { return episodes_ > 0 ? weighted_sum_ / episodes_ : std::nan(""); }
  int window() const { return window_; }

 private:
  int window_;
  std::deque<std::pair<int, double>> items_;  // (episodes, cor) of the last `window_` iterations
  int episodes_ = 0;
  double weighted_sum_ = 0;
};

/// The best COR estimate seen, and when. A policy becomes the best when the estimate rests on
/// at least `min_episodes` episodes and strictly exceeds the best so far.
struct BestCor {
  int min_episodes = 1;
  double cor = -1;    ///< -1: none yet.
  int iteration = 0;  ///< 0: none yet.
  /// Records the estimate after `iteration`. @return true if it is the new best (the caller
  /// saves best_policy.pt).
  bool Offer(const CorEstimate& estimate, int iteration);
};

/// Replays log rows (as TruncateLog keeps them) into `estimate` and `best`, so that a resumed
/// run continues them as if it had never stopped. Uses the columns "iteration", "episodes" and
/// "cor" of `header`. @return false (and leaves both as they were) if a column is missing.
bool ReplayLog(const std::string& header, const std::vector<std::string>& rows,
               CorEstimate* estimate, BestCor* best);

/// "45s", "12m05s", "3h02m".
std::string FormatDuration(double seconds);

/// `s` as one shell word: unchanged if it is made of safe characters, else single-quoted.
std::string ShellQuote(const std::string& s);

/// The progress of a training run on stderr, a line per iteration: iteration, env-steps done
/// and total, env-steps/s and ETA (both over this process's iterations, saving included), COR
/// estimate. Redrawn in place on a terminal; disabled by --quiet.
class TrainProgress {
 public:
  TrainProgress(bool enabled, long long start_env_steps, long long total_env_steps);
  ~TrainProgress();
  TrainProgress(const TrainProgress&) = delete;
  TrainProgress& operator=(const TrainProgress&) = delete;
  /// `note`, if not empty, takes the COR estimate's place (e.g. an imitation iteration's).
  void Iteration(int iteration, long long env_steps, const CorEstimate& cor,
                 std::string_view note = {});
  /// Ends the line on a terminal (before other output).
  void Finish();

 private:
  bool enabled_, tty_;
  bool open_line_ = false;
  long long start_env_steps_, total_;
  double start_s_;
};

/// The line Iteration prints, without control characters (for tests).
std::string ProgressLine(int iteration, long long env_steps, long long total,
                         double env_steps_per_s, const CorEstimate& cor,
                         std::string_view note = {});

}  // namespace apps
