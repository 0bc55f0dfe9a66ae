#include "apps/interrupt.h"

#include <atomic>
#include <csignal>
#include <string>

namespace apps {
namespace {

// The one piece of global state in the program, and it has to be: a POSIX signal handler can
// reach nothing else. A lock-free atomic rather than a volatile sig_atomic_t: the handler may
// run on a pool thread while the main thread reads the flag.
std::atomic<int> g_received_signal{0};
static_assert(std::atomic<int>::is_always_lock_free, "signal handlers need a lock-free flag");

void OnSignal(int signal) { g_received_signal.store(signal); }

constexpr int kSignals[] = {SIGINT, SIGTERM, SIGHUP};

}  // namespace

Interrupted::Interrupted(int signal)
    : std::runtime_error(std::string("interrupted by ") + SignalName(signal)), signal_(signal) {}

InterruptGuard::InterruptGuard() {
  g_received_signal.store(0);
  struct sigaction action {};
  action.sa_handler = OnSignal;
  sigemptyset(&action.sa_mask);
  action.sa_flags = SA_RESETHAND;
  for (int k = 0; k < 3; ++k) {
    sigaction(kSignals[k], nullptr, &previous_[k]);
    // A signal the caller ignores stays ignored: `nohup tihdp ...` must survive a hangup, and a
    // shell starts background jobs with SIGINT ignored.
    const bool ignored =
        !(previous_[k].sa_flags & SA_SIGINFO) && previous_[k].sa_handler == SIG_IGN;
    if (!ignored) sigaction(kSignals[k], &action, nullptr);
  }
}

InterruptGuard::~InterruptGuard() {
  for (int k = 0; k < 3; ++k) sigaction(kSignals[k], &previous_[k], nullptr);
}

int InterruptGuard::signal() const { return g_received_signal.load(); }

void InterruptGuard::ThrowIfInterrupted() const {
  if (const int s = g_received_signal.load(); s != 0) throw Interrupted(s);
}

const char* SignalName(int signal) {
  switch (signal) {
    case SIGINT: return "SIGINT";
    case SIGTERM: return "SIGTERM";
    case SIGHUP: return "SIGHUP";
    default: return "a signal";
  }
}

}  // namespace apps
