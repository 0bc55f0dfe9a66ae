// End-to-end tests of `tihdp train`: bad input is refused before any training (exit 2, the
// flag, file or field named), and a tiny run writes its folder and resumes from its checkpoint.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "model/builtin_scenarios.h"
#include "model/spec_yaml.h"
#include "policy/learned/run_folder.h"
#include "policy/learned/policy_file.h"
#include "policy/learned/train_config.h"
#include "policy/learned/trainer.h"
#include "tests/apps/run_tihdp.h"

namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::Not;
using tihdp_testing::Result;
using tihdp_testing::RunTihdp;

std::string TempDir(const std::string& name) { return tihdp_testing::FreshDir("train_" + name); }

std::string Read(const std::string& path) {
  std::ifstream in(path);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::vector<std::string> Lines(const std::string& path) {
  std::vector<std::string> lines;
  std::ifstream in(path);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

std::vector<std::string> Fields(const std::string& line) {
  std::vector<std::string> f;
  std::istringstream in(line);
  for (std::string x; std::getline(in, x, ',');) f.push_back(x);
  return f;
}

/// The iteration column (the first) of log.csv's rows.
std::vector<int> LoggedIterations(const std::string& log) {
  std::vector<int> its;
  const std::vector<std::string> lines = Lines(log);
  for (std::size_t i = 1; i < lines.size(); ++i) its.push_back(std::stoi(lines[i]));
  return its;
}

/// A scenario with 1 robot and 1 light object and short episodes, and a config with small
/// networks and 20-step episodes: with --envs 4 an iteration (one episode) is 80 env-steps.
struct TinySetup {
  std::string dir, scenario, config;
};
TinySetup MakeTiny(const std::string& name) {
  TinySetup t;
  t.dir = TempDir(name);
  t.scenario = t.dir + "/tiny.yaml";
  std::ofstream(t.scenario) << "version: 1\nname: tiny_1L_1R\nrobots: {count: 1}\n"
                               "objects: {light: 1}\ntask: {episode_steps: 20}\n";
  policy::TrainConfig c;
  c.actor_hidden = {32, 32};
  c.lstm_size = 16;
  c.critic_hidden = {32};
  c.epochs = 2;
  c.minibatches = 2;  // <= --envs 4
  t.config = t.dir + "/tiny.json";
  std::ofstream(t.config) << policy::TrainConfigToJson(c);
  return t;
}

std::string TinyRun(const TinySetup& t, const std::string& out, long long env_steps) {
  return "train -q --scenario " + t.scenario + " --config " + t.config + " --envs 4 --out " + out +
         " --env-steps " + std::to_string(env_steps);
}

TEST(TrainCliTest, HelpDocumentsEveryOptionWithItsDefault) {
  const Result r = RunTihdp("train --help");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const policy::TrainConfig d;
  const std::vector<std::string> texts = {"--method",
                                          "tihdp, tihdp-nocom, local, global",
                                          "--scenario TEXT=train",
                                          "--out",
                                          "--resume",
                                          "--config",
                                          "--env-steps",
                                          "=" + std::to_string(d.total_env_steps),
                                          "--envs",
                                          "=" + std::to_string(d.num_envs),
                                          "--seed",
                                          "--threads",
                                          "--torch-threads",
                                          "--init-lower",
                                          "--imitate",
                                          "--quiet",
                                          "epochs " + std::to_string(d.epochs),
                                          "checkpoint_every " + std::to_string(d.checkpoint_every)};
  for (const std::string& text : texts) {
    EXPECT_THAT(r.output, HasSubstr(text));
  }
  EXPECT_EQ(RunTihdp("train").exit_code, 2);  // --out is required.
}

TEST(TrainCliTest, UnknownMethodIsBadInput) {
  const std::string out = TempDir("method") + "/run";
  const Result r = RunTihdp("train --method tihdp2 --out " + out);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.output, HasSubstr("--method 'tihdp2'"));
  EXPECT_FALSE(fs::exists(out));  // Nothing created before the input is checked.
}

TEST(TrainCliTest, BadEnvsIsBadInput) {
  const std::string out = TempDir("envs") + "/run";
  for (const char* envs : {"0", "1e2"}) {
    const Result r = RunTihdp("train --envs " + std::string(envs) + " --out " + out);
    EXPECT_EQ(r.exit_code, 2) << envs;
    EXPECT_THAT(r.output, HasSubstr("--envs")) << envs;
    EXPECT_THAT(r.output, HasSubstr(envs)) << envs;
  }
  EXPECT_EQ(RunTihdp("train --env-steps 0 --out " + out).exit_code, 2);
  EXPECT_FALSE(fs::exists(out));
}

TEST(TrainCliTest, RefusesAnOutFolderThatIsNotEmpty) {
  const std::string out = TempDir("nonempty");
  std::ofstream(out + "/notes.txt") << "mine\n";
  const Result r = RunTihdp("train --out " + out);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.output, HasSubstr("--out " + out + ": exists and is not empty"));
  EXPECT_THAT(r.output, Not(HasSubstr("--resume")));  // not a run: nothing to resume
  EXPECT_EQ(Read(out + "/notes.txt"), "mine\n");
  EXPECT_FALSE(fs::exists(out + "/train_config.json"));
}

