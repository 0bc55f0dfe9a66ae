// The command line keeps its promises (issue 6, section 3): each test here failed before its
// fix. Same seed, same numbers for any batch size; seeds that are not 64-bit unsigned integers
// are rejected; an unwritable --out fails before any episode; an interrupted rollout leaves no
// file; `-m I1 FILE` checks FILE; non-finite tolerances are rejected; a run's output files are
// written all or nothing; results and rollouts record their provenance and layout fallbacks.

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "analysis/trace/jsonl.h"
#include "tests/apps/run_tihdp.h"

extern char** environ;

namespace {

using ::testing::HasSubstr;
using ::testing::Not;
using tihdp_testing::Result;
using tihdp_testing::ReadJson;
using tihdp_testing::RunTihdp;

std::string TempDir(const std::string& name) { return tihdp_testing::FreshDir("promise_" + name); }

std::vector<std::string> Entries(const std::string& dir) {
  std::vector<std::string> names;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    names.push_back(e.path().filename().string());
  }
  std::sort(names.begin(), names.end());
  return names;
}

// Before: batch b was laid out from (seed, b) and the random team's streams from the env index,
// so COR changed with --batch (0.609 / 0.583 / 0.599 on 64 episodes).
TEST(PromisesCliTest, SameSeedSameNumbersForAnyBatchSize) {
  std::vector<nlohmann::json> rows;
  for (int batch : {8, 32, 64}) {
    const std::string dir = TempDir("batch" + std::to_string(batch));
    const Result r = RunTihdp("eval -n 64 --seed 7 -q -s eval_2L1M1H_3R -t greedy -t random -j 2 "
                              "--batch " + std::to_string(batch) + " -o " + dir);
    ASSERT_EQ(r.exit_code, 0) << r.output;
    rows.push_back(ReadJson(dir + "/results.json").at("rows"));
  }
  for (std::size_t k = 1; k < rows.size(); ++k) {
    ASSERT_EQ(rows[k].size(), rows[0].size());
    for (std::size_t i = 0; i < rows[0].size(); ++i) {
      EXPECT_EQ(rows[k][i].at("cor"), rows[0][i].at("cor")) << rows[0][i].at("team");
      EXPECT_EQ(rows[k][i].at("tocr"), rows[0][i].at("tocr")) << rows[0][i].at("team");
      EXPECT_EQ(rows[k][i].at("mean_return"), rows[0][i].at("mean_return"));
    }
  }
}

// Before: CLI11 wrapped -1 and saturated 2^64 and 2^65 to 18446744073709551615.
TEST(PromisesCliTest, SeedMustBeAnUnsigned64BitInteger) {
  const std::string dir = TempDir("seed");
  for (const char* bad : {"-1", "18446744073709551616", "36893488147419103232", "1e3", "0x10",
                          "+5", "seven"}) {
    for (const std::string& cmd : {"eval -n 1 -q -s train -t greedy -o " + dir + "/eval",
                                  "rollout -n 1 -q -o " + dir + "/r.jsonl",
                                  std::string("check -n 1 -q -t greedy --json ''")}) {
      const Result r = RunTihdp(cmd + " --seed " + bad);
      EXPECT_EQ(r.exit_code, 2) << cmd << " --seed " << bad << "\n" << r.output;
      EXPECT_THAT(r.output, HasSubstr("is not a seed: expected a decimal integer in [0, "
                                      "18446744073709551615]"))
          << cmd << " " << bad;
    }
  }
  const Result ok = RunTihdp("rollout -n 1 -q --seed 18446744073709551615 -o " + dir + "/max.jsonl");
  ASSERT_EQ(ok.exit_code, 0) << ok.output;
  EXPECT_EQ(analysis::trace::ReadRolloutFile(dir + "/max.jsonl").header.seed, 18446744073709551615ull);
  // Leading zeros are decimal too (CLI11 alone would read "010" as octal 8, "08" not at all).
  for (const auto& [text, value] : {std::pair{"010", 10ull}, std::pair{"08", 8ull}}) {
    const std::string file = dir + "/zeros" + text + ".jsonl";
    const Result z = RunTihdp("rollout -n 1 -q --seed " + std::string(text) + " -o " + file);
    ASSERT_EQ(z.exit_code, 0) << text << "\n" << z.output;
    EXPECT_EQ(analysis::trace::ReadRolloutFile(file).header.seed, value) << text;
  }
}

