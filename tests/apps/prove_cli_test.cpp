// End-to-end test of `tihdp prove`: exit code, report, JSON.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>

#include "tests/apps/run_tihdp.h"

namespace {

using ::testing::HasSubstr;

std::pair<int, std::string> Prove(const std::string& args) {
  const tihdp_testing::Result r = tihdp_testing::RunTihdp("prove " + args);
  return {r.exit_code, r.output};
}

TEST(ProveCliTest, SmallSizesProveProjectedAndRefutePaper) {
  const std::string json = ::testing::TempDir() + "/tihdp_prove.json";
  std::filesystem::remove(json);
  const auto [rc, out] = Prove("--max-objects 3 --max-robots 2 -q --json " + json);
  EXPECT_EQ(rc, 0) << out;
  EXPECT_THAT(out, HasSubstr("paper I1"));
  EXPECT_THAT(out, HasSubstr("confirmed"));
  EXPECT_THAT(out, HasSubstr("0 unknown"));
  EXPECT_TRUE(std::filesystem::exists(json));
}

TEST(ProveCliTest, BadSizeIsBadInput) {
  const auto [rc, out] = Prove("--max-objects 0");
  EXPECT_EQ(rc, 2) << out;
}

}  // namespace
