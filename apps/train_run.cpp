#include "apps/train_run.h"

#include <unistd.h>

#include <charconv>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <system_error>

#include "reports/output.h"

namespace apps {
namespace {

namespace fs = std::filesystem;

double NowSeconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

std::vector<std::string> SplitCsv(const std::string& line) {
  std::vector<std::string> fields;
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = line.find(',', start);
    fields.push_back(line.substr(start, comma == std::string::npos ? comma : comma - start));
    if (comma == std::string::npos) return fields;
    start = comma + 1;
  }
}

int ColumnIndex(const std::vector<std::string>& header, const std::string& name) {
  for (std::size_t i = 0; i < header.size(); ++i) {
    if (header[i] == name) return static_cast<int>(i);
  }
  return -1;
}

bool ParseInt(const std::string& s, long long* v) {
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), *v, 10);
  return ec == std::errc() && end == s.data() + s.size();
}

bool ParseDouble(const std::string& s, double* v) {
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), *v);
  return ec == std::errc() && end == s.data() + s.size() && std::isfinite(*v);
}

}  // namespace

std::string NewRunFolderProblem(const fs::path& dir) {
  std::error_code ec;
  const fs::file_status st = fs::status(dir, ec);
  if (!fs::exists(st)) return {};
  if (!fs::is_directory(st)) return "exists and is not a directory";
  if (!fs::is_empty(dir, ec) || ec) {
    const RunFolder f{dir};
    if (fs::exists(f.Checkpoint(), ec)) {
      return "holds a run (continue it with --resume, or choose another --out)";
    }
    if (fs::exists(f.Config(), ec)) {
      // What --resume says too: there is nothing to continue.
      return "holds a run that stopped before its first checkpoint, so there is nothing to "
             "resume (remove " + dir.string() + " and start it again, or choose another --out)";
    }
    return "exists and is not empty (choose another --out)";
  }
  return {};
}

std::string ReadTextFile(const std::string& path) {
  std::error_code ec;
  if (fs::is_directory(path, ec)) throw std::runtime_error(path + ": is a directory");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path + ": cannot be read (missing or not readable)");
  std::ostringstream s;
  s << in.rdbuf();
  if (in.bad()) throw std::runtime_error(path + ": read error");
  return s.str();
}

LogTruncation TruncateLog(const std::string& path, const std::string& header, int last_iteration) {
  LogTruncation t;
  std::error_code ec;
  if (!fs::exists(path, ec)) {
    if (last_iteration > 0) {
      throw std::invalid_argument(
          path + ": missing, but the checkpoint is at iteration " +
          std::to_string(last_iteration) + ": its rows 1.." + std::to_string(last_iteration) +
          " are the COR estimate and the best policy's record, which cannot be rebuilt without "
          "them (restore the file, or start a new run)");
    }
    reports::WriteFileAtomic(path, header + "\n");
    t.created = true;
    return t;
  }
  std::istringstream in(ReadTextFile(path));
  std::string line;
  if (!std::getline(in, line) || line != header) {
    throw std::invalid_argument(path +
                                ":1: its header is not this build's log header (a log of "
                                "another version?); move it aside to resume");
  }
  const std::vector<std::string> columns = SplitCsv(header);
  const int col = std::max(ColumnIndex(columns, "iteration"), 0);
  const int episodes_col = ColumnIndex(columns, "episodes");
  const int cor_col = ColumnIndex(columns, "cor");
  // Rows 1..last_iteration are the checkpoint's history and must all be there, whole and in
  // order: a damaged one is refused, not dropped (the COR estimate and best policy are
  // rebuilt from them). Rows after them were written after the checkpoint (a crash before
  // the next one, the last possibly cut short) and are dropped: the resumed run redoes them.
  int line_number = 1;
  auto damaged = [&](const std::string& why) {
    return std::invalid_argument(path + ":" + std::to_string(line_number) + ": " + why +
                                 "; the checkpoint is at iteration " +
                                 std::to_string(last_iteration) + " and needs rows 1.." +
                                 std::to_string(last_iteration) +
                                 " intact (repair or restore the file, or start a new run)");
  };
  while (static_cast<int>(t.rows.size()) < last_iteration && std::getline(in, line)) {
    ++line_number;
    const long long want = static_cast<long long>(t.rows.size()) + 1;
    const std::vector<std::string> fields = SplitCsv(line);
    if (fields.size() != columns.size()) {
      throw damaged("row of " + std::to_string(fields.size()) + " field(s), the header has " +
                    std::to_string(columns.size()) + " (cut short or garbled)");
    }
    long long it = 0, episodes = 0;
    double cor = 0;
    if (!ParseInt(fields[static_cast<std::size_t>(col)], &it)) {
      throw damaged("iteration '" + fields[static_cast<std::size_t>(col)] + "' is not an integer");
    }
    if (it != want) {
      throw damaged("iteration " + std::to_string(it) + " where iteration " +
                    std::to_string(want) + " belongs (a row missing or repeated)");
    }
    if (episodes_col >= 0 && !ParseInt(fields[static_cast<std::size_t>(episodes_col)], &episodes)) {
      throw damaged("episodes '" + fields[static_cast<std::size_t>(episodes_col)] +
                    "' is not an integer");
    }
    if (cor_col >= 0 && !ParseDouble(fields[static_cast<std::size_t>(cor_col)], &cor)) {
      throw damaged("cor '" + fields[static_cast<std::size_t>(cor_col)] +
                    "' is not a finite number");
    }
    t.rows.push_back(line);
  }
  if (static_cast<int>(t.rows.size()) < last_iteration) {
    ++line_number;
    throw damaged("the log ends after iteration " + std::to_string(t.rows.size()));
  }
  while (std::getline(in, line)) ++t.dropped;
  if (t.dropped > 0) {
    std::string text = header + "\n";
    for (const std::string& r : t.rows) text += r + "\n";
    reports::WriteFileAtomic(path, text);
  }
  return t;
}

