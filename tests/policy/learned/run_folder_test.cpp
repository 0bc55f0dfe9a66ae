// A training run's folder and resuming it (policy/learned/run_folder.h): the log, the COR
// estimate and best policy rebuilt from it, and the folder's checks, without a trainer.

#include "policy/learned/run_folder.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <stdexcept>

#include "model/spec_yaml.h"
#include "tests/common/model_fixtures.h"

#include <unistd.h>

namespace policy {
namespace {

using ::testing::ElementsAre;
using ::testing::HasSubstr;

std::string FreshDir(const std::string& name) {
  const std::string d = ::testing::TempDir() + "/tihdp_" + name + "_" + std::to_string(::getpid());
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}

constexpr const char* kHeader = "iteration,env_steps,episodes,cor";

std::string Read(const std::string& path) { return ReadTextFile(path); }

void Write(const std::string& path, const std::string& text) { std::ofstream(path) << text; }

TEST(TrimLogTest, KeepsTheRowsUpToTheCheckpointAndDropsTheRest) {
  const std::string dir = FreshDir("train_run_truncate");
  const std::string log = dir + "/log.csv";
  // Rows 1-3 covered by the checkpoint, then 4 and 5 written after it, then a cut-off line.
  Write(log, std::string(kHeader) + "\n1,10,0,0\n2,20,1,0.5\n3,30,2,1\n4,40,0,1\n5,50,1,0\n6,6");
  const std::string before = Read(log);
  const LogTruncation t = TrimLog(log, kHeader, 3);
  EXPECT_THAT(t.rows, ElementsAre("1,10,0,0", "2,20,1,0.5", "3,30,2,1"));
  EXPECT_EQ(t.dropped, 3);
  EXPECT_FALSE(t.created);
  EXPECT_TRUE(t.rewrite);
  EXPECT_EQ(t.text, std::string(kHeader) + "\n1,10,0,0\n2,20,1,0.5\n3,30,2,1\n");
  EXPECT_EQ(Read(log), before);  // the caller writes
}

// The rows the checkpoint covers rebuild the COR estimate and the best policy: a damaged one
// is refused naming the file and line, and nothing is rewritten (truncated rows vanished, a
// garbage row was dropped, a missing log restarted silently).
TEST(TrimLogTest, RefusesADamagedHistoryNamingTheFileAndLine) {
  const std::string dir = FreshDir("train_run_damaged");
  const std::string log = dir + "/log.csv";
  const std::string h = std::string(kHeader) + "\n";
  const struct {
    std::string text, message;
  } cases[] = {
      {h + "1,10,0,0\n2,20\n3,30,2,1\n",
       ":3: row of 2 field(s), the header has 4 (cut short or garbled); the checkpoint is at "
       "iteration 3 and needs rows 1..3 intact"},
      {h + "1,10,0,0\nx,1,1,1\n2,20,1,0.5\n3,30,2,1\n", ":3: iteration 'x' is not an integer"},
      {h + "1,10,0,0\n2,20,1,0.5\n2,20,1,0.5\n3,30,2,1\n",
       ":4: iteration 2 where iteration 3 belongs (a row missing or repeated)"},
      {h + "1,10,0,0\n3,30,2,1\n", ":3: iteration 3 where iteration 2 belongs"},
      {h + "1,10,0,0\n2,20,one,0.5\n3,30,2,1\n", ":3: episodes 'one' is not an integer"},
      {h + "1,10,0,0\n2,20,1,nan\n3,30,2,1\n", ":3: cor 'nan' is not a finite number"},
      {h + "1,10,0,0\n2,20,1,0.5\n", ":4: the log ends after iteration 2"},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.text);
    Write(log, c.text);
    try {
      TrimLog(log, kHeader, 3);
      ADD_FAILURE() << "accepted";
    } catch (const RunFolderError& e) {
      EXPECT_THAT(e.what(), HasSubstr(log + c.message));
    }
    EXPECT_EQ(Read(log), c.text);  // not rewritten
  }
  std::filesystem::remove(log);
  try {
    TrimLog(log, kHeader, 3);
    ADD_FAILURE() << "a missing log was accepted";
  } catch (const RunFolderError& e) {
    EXPECT_THAT(e.what(), HasSubstr(log + ": missing, but the checkpoint is at iteration 3"));
  }
  EXPECT_FALSE(std::filesystem::exists(log));
}

TEST(TrimLogTest, LeavesAnAgreeingLogAsItIsAndGivesAMissingOneItsHeader) {
  const std::string dir = FreshDir("train_run_same");
  const std::string log = dir + "/log.csv";
  const std::string text = std::string(kHeader) + "\n1,10,0,0\n2,20,1,0.5\n";
  Write(log, text);
  const auto before = std::filesystem::last_write_time(log);
  const LogTruncation t = TrimLog(log, kHeader, 2);
  EXPECT_EQ(t.dropped, 0);
  EXPECT_EQ(t.rows.size(), 2u);
  EXPECT_FALSE(t.rewrite);
  EXPECT_EQ(t.text, text);
  EXPECT_EQ(Read(log), text);
  EXPECT_EQ(std::filesystem::last_write_time(log), before);

  const std::string missing = dir + "/new.csv";
  const LogTruncation c = TrimLog(missing, kHeader, 0);
  EXPECT_TRUE(c.created);
  EXPECT_TRUE(c.rewrite);
  EXPECT_TRUE(c.rows.empty());
  EXPECT_EQ(c.text, std::string(kHeader) + "\n");
  EXPECT_FALSE(std::filesystem::exists(missing));
}

TEST(TrimLogTest, RejectsALogOfAnotherHeader) {
  const std::string dir = FreshDir("train_run_header");
  const std::string log = dir + "/log.csv";
  Write(log, "iteration,something_else\n1,2\n");
  try {
    TrimLog(log, kHeader, 1);
    FAIL() << "no exception";
  } catch (const RunFolderError& e) {
    EXPECT_THAT(e.what(), HasSubstr(log));
    EXPECT_THAT(e.what(), HasSubstr("header"));
  }
  EXPECT_EQ(Read(log), "iteration,something_else\n1,2\n");  // Not rewritten.
}

TEST(CorEstimateTest, WeighsIterationsByTheirEpisodesOverTheWindow) {
  CorEstimate e(3);
  EXPECT_TRUE(std::isnan(e.value()));
  e.Add(0, 0.9);  // No episode ended: the COR repeated from before carries no weight.
  EXPECT_EQ(e.episodes(), 0);
  EXPECT_TRUE(std::isnan(e.value()));
  e.Add(1, 1.0);
  e.Add(3, 0.0);
  EXPECT_EQ(e.episodes(), 4);
  EXPECT_DOUBLE_EQ(e.value(), 0.25);
  e.Add(4, 0.5);  // The window (3) drops the first iteration: (1 + 0 + 2) / 8.
  EXPECT_EQ(e.episodes(), 8);
  EXPECT_DOUBLE_EQ(e.value(), 3.0 / 8);
  e.Add(0, 0.0);  // Drops the 1-episode iteration: (0 + 2) / 7.
  EXPECT_EQ(e.episodes(), 7);
  EXPECT_DOUBLE_EQ(e.value(), 2.0 / 7);
}

TEST(BestCorTest, NeedsEnoughEpisodesAndAStrictImprovement) {
  BestCor best;
  best.min_episodes = 4;
  CorEstimate e(10);
  e.Add(2, 1.0);
  EXPECT_FALSE(best.Offer(e, 1));  // 2 < 4 episodes: a lucky start is not a best policy.
  e.Add(2, 0.5);
  EXPECT_TRUE(best.Offer(e, 2));
  EXPECT_DOUBLE_EQ(best.cor, 0.75);
  EXPECT_EQ(best.iteration, 2);
  e.Add(0, 0.0);
  EXPECT_FALSE(best.Offer(e, 3));  // Equal is not better.
  e.Add(4, 0.25);
  EXPECT_FALSE(best.Offer(e, 4));
  e.Add(12, 1.0);  // (2 + 1 + 1 + 12) / 20 = 0.8.
  EXPECT_TRUE(best.Offer(e, 5));
  EXPECT_DOUBLE_EQ(best.cor, 0.8);
  EXPECT_EQ(best.iteration, 5);
}

TEST(ReplayLogTest, ContinuesTheEstimateAsAnUninterruptedRunWould) {
  const std::string header = "iteration,env_steps,cor,tocr,episodes";
  const std::vector<std::string> rows = {"1,10,1,0,2", "2,20,0.5,0,2", "3,30,0.9,0,6"};
  CorEstimate replayed(2);
  BestCor best_replayed;
  best_replayed.min_episodes = 4;
  ASSERT_TRUE(ReplayLog(header, rows, &replayed, &best_replayed));

  CorEstimate live(2);
  BestCor best_live;
  best_live.min_episodes = 4;
  live.Add(2, 1.0);
  best_live.Offer(live, 1);
  live.Add(2, 0.5);
  best_live.Offer(live, 2);
  live.Add(6, 0.9);
  best_live.Offer(live, 3);
  EXPECT_EQ(replayed.episodes(), live.episodes());
  EXPECT_DOUBLE_EQ(replayed.value(), live.value());
  EXPECT_EQ(best_replayed.iteration, best_live.iteration);
  EXPECT_EQ(best_replayed.iteration, 3);
  EXPECT_DOUBLE_EQ(best_replayed.cor, best_live.cor);

  CorEstimate untouched(2);
  BestCor b;
  EXPECT_FALSE(ReplayLog("iteration,env_steps", {"1,10"}, &untouched, &b));
  EXPECT_EQ(untouched.episodes(), 0);
}

TEST(NewRunFolderTest, OnlyAMissingOrEmptyFolderStartsARun) {
  const std::string dir = FreshDir("train_run_folder");
  EXPECT_EQ(NewRunFolderProblem(dir + "/missing"), "");
  EXPECT_EQ(NewRunFolderProblem(dir), "");
  Write(dir + "/x", "x");
  EXPECT_EQ(NewRunFolderProblem(dir), "exists and is not empty (choose another --out)");
  EXPECT_THAT(NewRunFolderProblem(dir + "/x"), HasSubstr("not a directory"));
  // A run that stopped before its first checkpoint has nothing to resume (as --resume says).
  Write(dir + "/train_config.json", "{}");
  EXPECT_THAT(NewRunFolderProblem(dir), HasSubstr("stopped before its first checkpoint, so there "
                                                  "is nothing to resume (remove " + dir));
  Write(dir + "/checkpoint.pt", "x");
  EXPECT_THAT(NewRunFolderProblem(dir), HasSubstr("holds a run (continue it with --resume"));
}


// ReadRunFolder refuses what is not a resumable run, naming the folder or file and the field.
TEST(ReadRunFolderTest, RefusesAFolderThatIsNotAResumableRun) {
  const std::string dir = FreshDir("run_folder_read");
  const RunFolder f{dir};
  auto refused = [](const RunFolder& folder) -> std::string {
    try {
      ReadRunFolder(folder);
    } catch (const RunFolderError& e) {
      return e.what();
    }
    return "accepted";
  };
  EXPECT_THAT(refused(RunFolder{dir + "/missing"}),
              HasSubstr(dir + "/missing is not a run folder (it does not exist)"));
  EXPECT_THAT(refused(f), HasSubstr(dir + " is not a run folder (no train_config.json)"));
  Write(f.Config(), TrainConfigToJson(TrainConfig{}));
  EXPECT_THAT(refused(f), HasSubstr(f.Checkpoint() + " does not exist: the run stopped before "
                                    "its first checkpoint, so there is nothing to resume"));
  Write(f.Checkpoint(), "x");
  Write(f.Scenario(), model::SaveSpecToString(tihdp_testing::MakeModel(1, 1, 0, 0, 40).spec));
  EXPECT_NO_THROW(ReadRunFolder(f));
  Write(f.Config(), "{\"learning_rate_typo\": 1}");
  EXPECT_THAT(refused(f), HasSubstr("learning_rate_typo"));
  TrainConfig bad;
  bad.num_envs = 0;
  Write(f.Config(), TrainConfigToJson(bad));
  EXPECT_THAT(refused(f), HasSubstr(f.Config() + ": "));
  EXPECT_THAT(refused(f), HasSubstr("num_envs"));
  Write(f.Config(), TrainConfigToJson(TrainConfig{}));
  Write(f.Scenario(), "robots: {count: -1}\n");
  EXPECT_THAT(refused(f), HasSubstr(f.Scenario()));
}

TrainConfig TinyConfig() {
  TrainConfig c;
  c.num_envs = 4;
  c.actor_hidden = {16};
  c.lstm_size = 8;
  c.critic_hidden = {16};
  c.epochs = 1;
  c.minibatches = 1;
  c.seed = 5;
  c.checkpoint_every = 1;
  return c;
}

// A run of two iterations, checkpointed, whose log has a third row written after the
// checkpoint: ResumeRun continues the trainer at iteration 2, drops the third row (in the text
// it returns, not on disk), rebuilds the COR estimate and best policy as the live run had
// them, and refuses a folder whose files disagree, writing nothing.
TEST(ResumeRunTest, ContinuesFromTheCheckpointAndRefusesFilesThatDisagree) {
  const std::string dir = FreshDir("run_folder_resume");
  const RunFolder f{dir};
  const model::Model m = tihdp_testing::MakeModel(1, 1, 0, 0, 40);
  TrainConfig c = TinyConfig();
  c.total_env_steps = 10 * c.num_envs * m.episode_steps;
  std::string log = IterationLogCsvHeader() + "\n";
  CorEstimate live;
  BestCor best_live;
  best_live.min_episodes = c.num_envs;
  {
    std::unique_ptr<Trainer> t = MakeTrainer(m, c);
    for (int i = 0; i < 3; ++i) {
      const IterationLog l = t->RunIteration();
      log += IterationLogCsvRow(l) + "\n";
      if (i < 2) {
        live.Add(l.episodes, l.cor);
        best_live.Offer(live, l.iteration);
      }
      if (i == 1) t->SaveCheckpoint(f.Checkpoint());
    }
  }
  Write(f.Config(), TrainConfigToJson(c));
  Write(f.Scenario(), model::SaveSpecToString(m.spec));
  Write(f.Log(), log);

  StoredRun run = ReadRunFolder(f);
  EXPECT_EQ(TrainConfigToJson(run.config), TrainConfigToJson(c));
  EXPECT_EQ(run.model.num_robots, 1);
  ResumedRun r = ResumeRun(f, run);
  ASSERT_NE(r.trainer, nullptr);
  EXPECT_EQ(r.trainer->iteration(), 2);
  EXPECT_EQ(r.trainer->env_steps(), 2LL * c.num_envs * m.episode_steps);
  EXPECT_EQ(r.log.rows.size(), 2u);
  EXPECT_EQ(r.log.dropped, 1);
  EXPECT_TRUE(r.log.rewrite);
  EXPECT_EQ(r.log.text, log.substr(0, log.rfind('\n', log.size() - 2) + 1));
  EXPECT_EQ(Read(f.Log()), log);  // nothing written
  EXPECT_TRUE(r.replayed);
  EXPECT_EQ(r.estimate.episodes(), live.episodes());
  EXPECT_EQ(r.best.min_episodes, c.num_envs);
  EXPECT_EQ(r.best.iteration, best_live.iteration);

  auto refused = [&](const StoredRun& bad) -> std::string {
    try {
      ResumeRun(f, bad);
    } catch (const RunFolderError& e) {
      return e.what();
    }
    return "accepted";
  };
  StoredRun other_seed = run;
  other_seed.config.seed = 6;
  EXPECT_THAT(refused(other_seed), HasSubstr(f.Config() + " does not match " + f.Checkpoint() +
                                             ": seed: 6 in train_config.json, 5 in checkpoint.pt"));
  StoredRun below = run;
  below.config.total_env_steps = c.num_envs * m.episode_steps;
  EXPECT_THAT(refused(below), HasSubstr("the run has done " +
                                        std::to_string(2 * c.num_envs * m.episode_steps) +
                                        " env-steps already"));
  StoredRun other_scenario = run;
  other_scenario.model = tihdp_testing::MakeModel(2, 1, 0, 0, 40);
  EXPECT_THAT(refused(other_scenario), HasSubstr(f.Checkpoint()));
  Write(f.Log(), IterationLogCsvHeader() + "\n");  // the checkpoint's rows are gone
  EXPECT_THAT(refused(run), HasSubstr(f.Log() + ":2: the log ends after iteration 0"));
  EXPECT_EQ(Read(f.Log()), IterationLogCsvHeader() + "\n");
}

// The memory check names num_envs and what to lower; an unknown amount (0) is no refusal.
TEST(MemoryProblemTest, RefusesARunAboveTheMemoryAvailable) {
  const model::Model m = tihdp_testing::MakeModel(3, 2, 1, 1, 400);
  const TrainConfig c;
  const double need = EstimateTrainingBytes(c, m);
  EXPECT_EQ(MemoryProblem(c, m, 2 * need), "");
  EXPECT_EQ(MemoryProblem(c, m, 0), "");
  EXPECT_THAT(MemoryProblem(c, m, need / 2),
              HasSubstr("num_envs = " + std::to_string(c.num_envs) + ": training would need"));
}

}  // namespace
}  // namespace policy