TEST(TrainCliTest, UnknownKeyInTheConfigFileNamesTheFileAndTheKey) {
  const std::string dir = TempDir("config");
  const std::string config = dir + "/cfg.json";
  std::ofstream(config) << "{\"num_envs\": 4, \"learning_rate_typo\": 0.001}\n";
  const Result r = RunTihdp("train --config " + config + " --out " + dir + "/run");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.output, HasSubstr(config));
  EXPECT_THAT(r.output, HasSubstr("learning_rate_typo"));
  EXPECT_FALSE(fs::exists(dir + "/run"));

  const Result missing = RunTihdp("train --config " + dir + "/none.json --out " + dir + "/run");
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_THAT(missing.output, HasSubstr(dir + "/none.json"));
}

TEST(TrainCliTest, ResumeNeedsARunFolderWithACheckpoint) {
  const std::string dir = TempDir("nockpt");
  Result r = RunTihdp("train --resume --out " + dir + "/missing");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.output, HasSubstr(dir + "/missing"));

  r = RunTihdp("train --resume --out " + dir);  // Empty folder: no train_config.json.
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.output, HasSubstr("train_config.json"));

  std::ofstream(dir + "/train_config.json") << policy::TrainConfigToJson(policy::TrainConfig{});
  r = RunTihdp("train --resume --out " + dir);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.output, HasSubstr(dir + "/checkpoint.pt does not exist"));
  EXPECT_THAT(r.output, HasSubstr("nothing to resume (remove " + dir + " and start it again"));
  // A new run in it says the same (it said "continue the run in it with --resume").
  r = RunTihdp("train --out " + dir);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.output, HasSubstr("stopped before its first checkpoint, so there is nothing to "
                                  "resume (remove " + dir + " and start it again"));
}

