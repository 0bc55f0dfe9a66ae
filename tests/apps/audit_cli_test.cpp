// `tihdp audit optimality` end to end: fresh teams, a policy file and a rollout file; the
// summary and the JSON; bad input exits 2 with a message naming it.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>

#include "tests/apps/run_tihdp.h"

namespace {

using ::testing::HasSubstr;
using ::testing::Not;
using tihdp_testing::FreshDir;
using tihdp_testing::ReadJson;
using tihdp_testing::RunTihdp;

TEST(AuditCliTest, OptimalityOfScriptedTeamsAndTheOracle) {
  const std::string dir = FreshDir("audit_teams");
  const auto r = RunTihdp("audit optimality -q -n 4 -t greedy,oracle -s eval_2L1M1H_3R --json " +
                          dir + "/o.json");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("optimality gap: greedy on eval_2L1M1H_3R (fresh:greedy@eval_2L1M1H_3R/seed1), 4 episodes, "
                                  "160 decisions (every 10 steps)"));
  EXPECT_THAT(r.output, HasSubstr("robots needed (contact mechanics): light 1, medium 2, heavy immovable"));
  EXPECT_THAT(r.output, HasSubstr("optimality gap: oracle on eval_2L1M1H_3R"));
  EXPECT_THAT(r.output, HasSubstr("json: " + dir + "/o.json"));
  const nlohmann::json j = ReadJson(dir + "/o.json");
  EXPECT_EQ(j["format"], "tihdp-optimality");
  ASSERT_EQ(j["inputs"].size(), 2u);
  const auto& greedy = j["inputs"][0];
  const auto& oracle = j["inputs"][1];
  EXPECT_EQ(greedy["summary"]["episodes"], 4);
  EXPECT_EQ(greedy["decisions"].size(), 160u);
  EXPECT_EQ(greedy["episodes"].size(), 4u);
  EXPECT_EQ(greedy["robots_needed"]["heavy"], 0);
  // Greedy pushes the heavy object, the oracle never does.
  EXPECT_GT(greedy["summary"]["heavy_robot_s"]["value"].get<double>(), 0.0);
  EXPECT_EQ(oracle["summary"]["heavy_robot_s"]["value"].get<double>(), 0.0);
  EXPECT_GE(oracle["summary"]["delivered_fraction"]["value"].get<double>(),
            greedy["summary"]["delivered_fraction"]["value"].get<double>());
}

TEST(AuditCliTest, OptimalityOfARolloutFileAndOfAPolicyFile) {
  const std::string dir = FreshDir("audit_files");
  const std::string rollout = dir + "/r.jsonl";
  ASSERT_EQ(RunTihdp("rollout -q -s eval_3L1M1H_3R -t prioritized -n 2 -o " + rollout).exit_code, 0);
  auto r = RunTihdp("audit optimality -q --rollouts " + rollout + " --json ''");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("optimality gap: prioritized (projected, k_phi 0.1, communication on) on eval_3L1M1H_3R (" + rollout +
                                  "), 2 episodes, 80 decisions"));
  EXPECT_THAT(r.output, ::testing::Not(HasSubstr("json:")));
  r = RunTihdp(std::string("audit optimality -q -n 2 -s eval_3L1M1H_3R --policy ") + TIHDP_SOURCE_DIR +
               "/policies/tihdp/policy.pt --json " + dir + "/p.json");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("optimality gap: learned (projected, k_phi 0.1, communication on) from "));
  EXPECT_EQ(ReadJson(dir + "/p.json")["inputs"][0]["decisions"].size(), 80u);
}

TEST(AuditCliTest, BadInputExitsTwoNamingIt) {
  const std::string dir = FreshDir("audit_bad");
  auto r = RunTihdp("audit optimality -q -n 1 -t bogus");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.output, HasSubstr("tihdp audit optimality: team 'bogus': unknown team"));
  r = RunTihdp("audit optimality -q --rollouts " + dir + "/missing.jsonl");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.output, HasSubstr(dir + "/missing.jsonl: not a readable rollout file"));
  std::ofstream(dir + "/corrupt.jsonl") << "{\"format\": \"tihdp-rollout\"\n";
  r = RunTihdp("audit optimality -q --rollouts " + dir + "/corrupt.jsonl");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.output, HasSubstr(dir + "/corrupt.jsonl:"));
  // A record error in a rollout file names the file (review finding).
  ASSERT_EQ(RunTihdp("rollout -q -s eval_2L1M1H_3R -t greedy -n 1 -o " + dir + "/r.jsonl").exit_code, 0);
  ASSERT_EQ(std::system(("sed -i '3s/\\[\\[[-0-9.e]*,/[[\"nan\",/' " + dir + "/r.jsonl").c_str()), 0);
  for (const char* audit : {"optimality", "specs", "collisions"}) {
    r = RunTihdp(std::string("audit ") + audit + " -q --json '' --rollouts " + dir + "/r.jsonl");
    EXPECT_EQ(r.exit_code, 2) << audit << ": " << r.output;
    EXPECT_THAT(r.output, HasSubstr(dir + "/r.jsonl")) << audit;
    EXPECT_THAT(r.output, HasSubstr("non-finite")) << audit;
  }
  r = RunTihdp("audit collisions -q -n 1 --near-miss 0.5");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.output, HasSubstr("--near-miss 0.5: must lie in"));
  r = RunTihdp("audit optimality -q -n 1 -s no_such_scenario");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.output, HasSubstr("no_such_scenario"));
  r = RunTihdp("audit optimality -q -n 1 --decision-period 0");
  EXPECT_EQ(r.exit_code, 2);
  r = RunTihdp("audit");
  EXPECT_EQ(r.exit_code, 2);
  r = RunTihdp("audit optimality --help");
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_THAT(r.output, HasSubstr("--rollouts"));
  EXPECT_THAT(r.output, HasSubstr("--decision-period"));
}

}  // namespace

