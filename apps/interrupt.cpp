#include "apps/interrupt.h"

#include <csignal>
#include <string>

namespace apps {
namespace {

// The one piece of global state in the program, and it has to be: a POSIX signal handler can
// reach nothing else, and may only store to a volatile sig_atomic_t.
volatile std::sig_atomic_t g_received_signal = 0;

void OnSignal(int signal) { g_received_signal = signal; }

constexpr int kSignals[] = {SIGINT, SIGTERM, SIGHUP};

}  // namespace

Interrupted::Interrupted(int signal)
    : std::runtime_error(std::string("interrupted by ") + SignalName(signal)), signal_(signal) {}

InterruptGuard::InterruptGuard() {
  g_received_signal = 0;
  struct sigaction action {};
  action.sa_handler = OnSignal;
  sigemptyset(&action.sa_mask);
  action.sa_flags = SA_RESETHAND;
  for (int k = 0; k < 3; ++k) sigaction(kSignals[k], &action, &previous_[k]);
}

InterruptGuard::~InterruptGuard() {
  for (int k = 0; k < 3; ++k) sigaction(kSignals[k], &previous_[k], nullptr);
}

int InterruptGuard::signal() const { return g_received_signal; }

void InterruptGuard::ThrowIfInterrupted() const {
  if (const int s = g_received_signal; s != 0) throw Interrupted(s);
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
