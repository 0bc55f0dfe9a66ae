// End-to-end tests of `tihdp check`: exit codes, the summary a user reads, and the JSON and
// JUnit files CI reads.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <sstream>

#include "model/builtin_scenarios.h"
#include "analysis/trace/capture.h"
#include "analysis/trace/jsonl.h"
#include "tests/apps/run_tihdp.h"

namespace {

using ::testing::HasSubstr;
using ::testing::Not;

using tihdp_testing::Result;
using tihdp_testing::RunTihdp;

std::string TempDir(const std::string& name) {
  return tihdp_testing::FreshDir("check_cli_" + name);
}

std::string ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// A train-scenario rollout of one episode with three steps at rest; with `plant_overlap` robot 1
// drives into robot 0 (along its heading, its recorded velocity matching its motion, so only
// the overlap is wrong) and overlaps it by 5 cm at t = 2.
std::string CraftedRollout(bool plant_overlap) {
  const model::Model m = model::Compile(model::LoadScenario("train"));
  policy::TeamSpec crafted;
  crafted.name = "crafted";
  analysis::trace::RolloutHeader header = analysis::trace::MakeRolloutHeader(m, crafted, 1);
  std::ostringstream out;
  analysis::trace::RolloutWriter writer(out, header);
  analysis::trace::EpisodeInfo info;
  info.env = 1;
  info.episode = 4;
  for (int l = 0; l < m.num_objects; ++l) {
    info.classes.push_back("light");
    info.masses_kg.push_back(1.0);
    info.goal_x.push_back(3.0);
    info.goal_y.push_back(-1.5 + l);
  }
  writer.BeginEpisode(info);
  for (int t = 0; t < 3; ++t) {
    analysis::trace::StepRecord s;
    s.t = t;
    s.robots.resize(m.num_robots);
    for (int i = 0; i < m.num_robots; ++i) {
      s.robots[i].x = -2.0;
      s.robots[i].y = -1.0 + i;
    }
    if (plant_overlap) {
      s.robots[1].theta = -std::numbers::pi / 2;
      s.robots[1].y = -1.0 + 0.32 - 0.05 + 0.065 * (2 - t);
      s.robots[1].vy = t > 0 ? -0.65 : 0.0;
    }
    s.objects.resize(m.num_objects);
    for (int l = 0; l < m.num_objects; ++l) {
      s.objects[l].x = 1.0;
      s.objects[l].y = -1.5 + l;
    }
    writer.WriteStep(info.env, info.episode, s);
  }
  writer.EndEpisode(info.env, info.episode, 3);
  return out.str();
}

std::string WriteRollout(const std::string& dir, const std::string& name, const std::string& text) {
  const std::string path = dir + "/" + name;
  std::ofstream(path, std::ios::binary) << text;
  return path;
}

// Tags close in order and attribute quotes pair up: enough to catch broken escaping.
bool WellFormedXml(const std::string& xml) {
  if (xml.rfind("<?xml", 0) != 0) return false;
  std::vector<std::string> stack;
  for (std::size_t i = xml.find("?>") + 2; i < xml.size(); ++i) {
    if (xml[i] != '<') continue;
    const std::size_t end = xml.find('>', i);
    if (end == std::string::npos) return false;
    const std::string tag = xml.substr(i + 1, end - i - 1);
    if (std::count(tag.begin(), tag.end(), '"') % 2 != 0) return false;
    if (tag[0] == '/') {
      if (stack.empty() || stack.back() != tag.substr(1)) return false;
      stack.pop_back();
    } else if (tag.back() != '/') {
      stack.push_back(tag.substr(0, tag.find_first_of(" \n")));
    }
    i = end;
  }
  return stack.empty();
}

TEST(CheckCliTest, Help) {
  const Result r = RunTihdp("check --help");
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_THAT(r.output, HasSubstr("Usage"));
  EXPECT_THAT(r.output, HasSubstr("--monitor"));
  EXPECT_THAT(r.output, HasSubstr("--junit"));
  EXPECT_THAT(r.output,
              HasSubstr("Exit codes: 0 every invariant held, 1 a violation, 2 bad input"));
  const Result list = RunTihdp("check --list-monitors");
  EXPECT_EQ(list.exit_code, 0);
  EXPECT_THAT(list.output, HasSubstr("I1 simplex [priority]"));
  EXPECT_THAT(list.output, HasSubstr("T2 reward [task]"));
}

TEST(CheckCliTest, CleanFreshRolloutPassesAndWritesJson) {
  const std::string dir = TempDir("fresh");
  const Result r =
      RunTihdp("check --team greedy --scenario train -n 2 -q --json " + dir + "/c.json");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("check fresh:greedy@train/seed1 (scenario train, team greedy"));
  EXPECT_THAT(r.output, HasSubstr("2 episodes, 802 steps"));
  EXPECT_THAT(r.output, HasSubstr("P4 penetration      yes"));
  EXPECT_THAT(r.output, HasSubstr("I1 simplex          n/a"));
  EXPECT_THAT(r.output, HasSubstr("PASS: no violations in 1 input"));
  EXPECT_THAT(r.output, HasSubstr("json: " + dir + "/c.json"));
  EXPECT_THAT(ReadFile(dir + "/c.json"), HasSubstr("\"verdict\": \"passed\""));
}

