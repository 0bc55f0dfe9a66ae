// End-to-end tests of the `tihdp` program: exit codes and messages a user or script sees.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>

#include "analysis/trace/jsonl.h"
#include "tests/apps/run_tihdp.h"

namespace {

using ::testing::HasSubstr;
using tihdp_testing::Result;
using tihdp_testing::RunTihdp;

std::string TempDir(const std::string& name) {
  return tihdp_testing::FreshDir("cli_" + name);
}

TEST(CliTest, HelpEverywhere) {
  for (const char* sub : {"", "eval", "rollout", "scenario", "scenario show"}) {
    const Result r = RunTihdp(std::string(sub) + " --help");
    EXPECT_EQ(r.exit_code, 0) << sub;
    EXPECT_THAT(r.output, HasSubstr("Usage")) << sub;
  }
  const Result none = RunTihdp("");
  EXPECT_EQ(none.exit_code, 2);
}

TEST(CliTest, EvalPrintsTableAndWritesReport) {
  const std::string dir = TempDir("eval");
  const Result r = RunTihdp("eval -n 4 -s train -t greedy -t random -q -o " + dir);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("#Robots  Metric  greedy"));
  EXPECT_THAT(r.output, HasSubstr("TOCR"));
  EXPECT_THAT(r.output, HasSubstr("report: " + dir + "/report.html"));
  EXPECT_TRUE(std::filesystem::exists(dir + "/results.json"));
  EXPECT_TRUE(std::filesystem::exists(dir + "/report.md"));
}

// The oracle's plan takes at most 30 robots while scenarios allow 64: on 31 robots its column
// is a "–" with the reason, known before any episode, and the other teams run (eval failed
// after the other columns had run).
TEST(CliTest, OracleBeyondItsRobotsIsNotApplicable) {
  const std::string dir = TempDir("oracle31");
  const std::string yaml = dir + "/ring31.yaml";
  std::ofstream(yaml) << "version: 1\nname: ring_31R\nrobots: {count: 31}\n"
                         "objects: {light: 2, medium: 1}\ntask: {episode_steps: 20}\n"
                         "layout: {robot_ring_radius_m: 1.7, robot_offset_max_m: 0.1, "
                         "object_ring_radius_m: 2.4, goal_ring_radius_m: 3.3}\n";
  const Result r = RunTihdp("eval -n 1 -s " + yaml + " -t oracle,greedy -o " + dir + "/out");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::string why =
      "oracle on ring_31R: the oracle's time-extended plan takes at most 30 robots; scenario "
      "'ring_31R' has N = 31";
  EXPECT_THAT(r.output, HasSubstr(why));
  EXPECT_THAT(r.output, ::testing::Not(HasSubstr("ring_31R / oracle")));  // no progress: not run
  const nlohmann::json j = tihdp_testing::ReadJson(dir + "/out/results.json");
  ASSERT_EQ(j.at("rows").size(), 2u);
  for (const nlohmann::json& row : j["rows"]) {
    SCOPED_TRACE(row.dump());
    if (row.at("team") == "oracle") {
      EXPECT_EQ(row.at("applicable"), false);
      EXPECT_EQ(row.at("episodes"), 0);
    } else {
      EXPECT_FALSE(row.contains("applicable"));
      EXPECT_EQ(row.at("episodes"), 1);
    }
  }
}

