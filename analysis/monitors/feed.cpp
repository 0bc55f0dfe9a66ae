// The three ways to feed a MonitorSuite: a stream, a file, and a fresh run checked live.

#include "analysis/monitors/feed.h"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <istream>
#include <memory>
#include <ostream>
#include <stdexcept>
#include <streambuf>

#include "sim/record.h"
#include "sim/rollout_io.h"

namespace analysis {

RolloutCheck CheckRolloutStream(std::istream& in, const std::string& source, MonitorSuite& suite,
                                const CheckProgress& progress, std::uintmax_t total_bytes) {
  std::unique_ptr<sim::RolloutReader> reader;
  try {
    reader = std::make_unique<sim::RolloutReader>(in, source);
  } catch (const sim::RolloutError& e) {
    RolloutCheck failed;
    failed.source = source;
    failed.error = e.what();
    return failed;
  }
  suite.BeginRollout(reader->header(), source);
  sim::RolloutRecord record;
  std::string error;
  long long count = 0;
  try {
    while (reader->Next(&record)) {
      suite.Observe(record);
      // Every 1024 records (two or three train episodes): often enough for a bar, and the
      // seek that reads the position is cheap at that rate.
      if (progress && total_bytes > 0 && (++count & 1023) == 0) {
        const std::streamoff pos = in.rdbuf()->pubseekoff(0, std::ios::cur, std::ios::in);
        if (pos > 0) progress(std::min(1.0, static_cast<double>(pos) / total_bytes));
      }
    }
  } catch (const sim::RolloutError& e) {
    error = e.what();
  }
  std::vector<std::string> warnings;
  if (error.empty()) warnings = reader->EndOfInputWarnings();
  RolloutCheck out = suite.EndRollout(std::move(warnings));
  out.error = std::move(error);
  if (progress) progress(1.0);
  return out;
}

RolloutCheck CheckRolloutFile(const std::string& path, MonitorSuite& suite,
                              const CheckProgress& progress) {
  std::ifstream file(path, std::ios::binary);
  std::error_code ec;
  const bool is_dir = std::filesystem::is_directory(path, ec);
  if (!file || is_dir) {
    RolloutCheck failed;
    failed.source = path;
    failed.error =
        sim::RolloutError(path, 0,
                          is_dir ? "is a directory, not a rollout file" : "cannot open for reading")
            .what();
    return failed;
  }
  const std::uintmax_t size = std::filesystem::file_size(path, ec);
  return CheckRolloutStream(file, path, suite, progress, ec ? 0 : size);
}

namespace {

// A one-way in-memory pipe: the run's RolloutWriter writes lines into it, a RolloutReader
// reads them back out (sgetn), and consumed bytes are dropped, so memory stays at about one
// control step of records however long the run is. The reader treats "no bytes now" as the
// end of input for now and resumes on its next call, as it does when following a file.
class PipeBuffer final : public std::streambuf {
 protected:
  std::streamsize xsputn(const char* s, std::streamsize n) override {
    data_.append(s, static_cast<std::size_t>(n));
    return n;
  }
  int_type overflow(int_type c) override {
    if (!traits_type::eq_int_type(c, traits_type::eof()))
      data_.push_back(traits_type::to_char_type(c));
    return traits_type::not_eof(c);
  }
  std::streamsize xsgetn(char* s, std::streamsize n) override {
    const std::size_t k = std::min(static_cast<std::size_t>(n), data_.size() - read_);
    data_.copy(s, k, read_);
    read_ += k;
    if (read_ == data_.size()) {
      data_.clear();
      read_ = 0;
    } else if (read_ > (std::size_t{1} << 20)) {
      data_.erase(0, read_);
      read_ = 0;
    }
    return static_cast<std::streamsize>(k);
  }
  int_type underflow() override {
    return read_ < data_.size() ? traits_type::to_int_type(data_[read_]) : traits_type::eof();
  }

 private:
  std::string data_;
  std::size_t read_ = 0;
};

}  // namespace

RolloutCheck CheckFreshRollouts(const model::Model& m, const policy::TeamSpec& team,
                                const RunOptions& options, MonitorSuite& suite, RunResult* run) {
  if (options.writer != nullptr) {
    throw std::invalid_argument("CheckFreshRollouts: options.writer must be null");
  }
  // RunEpisodes' own checks, made here so that a throw from inside the run can only mean the
  // run itself failed.
  if (options.episodes < 1) throw std::invalid_argument("episodes must be >= 1");
  if (options.max_batch < 1) throw std::invalid_argument("max_batch must be >= 1");
  if (options.num_threads < 1) throw std::invalid_argument("threads must be >= 1");
  policy::ValidateTeamSpec(team);
  sim::RolloutHeader header = sim::MakeRolloutHeader(m);
  header.team = policy::ToRolloutTeam(team);
  header.seed = options.seed;
  const std::string source =
      "fresh:" + team.name + "@" + m.spec.name + "/seed" + std::to_string(options.seed);

  PipeBuffer pipe;
  std::ostream out(&pipe);
  std::istream in(&pipe);
  sim::RolloutWriter writer(out, header);
  sim::RolloutReader reader(in, source);
  suite.BeginRollout(reader.header(), source);
  sim::RolloutRecord record;
  auto drain = [&]() {
    while (reader.Next(&record)) suite.Observe(record);
  };
  RunOptions o = options;
  o.writer = &writer;
  o.progress = [&](double f) {
    drain();
    if (options.progress) options.progress(f);
  };
  // A run that stops half-way (the simulator's non-finite guard, a policy emitting a NaN
  // command) is a finding, not a crash of the check: keep what was checked and say why.
  std::string error;
  RunResult result;
  try {
    result = RunEpisodes(m, team, o);
    writer.Flush();
  } catch (const std::exception& e) {
    error = source + ": the run stopped: " + e.what();
  }
  try {
    drain();
  } catch (const sim::RolloutError& e) {
    if (error.empty()) error = e.what();
  }
  RolloutCheck check = suite.EndRollout(reader.EndOfInputWarnings());
  check.error = std::move(error);
  if (run) *run = std::move(result);
  return check;
}

}  // namespace analysis