// Before: CLI11 converted counts with strtol(text, 0): "-n 010" ran 8 episodes, "-n 08" failed
// with CLI11's own message. Counts are decimal, and anything else names the option and range.
TEST(PromisesCliTest, CountsAreDecimalIntegersInTheirRange) {
  const std::string dir = TempDir("counts");
  const Result r = RunTihdp("eval -s train -t greedy -n 010 --batch 08 -q -o " + dir + "/e");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(ReadJson(dir + "/e/results.json")["meta"]["episodes"], 10);
  for (const char* bad : {"-n 1e2", "-n 0", "-n -3", "--batch 0x10", "-j 300", "-n ten"}) {
    const Result b = RunTihdp(std::string("eval -q -o ") + dir + "/b " + bad);
    EXPECT_EQ(b.exit_code, 2) << bad << "\n" << b.output;
    EXPECT_THAT(b.output, HasSubstr("is not a decimal integer in [")) << bad;
  }
}

// Before: every episode ran, then the report could not be written (exit 1).
TEST(PromisesCliTest, UnwritableOutputFailsBeforeAnyEpisode) {
  const Result r = RunTihdp("eval -n 64 -s train -t greedy -q -o /proc/1/xx");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_THAT(r.output, HasSubstr("--out: /proc/1/xx"));
  EXPECT_THAT(r.output, Not(HasSubstr("COR")));  // no table: nothing ran
  const Result ro = RunTihdp("rollout -n 1 -q -o /proc/1/xx/r.jsonl");
  EXPECT_EQ(ro.exit_code, 2) << ro.output;
  EXPECT_THAT(ro.output, HasSubstr("--out: /proc/1/xx"));
  // A directory that exists but takes no files (even for root).
  const Result existing = RunTihdp("rollout -n 1 -q -o /proc/1/r.jsonl");
  EXPECT_EQ(existing.exit_code, 2) << existing.output;
  EXPECT_THAT(existing.output, HasSubstr("--out: /proc/1/r.jsonl: cannot create a file there"));
}

