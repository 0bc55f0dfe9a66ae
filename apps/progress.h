#pragma once
// A progress bar on stderr: redrawn in place on a terminal, a line every 10 % otherwise (so
// CI logs stay short). Disabled with --quiet.

#include <chrono>
#include <string>

namespace apps {

class Progress {
 public:
  Progress(std::string label, bool enabled);
  ~Progress();
  /// @param fraction in [0, 1].
  void Update(double fraction);
  /// Completes the bar (prints 100 % once).
  void Finish();

 private:
  std::string label_;
  bool enabled_;
  bool tty_;
  bool finished_ = false;
  int last_decile_ = -1;
  double last_drawn_ = -1;
  std::chrono::steady_clock::time_point start_;
};

}  // namespace apps
