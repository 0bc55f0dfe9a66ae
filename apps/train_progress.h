#pragma once
// The progress line of `tihdp train` and the small formatting it needs. The run folder and
// resuming it are library code (policy/learned/run_folder.h).

#include <string>
#include <string_view>

#include "policy/learned/run_folder.h"

namespace apps {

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
  void Iteration(int iteration, long long env_steps, const policy::CorEstimate& cor,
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
                         double env_steps_per_s, const policy::CorEstimate& cor,
                         std::string_view note = {});

}  // namespace apps
