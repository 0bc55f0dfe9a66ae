// End-to-end tests of --policy on `tihdp eval`, `check` and `rollout`: a learned policy file is a
// team column beside the scripted ones, a two-layered-global policy prints the paper's dash on a
// scenario with another N or M (and the JSON says why), and a bad file is bad input (exit 2,
// the file named) before any episode runs.
//
// The policies are trained once for the suite by `tihdp train` on a 3-robot, 2L 1M 1H scenario
// with 20-step episodes and small networks (one iteration of 2 environments, ~1 s each).

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "policy/learned/train_config.h"
#include "tests/apps/run_tihdp.h"

namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::Not;
using tihdp_testing::Result;
using tihdp_testing::RunTihdp;

constexpr const char* kDash = "\u2013";

// `s` as report.md shows it (reports::MarkdownText): the test paths' underscores escaped.
std::string Md(std::string s) {
  for (std::size_t i = s.find('_'); i != std::string::npos; i = s.find('_', i + 2)) s.insert(i, "\\");
  return s;
}

std::string Read(const std::string& path) {
  std::ifstream in(path);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// The rows of results.json whose team is `team` (and scenario `scenario`, if given).
std::vector<nlohmann::json> RowsOf(const nlohmann::json& j, const std::string& team,
                                   const std::string& scenario = "") {
  std::vector<nlohmann::json> rows;
  for (const nlohmann::json& r : j.at("rows")) {
    if (r.at("team") == team && (scenario.empty() || r.at("scenario") == scenario)) {
      rows.push_back(r);
    }
  }
  return rows;
}

class PolicyCliTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = tihdp_testing::FreshDir("policy_cli");
    scenario_ = dir_ + "/tiny.yaml";
    // N = 3 and M = 4 as eval_2L1M1H_3R, so that a global policy trained here runs there and not
    // on eval_3L1M1H_3R (M = 5).
    std::ofstream(scenario_) << "version: 1\nname: tiny_2L1M1H_3R\nrobots: {count: 3}\n"
                                "objects: {light: 2, medium: 1, heavy: 1}\n"
                                "task: {episode_steps: 20}\n";
    policy::TrainConfig c;
    c.actor_hidden = {16};
    c.lstm_size = 8;
    c.critic_hidden = {16};
    c.epochs = 1;
    c.minibatches = 1;  // <= --envs 2
    c.k_phi = 0.15;  // not the command line's default: a --policy run takes the trained k_phi
    const std::string config = dir_ + "/tiny.json";
    std::ofstream(config) << policy::TrainConfigToJson(c);
    for (const char* method : {"tihdp", "global"}) {
      const std::string out = dir_ + "/run-" + method;
      const Result r =
          RunTihdp("train -q --method " + std::string(method) + " --scenario " + scenario_ +
                   " --config " + config + " --envs 2 --env-steps 40" + " --out " + out);
      ASSERT_EQ(r.exit_code, 0) << r.output;
      ASSERT_TRUE(fs::exists(out + "/policy.pt")) << r.output;
    }
  }

  static std::string TihdpPolicy() { return dir_ + "/run-tihdp/policy.pt"; }
  static std::string GlobalPolicy() { return dir_ + "/run-global/policy.pt"; }

  static std::string dir_, scenario_;
};
std::string PolicyCliTest::dir_;
std::string PolicyCliTest::scenario_;

TEST_F(PolicyCliTest, EvalPrintsThePolicyBesideAScriptedTeam) {
  const std::string out = dir_ + "/eval-both";
  const Result r = RunTihdp("eval -q -n 2 -s " + scenario_ + " -t greedy --policy " +
                            TihdpPolicy() + " -o " + out);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::string label = "tihdp (" + TihdpPolicy() + ")";
  EXPECT_THAT(r.output, HasSubstr("Metric  greedy                      " + label));
  // Both COR cells are numbers; no dash, no not-applicable note.
  EXPECT_THAT(r.output,
              testing::ContainsRegex("COR +[01]\\.[0-9]{3} \\[[^]]*\\] +[01]\\.[0-9]{3} \\["));
  EXPECT_THAT(r.output, Not(HasSubstr("not applicable")));
  const nlohmann::json j = nlohmann::json::parse(Read(out + "/results.json"));
  ASSERT_EQ(j.at("rows").size(), 2u);
  const std::vector<nlohmann::json> learned = RowsOf(j, "learned");
  ASSERT_EQ(learned.size(), 1u);
  EXPECT_EQ(learned[0].at("label"), label);
  EXPECT_EQ(learned[0].at("policy_file"), TihdpPolicy());
  EXPECT_EQ(learned[0].at("method"), "tihdp");
  EXPECT_EQ(learned[0].at("episodes"), 2);
  EXPECT_TRUE(learned[0].at("cor").at("value").is_number());
  EXPECT_FALSE(learned[0].contains("not_applicable"));
  EXPECT_THAT(learned[0].at("team_spec").get<std::string>(),
              HasSubstr("k_phi 0.15, communication on) from " + TihdpPolicy()));
  EXPECT_THAT(Read(out + "/report.md"), HasSubstr("| greedy | " + Md(label) + " |"));
}

