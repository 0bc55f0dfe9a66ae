// FanOut and EpisodeRecorder (analysis/run/observers.h) on a real run.

#include <gtest/gtest.h>

#include "analysis/run/runner.h"
#include "analysis/trace/observers.h"
#include "model/builtin_scenarios.h"

namespace analysis {
namespace {

/// Counts what it is given.
struct Counter final : trace::TraceObserver {
  int traces = 0, begins = 0, steps = 0, ends = 0, trace_ends = 0;
  void BeginTrace(const trace::RolloutHeader&, const model::Model&, const std::string&) override {
    ++traces;
  }
  void BeginEpisode(const analysis::trace::EpisodeInfo&, std::int64_t) override { ++begins; }
  void Step(int, int, const analysis::trace::StepRecord&, std::int64_t) override { ++steps; }
  void EndEpisode(int, int, int, std::int64_t) override { ++ends; }
  void EndTrace(const trace::TraceEnd&) override { ++trace_ends; }
};

TEST(Observers, FanOutFeedsEveryObserverAndTheRecorderKeepsTheChosenEpisodes) {
  const model::Model m = model::Compile(model::LoadScenario("eval_2L1M1H_3R"));
  policy::TeamSpec team;
  team.name = "greedy";
  Counter a, b;
  trace::EpisodeRecorder every({1}, 1), strided({0, 2}, 7);
  trace::FanOut fan({&a, &b, &every, &strided});
  RunOptions o;
  o.episodes = 3;
  o.observer = &fan;
  RunEpisodes(m, team, o);
  const int records = 3 * (m.episode_steps + 1);
  EXPECT_EQ(a.begins, 3);
  EXPECT_EQ(a.steps, records);
  EXPECT_EQ(a.ends, 3);
  EXPECT_EQ(a.traces, 1);
  EXPECT_EQ(a.trace_ends, 1);
  EXPECT_EQ(b.steps, records);

  const std::vector<analysis::trace::Episode> one = every.Episodes();
  ASSERT_EQ(one.size(), 1u);
  EXPECT_EQ(one[0].info.episode, 1);
  EXPECT_TRUE(one[0].complete);
  ASSERT_EQ(one[0].steps.size(), static_cast<std::size_t>(m.episode_steps + 1));
  EXPECT_EQ(one[0].steps.back().t, m.episode_steps);

  const std::vector<analysis::trace::Episode> two = strided.Episodes();
  ASSERT_EQ(two.size(), 2u);
  EXPECT_EQ(two[0].info.episode, 0);
  EXPECT_EQ(two[1].info.episode, 2);
  // t = 0, 7, ..., 399 and the last record (400), which the stride skips.
  ASSERT_EQ(two[0].steps.size(), static_cast<std::size_t>(m.episode_steps / 7 + 1 + 1));
  EXPECT_EQ(two[0].steps[1].t, 7);
  EXPECT_EQ(two[0].steps.back().t, m.episode_steps);

  EXPECT_THROW(trace::EpisodeRecorder({0}, 0), std::invalid_argument);
  EXPECT_THROW(trace::FanOut({nullptr}), std::invalid_argument);
}

}  // namespace
}  // namespace analysis