CorEstimate::CorEstimate(int window) : window_(window < 1 ? 1 : window) {}

void CorEstimate::Add(int episodes, double cor) {
  if (episodes < 0 || !std::isfinite(cor)) episodes = 0;
  items_.emplace_back(episodes, episodes > 0 ? cor : 0.0);
  if (static_cast<int>(items_.size()) > window_) items_.pop_front();
  // Summed afresh (the window is short): no drift from adding and subtracting over a long run.
  episodes_ = 0;
  weighted_sum_ = 0;
  for (const auto& [n, c] : items_) {
    episodes_ += n;
    weighted_sum_ += n * c;
  }
}

bool BestCor::Offer(const CorEstimate& estimate, int it) {
  if (estimate.episodes() < min_episodes || estimate.episodes() == 0) return false;
  if (!(estimate.value() > cor)) return false;
  cor = estimate.value();
  iteration = it;
  return true;
}

bool ReplayLog(const std::string& header, const std::vector<std::string>& rows,
               CorEstimate* estimate, BestCor* best) {
  const std::vector<std::string> columns = SplitCsv(header);
  const int it_col = ColumnIndex(columns, "iteration");
  const int ep_col = ColumnIndex(columns, "episodes");
  const int cor_col = ColumnIndex(columns, "cor");
  const int imitation_col = ColumnIndex(columns, "imitation");
  if (it_col < 0 || ep_col < 0 || cor_col < 0) return false;
  CorEstimate e = *estimate;
  BestCor b = *best;
  for (const std::string& row : rows) {
    const std::vector<std::string> f = SplitCsv(row);
    if (f.size() != columns.size()) continue;
    long long it = 0, episodes = 0;
    double cor = 0;
    if (!ParseInt(f[it_col], &it) || !ParseInt(f[ep_col], &episodes) ||
        !ParseDouble(f[cor_col], &cor)) {
      continue;
    }
    // An imitation iteration's COR is the scripted team's, not the learned policy's.
    if (imitation_col >= 0 && f[static_cast<std::size_t>(imitation_col)] == "1") continue;
    e.Add(static_cast<int>(episodes), cor);
    b.Offer(e, static_cast<int>(it));
  }
  *estimate = e;
  *best = b;
  return true;
}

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
                         double env_steps_per_s, const CorEstimate& cor, std::string_view note) {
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

void TrainProgress::Iteration(int iteration, long long env_steps, const CorEstimate& cor,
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