// A resumed run rebuilds its COR estimate and best policy from log.csv: a damaged history is
// refused naming the file and line (truncated rows vanished, a garbage row was dropped, a
// missing log restarted at the checkpoint's iteration), as are a budget below the steps done
// (it printed "48000 of 3200 env-steps done") and an unreadable checkpoint, called one.
TEST(TrainCliTest, ResumeRefusesADamagedLogABudgetBelowTheStepsDoneAndNamesTheCheckpoint) {
  const TinySetup t = MakeTiny("resume_damaged");
  const std::string run = t.dir + "/run";
  const Result first = RunTihdp(TinyRun(t, run, 160));  // 2 iterations of 80 env-steps.
  ASSERT_EQ(first.exit_code, 0) << first.output;
  const std::vector<std::string> lines = Lines(run + "/log.csv");
  ASSERT_EQ(lines.size(), 3u);
  const auto copy = [&](const std::string& name) {
    const std::string dir = t.dir + "/" + name;
    fs::copy(run, dir, fs::copy_options::recursive);
    return dir;
  };
  const auto write_log = [](const std::string& dir, const std::string& text) {
    std::ofstream(dir + "/log.csv", std::ios::trunc) << text;
  };
  const struct {
    std::string name, log, message;  // log "-": removed
  } cases[] = {
      {"truncated", lines[0] + "\n" + lines[1].substr(0, 10) + "\n" + lines[2] + "\n",
       "/log.csv:2: row of "},
      {"garbage", lines[0] + "\n" + lines[1] + "\n#garbage\n" + lines[2] + "\n",
       "/log.csv:3: row of 1 field(s)"},
      {"short", lines[0] + "\n" + lines[1] + "\n", "/log.csv:3: the log ends after iteration 1"},
      {"missing", "-", "/log.csv: missing, but the checkpoint is at iteration 2"},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.name);
    const std::string dir = copy(c.name);
    if (c.log == "-") {
      fs::remove(dir + "/log.csv");
    } else {
      write_log(dir, c.log);
    }
    const Result r = RunTihdp("train -q --resume --out " + dir + " --env-steps 240");
    EXPECT_EQ(r.exit_code, 2) << r.output;
    EXPECT_THAT(r.output, HasSubstr("--resume: " + dir + c.message));
    EXPECT_THAT(r.output, Not(HasSubstr("resuming")));
    if (c.log != "-") {
      EXPECT_EQ(Read(dir + "/log.csv"), c.log);  // left as it was
    }
  }

  const std::string below = copy("below");
  Result r = RunTihdp("train -q --resume --out " + below + " --env-steps 80");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_THAT(r.output, HasSubstr("--resume: a budget of 80 env-steps cannot be met: the run has done 160 env-steps already"));
  EXPECT_EQ(policy::TrainConfigFromJson(Read(below + "/train_config.json"), "t").total_env_steps,
            160);  // the budget is not rewritten

  const std::string junk = copy("junk_checkpoint");
  std::ofstream(junk + "/checkpoint.pt", std::ios::trunc) << "not a torch archive";
  r = RunTihdp("train -q --resume --out " + junk);
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_THAT(r.output, HasSubstr("--resume: checkpoint '" + junk + "/checkpoint.pt': "));
  EXPECT_THAT(r.output, Not(HasSubstr("policy file")));
}

TEST(TrainCliTest, ResumeRefusesFlagsThatChangeTheRun) {
  // Checked against train_config.json before the checkpoint is read.
  const std::string dir = TempDir("mismatch");
  std::ofstream(dir + "/train_config.json") << policy::TrainConfigToJson(policy::TrainConfig{});
  std::ofstream(dir + "/scenario.yaml") << model::SaveSpecToString(model::LoadScenario("train"));
  std::ofstream(dir + "/checkpoint.pt") << "";
  Result r = RunTihdp("train --resume --method local --out " + dir);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.output, HasSubstr("--method local does not match the run's method tihdp"));
  r = RunTihdp("train --resume --envs 8 --out " + dir);
  EXPECT_EQ(r.exit_code, 2);
  ASSERT_NE(policy::TrainConfig{}.num_envs, 8);
  EXPECT_THAT(r.output, HasSubstr("--envs 8 does not match the run's num_envs " +
                                  std::to_string(policy::TrainConfig{}.num_envs)));
  r = RunTihdp("train --resume --config " + dir + "/train_config.json --out " + dir);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.output, HasSubstr("--config cannot be combined with --resume"));
}