TEST_F(PolicyCliTest, GlobalPolicyOnAnotherNOrMIsADashWithItsReason) {
  const std::string out = dir_ + "/eval-global";
  const Result r = RunTihdp("eval -q -n 2 -s " + scenario_ + " -s eval_3L1M1H_3R -t greedy" +
                            " --policy " + GlobalPolicy() + " -o " + out);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::string label = "global (" + GlobalPolicy() + ")";
  const std::string reason =
      "two-layered-global policy trained on N = 3 robots and M = 4 objects; scenario "
      "'eval_3L1M1H_3R' has N = 3, M = 5";
  // The second scenario's block: greedy ran, the global column is the dash, in both rows.
  const std::string cell = "[01]\\.[0-9]{3} \\[[^]]*\\] +";
  EXPECT_THAT(r.output, testing::ContainsRegex("\n3   1   1   3        COR     " + cell + kDash +
                                               " +\n +TOCR    " + cell + kDash + " +\n"));
  EXPECT_THAT(r.output, HasSubstr(std::string(kDash) + " not applicable:\n  " + label +
                                  " on eval_3L1M1H_3R: " + reason + "\n"));
  EXPECT_THAT(r.output, HasSubstr("layout fallbacks: 0 of 6 episodes"));  // 3 cells ran, not 4

  const nlohmann::json j = nlohmann::json::parse(Read(out + "/results.json"));
  ASSERT_EQ(j.at("rows").size(), 4u);
  const std::vector<nlohmann::json> na = RowsOf(j, "learned", "eval_3L1M1H_3R");
  ASSERT_EQ(na.size(), 1u);
  EXPECT_EQ(na[0].at("applicable"), false);
  EXPECT_EQ(na[0].at("not_applicable"), reason);
  EXPECT_TRUE(na[0].at("cor").is_null());
  EXPECT_TRUE(na[0].at("tocr").is_null());
  EXPECT_EQ(na[0].at("episodes"), 0);
  // On its own N and M the global policy runs.
  const std::vector<nlohmann::json> ran = RowsOf(j, "learned", "tiny_2L1M1H_3R");
  ASSERT_EQ(ran.size(), 1u);
  EXPECT_FALSE(ran[0].contains("not_applicable"));
  EXPECT_TRUE(ran[0].at("cor").at("value").is_number());

  const std::string md = Read(out + "/report.md");
  EXPECT_THAT(md, HasSubstr("| " + std::string(kDash) + " |"));
  EXPECT_THAT(md, HasSubstr("- " + Md(label + " on eval_3L1M1H_3R: " + reason)));
  EXPECT_THAT(Read(out + "/report.html"), HasSubstr("title=\"not applicable: two-layered"));
}

TEST_F(PolicyCliTest, JunkPolicyFileIsBadInputBeforeAnyEpisode) {
  const std::string junk = dir_ + "/junk.pt";
  std::ofstream(junk) << "not a torch archive";
  const std::string out = dir_ + "/eval-junk";
  // Without -q: the progress of greedy, listed first, would show if any episode ran.
  const Result e =
      RunTihdp("eval -n 2 -s " + scenario_ + " -t greedy --policy " + junk + " -o " + out);
  EXPECT_EQ(e.exit_code, 2) << e.output;
  EXPECT_THAT(e.output, HasSubstr("tihdp eval: policy file '" + junk + "': "));
  EXPECT_THAT(e.output, Not(HasSubstr("/ greedy")));
  EXPECT_FALSE(fs::exists(out + "/results.json"));

  const Result missing =
      RunTihdp("eval -q -n 2 -s " + scenario_ + " --policy " + dir_ + "/none.pt -o " + out);
  EXPECT_EQ(missing.exit_code, 2) << missing.output;
  EXPECT_THAT(missing.output, HasSubstr("policy file '" + dir_ + "/none.pt': no such file"));
  // A run folder given for its policy is a directory, not a missing file.
  const Result folder =
      RunTihdp("eval -q -n 2 -s " + scenario_ + " --policy " + dir_ + "/run-tihdp -o " + out);
  EXPECT_EQ(folder.exit_code, 2) << folder.output;
  EXPECT_THAT(folder.output, HasSubstr("policy file '" + dir_ + "/run-tihdp': is a directory, "
                                       "not a file (a run folder? its policy is " + dir_ +
                                       "/run-tihdp/policy.pt)"));

  const Result c = RunTihdp("check -q -n 1 -s " + scenario_ + " --policy " + junk);
  EXPECT_EQ(c.exit_code, 2) << c.output;
  EXPECT_THAT(c.output, HasSubstr("tihdp check: policy file '" + junk + "': "));
  const Result ro =
      RunTihdp("rollout -q -s " + scenario_ + " --policy " + junk + " -o " + dir_ + "/junk.jsonl");
  EXPECT_EQ(ro.exit_code, 2) << ro.output;
  EXPECT_THAT(ro.output, HasSubstr("tihdp rollout: policy file '" + junk + "': "));
  EXPECT_FALSE(fs::exists(dir_ + "/junk.jsonl"));
}

