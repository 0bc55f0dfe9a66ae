#pragma once
// A training run's folder (runs/NAME/) and what resuming it takes: which files a run holds,
// reading and checking them, continuing the Trainer from its checkpoint, making log.csv agree
// with that checkpoint, and rebuilding the COR estimate and best policy from the log. `tihdp
// train` (apps/cmd_train.cpp) parses its flags, calls these and writes the files; nothing here
// writes a file, so a refused resume leaves the folder as it was.
//
// A run folder holds:
//   train_config.json  the whole TrainConfig (written before the first iteration; rewritten
//                      when a resume raises the budget)
//   scenario.yaml      the scenario trained on, every field (model::SaveSpecToString)
//   log.csv            one row per iteration (IterationLogCsvHeader/Row), flushed
//   checkpoint.pt      the full training state (every checkpoint_every iterations and at the end)
//   policy.pt          the policy after the latest iteration (the one the next iteration runs)
//   best_policy.pt     the policy that ran the iteration with the best COR estimate
//                      (CorEstimate): policy.pt as it was before that iteration's update

#include <cmath>
#include <deque>
#include <filesystem>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "model/model.h"
#include "policy/learned/train_config.h"
#include "policy/learned/trainer.h"

namespace policy {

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

/// A run folder that cannot be resumed, or files of it that disagree: the message names the
/// file and the reason. Bad input (`tihdp train` exits 2).
class RunFolderError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

/// Why a new run may not start in `dir`: empty if `dir` does not exist or is an empty
/// directory, else the reason: "exists and is not a directory", "holds a run (continue it with
/// --resume ...)" (it has a checkpoint), "holds a run that stopped before its first checkpoint,
/// so there is nothing to resume (remove DIR ...)", or "exists and is not empty ...".
std::string NewRunFolderProblem(const std::filesystem::path& dir);

/// The whole text of a file. @throws std::runtime_error "<path>: <reason>".
std::string ReadTextFile(const std::string& path);

/// What TrimLog keeps of log.csv.
struct LogTruncation {
  std::vector<std::string> rows;  ///< The data rows kept, in order, without newlines.
  int dropped = 0;                ///< Lines after the checkpoint's iteration, removed.
  bool created = false;           ///< The file did not exist (and last_iteration is 0).
  /// The file's text as it must be: the header and `rows`. The caller writes it (atomically)
  /// when `rewrite` is set: rows were dropped or the file is created.
  std::string text;
  bool rewrite = false;
};

/// Makes log.csv at `path` agree with a checkpoint taken after iteration `last_iteration`. Its
/// rows of iterations 1..last_iteration (the iteration is the column named "iteration", else
/// the first) must all be there, in order, whole (the header's number of fields) and readable
/// (an integer iteration and "episodes", a finite "cor"): they are the checkpoint's history.
/// The rows after them (written after the checkpoint, the last possibly cut short) are
/// dropped. A missing file is created with `header` when last_iteration is 0. Reads only.
/// @throws RunFolderError "<path>:<line>: <reason>; ..." if the header is not `header` (a log
///   of another version), a row of 1..last_iteration is cut short, garbled, missing or
///   repeated, the log ends before last_iteration, or the file is missing and
///   last_iteration > 0. std::runtime_error on I/O errors.
LogTruncation TrimLog(const std::string& path, const std::string& header, int last_iteration);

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

/// Replays log rows (as TrimLog keeps them) into `estimate` and `best`, so that a resumed run
/// continues them as if it had never stopped. Uses the columns "iteration", "episodes" and
/// "cor" of `header`; skips imitation rows (column "imitation" = 1: the scripted team's COR).
/// @return false (and leaves both as they were) if a column is missing.
bool ReplayLog(const std::string& header, const std::vector<std::string>& rows,
               CorEstimate* estimate, BestCor* best);

/// Where two configurations of one run differ, the budget (total_env_steps) aside: "field: X
/// in train_config.json, Y in checkpoint.pt" for the first field that differs, or empty.
std::string ConfigDifference(const TrainConfig& in_config_file, TrainConfig in_checkpoint);

/// Why a run of `config` on `model` cannot start on a machine with `available_bytes` of memory
/// (EstimateTrainingBytes above it), naming num_envs and what to lower; empty if it fits or if
/// `available_bytes` is 0 (unknown).
std::string MemoryProblem(const TrainConfig& config, const model::Model& model,
                          double available_bytes);

/// A run folder as it lies on disk, checked: its train_config.json and scenario.yaml.
struct StoredRun {
  TrainConfig config;  ///< As in train_config.json (total_env_steps: the budget).
  model::Model model;  ///< scenario.yaml, compiled.
};

/// Reads the run in `folder`. @throws RunFolderError if it is not a run folder (missing, no
/// train_config.json), stopped before its first checkpoint (nothing to resume), or a file is
/// unreadable or invalid (naming the file and field).
StoredRun ReadRunFolder(const RunFolder& folder);

/// A run continued from its checkpoint, ready for its next iteration.
struct ResumedRun {
  std::unique_ptr<Trainer> trainer;
  LogTruncation log;     ///< log.csv as it must be (write log.text when log.rewrite).
  CorEstimate estimate;  ///< Rebuilt from the log's rows.
  BestCor best;          ///< Rebuilt from the log's rows; min_episodes = num_envs.
  bool replayed = true;  ///< false: the log has no iteration/episodes/cor columns.
};

/// Continues `run` (as ReadRunFolder gave it; its config's budget may have been raised) from
/// checkpoint.pt, and makes its log agree. Loads the trainer (its buffers: check MemoryProblem
/// first). Reads only.
/// @throws RunFolderError if the checkpoint cannot be loaded or does not belong to this run
///   (scenario, method, sizes), train_config.json and checkpoint.pt differ (ConfigDifference),
///   the budget is below the env-steps already done, or log.csv is damaged (TrimLog).
///   std::runtime_error on I/O errors.
ResumedRun ResumeRun(const RunFolder& folder, const StoredRun& run);

}  // namespace policy