// Needs the real trainer (policy/learned/trainer.cpp).
TEST(TrainCliTest, TinyRunWritesLogConfigScenarioCheckpointAndPolicy) {
  const TinySetup t = MakeTiny("tiny");
  const std::string out = t.dir + "/run";
  const Result r = RunTihdp(TinyRun(t, out, 240));  // 3 iterations of 80 env-steps.
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::vector<std::string> lines = Lines(out + "/log.csv");
  ASSERT_EQ(lines.size(), 4u) << Read(out + "/log.csv");
  EXPECT_EQ(lines[0], policy::IterationLogCsvHeader());
  EXPECT_EQ(LoggedIterations(out + "/log.csv"), (std::vector<int>{1, 2, 3}));
  for (const char* f : {"train_config.json", "scenario.yaml", "checkpoint.pt", "policy.pt"}) {
    EXPECT_TRUE(fs::exists(out + "/" + f)) << f;
  }
  // The saved config is the file's plus the flags; the saved scenario is the one trained on.
  const policy::TrainConfig saved =
      policy::TrainConfigFromJson(Read(out + "/train_config.json"), "train_config.json");
  EXPECT_EQ(saved.num_envs, 4);
  EXPECT_EQ(saved.epochs, 2);
  EXPECT_EQ(saved.total_env_steps, 240);
  EXPECT_THAT(Read(out + "/scenario.yaml"), HasSubstr("tiny_1L_1R"));
  EXPECT_THAT(r.output, HasSubstr("run: " + out));
  EXPECT_THAT(r.output, HasSubstr("final COR estimate: "));
  EXPECT_THAT(r.output, HasSubstr("tihdp eval -t greedy,prioritized --policy " + out + "/policy.pt"));
  // No leftover temporaries.
  for (const auto& e : fs::directory_iterator(out)) {
    EXPECT_THAT(e.path().filename().string(), Not(HasSubstr(".tmp"))) << e.path();
  }
}

// `train --shield` reaches the saved config (TrainConfig::shield), which a resume checks and
// the trainer reads; without it the run is unshielded.
TEST(TrainCliTest, ShieldFlagReachesTheSavedConfig) {
  const TinySetup t = MakeTiny("tiny_shield");
  const std::string out = t.dir + "/run";
  const Result r = RunTihdp(TinyRun(t, out, 80) + " --shield");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(policy::TrainConfigFromJson(Read(out + "/train_config.json"), "train_config.json").shield);
  const std::string plain = t.dir + "/plain";
  ASSERT_EQ(RunTihdp(TinyRun(t, plain, 80)).exit_code, 0);
  EXPECT_FALSE(policy::TrainConfigFromJson(Read(plain + "/train_config.json"), "train_config.json").shield);
}

// A config file may set shield_penalty and leave shield to the --shield flag: the flags
// complete the file before the whole is validated (it was once refused as "shield_penalty
// without shield"). Without the flag the same file is still refused, naming the field.
TEST(TrainCliTest, ShieldPenaltyInTheConfigFileWithTheShieldFlag) {
  const TinySetup t = MakeTiny("penalty");
  policy::TrainConfig c = policy::TrainConfigFromJson(Read(t.config), t.config);
  c.shield_penalty = 0.1;
  const std::string config = t.dir + "/penalty.json";
  std::ofstream(config) << policy::TrainConfigToJson(c);
  const std::string run = "train -q --scenario " + t.scenario + " --config " + config +
                          " --envs 4 --env-steps 80 --out ";
  const Result r = RunTihdp(run + t.dir + "/run --shield");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const policy::TrainConfig saved =
      policy::TrainConfigFromJson(Read(t.dir + "/run/train_config.json"), "train_config.json");
  EXPECT_TRUE(saved.shield);
  EXPECT_DOUBLE_EQ(saved.shield_penalty, 0.1);

  const Result plain = RunTihdp(run + t.dir + "/plain");
  EXPECT_EQ(plain.exit_code, 2) << plain.output;
  EXPECT_THAT(plain.output, HasSubstr(config));
  EXPECT_THAT(plain.output, HasSubstr("shield_penalty = 0.1"));
  EXPECT_FALSE(fs::exists(t.dir + "/plain"));
}

// best_policy.pt is the policy that ran the best iteration's episodes: policy.pt before that
// iteration's update (it once was the policy after it).
TEST(TrainCliTest, BestPolicyIsThePolicyThatRanTheBestIteration) {
  const TinySetup t = MakeTiny("best");
  const std::string out = t.dir + "/run";
  const Result r = RunTihdp(TinyRun(t, out, 240));  // 3 iterations of 80 env-steps.
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::vector<std::string> lines = Lines(out + "/log.csv");
  ASSERT_EQ(lines.size(), 4u);
  policy::CorEstimate estimate;
  policy::BestCor best;
  best.min_episodes = 4;  // --envs 4
  ASSERT_TRUE(policy::ReplayLog(lines[0], {lines.begin() + 1, lines.end()}, &estimate, &best));
  ASSERT_GE(best.iteration, 1);
  EXPECT_EQ(policy::ReadPolicyInfo(out + "/best_policy.pt").iteration, best.iteration - 1);
  EXPECT_EQ(policy::ReadPolicyInfo(out + "/policy.pt").iteration, 3);
}

