#include "analysis/specifications/checker.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "model/builtin_scenarios.h"
#include "policy/team_spec.h"
#include "analysis/run/drive.h"
#include "analysis/trace/capture.h"
#include "analysis/trace/jsonl.h"
#include "analysis/trace/observers.h"

namespace analysis::specifications {
namespace {

using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

TEST(SpecificationCheckerTest, HandMadeEpisodeGivesKnownRobustness) {
  const model::Model m = model::Compile(model::LoadScenario("eval_3L2M1H_4R"));
  const SpecificationSet specs = LoadSpecificationsFromString(
      "version: 1\nspecifications:\n"
      "  - name: clear\n    formula: always (robot_robot_clearance_m >= 0.05)\n"
      "  - name: late\n    formula: eventually[0, 0.1] (time_s >= 0.2)\n",
      "t.yaml");
  SpecificationChecker checker(specs);
  policy::TeamSpec crafted;
  crafted.name = "crafted";
  checker.BeginTrace(analysis::trace::MakeRolloutHeader(m, crafted, 1), m, "crafted");
  analysis::trace::EpisodeInfo info;
  info.episode = 7;
  info.env = 1;
  info.classes = {"light", "light", "light", "medium", "medium", "heavy"};
  info.goal_x.assign(6, 0);
  info.goal_y.assign(6, 0);
  checker.BeginEpisode(info, 0);
  const double gaps[] = {0.5, 0.03, 0.2};
  for (int t = 0; t < 3; ++t) {
    analysis::trace::StepRecord s;
    s.t = t;
    for (int i = 0; i < 4; ++i) s.robots.push_back({.x = -1.5 + i * 1.0, .y = -1.5});
    s.robots[1].x = s.robots[0].x + 2 * m.robot_radius_m + gaps[t];
    for (int l = 0; l < 6; ++l) s.objects.push_back({.x = -1.5 + (l % 3) * 1.5, .y = 0.5 + (l / 3) * 1.0});
    checker.Step(1, 7, s, 0);
  }
  checker.EndEpisode(1, 7, 3, 0);
  EXPECT_THAT([&] { checker.Step(0, 3, analysis::trace::StepRecord{}, 0); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("episode 3 (env 0), step 0: step of an episode never begun")));
  checker.EndTrace({});
  const SpecReport r = checker.Result();
  EXPECT_TRUE(!r.Passed());
  ASSERT_EQ(r.results.size(), 2u);
  EXPECT_NEAR(r.results[0].robustness, 0.03 - 0.05, 1e-6);  // float radius: 1e-6
  EXPECT_TRUE(r.results[0].violated);
  EXPECT_DOUBLE_EQ(r.results[0].when.first_s, 0.1);
  EXPECT_NEAR(r.results[1].robustness, 0.1 - 0.2, 1e-12);
  EXPECT_DOUBLE_EQ(r.results[1].when.first_s, 0.1);
  ASSERT_EQ(r.specs.size(), 2u);
  EXPECT_EQ(r.specs[0].name, "clear");
  EXPECT_EQ(r.specs[0].episodes, 1);
  EXPECT_EQ(r.specs[0].violations, 1);
  EXPECT_EQ(r.specs[0].min_episode, 7);
  EXPECT_EQ(r.total_violations(), 2);
}

// No evidence is not a pass: a trace without an episode has no violation and does not pass.
TEST(SpecificationCheckerTest, ATraceWithoutEpisodesDoesNotPass) {
  const model::Model m = model::Compile(model::LoadScenario("eval_2L1M1H_3R"));
  SpecificationChecker checker(LoadSpecifications("default"));
  policy::TeamSpec crafted;
  crafted.name = "crafted";
  checker.BeginTrace(analysis::trace::MakeRolloutHeader(m, crafted, 1), m, "empty");
  checker.EndTrace({});
  EXPECT_EQ(checker.Result().total_violations(), 0);
  EXPECT_FALSE(checker.Result().Passed());
}

TEST(SpecificationCheckerTest, AFreshRunAndItsRolloutFileGiveTheSameReport) {
  const model::Model m = model::Compile(model::LoadScenario("eval_3L2M1H_4R"));
  policy::TeamSpec team;
  team.name = "greedy";
  RunOptions o;
  o.episodes = 4;
  o.seed = 3;
  const SpecificationSet specs = LoadSpecifications("default");
  const std::size_t S = specs.specs.size();
  SpecificationChecker checker(specs);
  Drive(FreshRun{&m, team, o}, {&checker});
  const SpecReport fresh = checker.Result();

  const std::string path = (std::filesystem::temp_directory_path() /
                            ("specifications_test_" + std::to_string(::getpid()) + ".jsonl")).string();
  {
    std::ofstream file(path);
    analysis::trace::TraceWriter writer(file);
    RunOptions w = o;
    w.observer = &writer;
    RunEpisodes(m, team, w);
  }
  SpecificationChecker from_file(specs);
  Drive(RecordedTrace{path, {}}, {&from_file});
  const SpecReport file = from_file.Result();
  // One episode directly, as a falsifier would: MakeTrace + Robustness.
  const analysis::trace::Rollout rollout = analysis::trace::ReadRolloutFile(path);
  std::filesystem::remove(path);
  ASSERT_EQ(rollout.episodes.size(), 4u);
  const Trace trace = MakeTrace(m, rollout.episodes[2]);
  EXPECT_EQ(trace.size(), m.episode_steps + 1);
  for (std::size_t k = 0; k < S; ++k) {
    EXPECT_DOUBLE_EQ(Robustness(specs.specs[k].formula, trace), file.results[2 * S + k].robustness);
  }

  ASSERT_EQ(fresh.results.size(), 4u * S);
  ASSERT_EQ(file.results.size(), fresh.results.size());
  for (std::size_t k = 0; k < fresh.results.size(); ++k) {
    const SpecResult& a = fresh.results[k];
    const SpecResult& b = file.results[k];
    EXPECT_TRUE(std::isfinite(a.robustness)) << k;
    EXPECT_EQ(a.episode, static_cast<int>(k / S));
    EXPECT_EQ(a.spec, static_cast<int>(k % S));
    EXPECT_EQ(a.steps, m.episode_steps + 1);
    EXPECT_EQ(a.episode, b.episode);
    EXPECT_DOUBLE_EQ(a.robustness, b.robustness) << k;
    EXPECT_EQ(a.violated, b.violated) << k;
    EXPECT_EQ(std::isnan(a.when.first_s), std::isnan(b.when.first_s)) << k;
    if (a.violated) {
      EXPECT_DOUBLE_EQ(a.when.first_s, b.when.first_s) << k;
    }
  }
  // Robustness is a margin in the signal's unit: the clearance spec stays within a robot's size.
  for (const SpecResult& r : fresh.results) {
    if (r.spec == 0) {
      EXPECT_LT(std::abs(r.robustness), 10.0);
    } else if (r.spec == 2) {  // wall clearance: within the arena's half extent
      EXPECT_LE(r.robustness, m.arena_half_extent_m);
      EXPECT_GE(r.robustness, -1.0);
    }
  }
  ASSERT_EQ(fresh.specs.size(), S);
  for (std::size_t k = 0; k < S; ++k) {
    EXPECT_EQ(fresh.specs[k].episodes, 4);
    EXPECT_EQ(fresh.specs[k].violations, file.specs[k].violations);
    EXPECT_DOUBLE_EQ(fresh.specs[k].min_robustness, file.specs[k].min_robustness);
    EXPECT_EQ(fresh.specs[k].min_episode, file.specs[k].min_episode);
  }
  EXPECT_EQ(file.source, path);
  EXPECT_EQ(fresh.team, file.team);
  EXPECT_TRUE(file.warnings.empty());
  EXPECT_EQ(fresh.source, FreshSource(m, team, o.seed));
  RunOptions bad = o;
  bad.observer = &checker;
  EXPECT_THAT([&] { Drive(FreshRun{&m, team, bad}, {&checker}); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("options.observer must be null")));
}

}  // namespace
}  // namespace analysis::specifications
