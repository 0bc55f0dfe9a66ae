// The report pipeline as library code (reports/report_pipeline.h), on a small plan: every team
// on every scenario with every analysis, the monitors on the candidate only, the trajectories of
// the first scenario, a not-applicable cell that is not run, the proofs and one falsification.

#include "reports/report_pipeline.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "analysis/optimality/teams.h"
#include "model/builtin_scenarios.h"

namespace reports {
namespace {

using ::testing::HasSubstr;

model::Model Short(const char* name) {
  model::ScenarioSpec spec = model::LoadScenario(name);
  spec.task.episode_steps = 30;
  return model::Compile(spec);
}

ReportTeam Team(const std::string& name, bool candidate) {
  ReportTeam t;
  t.spec.name = name;
  t.label = name;
  t.candidate = candidate;
  return t;
}

ReportPlan SmallPlan() {
  ReportPlan p;
  p.models = {Short("eval_2L1M1H_3R"), Short("eval_3L2M1H_4R")};
  p.teams = {Team("greedy", false), Team("oracle", false), Team("prioritized", true)};
  p.not_applicable = {{"", "", ""}, {"", "the oracle is out (test)", ""}};
  p.specs = analysis::specifications::LoadSpecifications("default");
  p.run.episodes = 2;
  p.run.make_team = analysis::optimality::MakeAnyTeam;
  p.proofs.max_objects = 2;
  p.proofs.max_robots = 2;
  p.falsify_spec = "robot_clearance";
  p.falsify_budget = 3;
  p.worst_case_file = "out/worst.yaml";
  return p;
}

TEST(ReportPipelineTest, EveryCellEveryAnalysisAndTheCandidatesMonitors) {
  std::vector<std::string> stages;
  int notes = 0;
  ReportHooks hooks;
  hooks.begin = [&](const std::string& s) { stages.push_back(s); };
  hooks.note = [&](const std::string&) { ++notes; };
  const ReportInputs in = RunReportPipeline(SmallPlan(), hooks);
  EXPECT_EQ(in.candidate, "prioritized");
  EXPECT_EQ(in.ceiling_team, "oracle");
  EXPECT_EQ(in.scenarios, (std::vector<std::string>{"eval_2L1M1H_3R", "eval_3L2M1H_4R"}));
  ASSERT_EQ(in.cells.size(), 6u);
  for (const ReportCell& c : in.cells) {
    const bool skipped = c.row.scenario == "eval_3L2M1H_4R" && c.row.team == "oracle";
    EXPECT_EQ(c.row.not_applicable.empty(), !skipped) << c.row.scenario << " " << c.row.team;
    EXPECT_EQ(c.gap.has_value(), !skipped);
    EXPECT_EQ(c.collisions.has_value(), !skipped);
    EXPECT_EQ(c.specs.has_value(), !skipped);
    EXPECT_EQ(c.monitors.has_value(), c.candidate) << c.row.team;  // the candidate's only
    if (skipped) continue;
    EXPECT_EQ(c.row.metrics.episodes, 2);
    EXPECT_EQ(c.collisions->summary.episodes, 2);
    EXPECT_EQ(c.specs->results.size(), 2u * c.specs->specs.size());
  }
  // Episode 0 of the first scenario, per team; none of the second.
  ASSERT_EQ(in.trajectories.size(), 3u);
  for (const ReportTrajectory& t : in.trajectories) EXPECT_EQ(t.scenario, "eval_2L1M1H_3R");
  ASSERT_TRUE(in.proofs.has_value());
  EXPECT_EQ(in.proofs->options.max_objects, 2);
  ASSERT_EQ(in.falsification.size(), 1u);
  EXPECT_EQ(in.falsification[0].report.team, "prioritized");
  EXPECT_EQ(in.falsification[0].worst_case_file, "out/worst.yaml");
  EXPECT_EQ(notes, 0);
  // 5 runs, the proofs, the falsification.
  ASSERT_EQ(stages.size(), 7u);
  EXPECT_EQ(stages[0], "eval_2L1M1H_3R / greedy");
  EXPECT_THAT(stages[5], HasSubstr("proofs"));
  EXPECT_THAT(stages[6], HasSubstr("falsify prioritized on eval_2L1M1H_3R"));
  // The verdict judges the candidate's evidence.
  const Verdict v = ComputeVerdict(in);
  EXPECT_EQ(v.gates.size(), 4u);
}

TEST(ReportPipelineTest, ACandidateThatCannotRunOnTheFirstScenarioIsNotFalsified) {
  ReportPlan p = SmallPlan();
  p.not_applicable[0][2] = "not here (test)";
  std::string note;
  ReportHooks hooks;
  hooks.note = [&](const std::string& n) { note = n; };
  const ReportInputs in = RunReportPipeline(p, hooks);
  EXPECT_TRUE(in.falsification.empty());
  EXPECT_THAT(note, HasSubstr("falsification: skipped, prioritized does not run on eval_2L1M1H_3R"));
}

TEST(ReportPipelineTest, BadPlansAreRefusedNamingWhy) {
  ReportPlan p = SmallPlan();
  p.teams[0].candidate = true;
  EXPECT_THAT([&] { RunReportPipeline(p); },
              ::testing::ThrowsMessage<std::invalid_argument>(HasSubstr("2 candidates")));
  p = SmallPlan();
  p.not_applicable.pop_back();
  EXPECT_THAT([&] { RunReportPipeline(p); },
              ::testing::ThrowsMessage<std::invalid_argument>(HasSubstr("[scenario][team] (2 x 3)")));
  p = SmallPlan();
  p.models.clear();
  EXPECT_THAT([&] { RunReportPipeline(p); },
              ::testing::ThrowsMessage<std::invalid_argument>(HasSubstr("no scenario")));
}

// A hook that throws (Ctrl-C in the command) stops the pipeline there.
TEST(ReportPipelineTest, AHookThatThrowsStopsThePipeline) {
  ReportHooks hooks;
  int runs = 0;
  hooks.begin = [&](const std::string&) {
    if (++runs == 2) throw std::runtime_error("interrupted");
  };
  EXPECT_THROW(RunReportPipeline(SmallPlan(), hooks), std::runtime_error);
  EXPECT_EQ(runs, 2);
}

}  // namespace
}  // namespace reports