// Settings without a bound or beyond the machine's memory are refused before anything is
// allocated or written: 10^9 epochs grew to 24 GB (a permutation per epoch) and ignored SIGTERM,
// and 65536 environments died on one 10 GB allocation with a libtorch stack trace.
TEST(TrainCliTest, SettingsBeyondTheirBoundsOrTheMemoryAreBadInput) {
  const TinySetup t = MakeTiny("bounds");
  const std::string out = t.dir + "/run";
  const std::string epochs = t.dir + "/epochs.json";
  std::ofstream(epochs) << "{\"epochs\": 1000000000}";
  const std::string twice = t.dir + "/twice.json";
  std::ofstream(twice) << "{\"epochs\": 2, \"obs\": {\"k_objects\": 3, \"k_objects\": 4}}";
  // 16 robots, 4000-step episodes: far beyond any machine at 65536 environments.
  const std::string big = t.dir + "/big.yaml";
  std::ofstream(big) << "version: 1\nname: big_16R\nrobots: {count: 16}\n"
                        "objects: {light: 8}\ntask: {episode_steps: 4000}\n";
  const struct {
    std::string command, message;
  } cases[] = {
      {"train -q --config " + epochs + " --out " + out,
       "epochs = 1000000000: must be in [1, 1000]"},
      {"train -q --config " + twice + " --out " + out,
       twice + ": duplicate key \"obs.k_objects\""},
      {"train -q --scenario " + big + " --envs 65536 --out " + out,
       "num_envs = 65536: training would need about "},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.command);
    const Result r = RunTihdp(c.command);
    EXPECT_EQ(r.exit_code, 2) << r.output;
    EXPECT_THAT(r.output, HasSubstr(c.message));
    EXPECT_THAT(r.output, Not(HasSubstr("Exception raised from")));
    EXPECT_FALSE(fs::exists(out));
  }
}

// Flags that say how a run starts (imitation, a start file, a warm start) and cannot work are
// bad input naming the flag, the field or the file, and leave no run folder behind.
TEST(TrainCliTest, StartFlagsThatCannotWorkAreBadInput) {
  const TinySetup t = MakeTiny("start_bad");
  const std::string out = t.dir + "/run";
  const std::string missing = t.dir + "/missing.pt";
  const struct {
    std::string command, message;
  } cases[] = {
      {TinyRun(t, out, 80) + " --method local --imitate 2", "imitation_iterations = 2 with method local"},
      {TinyRun(t, out, 80) + " --imitate -1", "--imitate"},
      {TinyRun(t, out, 80) + " --init-lower ''", "--init-lower: empty file name"},
      {TinyRun(t, out, 80) + " --init-from ''", "--init-from: empty file name"},
      {TinyRun(t, out, 80) + " --init-from " + missing, "init_from '" + missing + "'"},
      {"train --resume --imitate 3 --out " + t.dir, "--imitate cannot be combined with --resume"},
      {"train --resume --init-from a.pt --out " + t.dir,
       "--init-from cannot be combined with --resume"},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.command);
    const Result r = RunTihdp(c.command);
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_THAT(r.output, HasSubstr(c.message));
    EXPECT_FALSE(fs::exists(out));
  }
}