/// Starts `tihdp rollout` of many episodes into `dir` and returns once it is writing (its
/// temporary exists and has grown), at most ~60 s. Signal dispositions the test process set to
/// SIG_IGN are inherited by the child, as from a shell's `nohup` or `&`.
pid_t SpawnLongRollout(const std::string& dir) {
  const std::string binary = tihdp_testing::TihdpBinary();
  std::vector<std::string> args = {binary, "rollout", "-n", "100000", "-q", "-o", dir + "/r.jsonl"};
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid = 0;
  if (posix_spawn(&pid, binary.c_str(), nullptr, nullptr, argv.data(), environ) != 0) return 0;
  bool writing = false;
  for (int k = 0; k < 6000 && !writing; ++k) {
    for (const std::string& name : Entries(dir)) {
      std::error_code ec;
      writing = writing || std::filesystem::file_size(dir + "/" + name, ec) > 100000;
    }
    if (!writing) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  if (!writing) {
    kill(pid, SIGKILL);
    waitpid(pid, nullptr, 0);
    return 0;
  }
  return pid;
}

/// Waits for `pid` to stop by itself; one that does not within ~30 s is killed (a safety net
/// for the test, not a timing assertion) and reported. Returns the wait status.
int WaitOrKill(pid_t pid, const std::string& what) {
  int status = 0;
  pid_t done = 0;
  for (int k = 0; k < 3000 && done == 0; ++k) {
    done = waitpid(pid, &status, WNOHANG);
    if (done == 0) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  if (done == 0) {
    kill(pid, SIGKILL);
    waitpid(pid, &status, 0);
    ADD_FAILURE() << "the rollout did not stop after " << what;
  }
  return status;
}

// Before: SIGINT killed the process and left NAME.jsonl.tmp (226 MB after 3 s). Now the first
// signal stops the run, the temporary is removed and the exit code is 128 + SIGINT.
TEST(PromisesCliTest, InterruptedRolloutLeavesNoFile) {
  for (int sig : {SIGINT, SIGTERM}) {
    const std::string dir = TempDir("sigint" + std::to_string(sig));
    const pid_t pid = SpawnLongRollout(dir);
    ASSERT_NE(pid, 0) << "the rollout never started writing";
    ASSERT_EQ(kill(pid, sig), 0);
    const int status = WaitOrKill(pid, "signal " + std::to_string(sig));
    ASSERT_TRUE(WIFEXITED(status)) << "killed by signal " << (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
    EXPECT_EQ(WEXITSTATUS(status), 128 + sig);
    EXPECT_EQ(Entries(dir), std::vector<std::string>{}) << "files left behind";
  }
}

// A signal the caller ignores stays ignored (`nohup tihdp ...` must survive a hangup); the
// ones it does not ignore still stop the run. Before: SIGHUP stopped it even under nohup.
TEST(PromisesCliTest, SignalsTheCallerIgnoresStayIgnored) {
  const std::string dir = TempDir("sighup");
  struct sigaction ignore {}, previous {};
  ignore.sa_handler = SIG_IGN;
  sigemptyset(&ignore.sa_mask);
  ASSERT_EQ(sigaction(SIGHUP, &ignore, &previous), 0);
  const pid_t pid = SpawnLongRollout(dir);
  sigaction(SIGHUP, &previous, nullptr);
  ASSERT_NE(pid, 0) << "the rollout never started writing";
  ASSERT_EQ(kill(pid, SIGHUP), 0);
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  int status = 0;
  EXPECT_EQ(waitpid(pid, &status, WNOHANG), 0) << "SIGHUP stopped a run that ignores it";
  kill(pid, SIGINT);
  status = WaitOrKill(pid, "SIGINT");
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 128 + SIGINT);
}

// Before: `-m I1 r.jsonl` took r.jsonl as a second monitor ("unknown monitor or tag"), and
// --simplex-tol nan was accepted.
TEST(PromisesCliTest, MonitorOptionTakesOneValueAndTolerancesMustBeFinite) {
  const std::string dir = TempDir("check");
  const std::string file = dir + "/r.jsonl";
  ASSERT_EQ(RunTihdp("rollout -n 1 -q -t prioritized -o " + file).exit_code, 0);
  Result r = RunTihdp("check -q -m I1 " + file + " --json ''");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("check " + file));
  EXPECT_THAT(r.output, HasSubstr("I1 simplex"));
  EXPECT_THAT(r.output, Not(HasSubstr("P1 ")));
  r = RunTihdp("check -q -m I1,P2 -m T1 " + file + " --json ''");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("P2 speed-limits"));
  EXPECT_THAT(r.output, HasSubstr("T1 delivery"));
  for (const char* bad : {"nan", "inf", "-1e-9", "0"}) {
    r = RunTihdp(std::string("check -q --json '' --simplex-tol ") + bad + " " + file);
    EXPECT_EQ(r.exit_code, 2) << bad << "\n" << r.output;
    EXPECT_THAT(r.output, HasSubstr("is not a tolerance")) << bad;
  }
  for (const char* bad : {"nan", "-inf", "-0.5"}) {
    r = RunTihdp(std::string("check -q --json '' --penetration-tol ") + bad + " " + file);
    EXPECT_EQ(r.exit_code, 2) << bad << "\n" << r.output;
  }
  EXPECT_EQ(RunTihdp("check -q --penetration-tol 0 --json '' " + file).exit_code != 2, true);
}

