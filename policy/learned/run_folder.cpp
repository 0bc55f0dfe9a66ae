#include "policy/learned/run_folder.h"

#include <algorithm>
#include <charconv>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <system_error>

#include "model/error.h"
#include "model/spec_yaml.h"

namespace policy {
namespace {

namespace fs = std::filesystem;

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

LogTruncation TrimLog(const std::string& path, const std::string& header, int last_iteration) {
  LogTruncation t;
  std::error_code ec;
  if (!fs::exists(path, ec)) {
    if (last_iteration > 0) {
      throw RunFolderError(
          path + ": missing, but the checkpoint is at iteration " +
          std::to_string(last_iteration) + ": its rows 1.." + std::to_string(last_iteration) +
          " are the COR estimate and the best policy's record, which cannot be rebuilt without "
          "them (restore the file, or start a new run)");
    }
    t.created = true;
    t.text = header + "\n";
    t.rewrite = true;
    return t;
  }
  std::istringstream in(ReadTextFile(path));
  std::string line;
  if (!std::getline(in, line) || line != header) {
    throw RunFolderError(path +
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
    return RunFolderError(path + ":" + std::to_string(line_number) + ": " + why +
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
  t.text = header + "\n";
  for (const std::string& r : t.rows) t.text += r + "\n";
  t.rewrite = t.dropped > 0;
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

std::string ConfigDifference(const TrainConfig& in_config_file, TrainConfig in_checkpoint) {
  in_checkpoint.total_env_steps = in_config_file.total_env_steps;
  const std::string a_text = TrainConfigToJson(in_config_file);
  const std::string b_text = TrainConfigToJson(in_checkpoint);
  if (a_text == b_text) return {};
  try {
    const nlohmann::json a = nlohmann::json::parse(a_text);
    const nlohmann::json b = nlohmann::json::parse(b_text);
    for (auto it = a.begin(); it != a.end(); ++it) {
      const auto other = b.find(it.key());
      if (other == b.end() || *other != it.value()) {
        return it.key() + ": " + it.value().dump() + " in train_config.json, " +
               (other == b.end() ? std::string("missing") : other->dump()) + " in checkpoint.pt";
      }
    }
  } catch (const nlohmann::json::exception&) {
  }
  return "the two configurations differ";
}

std::string MemoryProblem(const TrainConfig& c, const model::Model& m, double available_bytes) {
  const double need = EstimateTrainingBytes(c, m);
  if (available_bytes <= 0 || need <= available_bytes) return {};
  char buf[512];
  std::snprintf(buf, sizeof buf,
                "num_envs = %d: training would need about %.3g GB (rollout and update buffers "
                "of %d envs x %d steps x %d robots, epochs = %d, minibatches = %d), more than "
                "the %.3g GB of memory available on this machine; lower --envs (num_envs) or "
                "raise minibatches",
                c.num_envs, need / 1e9, c.num_envs, m.episode_steps, m.num_robots, c.epochs,
                c.minibatches, available_bytes / 1e9);
  return buf;
}

StoredRun ReadRunFolder(const RunFolder& f) {
  const std::string dir = f.dir.string();
  std::error_code ec;
  if (!fs::is_directory(f.dir, ec)) {
    throw RunFolderError(dir + " is not a run folder (it does not exist)");
  }
  if (!fs::exists(f.Config(), ec)) {
    throw RunFolderError(dir + " is not a run folder (no train_config.json)");
  }
  if (!fs::exists(f.Checkpoint(), ec)) {
    throw RunFolderError(f.Checkpoint() +
                         " does not exist: the run stopped before its first checkpoint, so there "
                         "is nothing to resume (remove " + dir + " and start it again)");
  }
  StoredRun run;
  try {
    run.config = TrainConfigFromJson(ReadTextFile(f.Config()), f.Config());
  } catch (const std::exception& e) {  // the file names itself and the field
    throw RunFolderError(e.what());
  }
  try {
    ValidateTrainConfig(run.config);
  } catch (const std::invalid_argument& e) {
    throw RunFolderError(f.Config() + ": " + e.what());
  }
  try {
    run.model = model::Compile(model::LoadSpecFromFile(f.Scenario()));
  } catch (const model::SpecError& e) {
    throw RunFolderError(e.what());
  }
  return run;
}

ResumedRun ResumeRun(const RunFolder& f, const StoredRun& run) {
  const TrainConfig& c = run.config;
  try {
    ValidateTrainConfig(c);  // a raised budget, say
  } catch (const std::invalid_argument& e) {
    throw RunFolderError(f.Config() + ": " + e.what());
  }
  ResumedRun r;
  try {
    r.trainer = ResumeTrainer(run.model, f.Checkpoint());
  } catch (const std::exception& e) {  // names the checkpoint and what does not match
    throw RunFolderError(e.what());
  }
  if (const std::string diff = ConfigDifference(c, r.trainer->config()); !diff.empty()) {
    throw RunFolderError(f.Config() + " does not match " + f.Checkpoint() + ": " + diff);
  }
  const long long done = r.trainer->env_steps();
  if (c.total_env_steps < done) {
    throw RunFolderError("a budget of " + std::to_string(c.total_env_steps) +
                         " env-steps cannot be met: the run has done " + std::to_string(done) +
                         " env-steps already (" + f.Checkpoint() + ", iteration " +
                         std::to_string(r.trainer->iteration()) + "); give at least " +
                         std::to_string(done));
  }
  r.log = TrimLog(f.Log(), IterationLogCsvHeader(), r.trainer->iteration());
  r.best.min_episodes = c.num_envs;
  r.replayed = ReplayLog(IterationLogCsvHeader(), r.log.rows, &r.estimate, &r.best);
  return r;
}

}  // namespace policy