// Imitation rows are marked, agree with the scripted targets, and never count for the COR
// estimate or best_policy.pt: their episodes were allocated by the scripted team.
TEST(TrainCliTest, ImitationIterationsAreLoggedAndKeptOutOfTheBestPolicy) {
  const TinySetup t = MakeTiny("imitate");
  const std::string out = t.dir + "/run";
  const std::string cmd = "train --scenario " + t.scenario + " --config " + t.config +
                          " --envs 4 --out " + out + " --env-steps 240 --imitate 2";
  const Result r = RunTihdp(cmd);  // 3 iterations, the first 2 imitating.
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("iteration 1: 80/240 env-steps"));
  EXPECT_THAT(r.output, HasSubstr("imitating the prioritized allocation (COR "));
  EXPECT_THAT(r.output, HasSubstr("target agreement 1.000"));
  const std::vector<std::string> lines = Lines(out + "/log.csv");
  ASSERT_EQ(lines.size(), 4u);
  const std::vector<std::string> columns = Fields(lines[0]);
  const auto column = [&](const std::string& name) {
    return std::find(columns.begin(), columns.end(), name) - columns.begin();
  };
  const std::size_t imitation = column("imitation"), agreement = column("teacher_agreement");
  ASSERT_LT(imitation, columns.size());
  ASSERT_LT(agreement, columns.size());
  for (int row = 1; row <= 3; ++row) {
    const std::vector<std::string> f = Fields(lines[row]);
    ASSERT_EQ(f.size(), columns.size());
    EXPECT_EQ(f[imitation], row <= 2 ? "1" : "0") << lines[row];
    EXPECT_EQ(f[agreement], row <= 2 ? "1" : "0") << lines[row];
  }
  EXPECT_EQ(policy::TrainConfigFromJson(Read(out + "/train_config.json"), "c").imitation_iterations,
            2);
  // Only iteration 3 has a COR of the learned policy: the best policy is the one that ran it.
  EXPECT_EQ(policy::ReadPolicyInfo(out + "/best_policy.pt").iteration, 2);
  EXPECT_THAT(r.output, HasSubstr("final COR estimate: "));
  EXPECT_THAT(r.output, HasSubstr("(4 episodes ended in the last"));
  policy::CorEstimate estimate;
  policy::BestCor best;
  best.min_episodes = 4;
  ASSERT_TRUE(policy::ReplayLog(lines[0], {lines.begin() + 1, lines.end()}, &estimate, &best));
  EXPECT_EQ(best.iteration, 3);
  EXPECT_EQ(estimate.episodes(), 4);
}

// Needs the real trainer (policy/learned/trainer.cpp).
TEST(TrainCliTest, ResumeContinuesFromTheCheckpointsIteration) {
  const TinySetup t = MakeTiny("resume");
  const std::string out = t.dir + "/run";
  Result r = RunTihdp(TinyRun(t, out, 160));  // 2 iterations.
  ASSERT_EQ(r.exit_code, 0) << r.output;
  // A row written after the last checkpoint by a run killed before its next checkpoint: the
  // resumed run redoes iteration 3 and must not log it twice.
  std::vector<std::string> lines = Lines(out + "/log.csv");
  ASSERT_EQ(lines.size(), 3u);
  std::ofstream(out + "/log.csv", std::ios::app)
      << "3" << lines.back().substr(lines.back().find(',')) << "\n";

  r = RunTihdp("train -q --resume --out " + out + " --env-steps 320");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("dropped 1 row"));
  EXPECT_THAT(r.output, HasSubstr("resuming " + out + " at iteration 2"));
  EXPECT_EQ(LoggedIterations(out + "/log.csv"), (std::vector<int>{1, 2, 3, 4}));
  EXPECT_EQ(Lines(out + "/log.csv")[0], policy::IterationLogCsvHeader());
  EXPECT_EQ(policy::TrainConfigFromJson(Read(out + "/train_config.json"), "t").total_env_steps,
            320);

  r = RunTihdp("train --resume --out " + out);  // The new budget is the run's now.
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("is finished: 320 of 320 env-steps"));
  EXPECT_EQ(LoggedIterations(out + "/log.csv").size(), 4u);

  r = RunTihdp("train --resume --out " + out + " --scenario train");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.output,
              HasSubstr("scenario 'train' does not match the run's scenario 'tiny_1L_1R'"));
  r = RunTihdp("train --resume --out " + out + " --method global");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.output, HasSubstr("--method global does not match the run's method tihdp"));
}

}  // namespace
