#include "apps/train_progress.h"

#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>

namespace apps {
namespace {

double NowSeconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

}  // namespace

std::string FormatDuration(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0) return "?";
  const long long s = static_cast<long long>(seconds + 0.5);
  char buf[48];
  if (s < 60) {
    std::snprintf(buf, sizeof buf, "%llds", s);
  } else if (s < 3600) {
    std::snprintf(buf, sizeof buf, "%lldm%02llds", s / 60, s % 60);
  } else {
    std::snprintf(buf, sizeof buf, "%lldh%02lldm", s / 3600, (s % 3600) / 60);
  }
  return buf;
}

std::string ShellQuote(const std::string& s) {
  bool safe = !s.empty();
  for (const char c : s) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                    std::string_view("_./=:,+-@%").find(c) != std::string_view::npos;
    safe = safe && ok;
  }
  if (safe) return s;
  std::string q = "'";
  for (const char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

std::string ProgressLine(int iteration, long long env_steps, long long total,
                         double env_steps_per_s, const policy::CorEstimate& cor, std::string_view note) {
  char buf[384];
  const double pct = total > 0 ? 100.0 * static_cast<double>(env_steps) / total : 100.0;
  const long long left = total > env_steps ? total - env_steps : 0;
  const double eta = env_steps_per_s > 0 ? left / env_steps_per_s : std::nan("");
  char cor_text[160];
  if (!note.empty()) {
    std::snprintf(cor_text, sizeof cor_text, "%.*s", static_cast<int>(note.size()), note.data());
  } else if (cor.episodes() > 0) {
    std::snprintf(cor_text, sizeof cor_text, "COR %.3f (%d episode%s)", cor.value(), cor.episodes(),
                  cor.episodes() == 1 ? "" : "s");
  } else {
    std::snprintf(cor_text, sizeof cor_text, "COR - (no episode ended yet)");
  }
  std::snprintf(buf, sizeof buf,
                "iteration %d: %lld/%lld env-steps (%.1f%%), %.0f env-steps/s, %s, ETA %s",
                iteration, env_steps, total, pct > 100 ? 100.0 : pct, env_steps_per_s, cor_text,
                left == 0 ? "0s" : FormatDuration(eta).c_str());
  return buf;
}

TrainProgress::TrainProgress(bool enabled, long long start_env_steps, long long total)
    : enabled_(enabled),
      tty_(isatty(STDERR_FILENO) != 0),
      start_env_steps_(start_env_steps),
      total_(total),
      start_s_(NowSeconds()) {}

TrainProgress::~TrainProgress() { Finish(); }

void TrainProgress::Iteration(int iteration, long long env_steps, const policy::CorEstimate& cor,
                              std::string_view note) {
  if (!enabled_) return;
  const double elapsed = NowSeconds() - start_s_;
  const double rate =
      elapsed > 0 ? static_cast<double>(env_steps - start_env_steps_) / elapsed : 0.0;
  const std::string line = ProgressLine(iteration, env_steps, total_, rate, cor, note);
  if (tty_) {
    std::fprintf(stderr, "\r%s\033[K", line.c_str());
    open_line_ = true;
  } else {
    std::fprintf(stderr, "%s\n", line.c_str());
  }
  std::fflush(stderr);
}

void TrainProgress::Finish() {
  if (open_line_) std::fputc('\n', stderr);
  open_line_ = false;
}

}  // namespace apps
