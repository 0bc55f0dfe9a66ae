// The optimality-gap analysis on hand-made record streams (known answers) and on runs: a fresh
// run and its rollout file give the same report; gaps have the signs the definitions force.

#include "analysis/optimality/gap.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <unistd.h>

#include "analysis/optimality/teams.h"
#include "model/builtin_scenarios.h"
#include "analysis/run/drive.h"
#include "analysis/trace/capture.h"
#include "analysis/trace/observers.h"
#include "analysis/trace/jsonl.h"
#include "tests/common/model_fixtures.h"

namespace analysis::optimality {
namespace {

// A hand-fed analyzer: a trace of `m` begun with a crafted team.
void Begin(GapAnalyzer& a, const model::Model& m) {
  policy::TeamSpec crafted;
  crafted.name = "crafted";
  a.BeginTrace(analysis::trace::MakeRolloutHeader(m, crafted, 1), m, "crafted");
}

GapReport End(GapAnalyzer& a) {
  a.EndTrace({});
  return a.Result();
}

// Fresh episodes of `team` through the one driver (every team, the oracle included).
GapReport AnalyzeTeam(const model::Model& m, const policy::TeamSpec& team, RunOptions o,
                      const GapOptions& options) {
  if (!o.make_team) o.make_team = MakeAnyTeam;
  GapAnalyzer a(options);
  trace::ThrowIfFailed(Drive(FreshRun{&m, team, o}, {&a}).end);
  return a.Result();
}

using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

// Times are steps times the model's control period, a float (0.1f): compared to 1e-6 s.
// Objects at (2, 0) light and (-2, 0) heavy (ids: light first, then heavy), goals 1 m further
// out; robots near the origin.
analysis::trace::EpisodeInfo Info(int episode = 0) {
  analysis::trace::EpisodeInfo info;
  info.episode = episode;
  info.classes = {"light", "heavy"};
  info.masses_kg = {1.0, 20.0};
  info.goal_x = {3.0, -3.0};
  info.goal_y = {0.0, 0.0};
  return info;
}

analysis::trace::StepRecord Record(int t, std::vector<int> targets, bool light_delivered = false) {
  analysis::trace::StepRecord r;
  r.t = t;
  r.robots.resize(targets.size());
  for (std::size_t i = 0; i < targets.size(); ++i) {
    r.robots[i].x = 0.5 * static_cast<double>(i);
    r.robots[i].y = 0.5;
  }
  r.objects.resize(2);
  r.objects[0].x = light_delivered ? 3.0 : 2.0;
  r.objects[0].delivered = light_delivered;
  r.objects[1].x = -2.0;
  r.internals.resize(targets.size());
  for (std::size_t i = 0; i < targets.size(); ++i) r.internals[i].target = targets[i];
  return r;
}

TEST(GapAnalyzerTest, CoalitionErrorsAreRobotSecondsOfTheirKind) {
  const model::Model m = tihdp_testing::MakeModel(2, 1, 0, 1, /*episode_steps=*/20);
  GapAnalyzer a({});
  Begin(a, m);
  a.BeginEpisode(Info(), 0);
  // Steps 0..9: robot 0 on the heavy object, robot 1 idle; 10..19 both on the light one.
  for (int t = 0; t < 20; ++t) a.Step(0, 0, t < 10 ? Record(t, {1, -1}) : Record(t, {0, 0}), 0);
  a.Step(0, 0, Record(20, {0, 0}), 0);
  a.EndEpisode(0, 0, 21, 0);
  const GapReport r = End(a);
  ASSERT_EQ(r.episodes.size(), 1u);
  const EpisodeGap& e = r.episodes[0];
  EXPECT_EQ(r.robots_needed[0], 1);
  EXPECT_EQ(r.robots_needed[2], 0);  // heavy: immovable
  EXPECT_EQ(e.transportable, 1);
  EXPECT_NEAR(e.heavy_robot_s, 10 * 0.1, 1e-6);
  // Robot 1 idle for 10 steps; robot 0 on the heavy object counts there, not as idle.
  EXPECT_NEAR(e.idle_robot_s, 10 * 0.1, 1e-6);
  EXPECT_NEAR(e.undermanned_robot_s, 0, 1e-6);
  EXPECT_EQ(e.delivered, 0);
  EXPECT_TRUE(std::isnan(e.completion_s));
  // Decisions at t = 0 and 10.
  ASSERT_EQ(r.decisions.size(), 2u);
  const DecisionGap& d0 = r.decisions[0];
  EXPECT_EQ(d0.optimal_served, 1);
  EXPECT_EQ(d0.team_served, 0);
  EXPECT_FALSE(d0.team_optimal);
  const DecisionGap& d1 = r.decisions[1];
  EXPECT_EQ(d1.team_served, 1);
  // Both robots on the light object: served, but the second robot's distance is wasted.
  EXPECT_GT(d1.team_distance_m, d1.optimal_distance_m);
  EXPECT_FALSE(d1.team_optimal);
  EXPECT_EQ(d1.robots_agreeing, 1);
  EXPECT_NEAR(r.summary.served_gap.value, 0.5, 1e-12);
  EXPECT_EQ(r.summary.distance_gap_decisions, 1);
}

TEST(GapAnalyzerTest, TheOptimalAllocationHasNoGapAndFullAgreement) {
  const model::Model m = tihdp_testing::MakeModel(2, 1, 0, 1, 10);
  GapAnalyzer a({});
  Begin(a, m);
  a.BeginEpisode(Info(), 0);
  // Robot 1 (x = 0.5) is nearer the light object's pushing position (x = 2 - 0.31 - ...).
  for (int t = 0; t <= 10; ++t) a.Step(0, 0, Record(t, {-1, 0}, /*light_delivered=*/t >= 5), 0);
  a.EndEpisode(0, 0, 11, 0);
  const GapReport r = End(a);
  ASSERT_EQ(r.decisions.size(), 1u);
  EXPECT_TRUE(r.decisions[0].team_optimal);
  EXPECT_EQ(r.decisions[0].robots_agreeing, 2);
  EXPECT_DOUBLE_EQ(r.summary.agreement_rate, 1.0);
  EXPECT_EQ(r.episodes[0].delivered, 1);
  EXPECT_NEAR(r.episodes[0].completion_s, 0.5, 1e-6);
  // Once the light object is delivered nothing transportable is left: nobody counts as idle.
  EXPECT_NEAR(r.episodes[0].idle_robot_s, 5 * 0.1, 1e-6);  // robot 0 idle during t = 0..4
  EXPECT_TRUE(std::isfinite(r.episodes[0].oracle_makespan_s));
  EXPECT_EQ(r.episodes[0].oracle_planned, 1);
}

TEST(GapAnalyzerTest, AMediumObjectWithOneRobotIsUndermanned) {
  const model::Model m = tihdp_testing::MakeModel(2, 0, 1, 0, 10);
  ASSERT_EQ([&] { GapAnalyzer g({}); Begin(g, m); return End(g); }().robots_needed[1], 2);
  GapAnalyzer a({});
  Begin(a, m);
  analysis::trace::EpisodeInfo info;
  info.classes = {"medium"};
  info.masses_kg = {3.5};
  info.goal_x = {3.0};
  info.goal_y = {0.0};
  a.BeginEpisode(info, 0);
  for (int t = 0; t <= 10; ++t) {
    analysis::trace::StepRecord r = Record(t, {0, -1});
    r.objects.resize(1);
    a.Step(0, 0, r, 0);
  }
  a.EndEpisode(0, 0, 11, 0);
  const GapReport r = End(a);
  EXPECT_NEAR(r.episodes[0].undermanned_robot_s, 10 * 0.1, 1e-6);
  EXPECT_NEAR(r.episodes[0].idle_robot_s, 10 * 0.1, 1e-6);
  EXPECT_EQ(r.decisions[0].team_served, 0);
  EXPECT_EQ(r.decisions[0].optimal_served, 1);
}

TEST(GapAnalyzerTest, BadRecordsAreRejectedNamingEpisodeAndStep) {
  const model::Model m = tihdp_testing::MakeModel(2, 1, 0, 1, 10);
  GapAnalyzer a({});
  Begin(a, m);
  a.BeginEpisode(Info(7), 0);
  analysis::trace::StepRecord r = Record(3, {0, 0});
  r.internals.clear();
  EXPECT_THAT([&] { a.Step(0, 7, r, 0); },
              ThrowsMessage<std::invalid_argument>(HasSubstr(
                  "episode 7 (env 0), step 3: no robot targets recorded (internals)")));
  r = Record(4, {0, 5});
  EXPECT_THAT([&] { a.Step(0, 7, r, 0); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("robot 1 has target 5, not in [-1, 2)")));
  EXPECT_THAT([&] { a.Step(1, 7, Record(0, {0, 0}), 0); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("step of an episode never begun")));
  analysis::trace::EpisodeInfo bad = Info(8);
  bad.classes[1] = "feather";
  EXPECT_THAT([&] { a.BeginEpisode(bad, 0); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("object 1 has unknown weight class 'feather'")));
  GapOptions zero;
  zero.decision_period_steps = 0;
  EXPECT_THAT([&] { GapAnalyzer{zero}; },
              ThrowsMessage<std::invalid_argument>(HasSubstr("decision period = 0 steps: must be >= 1")));
}

// A NaN position reached the ILP and failed there without episode or step (review finding).
TEST(GapAnalyzerTest, ANonFinitePositionIsRefusedNamingEpisodeAndStep) {
  const model::Model m = tihdp_testing::MakeModel(2, 1, 0, 1, 10);
  GapAnalyzer a({});
  Begin(a, m);
  a.BeginEpisode(Info(2), 0);
  analysis::trace::StepRecord r = Record(4, {0, -1});
  r.robots[1].y = std::nan("");
  EXPECT_THAT([&] { a.Step(0, 2, r, 0); },
              ThrowsMessage<std::invalid_argument>(HasSubstr(
                  "episode 2 (env 0), step 4: robot 1 has a non-finite position")));
  analysis::trace::EpisodeInfo bad = Info(5);
  bad.goal_x[0] = INFINITY;
  EXPECT_THAT([&] { a.BeginEpisode(bad, 0); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("episode 5: goal of object 0 is not finite")));
}

TEST(GapAnalysisTest, AFreshRunAndItsRolloutFileGiveTheSameReport) {
  model::ScenarioSpec spec = model::LoadScenario("eval_3L2M1H_4R");
  spec.task.episode_steps = 120;
  const model::Model m = model::Compile(spec);
  policy::TeamSpec team;
  team.name = "greedy";
  RunOptions o;
  o.episodes = 3;
  o.seed = 5;
  const GapReport fresh = AnalyzeTeam(m, team, o, {});

  const std::string path = (std::filesystem::temp_directory_path() /
                            ("gap_test_" + std::to_string(::getpid()) + ".jsonl")).string();
  {
    std::ofstream file(path);
    analysis::trace::TraceWriter writer(file);
    RunOptions w = o;
    w.observer = &writer;
    RunEpisodes(m, team, w);
  }
  GapAnalyzer from_file({});
  trace::ThrowIfFailed(Drive(RecordedTrace{path, {}}, {&from_file}).end);
  const GapReport file = from_file.Result();
  std::filesystem::remove(path);
  ASSERT_EQ(fresh.decisions.size(), file.decisions.size());
  ASSERT_EQ(fresh.decisions.size(), 3u * 12);
  for (std::size_t k = 0; k < fresh.decisions.size(); ++k) {
    EXPECT_EQ(fresh.decisions[k].team_served, file.decisions[k].team_served) << k;
    EXPECT_EQ(fresh.decisions[k].optimal_served, file.decisions[k].optimal_served) << k;
    EXPECT_DOUBLE_EQ(fresh.decisions[k].team_distance_m, file.decisions[k].team_distance_m) << k;
    EXPECT_NEAR(fresh.decisions[k].optimal_distance_m, file.decisions[k].optimal_distance_m, 1e-9) << k;
  }
  ASSERT_EQ(fresh.episodes.size(), 3u);
  for (std::size_t k = 0; k < 3; ++k) {
    EXPECT_DOUBLE_EQ(fresh.episodes[k].heavy_robot_s, file.episodes[k].heavy_robot_s);
    EXPECT_DOUBLE_EQ(fresh.episodes[k].idle_robot_s, file.episodes[k].idle_robot_s);
    EXPECT_EQ(fresh.episodes[k].delivered, file.episodes[k].delivered);
  }
  EXPECT_EQ(file.source, path);
  EXPECT_EQ(file.team, fresh.team);
  EXPECT_TRUE(file.warnings.empty());
}

// Memory stays flat in the episodes: decisions beyond max_kept_decisions are counted in the
// summary, not listed, and the report says so; the summary is the same as with all listed.
TEST(GapAnalysisTest, DecisionsBeyondTheCapAreSummarizedNotListed) {
  model::ScenarioSpec spec = model::LoadScenario("eval_2L1M1H_3R");
  spec.task.episode_steps = 60;
  const model::Model m = model::Compile(spec);
  policy::TeamSpec team;
  team.name = "greedy";
  RunOptions o;
  o.episodes = 3;
  GapOptions capped;
  capped.max_kept_decisions = 5;
  GapAnalyzer all({}), few(capped);
  trace::ThrowIfFailed(Drive(FreshRun{&m, team, o}, {&all, &few}).end);
  ASSERT_EQ(all.Result().decisions.size(), 3u * 6);
  EXPECT_EQ(few.Result().decisions.size(), 5u);
  const GapSummary &a = all.Result().summary, &b = few.Result().summary;
  EXPECT_EQ(b.decisions, 18);
  EXPECT_EQ(a.optimal_rate, b.optimal_rate);
  EXPECT_EQ(a.agreement_rate, b.agreement_rate);
  EXPECT_EQ(a.served_gap.value, b.served_gap.value);
  EXPECT_EQ(a.distance_gap_decisions, b.distance_gap_decisions);
  ASSERT_FALSE(few.Result().warnings.empty());
  EXPECT_THAT(few.Result().warnings.back(), HasSubstr("13 of 18 decisions not listed"));
}

TEST(GapAnalysisTest, NoTeamServesMoreThanTheOptimumOrIsNearerWithTheSameService) {
  model::ScenarioSpec spec = model::LoadScenario("eval_3L2M1H_4R");
  spec.task.episode_steps = 200;
  const model::Model m = model::Compile(spec);
  for (const char* name : {"greedy", "prioritized", "oracle", "random"}) {
    policy::TeamSpec team;
    team.name = name;
    RunOptions o;
    o.episodes = 4;
    GapOptions every5;
    every5.decision_period_steps = 5;
    const GapReport r = AnalyzeTeam(m, team, o, every5);
    ASSERT_EQ(r.decisions.size(), 4u * 40) << name;
    for (const DecisionGap& d : r.decisions) {
      ASSERT_EQ(d.solve.status, SolveStatus::kOptimal) << name;
      EXPECT_LE(d.team_served, d.optimal_served) << name << " t " << d.t;
      if (d.team_served == d.optimal_served) {
        EXPECT_GE(d.team_distance_m, d.optimal_distance_m - 1e-9) << name << " t " << d.t;
      }
      EXPECT_LE(d.robots_agreeing, m.num_robots);
    }
  }
}

TEST(GapAnalysisTest, TheOracleWastesNoRobotOnTheHeavyObjectAndGreedyDoes) {
  const model::Model m = model::Compile(model::LoadScenario("eval_2L1M1H_3R"));
  RunOptions o;
  o.episodes = 8;
  policy::TeamSpec oracle;
  oracle.name = "oracle";
  policy::TeamSpec greedy;
  greedy.name = "greedy";
  const GapReport ro = AnalyzeTeam(m, oracle, o, {});
  const GapReport rg = AnalyzeTeam(m, greedy, o, {});
  EXPECT_EQ(ro.summary.heavy_robot_s.value, 0.0);
  EXPECT_GT(rg.summary.heavy_robot_s.value, 1.0);
  EXPECT_GE(ro.summary.delivered_fraction.value, rg.summary.delivered_fraction.value);
}

}  // namespace
}  // namespace analysis::optimality