namespace {

TEST(AuditCliTest, CollisionsOfARunAndARolloutWithExitCodes) {
  const std::string dir = FreshDir("audit_collisions");
  // Greedy robots on the 4-robot scenario touch each other and non-target objects: exit 1.
  auto r = RunTihdp("audit collisions -q -n 2 -t greedy -s eval_3L2M1H_4R --json " + dir + "/c.json");
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_THAT(r.output, HasSubstr("collisions: greedy on eval_3L2M1H_4R (fresh:greedy@eval_3L2M1H_4R/seed1), 2 episodes, 802 frames, "
                                  "footprint disc, CCD on"));
  EXPECT_THAT(r.output, HasSubstr("FCL vs simulator distances: "));
  EXPECT_THAT(r.output, HasSubstr(" 0 over 1e-06 m"));
  EXPECT_THAT(r.output, HasSubstr("FAIL: collisions or disagreements found (exit 1)"));
  const nlohmann::json j = ReadJson(dir + "/c.json");
  EXPECT_EQ(j["format"], "tihdp-collisions");
  EXPECT_EQ(j["verdict"], "fail");
  EXPECT_EQ(j["inputs"][0]["series"].size(), 2u);
  EXPECT_GT(j["inputs"][0]["events"].size(), 0u);
  // A rollout with one robot and one object that it pushes to its goal: clean, exit 0.
  std::ofstream(dir + "/one.yaml") << "version: 1\nname: one_robot\nrobots: {count: 1}\n"
                                      "objects: {light: 1}\ntask: {episode_steps: 100}\n";
  ASSERT_EQ(RunTihdp("rollout -q -s " + dir + "/one.yaml -t greedy -n 1 -o " + dir + "/one.jsonl").exit_code, 0);
  r = RunTihdp("audit collisions -q --rollouts " + dir + "/one.jsonl --json ''");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("PASS"));
  r = RunTihdp("audit collisions -q -n 1 --footprint round");
  EXPECT_EQ(r.exit_code, 2);
}

TEST(AuditCliTest, SpecificationsWithExitCodesAndSpecFileErrors) {
  const std::string dir = FreshDir("audit_specs");
  std::ofstream(dir + "/loose.yaml") << "version: 1\nspecifications:\n"
                                        "  - name: far_from_walls\n"
                                        "    formula: \"always (wall_clearance_m >= -1)\"\n";
  auto r = RunTihdp("audit specs -q -n 2 -t greedy --specs " + dir + "/loose.yaml --json " + dir + "/s.json");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("PASS: every specification held"));
  EXPECT_EQ(ReadJson(dir + "/s.json")["verdict"], "pass");
  r = RunTihdp("audit specs -q -n 2 -t greedy --json ''");  // the default (safety) specifications
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_THAT(r.output, HasSubstr("non_target_contact"));
  EXPECT_THAT(r.output, Not(HasSubstr("delivered_in_40s")));
  r = RunTihdp("audit specs -q -n 2 -t greedy --specs performance --json ''");
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_THAT(r.output, HasSubstr("delivered_in_40s"));
  std::ofstream(dir + "/bad.yaml") << "version: 1\nspecifications:\n"
                                      "  - name: typo\n"
                                      "    formula: \"always (clearence >= 0)\"\n";
  r = RunTihdp("audit specs -q -n 1 --specs " + dir + "/bad.yaml");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.output, HasSubstr(dir + "/bad.yaml:4: specifications[0].formula:"));
  EXPECT_THAT(r.output, HasSubstr("unknown signal 'clearence'"));
}

}  // namespace

namespace {

// No evidence is not a pass: a rollout with a header and no steps used to pass `check`, `audit
// collisions` and `audit specs` (exit 0). Every command that judges a rollout now exits 2 and
// says why.
TEST(AuditCliTest, ARolloutWithAHeaderAndNoStepsIsNotAPass) {
  const std::string dir = FreshDir("audit_empty");
  ASSERT_EQ(RunTihdp("rollout -q -n 1 -t greedy -s eval_2L1M1H_3R -o " + dir + "/r.jsonl").exit_code, 0);
  std::ifstream in(dir + "/r.jsonl");
  std::string header;
  std::getline(in, header);
  std::ofstream(dir + "/empty.jsonl") << header << "\n";
  const std::string file = dir + "/empty.jsonl";
  for (const std::string cmd : {"audit collisions", "audit specs", "audit optimality"}) {
    const auto r = RunTihdp(cmd + " -q --json '' --rollouts " + file);
    EXPECT_EQ(r.exit_code, 2) << cmd << ": " << r.output;
    EXPECT_THAT(r.output, HasSubstr(file + ":0: holds no step records")) << cmd;
  }
  const auto c = RunTihdp("check -q --json '' " + file);
  EXPECT_EQ(c.exit_code, 2) << c.output;
  EXPECT_THAT(c.output, HasSubstr("without a single step record (no evidence is not a pass)"));
}

}  // namespace