// -s, -t and --policy take both forms in every subcommand: repeated, or a comma list. Where a
// command takes several, both give the same run; where it takes one, "a,b" is two values, as
// "-s a -s b" is (it was read as one scenario file named "a,b").
TEST(CliTest, ScenarioTeamAndPolicyTakeARepeatOrACommaListEverywhere) {
  const std::string dir = TempDir("lists");
  const Result comma = RunTihdp("eval -q -n 1 -s train,eval_2L1M1H_3R -t greedy,random -o " + dir + "/a");
  const Result repeat =
      RunTihdp("eval -q -n 1 -s train -s eval_2L1M1H_3R -t greedy -t random -o " + dir + "/b");
  ASSERT_EQ(comma.exit_code, 0) << comma.output;
  ASSERT_EQ(repeat.exit_code, 0) << repeat.output;
  const nlohmann::json a = tihdp_testing::ReadJson(dir + "/a/results.json");
  const nlohmann::json b = tihdp_testing::ReadJson(dir + "/b/results.json");
  ASSERT_EQ(a.at("rows").size(), 4u);
  nlohmann::json ra = a.at("rows"), rb = b.at("rows");
  for (nlohmann::json* rows : {&ra, &rb}) {
    for (nlohmann::json& r : *rows) r.erase("wall_seconds");
  }
  EXPECT_EQ(ra, rb);

  const struct {
    std::string comma, repeat;
  } single[] = {
      {"check -q -n 1 -s train,eval_2L1M1H_3R", "check -q -n 1 -s train -s eval_2L1M1H_3R"},
      {"check -q -n 1 -s train -t greedy,random", "check -q -n 1 -s train -t greedy -t random"},
      {"rollout -q -n 1 -s train,train -o " + dir + "/r.jsonl",
       "rollout -q -n 1 -s train -s train -o " + dir + "/r.jsonl"},
      {"rollout -q -n 1 -t greedy,random -o " + dir + "/r.jsonl",
       "rollout -q -n 1 -t greedy -t random -o " + dir + "/r.jsonl"},
      {"falsify -s eval_2L1M1H_3R,train --budget 1", "falsify -s eval_2L1M1H_3R -s train --budget 1"},
      {"falsify -t greedy,random --budget 1", "falsify -t greedy -t random --budget 1"},
      {"report -q -t greedy,random --out " + dir + "/rep",
       "report -q -t greedy -t random --out " + dir + "/rep"},
      {"report -q --policy a.pt,b.pt --out " + dir + "/rep",
       "report -q --policy a.pt --policy b.pt --out " + dir + "/rep"},
      {"train -s train,train --out " + dir + "/run", "train -s train -s train --out " + dir + "/run"},
  };
  for (const auto& c : single) {
    SCOPED_TRACE(c.comma);
    const Result x = RunTihdp(c.comma);
    const Result y = RunTihdp(c.repeat);
    EXPECT_EQ(x.exit_code, 2) << x.output;
    EXPECT_EQ(x.output, y.output);
    EXPECT_THAT(x.output, ::testing::Not(HasSubstr("no such file")));
  }
  EXPECT_FALSE(std::filesystem::exists(dir + "/r.jsonl"));
  EXPECT_FALSE(std::filesystem::exists(dir + "/run"));
}

TEST(CliTest, BadInputGetsExitCodeTwoAndAClearMessage) {
  const std::string dir = TempDir("bad");
  const std::string bad = dir + "/bad.yaml";
  std::ofstream(bad) << "version: 1\nname: bad\nrobots:\n  count: 0\nobjects: {light: 1}\n";
  Result r = RunTihdp("eval -n 2 -q -s " + bad + " -o " + dir);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.output, HasSubstr(bad + ":4: robots.count"));
  r = RunTihdp("eval -n 2 -q -s train -t nobody -o " + dir);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.output, HasSubstr("team 'nobody': unknown team"));
  r = RunTihdp("eval -n 0");
  EXPECT_EQ(r.exit_code, 2);
  r = RunTihdp("eval -s no_such_scenario -q");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.output, HasSubstr("not a shipped scenario"));
  r = RunTihdp("scenario check " + bad);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.output, HasSubstr("robots.count"));
}

TEST(CliTest, RolloutWritesAReadableFile) {
  const std::string dir = TempDir("rollout");
  const std::string path = dir + "/r.jsonl";
  const Result r = RunTihdp("rollout -s eval_3L2M1H_4R -n 2 -q -o " + path);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("rollout: " + path));
  const analysis::trace::Rollout ro = analysis::trace::ReadRolloutFile(path);
  EXPECT_EQ(ro.header.scenario_name, "eval_3L2M1H_4R");
  EXPECT_EQ(ro.header.num_robots, 4);
  EXPECT_EQ(ro.header.team.name, "greedy");
  ASSERT_EQ(ro.episodes.size(), 2u);
  EXPECT_EQ(ro.episodes[0].steps.size(), 401u);
  EXPECT_FALSE(std::filesystem::exists(path + ".tmp"));
}

TEST(CliTest, ScenarioListAndShow) {
  Result r = RunTihdp("scenario list");
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_THAT(r.output, HasSubstr("eval_3L2M1H_4R"));
  r = RunTihdp("scenario show train");
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_THAT(r.output, HasSubstr("substeps:"));
  EXPECT_THAT(r.output, HasSubstr("robots needed per class (light/medium/heavy): 1/2/8"));
}

}  // namespace