TEST(CheckCliTest, CraftedBadFileFailsNamingStepAndRobotAndJUnitCarriesTheFailure) {
  const std::string dir = TempDir("bad");
  const std::string path = WriteRollout(dir, "bad.jsonl", CraftedRollout(true));
  const std::string junit = dir + "/out/junit.xml";
  const Result r = RunTihdp("check -q " + path + " --json " + dir + "/c.json --junit " + junit);
  ASSERT_EQ(r.exit_code, 1) << r.output;
  EXPECT_THAT(r.output, HasSubstr(path + ":5: t=2 env=1 episode=4 robot=0: robot 0 and robot 1 "
                                         "overlap by 0.05"));
  EXPECT_THAT(r.output, HasSubstr("FAIL: 1 violation"));
  EXPECT_THAT(r.output, HasSubstr("junit: " + junit));
  const std::string xml = ReadFile(junit);
  EXPECT_TRUE(WellFormedXml(xml)) << xml;
  EXPECT_THAT(xml, HasSubstr("<testsuite name=\"" + path + "\""));
  const std::size_t p4 = xml.find("name=\"P4 penetration\"");
  ASSERT_NE(p4, std::string::npos);
  const std::size_t failure = xml.find("<failure", p4);
  ASSERT_NE(failure, std::string::npos);
  EXPECT_LT(failure, xml.find("</testcase>", p4));
  EXPECT_EQ(xml.find("<failure"), failure) << "only P4 fails";
  EXPECT_THAT(xml, HasSubstr("<skipped message=\"not applicable: no robot recorded priorities"));

  // Picking monitors: without P4 the same file passes.
  const Result only = RunTihdp("check -q " + path + " --json '' --monitor I1 --monitor task");
  EXPECT_EQ(only.exit_code, 0) << only.output;
  EXPECT_THAT(only.output, Not(HasSubstr("P4")));
  EXPECT_THAT(only.output, HasSubstr("T1 delivery"));
}

TEST(CheckCliTest, CorruptMissingAndTruncatedFiles) {
  const std::string dir = TempDir("corrupt");
  std::string text = CraftedRollout(false);
  // Line 3 is the first step: make its t a float.
  const std::size_t line3 = text.find('\n', text.find('\n') + 1) + 1;
  const std::size_t t = text.find("\"t\":0", line3);
  text.replace(t, 5, "\"t\":0.5");
  const std::string bad = WriteRollout(dir, "corrupt.jsonl", text);
  Result r = RunTihdp("check -q --json '' " + bad);
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_THAT(r.output, HasSubstr("tihdp check: " + bad + ":3: step: field \"t\""));

  r = RunTihdp("check -q --json '' " + dir + "/missing.jsonl");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.output, HasSubstr(dir + "/missing.jsonl:0: cannot open for reading"));

  // Cut in the middle of the last step line: checked up to t = 1, with the warning.
  const std::string clean = CraftedRollout(false);
  const std::size_t last_step = clean.rfind("{\"type\":\"step\"");
  const std::string cut = WriteRollout(dir, "cut.jsonl", clean.substr(0, last_step + 40));
  r = RunTihdp("check -q --json '' " + cut);
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("1 episode, 2 steps"));
  EXPECT_THAT(r.output, HasSubstr("warning: " + cut + ":5: truncated: last line incomplete"));
}

TEST(CheckCliTest, BadArgumentsExitTwo) {
  Result r = RunTihdp("check -q");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.output, HasSubstr("nothing to check"));
  r = RunTihdp("check -q --team nobody");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.output, HasSubstr("team 'nobody': unknown team"));
  r = RunTihdp("check -q --team greedy --monitor I7");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.output, HasSubstr("unknown monitor or tag 'I7'"));
  r = RunTihdp("check -q --team greedy --variant exact");
  EXPECT_EQ(r.exit_code, 2);
  r = RunTihdp("check -q --scenario no_such_scenario");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.output, HasSubstr("not a shipped scenario"));
}

}  // namespace
