// End-to-end test of `tihdp prove`: exit code, report, JSON.

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdio>
#include <filesystem>
#include <fstream>

namespace {

using ::testing::HasSubstr;

std::pair<int, std::string> Prove(const std::string& args) {
  const std::string cmd = std::string(TIHDP_BINARY) + " prove " + args + " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  std::string out;
  char buf[4096];
  while (std::size_t n = std::fread(buf, 1, sizeof buf, p)) out.append(buf, n);
  const int status = pclose(p);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, out};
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
