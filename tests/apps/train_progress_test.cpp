// The progress line of `tihdp train` and its formatting (apps/train_progress.h).

#include "apps/train_progress.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>

namespace apps {
namespace {

using ::testing::HasSubstr;

TEST(FormatTest, DurationsQuotingAndTheProgressLine) {
  EXPECT_EQ(FormatDuration(44.6), "45s");
  EXPECT_EQ(FormatDuration(725), "12m05s");
  EXPECT_EQ(FormatDuration(3 * 3600 + 125), "3h02m");
  EXPECT_EQ(FormatDuration(std::nan("")), "?");
  EXPECT_EQ(ShellQuote("runs/a-1"), "runs/a-1");
  EXPECT_EQ(ShellQuote("my runs/it's"), "'my runs/it'\\''s'");
  EXPECT_EQ(ShellQuote(""), "''");

  policy::CorEstimate e;
  e.Add(16, 0.5);
  const std::string line = ProgressLine(3, 19200, 76800, 1000, e);
  EXPECT_THAT(line, HasSubstr("iteration 3"));
  EXPECT_THAT(line, HasSubstr("19200/76800 env-steps (25.0%)"));
  EXPECT_THAT(line, HasSubstr("1000 env-steps/s"));
  EXPECT_THAT(line, HasSubstr("COR 0.500 (16 episodes)"));
  EXPECT_THAT(line, HasSubstr("ETA 58s"));  // 57600 steps left at 1000/s.
  EXPECT_THAT(ProgressLine(1, 10, 20, 5, policy::CorEstimate()), HasSubstr("no episode ended yet"));
}

}  // namespace
}  // namespace apps
