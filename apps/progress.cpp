#include "apps/progress.h"

#include <unistd.h>

#include <cstdio>

namespace apps {

Progress::Progress(std::string label, bool enabled)
    : label_(std::move(label)),
      enabled_(enabled),
      tty_(isatty(STDERR_FILENO) != 0),
      start_(std::chrono::steady_clock::now()) {}

Progress::~Progress() {
  if (enabled_ && tty_ && !finished_ && last_drawn_ >= 0) std::fputc('\n', stderr);
}

void Progress::Update(double f) {
  if (!enabled_ || finished_) return;
  f = f < 0 ? 0 : (f > 1 ? 1 : f);
  const double elapsed =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  if (tty_) {
    if (f - last_drawn_ < 0.005 && f < 1) return;
    last_drawn_ = f;
    const int width = 30, filled = static_cast<int>(f * width);
    std::string bar(filled, '#');
    bar += std::string(width - filled, '.');
    const double eta = f > 0 ? elapsed * (1 - f) / f : 0;
    std::fprintf(stderr, "\r%-28s [%s] %5.1f%%  %6.1fs elapsed, ~%.0fs left", label_.c_str(),
                 bar.c_str(), 100 * f, elapsed, eta);
    std::fflush(stderr);
  } else {
    const int decile = static_cast<int>(f * 10);
    if (decile == last_decile_) return;
    last_decile_ = decile;
    std::fprintf(stderr, "%s: %3d%% (%.1fs)\n", label_.c_str(), decile * 10, elapsed);
  }
}

void Progress::Finish() {
  if (!enabled_ || finished_) return;
  Update(1.0);
  finished_ = true;
  if (tty_) std::fputc('\n', stderr);
}

}  // namespace apps
