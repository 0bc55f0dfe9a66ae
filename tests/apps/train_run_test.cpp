// The run-folder bookkeeping of `tihdp train` (apps/train_run.h), without a trainer.

#include "apps/train_run.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <stdexcept>

#include "tests/apps/run_tihdp.h"

namespace apps {
namespace {

using ::testing::ElementsAre;
using ::testing::HasSubstr;

constexpr const char* kHeader = "iteration,env_steps,episodes,cor";

std::string Read(const std::string& path) { return ReadTextFile(path); }

void Write(const std::string& path, const std::string& text) { std::ofstream(path) << text; }

TEST(TruncateLogTest, KeepsTheRowsUpToTheCheckpointAndDropsTheRest) {
  const std::string dir = tihdp_testing::FreshDir("train_run_truncate");
  const std::string log = dir + "/log.csv";
  // Rows 1-3 covered by the checkpoint, then 4 and 5 written after it, then a cut-off line.
  Write(log, std::string(kHeader) + "\n1,10,0,0\n2,20,1,0.5\n3,30,2,1\n4,40,0,1\n5,50,1,0\n6,6");
  const LogTruncation t = TruncateLog(log, kHeader, 3);
  EXPECT_THAT(t.rows, ElementsAre("1,10,0,0", "2,20,1,0.5", "3,30,2,1"));
  EXPECT_EQ(t.dropped, 3);
  EXPECT_FALSE(t.created);
  EXPECT_EQ(Read(log), std::string(kHeader) + "\n1,10,0,0\n2,20,1,0.5\n3,30,2,1\n");
}

// The rows the checkpoint covers rebuild the COR estimate and the best policy: a damaged one
// is refused naming the file and line, and nothing is rewritten (truncated rows vanished, a
// garbage row was dropped, a missing log restarted silently).
TEST(TruncateLogTest, RefusesADamagedHistoryNamingTheFileAndLine) {
  const std::string dir = tihdp_testing::FreshDir("train_run_damaged");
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
      TruncateLog(log, kHeader, 3);
      ADD_FAILURE() << "accepted";
    } catch (const std::invalid_argument& e) {
      EXPECT_THAT(e.what(), HasSubstr(log + c.message));
    }
    EXPECT_EQ(Read(log), c.text);  // not rewritten
  }
  std::filesystem::remove(log);
  try {
    TruncateLog(log, kHeader, 3);
    ADD_FAILURE() << "a missing log was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr(log + ": missing, but the checkpoint is at iteration 3"));
  }
  EXPECT_FALSE(std::filesystem::exists(log));
}

TEST(TruncateLogTest, LeavesAnAgreeingLogUntouchedAndCreatesAMissingOne) {
  const std::string dir = tihdp_testing::FreshDir("train_run_same");
  const std::string log = dir + "/log.csv";
  const std::string text = std::string(kHeader) + "\n1,10,0,0\n2,20,1,0.5\n";
  Write(log, text);
  const auto before = std::filesystem::last_write_time(log);
  const LogTruncation t = TruncateLog(log, kHeader, 2);
  EXPECT_EQ(t.dropped, 0);
  EXPECT_EQ(t.rows.size(), 2u);
  EXPECT_EQ(Read(log), text);
  EXPECT_EQ(std::filesystem::last_write_time(log), before);

  const std::string missing = dir + "/new.csv";
  const LogTruncation c = TruncateLog(missing, kHeader, 0);
  EXPECT_TRUE(c.created);
  EXPECT_TRUE(c.rows.empty());
  EXPECT_EQ(Read(missing), std::string(kHeader) + "\n");
}

TEST(TruncateLogTest, RejectsALogOfAnotherHeader) {
  const std::string dir = tihdp_testing::FreshDir("train_run_header");
  const std::string log = dir + "/log.csv";
  Write(log, "iteration,something_else\n1,2\n");
  try {
    TruncateLog(log, kHeader, 1);
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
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
  const std::string dir = tihdp_testing::FreshDir("train_run_folder");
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

TEST(FormatTest, DurationsQuotingAndTheProgressLine) {
  EXPECT_EQ(FormatDuration(44.6), "45s");
  EXPECT_EQ(FormatDuration(725), "12m05s");
  EXPECT_EQ(FormatDuration(3 * 3600 + 125), "3h02m");
  EXPECT_EQ(FormatDuration(std::nan("")), "?");
  EXPECT_EQ(ShellQuote("runs/a-1"), "runs/a-1");
  EXPECT_EQ(ShellQuote("my runs/it's"), "'my runs/it'\\''s'");
  EXPECT_EQ(ShellQuote(""), "''");

  CorEstimate e;
  e.Add(16, 0.5);
  const std::string line = ProgressLine(3, 19200, 76800, 1000, e);
  EXPECT_THAT(line, HasSubstr("iteration 3"));
  EXPECT_THAT(line, HasSubstr("19200/76800 env-steps (25.0%)"));
  EXPECT_THAT(line, HasSubstr("1000 env-steps/s"));
  EXPECT_THAT(line, HasSubstr("COR 0.500 (16 episodes)"));
  EXPECT_THAT(line, HasSubstr("ETA 58s"));  // 57600 steps left at 1000/s.
  EXPECT_THAT(ProgressLine(1, 10, 20, 5, CorEstimate()), HasSubstr("no episode ended yet"));
}

}  // namespace
}  // namespace apps
