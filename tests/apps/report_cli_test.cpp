// `tihdp report` end to end: the three files, the JSON's content, the verdict line and exit
// code that follow the gates, and bad input that exits 2 naming it.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "tests/apps/run_tihdp.h"

namespace {

using ::testing::HasSubstr;
using tihdp_testing::FreshDir;
using tihdp_testing::RunTihdp;

std::string Slurp(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

constexpr const char* kSmall =
    "report -q -s eval_2L1M1H_3R -n 3 --proof-max-objects 2 --proof-max-robots 2 "
    "--falsify-budget 4 --training-log " TIHDP_SOURCE_DIR "/policies/tihdp/log.csv ";

TEST(ReportCliTest, WritesTheReportAndTheVerdictFollowsTheGates) {
  const std::string dir = FreshDir("report_greedy");
  const auto r = RunTihdp(std::string(kSmall) + "-t greedy --baselines oracle --out " + dir);
  // Greedy robots bump into each other: the collision gate fails, and so does the run.
  ASSERT_EQ(r.exit_code, 1) << r.output;
  EXPECT_THAT(r.output, HasSubstr("gate collisions     FAIL"));
  EXPECT_THAT(r.output, HasSubstr("gate invariants     pass"));
  EXPECT_THAT(r.output, HasSubstr("verdict: FAIL (audited team: greedy; exit 1)"));
  EXPECT_THAT(r.output, HasSubstr("report: "));
  const nlohmann::json j = nlohmann::json::parse(Slurp(dir + "/report.json"));
  EXPECT_EQ(j["format"], "tihdp-report");
  EXPECT_EQ(j["verdict"]["overall"], "fail");
  EXPECT_EQ(j["verdict"]["exit_code"], 1);
  EXPECT_EQ(j["table"]["teams"], nlohmann::json::array({"oracle", "greedy"}));
  EXPECT_EQ(j["table"]["ceiling_team"], "oracle");
  ASSERT_EQ(j["table"]["cells"].size(), 2u);
  EXPECT_EQ(j["table"]["cells"][0]["episodes"], 3);
  EXPECT_EQ(j["trajectories"].size(), 2u);  // episode 0 of each team, first scenario
  EXPECT_EQ(j["trajectories"][0]["robot_frames"].size(), 3u * 201u);  // every 2nd of 401 records
  EXPECT_EQ(j["optimality"].size(), 2u);
  EXPECT_GT(j["collisions"]["events"].size(), 0u);
  EXPECT_EQ(j["specifications"]["specs"].size(), 4u);
  EXPECT_EQ(j["falsification"].size(), 1u);
  EXPECT_EQ(j["falsification"][0]["searches"].size(), 2u);
  EXPECT_GT(j["invariants"]["monitors"].size(), 5u);
  EXPECT_GT(j["invariants"]["proofs"].size(), 0u);
  EXPECT_GT(j["learning_curves"][0]["points"].size(), 10u);
  const std::string html = Slurp(dir + "/report.html");
  EXPECT_GT(html.size(), 500000u);  // the Vega builds are inlined
  EXPECT_EQ(html.find("@@"), std::string::npos);
  EXPECT_EQ(html.find("src=\"http"), std::string::npos);
  EXPECT_THAT(Slurp(dir + "/report.md"), HasSubstr("## Verdict: FAIL"));
  EXPECT_TRUE(std::filesystem::is_regular_file(dir + "/worst_case.yaml"));
}

// The performance gate's requirement comes from the flags: an absolute COR floor that the
// candidate misses fails it and is named; without the baseline comparison and without a
// floor there is nothing to judge.
TEST(ReportCliTest, PerformanceRequirementFollowsTheFlags) {
  const std::string dir = FreshDir("report_performance");
  const auto floor = RunTihdp(std::string(kSmall) + "-t greedy --baselines '' "
                              "--no-baseline-requirement --min-cor 0.999 --min-tocr 0.5 --out " + dir);
  ASSERT_EQ(floor.exit_code, 1) << floor.output;
  EXPECT_THAT(floor.output, HasSubstr("gate performance    FAIL  greedy on 1 scenario against "
                                      "COR floor 0.999, TOCR floor 0.5: 2 shortfalls"));
  EXPECT_THAT(floor.output, HasSubstr("below the floor 0.999"));
  const auto none = RunTihdp(std::string(kSmall) + "-t greedy --baselines '' "
                             "--no-baseline-requirement --out " + dir + "_none");
  EXPECT_THAT(none.output, HasSubstr("gate performance    FAIL  no requirement set"));
  // A floor below the candidate's lower end (0.077 on these 3 episodes) is met.
  const auto met = RunTihdp(std::string(kSmall) + "-t greedy --baselines '' "
                            "--no-baseline-requirement --min-cor 0.05 --out " + dir + "_met");
  EXPECT_THAT(met.output, HasSubstr("gate performance    pass  greedy on 1 scenario against COR "
                                    "floor 0.05: met everywhere"));
}

// On 31 robots (the oracle plans for at most 30) the oracle's cells are not applicable with
// the reason, and the report is made; it ran 30 s and then exited 2.
TEST(ReportCliTest, OracleBeyondItsRobotsIsANotApplicableCell) {
  const std::string dir = FreshDir("report_oracle31");
  const std::string yaml = dir + "/ring31.yaml";
  std::ofstream(yaml) << "version: 1\nname: ring_31R\nrobots: {count: 31}\n"
                         "objects: {light: 2, medium: 1}\ntask: {episode_steps: 20}\n"
                         "layout: {robot_ring_radius_m: 1.7, robot_offset_max_m: 0.1, "
                         "object_ring_radius_m: 2.4, goal_ring_radius_m: 3.3}\n";
  const auto r = RunTihdp("report -q -s " + yaml + " -n 1 --proof-max-objects 1 "
                          "--proof-max-robots 1 --falsify-budget 0 --training-log " TIHDP_SOURCE_DIR
                          "/policies/tihdp/log.csv -t greedy --baselines oracle --out " + dir + "/out");
  ASSERT_NE(r.exit_code, 2) << r.output;
  EXPECT_THAT(r.output, HasSubstr("the oracle's time-extended plan takes at most 30 robots"));
  const nlohmann::json j = nlohmann::json::parse(Slurp(dir + "/out/report.json"));
  ASSERT_EQ(j["table"]["cells"].size(), 2u);
  EXPECT_EQ(j["table"]["cells"][0]["team"], "oracle");
  EXPECT_THAT(j["table"]["cells"][0]["not_applicable"].get<std::string>(),
              HasSubstr("scenario 'ring_31R' has N = 31"));
  EXPECT_FALSE(j["table"]["cells"][1].contains("not_applicable"));
}

// "--baselines ''" is what the help offers for no baselines; it said "unknown team ''".
TEST(ReportCliTest, EmptyBaselinesMeansNone) {
  const std::string dir = FreshDir("report_nobaselines");
  const auto r = RunTihdp("report -q -s eval_2L1M1H_3R -n 1 --proof-max-objects 1 "
                          "--proof-max-robots 1 --falsify-budget 0 --training-log " TIHDP_SOURCE_DIR
                          "/policies/tihdp/log.csv -t greedy --baselines '' --out " + dir);
  ASSERT_NE(r.exit_code, 2) << r.output;
  EXPECT_THAT(r.output, ::testing::Not(HasSubstr("unknown team")));
  const nlohmann::json j = nlohmann::json::parse(Slurp(dir + "/report.json"));
  EXPECT_EQ(j["table"]["teams"], nlohmann::json::array({"greedy"}));
}

TEST(ReportCliTest, BadInputExitsTwoNamingIt) {
  const std::string dir = FreshDir("report_bad");
  auto expect2 = [&](const std::string& args, const std::string& message) {
    const auto r = RunTihdp(std::string(kSmall) + "--out " + dir + " " + args);
    EXPECT_EQ(r.exit_code, 2) << args << "\n" << r.output;
    EXPECT_THAT(r.output, HasSubstr(message)) << args;
  };
  expect2("-t greedy --policy x.pt", "not both");
  expect2("-t greedy --web-dir " + dir + "/none", "report_template.html: missing");
  expect2("-t nosuchteam", "nosuchteam");
  expect2("-t greedy -s nosuchscenario", "nosuchscenario");
  expect2("-t greedy --falsify-spec nope", "no specification 'nope'");

  std::ofstream(dir + "/log.csv") << "iteration\n";
  expect2("-t greedy --training-log " + dir + "/log.csv", "has no column");
  // A first scenario with a fixed start has no spawn region to falsify.
  const auto r = RunTihdp("report -q -t greedy --out " + dir + " -s " TIHDP_SOURCE_DIR
                          "/tests/fuzz/corpus/scenario_loader/with_initial.yaml,eval_2L1M1H_3R");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_THAT(r.output, HasSubstr("has an explicit initial configuration and no spawn region"));
  EXPECT_FALSE(std::filesystem::exists(dir + "/report.html"));
}

}  // namespace
