#include "analysis/specifications/checker.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "model/builtin_scenarios.h"
#include "policy/team_spec.h"
#include "sim/record.h"
#include "sim/rollout_io.h"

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
  SpecificationChecker checker(m, specs);
  sim::EpisodeInfo info;
  info.episode = 7;
  info.env = 1;
  info.classes = {"light", "light", "light", "medium", "medium", "heavy"};
  info.goal_x.assign(6, 0);
  info.goal_y.assign(6, 0);
  checker.BeginEpisode(info);
  const double gaps[] = {0.5, 0.03, 0.2};
  for (int t = 0; t < 3; ++t) {
    sim::StepRecord s;
    s.t = t;
    for (int i = 0; i < 4; ++i) s.robots.push_back({.x = -1.5 + i * 1.0, .y = -1.5});
    s.robots[1].x = s.robots[0].x + 2 * m.robot_radius_m + gaps[t];
    for (int l = 0; l < 6; ++l) s.objects.push_back({.x = -1.5 + (l % 3) * 1.5, .y = 0.5 + (l / 3) * 1.0});
    checker.Step(1, 7, s);
  }
  checker.EndEpisode(1, 7, 3);
  const SpecReport r = checker.Finish();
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
  EXPECT_THAT([&] { checker.Step(0, 3, sim::StepRecord{}); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("episode 3 (env 0), step 0: step of an episode never begun")));
}

TEST(SpecificationCheckerTest, AFreshRunAndItsRolloutFileGiveTheSameReport) {
  const model::Model m = model::Compile(model::LoadScenario("eval_3L2M1H_4R"));
  policy::TeamSpec team;
  team.name = "greedy";
  RunOptions o;
  o.episodes = 4;
  o.seed = 3;
  const SpecificationSet specs = LoadSpecifications("default");
  SpecificationChecker checker(m, specs);
  RunOptions fresh_options = o;
  fresh_options.observer = &checker;
  RunEpisodes(m, team, fresh_options);
  const SpecReport fresh = checker.Finish();

  const std::string path = (std::filesystem::temp_directory_path() /
                            ("specifications_test_" + std::to_string(::getpid()) + ".jsonl")).string();
  {
    std::ofstream file(path);
    sim::RolloutHeader header = sim::MakeRolloutHeader(m);
    header.team = policy::ToRolloutTeam(team);
    sim::RolloutWriter writer(file, header);
    RunOptions w = o;
    w.writer = &writer;
    RunEpisodes(m, team, w);
    writer.Flush();
  }
  const SpecReport file = CheckRolloutFile(path, specs);
  // One episode directly, as a falsifier would: MakeTrace + Robustness.
  const sim::Rollout rollout = sim::ReadRolloutFile(path);
  std::filesystem::remove(path);
  ASSERT_EQ(rollout.episodes.size(), 4u);
  const Trace trace = MakeTrace(m, rollout.episodes[2]);
  EXPECT_EQ(trace.size(), m.episode_steps + 1);
  for (int k = 0; k < 3; ++k) {
    EXPECT_DOUBLE_EQ(Robustness(specs.specs[static_cast<std::size_t>(k)].formula, trace),
                     file.results[static_cast<std::size_t>(2 * 3 + k)].robustness);
  }

  ASSERT_EQ(fresh.results.size(), 4u * 3);
  ASSERT_EQ(file.results.size(), fresh.results.size());
  for (std::size_t k = 0; k < fresh.results.size(); ++k) {
    const SpecResult& a = fresh.results[k];
    const SpecResult& b = file.results[k];
    EXPECT_TRUE(std::isfinite(a.robustness)) << k;
    EXPECT_EQ(a.episode, static_cast<int>(k / 3));
    EXPECT_EQ(a.spec, static_cast<int>(k % 3));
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
    } else if (r.spec == 2) {
      EXPECT_GE(r.robustness, -1.0);
      EXPECT_LE(r.robustness, 0.0);  // delivered_fraction <= 1
    }
  }
  ASSERT_EQ(fresh.specs.size(), 3u);
  for (std::size_t k = 0; k < 3; ++k) {
    EXPECT_EQ(fresh.specs[k].episodes, 4);
    EXPECT_EQ(fresh.specs[k].violations, file.specs[k].violations);
    EXPECT_DOUBLE_EQ(fresh.specs[k].min_robustness, file.specs[k].min_robustness);
    EXPECT_EQ(fresh.specs[k].min_episode, file.specs[k].min_episode);
  }
  EXPECT_EQ(file.source, path);
  EXPECT_TRUE(file.warnings.empty());

  const SpecReport via = CheckTeam(m, team, o, specs);
  ASSERT_EQ(via.results.size(), fresh.results.size());
  EXPECT_DOUBLE_EQ(via.results[4].robustness, fresh.results[4].robustness);
  EXPECT_EQ(via.source, "fresh run");
  RunOptions bad = o;
  bad.observer = &checker;
  EXPECT_THAT([&] { CheckTeam(m, team, bad, specs); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("options.observer must be null")));
}

}  // namespace
}  // namespace analysis::specifications
