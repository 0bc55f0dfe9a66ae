#include "analysis/run/runner.h"

#include <gtest/gtest.h>

#include <sstream>

#include "model/builtin_scenarios.h"
#include "sim/rollout_io.h"

namespace analysis {
namespace {

model::Model Train(int steps = 60) {
  model::ScenarioSpec spec = model::LoadScenario("train");
  spec.task.episode_steps = steps;
  return model::Compile(spec);
}

TEST(RunnerTest, SameSeedSameOutcomesAnyThreadCountAndProgressReachesOne) {
  const model::Model m = Train(120);
  RunOptions o;
  o.episodes = 20;
  o.max_batch = 8;  // 3 batches
  o.seed = 4;
  double last = 0;
  o.progress = [&](double f) {
    EXPECT_GE(f, last);
    last = f;
  };
  const RunResult a = RunEpisodes(m, "greedy", o);
  EXPECT_DOUBLE_EQ(last, 1.0);
  o.progress = nullptr;
  o.num_threads = 2;
  const RunResult b = RunEpisodes(m, "greedy", o);
  ASSERT_EQ(a.outcomes.size(), 20u);
  EXPECT_EQ(a.env_steps, 20 * 120);
  for (std::size_t k = 0; k < a.outcomes.size(); ++k) {
    EXPECT_EQ(a.outcomes[k].delivered_transportable, b.outcomes[k].delivered_transportable);
    EXPECT_EQ(a.outcomes[k].team_return, b.outcomes[k].team_return);
    EXPECT_EQ(a.outcomes[k].transportable, 3);  // 2 light + 1 medium; the heavy one is not
    EXPECT_EQ(a.episode_seeds[k], b.episode_seeds[k]);
  }
  EXPECT_THROW(RunEpisodes(m, "nope", o), std::invalid_argument);
  o.episodes = 0;
  EXPECT_THROW(RunEpisodes(m, "greedy", o), std::invalid_argument);
}

TEST(RunnerTest, RecordedRolloutReadsBackAndAgreesWithOutcomes) {
  const model::Model m = Train(40);
  std::stringstream file;
  sim::RolloutHeader header;
  header.scenario_name = m.spec.name;
  header.num_robots = m.num_robots;
  header.num_objects = m.num_objects;
  header.team = "greedy";
  sim::RolloutWriter writer(file, header);
  RunOptions o;
  o.episodes = 3;
  o.writer = &writer;
  const RunResult r = RunEpisodes(m, "greedy", o);
  writer.Flush();
  const sim::Rollout back = sim::ReadRollout(file, "mem");
  EXPECT_TRUE(back.warnings.empty());
  ASSERT_EQ(back.episodes.size(), 3u);
  for (int k = 0; k < 3; ++k) {
    const sim::Episode& ep = back.episodes[k];
    EXPECT_TRUE(ep.complete);
    ASSERT_EQ(ep.steps.size(), 41u);  // t = 0 .. 40
    EXPECT_EQ(ep.steps.front().t, 0);
    EXPECT_EQ(ep.steps.back().t, 40);
    EXPECT_EQ(ep.info.seed, r.episode_seeds[k]);
    int delivered = 0;
    double ret = 0;
    for (std::size_t l = 0; l < ep.steps.back().objects.size(); ++l) {
      delivered += ep.steps.back().objects[l].delivered && ep.info.classes[l] != "heavy";
    }
    for (std::size_t t = 1; t < ep.steps.size(); ++t) {
      for (const auto& obj : ep.steps[t].objects) ret += obj.reward;
    }
    EXPECT_EQ(delivered, r.outcomes[k].delivered_transportable);
    EXPECT_NEAR(ret, r.outcomes[k].team_return, 1e-9);
    ASSERT_EQ(ep.steps[5].internals.size(), 3u);
    EXPECT_GE(ep.steps[5].internals[0].target, 0);  // greedy always has a target here
  }
}

}  // namespace
}  // namespace analysis