// The whole team spec is in the header: a --no-com run is told apart from a normal one.
TEST(PromisesCliTest, NoComRolloutIsToldApartByItsHeader) {
  const std::string dir = TempDir("nocom");
  ASSERT_EQ(RunTihdp("rollout -n 1 -q -t prioritized -o " + dir + "/com.jsonl").exit_code, 0);
  ASSERT_EQ(RunTihdp("rollout -n 1 -q -t prioritized --no-com --k-phi 0.2 -o " + dir +
                     "/nocom.jsonl").exit_code, 0);
  const analysis::trace::RolloutHeader com = analysis::trace::ReadRolloutFile(dir + "/com.jsonl").header;
  const analysis::trace::RolloutHeader nocom = analysis::trace::ReadRolloutFile(dir + "/nocom.jsonl").header;
  ASSERT_TRUE(com.team_priority.layer && nocom.team_priority.layer);
  EXPECT_EQ(com.team.priority.communication, true);
  EXPECT_EQ(nocom.team.priority.communication, false);
  EXPECT_EQ(com.team.priority.k_phi, 0.1);
  EXPECT_EQ(nocom.team.priority.k_phi, 0.2);
  EXPECT_EQ(com.team.priority.variant, policy::PriorityVariant::kProjected);
  const Result bad = RunTihdp("rollout -n 1 -q -t prioritized --k-phi 1 -o " + dir + "/x.jsonl");
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_THAT(bad.output, HasSubstr("k_phi = 1: must lie in (0, 1)"));
}

// Before: a name the JSON writer cannot encode (invalid UTF-8) failed after the whole run, and
// report.html and report.md were already written, results.json not.
TEST(PromisesCliTest, EvalWritesItsFilesAllOrNothing) {
  const std::string dir = TempDir("allornothing");
  const std::string yaml = dir + "/bad_name.yaml";
  // A scenario whose name is not UTF-8: rejected up front (a validated name) or failing in the
  // JSON writer; in both cases no report file may appear.
  // The raw byte 0xFF (not the YAML escape "\\xFF", which is the valid U+00FF).
  std::ofstream(yaml) << "version: 1\nname: bad\xFFname\nrobots: {count: 3}\n"
                         "objects: {light: 2, medium: 1, heavy: 1}\ntask: {episode_steps: 5}\n";
  const std::string out = dir + "/out";
  const Result r = RunTihdp("eval -n 2 -q -t greedy -s " + yaml + " -o " + out);
  EXPECT_NE(r.exit_code, 0) << r.output;
  for (const char* f : {"report.html", "report.md", "results.json"}) {
    EXPECT_FALSE(std::filesystem::exists(out + "/" + f)) << f << "\n" << r.output;
  }
  if (std::filesystem::exists(out)) {
    EXPECT_EQ(Entries(out), std::vector<std::string>{});
  }
}

// Provenance and layout fallbacks in results.json, the Markdown report, the terminal, and the
// rollout header.
TEST(PromisesCliTest, ResultsRecordCommitCpuBuildTypeAndFallbacks) {
  const std::string dir = TempDir("provenance");
  const Result r = RunTihdp("eval -n 2 -q -s train -t greedy -o " + dir);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("layout fallbacks: 0 of 2 episodes"));
  const nlohmann::json j = ReadJson(dir + "/results.json");
  for (const char* key : {"commit", "cpu", "build_type", "tool"}) {
    ASSERT_TRUE(j.at("meta").contains(key)) << key;
    EXPECT_FALSE(j.at("meta").at(key).get<std::string>().empty()) << key;
  }
  EXPECT_EQ(j.at("rows").at(0).at("layout_fallbacks"), 0);
  std::ifstream md(dir + "/report.md");
  std::stringstream text;
  text << md.rdbuf();
  EXPECT_THAT(text.str(), HasSubstr("commit " + j.at("meta").at("commit").get<std::string>()));
  EXPECT_THAT(text.str(), HasSubstr("CPU " + j.at("meta").at("cpu").get<std::string>()));

  const Result ro = RunTihdp("rollout -n 1 -q -o " + dir + "/r.jsonl");
  ASSERT_EQ(ro.exit_code, 0) << ro.output;
  EXPECT_THAT(ro.output, HasSubstr("layout fallbacks 0"));
  const analysis::trace::RolloutHeader h = analysis::trace::ReadRolloutFile(dir + "/r.jsonl").header;
  EXPECT_EQ(h.producer.commit, j.at("meta").at("commit").get<std::string>());
  EXPECT_EQ(h.producer.cpu, j.at("meta").at("cpu").get<std::string>());
  EXPECT_FALSE(h.producer.build_type.empty());
}

}  // namespace