// A candidate that cannot run on a scenario is bad input in report as in check (exit 2, the
// reason), before any episode; report exited 1 after running the baselines.
TEST_F(PolicyCliTest, ReportRefusesACandidateThatCannotRunOnAScenario) {
  const std::string out = dir_ + "/report-global";
  const Result r = RunTihdp("report -s " + scenario_ + ",eval_3L1M1H_3R -n 1 --baselines greedy "
                            "--falsify-budget 0 --policy " + GlobalPolicy() + " --out " + out);
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_THAT(r.output, HasSubstr("tihdp report: policy file '" + GlobalPolicy() +
                                  "' cannot run on scenario eval_3L1M1H_3R: two-layered-global "
                                  "policy trained on N = 3 robots and M = 4 objects"));
  EXPECT_THAT(r.output, Not(HasSubstr("/ greedy")));  // no episode ran
  EXPECT_FALSE(fs::exists(out + "/report.json"));
  const Result c = RunTihdp("check -q -n 1 -s eval_3L1M1H_3R --policy " + GlobalPolicy());
  EXPECT_EQ(c.exit_code, r.exit_code);
}

TEST_F(PolicyCliTest, PriorityFlagsApplyToTheLearnedTeam) {
  const std::string out = dir_ + "/eval-nocom";
  const Result r = RunTihdp("eval -q -n 1 -s " + scenario_ + " --policy " + TihdpPolicy() +
                            " --no-com --k-phi 0.2 -o " + out);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("tihdp --no-com (" + TihdpPolicy() + ")"));
  EXPECT_THAT(r.output, Not(HasSubstr("greedy")));  // no default teams beside --policy alone
  const nlohmann::json j = nlohmann::json::parse(Read(out + "/results.json"));
  ASSERT_EQ(j.at("rows").size(), 1u);
  EXPECT_THAT(j["rows"][0].at("team_spec").get<std::string>(),
              HasSubstr("k_phi 0.2, communication off"));
  // The paper variant is not one a learned policy runs: bad input naming the file.
  const Result paper = RunTihdp("eval -q -n 1 -s " + scenario_ + " --policy " + TihdpPolicy() +
                                " --variant paper -o " + out);
  EXPECT_EQ(paper.exit_code, 2) << paper.output;
  EXPECT_THAT(paper.output, HasSubstr("policy file '" + TihdpPolicy() +
                                      "': learned policies run "
                                      "the projected priority variant only"));
  const Result twice = RunTihdp("eval -q -n 1 -s " + scenario_ + " --policy " + TihdpPolicy() +
                                "," + TihdpPolicy() + " -o " + out);
  EXPECT_EQ(twice.exit_code, 2) << twice.output;
  EXPECT_THAT(twice.output, HasSubstr("--policy '" + TihdpPolicy() + "' given twice"));
}

TEST_F(PolicyCliTest, CheckRunsTheMonitorsOnAPolicy) {
  const std::string json = dir_ + "/check.json";
  const Result r =
      RunTihdp("check -q -n 2 -s " + scenario_ + " --policy " + TihdpPolicy() + " --json " + json);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("fresh:learned@tiny_2L1M1H_3R"));
  EXPECT_THAT(Read(json), HasSubstr("learned"));
  // A global policy on another M is refused, not run.
  const Result na = RunTihdp("check -q -n 1 -s eval_3L1M1H_3R --policy " + GlobalPolicy());
  EXPECT_EQ(na.exit_code, 2) << na.output;
  EXPECT_THAT(na.output, HasSubstr("policy file '" + GlobalPolicy() +
                                   "': not applicable: "
                                   "two-layered-global policy trained on N = 3"));
}

