#pragma once
// Stopping long commands cleanly on SIGINT, SIGTERM and SIGHUP: while an InterruptGuard lives,
// the first such signal only sets a flag; the command's loop polls it (ThrowIfInterrupted, from
// its progress callback), unwinds, removes its temporary files and exits 128 + signal. The
// handlers are one-shot (SA_RESETHAND): a second signal kills the process as usual, so a stuck
// command can still be stopped.

#include <csignal>
#include <stdexcept>

namespace apps {

/// Thrown by InterruptGuard::ThrowIfInterrupted.
class Interrupted : public std::runtime_error {
 public:
  explicit Interrupted(int signal);
  int signal() const { return signal_; }

 private:
  int signal_;
};

class InterruptGuard {
 public:
  /// Installs the handlers (and clears a flag left by an earlier guard).
  InterruptGuard();
  /// Restores the previous handlers.
  ~InterruptGuard();
  InterruptGuard(const InterruptGuard&) = delete;
  InterruptGuard& operator=(const InterruptGuard&) = delete;

  /// The signal received since construction, or 0.
  int signal() const;
  /// @throws Interrupted if a signal was received.
  void ThrowIfInterrupted() const;

 private:
  struct sigaction previous_[3];  // SIGINT, SIGTERM, SIGHUP before the guard.
};

/// "SIGINT", "SIGTERM", "SIGHUP", or "a signal" for any other.
const char* SignalName(int signal);

}  // namespace apps
