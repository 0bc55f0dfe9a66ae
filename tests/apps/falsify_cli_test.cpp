// `tihdp falsify` end to end: the summary, the worst case written as a scenario that `tihdp
// audit specs` replays to the same robustness, the JSON, and the exit codes (0 no violation,
// 1 a violation, 2 bad input).

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>

#include "tests/apps/run_tihdp.h"

namespace {

using ::testing::HasSubstr;
using tihdp_testing::FreshDir;
using tihdp_testing::ReadJson;
using tihdp_testing::RunTihdp;

void Write(const std::string& path, const std::string& text) { std::ofstream(path) << text; }

TEST(FalsifyCliTest, AViolationIsFoundWrittenAndReplayed) {
  const std::string dir = FreshDir("falsify_found");
  const auto r = RunTihdp("falsify -q -t greedy -s eval_2L1M1H_3R --spec robot_clearance --budget 10 "
                          "--out " + dir + "/worst.yaml --json " + dir + "/f.json");
  ASSERT_EQ(r.exit_code, 1) << r.output;
  EXPECT_THAT(r.output, HasSubstr("falsify: greedy on eval_2L1M1H_3R, specification robot_clearance"));
  EXPECT_THAT(r.output, HasSubstr("optimizer 10/10 rollouts"));
  EXPECT_THAT(r.output, HasSubstr("random    10/10 rollouts"));
  EXPECT_THAT(r.output, HasSubstr("(identical)"));
  EXPECT_THAT(r.output, HasSubstr("verdict: VIOLATED"));
  EXPECT_THAT(r.output, HasSubstr("replay: tihdp audit specs -t greedy -s " + dir +
                                  "/worst.yaml -n 1 --seed 1 --specs default"));
  const nlohmann::json j = ReadJson(dir + "/f.json");
  EXPECT_EQ(j["format"], "tihdp-falsification");
  EXPECT_EQ(j["verdict"], "violated");
  ASSERT_EQ(j["searches"].size(), 2u);
  EXPECT_EQ(j["searches"][0]["robustness"].size(), 10u);
  EXPECT_EQ(j["worst_case"]["robots"].size(), 3u);
  const double worst = j["worst_case"]["robustness"].get<double>();
  EXPECT_LT(worst, 0);
  // The written scenario replays through the ordinary audit to the same robustness.
  const auto replay = RunTihdp("audit specs -q -t greedy -s " + dir + "/worst.yaml -n 1 --seed 1 "
                               "--json " + dir + "/s.json");
  EXPECT_EQ(replay.exit_code, 1) << replay.output;
  const nlohmann::json s = ReadJson(dir + "/s.json");
  bool seen = false;
  for (const auto& res : s["inputs"][0]["results"]) {
    if (res["spec"] == "robot_clearance") {
      EXPECT_EQ(res["robustness"].get<double>(), worst);
      seen = true;
    }
  }
  EXPECT_TRUE(seen);
}

// The falsifier attacks a shielded team as any other, and its replay command runs that team:
// under the shield (it said plain `-t greedy` before, replaying another team).
TEST(FalsifyCliTest, AShieldedTeamIsAttackedAndReplayedUnderTheShield) {
  const std::string dir = FreshDir("falsify_shield");
  const auto r = RunTihdp("falsify -q -t greedy --shield -s eval_2L1M1H_3R --spec robot_clearance "
                          "--budget 6 --out " + dir + "/worst.yaml --json " + dir + "/f.json");
  ASSERT_NE(r.exit_code, 2) << r.output;
  EXPECT_THAT(r.output, HasSubstr("+ shield"));
  EXPECT_THAT(r.output, HasSubstr("replay: tihdp audit specs -t greedy --shield -s " + dir));
  const nlohmann::json j = ReadJson(dir + "/f.json");
  const double worst = j["worst_case"]["robustness"].get<double>();
  const auto replay = RunTihdp("audit specs -q -t greedy --shield -s " + dir +
                               "/worst.yaml -n 1 --seed 1 --json " + dir + "/s.json");
  const nlohmann::json s = ReadJson(dir + "/s.json");
  for (const auto& res : s["inputs"][0]["results"]) {
    if (res["spec"] == "robot_clearance") {
      EXPECT_EQ(res["robustness"].get<double>(), worst);
    }
  }
}

TEST(FalsifyCliTest, NoViolationExitsZero) {
  const std::string dir = FreshDir("falsify_clean");
  Write(dir + "/loose.yaml",
        "version: 1\nspecifications:\n  - name: inside\n    formula: \"always (wall_clearance_m >= 0.1)\"\n");
  const auto r = RunTihdp("falsify -q -t greedy --specs " + dir + "/loose.yaml --spec inside --budget 6 "
                          "--out " + dir + "/w.yaml --json ''");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("verdict: not violated within the budget"));
}

TEST(FalsifyCliTest, BadInputExitsTwoNamingIt) {
  const std::string dir = FreshDir("falsify_bad");
  auto expect2 = [](const std::string& args, const std::string& message) {
    const auto r = RunTihdp("falsify -q --json '' " + args);
    EXPECT_EQ(r.exit_code, 2) << args << "\n" << r.output;
    EXPECT_THAT(r.output, HasSubstr(message)) << args;
  };
  expect2("--spec nope --budget 3", "no specification 'nope' in default_specs.yaml");
  expect2("--global LN_BOBYQA --budget 3", "global algorithm 'LN_BOBYQA' is not a derivative-free");
  expect2("-t nosuchteam", "nosuchteam");
  expect2("-s nosuchscenario", "nosuchscenario");
  expect2("--budget 0", "--budget");
  expect2("--mass-perturbation 2", "--mass-perturbation");
  Write(dir + "/bad.yaml", "version: 1\nspecifications:\n  - name: x\n    formula: \"always (speed >= 0)\"\n");
  expect2("--specs " + dir + "/bad.yaml --spec x", dir + "/bad.yaml:4: specifications[0].formula");
  const auto fixed = RunTihdp("falsify -q --json '' --budget 2 --out " + dir + "/w.yaml");
  ASSERT_EQ(fixed.exit_code, 1) << fixed.output;  // greedy violates robot_clearance
  expect2("-s " + dir + "/w.yaml", "explicit initial configuration");
}

TEST(FalsifyCliTest, HelpNamesTheMethodsAndExitCodes) {
  const auto r = RunTihdp("falsify --help");
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_THAT(r.output, HasSubstr("GN_CRS2_LM"));
  EXPECT_THAT(r.output, HasSubstr("Exit codes: 0 no violation found"));
}

}  // namespace