TEST_F(PolicyCliTest, RolloutHeaderRecordsTheLearnedTeamAndItsFile) {
  const std::string path = dir_ + "/learned.jsonl";
  const Result r = RunTihdp("rollout -q -n 1 -s " + scenario_ + " --policy " + TihdpPolicy() +
                            " --no-com -o " + path);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  std::ifstream in(path);
  std::string first;
  ASSERT_TRUE(std::getline(in, first));
  const nlohmann::json h = nlohmann::json::parse(first);
  EXPECT_EQ(h.at("team").at("name"), "learned");
  EXPECT_EQ(h.at("team").at("policy_file"), TihdpPolicy());
  EXPECT_EQ(h.at("team").at("priority").at("communication"), false);
  // One team per rollout file.
  const Result both = RunTihdp("rollout -q -s " + scenario_ + " -t greedy --policy " +
                               TihdpPolicy() + " -o " + dir_ + "/both.jsonl");
  EXPECT_EQ(both.exit_code, 2) << both.output;
  EXPECT_THAT(both.output, HasSubstr("give -t TEAM or one --policy FILE"));
}

#ifdef TIHDP_POISON_POLICY
// A copy of `from` with one weight of `actor` replaced by `value` ("nan" or "inf").
std::string Poisoned(const std::string& dir, const std::string& from, const std::string& actor,
                     const std::string& value) {
  const std::string out = dir + "/" + actor + "-" + value + ".pt";
  const int rc = std::system((std::string(TIHDP_POISON_POLICY) + " " + from + " " + out + " " +
                              actor + " " + value).c_str());
  EXPECT_EQ(rc, 0);
  return out;
}

TEST_F(PolicyCliTest, NonFiniteWeightsAreBadInputNamingTheFileAndTheTensor) {
  const std::string nan_hi = Poisoned(dir_, TihdpPolicy(), "actor_hi", "nan");
  const std::string inf_lo = Poisoned(dir_, TihdpPolicy(), "actor_lo", "inf");
  const std::string out = dir_ + "/eval-nan";
  // Without -q: no episode may start (greedy, listed first, would show its progress).
  const Result e =
      RunTihdp("eval -n 2 -s " + scenario_ + " -t greedy --policy " + nan_hi + " -o " + out);
  EXPECT_EQ(e.exit_code, 2) << e.output;
  EXPECT_THAT(e.output, HasSubstr("tihdp eval: policy file '" + nan_hi +
                                  "': actor_hi parameter base.input_norm.weight holds 1 NaN of "
                                  "its "));
  EXPECT_THAT(e.output, Not(HasSubstr("/ greedy")));
  EXPECT_FALSE(fs::exists(out + "/results.json"));

  const Result lo = RunTihdp("eval -q -n 2 -s " + scenario_ + " --policy " + inf_lo + " -o " + out);
  EXPECT_EQ(lo.exit_code, 2) << lo.output;
  EXPECT_THAT(lo.output, HasSubstr("policy file '" + inf_lo + "': actor_lo parameter "
                                   "base.input_norm.weight holds 1 infinite of its "));

  for (const std::string& file : {nan_hi, inf_lo}) {
    const Result c = RunTihdp("check -q -n 1 -s " + scenario_ + " --policy " + file);
    EXPECT_EQ(c.exit_code, 2) << c.output;
    EXPECT_THAT(c.output, HasSubstr("tihdp check: policy file '" + file + "': actor_"));
    EXPECT_THAT(c.output, HasSubstr("(weights must be finite"));
  }
}

TEST_F(PolicyCliTest, TrainInitLowerRefusesNonFiniteWeightsAndLeavesNoRunFolder) {
  const std::string inf_lo = Poisoned(dir_, TihdpPolicy(), "actor_lo", "inf");
  const std::string nan_hi = Poisoned(dir_, TihdpPolicy(), "actor_hi", "nan");
  for (const std::string& file : {inf_lo, nan_hi}) {
    const std::string out = dir_ + "/run-poisoned";
    const Result r = RunTihdp("train -q --scenario " + scenario_ + " --config " + dir_ +
                              "/tiny.json --envs 2 --env-steps 40 --init-lower " + file +
                              " --out " + out);
    EXPECT_EQ(r.exit_code, 2) << r.output;
    EXPECT_THAT(r.output, HasSubstr("init_lower_from '" + file + "': policy file '" + file +
                                    "': actor_"));
    EXPECT_THAT(r.output, HasSubstr("(weights must be finite"));
    EXPECT_THAT(r.output, Not(HasSubstr("Exception raised from")));  // no libtorch stack trace
    EXPECT_FALSE(fs::exists(out)) << r.output;
  }
}
#endif  // TIHDP_POISON_POLICY

}  // namespace
