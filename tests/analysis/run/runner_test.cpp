#include "analysis/run/runner.h"

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <sstream>

#include "model/builtin_scenarios.h"
#include "analysis/trace/capture.h"
#include "analysis/trace/feed.h"
#include "analysis/trace/jsonl.h"
#include "analysis/trace/observers.h"

namespace analysis {
namespace {

model::Model Train(int steps = 60) {
  model::ScenarioSpec spec = model::LoadScenario("train");
  spec.task.episode_steps = steps;
  return model::Compile(spec);
}

policy::TeamSpec Team(const std::string& name, std::uint64_t seed = 1) {
  policy::TeamSpec spec;
  spec.name = name;
  spec.seed = seed;
  return spec;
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
  const RunResult a = RunEpisodes(m, Team("greedy"), o);
  EXPECT_DOUBLE_EQ(last, 1.0);
  o.progress = nullptr;
  o.num_threads = 2;
  const RunResult b = RunEpisodes(m, Team("greedy"), o);
  ASSERT_EQ(a.outcomes.size(), 20u);
  EXPECT_EQ(a.env_steps, 20 * 120);
  for (std::size_t k = 0; k < a.outcomes.size(); ++k) {
    EXPECT_EQ(a.outcomes[k].delivered_transportable, b.outcomes[k].delivered_transportable);
    EXPECT_EQ(a.outcomes[k].team_return, b.outcomes[k].team_return);
    EXPECT_EQ(a.outcomes[k].transportable, 3);  // 2 light + 1 medium; the heavy one is not
    EXPECT_EQ(a.episode_seeds[k], b.episode_seeds[k]);
  }
  EXPECT_THROW(RunEpisodes(m, Team("nope"), o), std::invalid_argument);
  o.episodes = 0;
  EXPECT_THROW(RunEpisodes(m, Team("greedy"), o), std::invalid_argument);
}

TEST(RunnerTest, RecordedRolloutReadsBackAndAgreesWithOutcomes) {
  const model::Model m = Train(40);
  std::stringstream file;
  analysis::trace::TraceWriter writer(file);
  RunOptions o;
  o.episodes = 3;
  o.observer = &writer;
  const RunResult r = RunEpisodes(m, Team("greedy"), o);
  const analysis::trace::Rollout back = analysis::trace::ReadRollout(file, "mem");
  EXPECT_TRUE(back.warnings.empty());
  ASSERT_EQ(back.episodes.size(), 3u);
  for (int k = 0; k < 3; ++k) {
    const analysis::trace::Episode& ep = back.episodes[k];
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

// Results depend on (seed, episode index) only: the same 24 episodes in batches of 5, 8 and 24
// (and on two threads) give the same outcomes, episode seeds and returns, for a deterministic
// team and for the stochastic one (whose actions are drawn from the episode seed). Before
// per-episode seeds, batch b was laid out from (seed, b), and every batch size gave other
// episodes.
// Every robot's pose and discrete action at every step of every episode, by episode index:
// what a batch-independent run must reproduce exactly (a random team rarely moves an object,
// so outcomes alone would not show a change in its actions).
std::map<int, std::vector<double>> Trajectories(const model::Model& m, const policy::TeamSpec& team,
                                                RunOptions o, RunResult* result) {
  std::stringstream file;
  analysis::trace::TraceWriter writer(file);
  o.observer = &writer;
  *result = RunEpisodes(m, team, o);
  std::map<int, std::vector<double>> out;
  for (const analysis::trace::Episode& ep : analysis::trace::ReadRollout(file, "mem").episodes) {
    std::vector<double>& v = out[ep.info.episode];
    for (const analysis::trace::StepRecord& s : ep.steps) {
      for (const analysis::trace::RobotFrame& r : s.robots) v.insert(v.end(), {r.x, r.y, r.theta, 1.0 * r.cmd_discrete});
    }
  }
  return out;
}

TEST(RunnerTest, OutcomesDependOnNeitherBatchSizeNorThreads) {
  const model::Model m = Train(80);
  for (const char* name : {"greedy", "random", "prioritized"}) {
    RunOptions o;
    o.episodes = 24;
    o.seed = 7;
    o.max_batch = 24;
    RunResult ref;
    const auto ref_traj = Trajectories(m, Team(name, 7), o, &ref);
    for (int batch : {5, 8}) {
      for (int threads : {1, 2}) {
        o.max_batch = batch;
        o.num_threads = threads;
        RunResult r;
        EXPECT_EQ(Trajectories(m, Team(name, 7), o, &r), ref_traj)
            << name << " batch " << batch << " threads " << threads;
        ASSERT_EQ(r.outcomes.size(), ref.outcomes.size());
        for (std::size_t k = 0; k < r.outcomes.size(); ++k) {
          SCOPED_TRACE(std::string(name) + " batch " + std::to_string(batch) + " threads " +
                       std::to_string(threads) + " episode " + std::to_string(k));
          EXPECT_EQ(r.episode_seeds[k], ref.episode_seeds[k]);
          EXPECT_EQ(r.episode_seeds[k], EpisodeSeed(7, static_cast<int>(k)));
          EXPECT_EQ(r.outcomes[k].delivered_transportable,
                    ref.outcomes[k].delivered_transportable);
          EXPECT_EQ(r.outcomes[k].team_return, ref.outcomes[k].team_return);  // same bits
        }
        EXPECT_EQ(r.layout_fallbacks, ref.layout_fallbacks);
      }
    }
  }
}

// The team seed matters for a stochastic team (and only the team's actions change: the
// layouts come from the run seed).
TEST(RunnerTest, RandomTeamSeedChangesActionsNotLayouts) {
  const model::Model m = Train(80);
  RunOptions o;
  o.episodes = 8;
  o.seed = 3;
  auto record = [&](std::uint64_t team_seed) {
    std::stringstream file;
    analysis::trace::TraceWriter writer(file);
    RunOptions r = o;
    r.observer = &writer;
    RunEpisodes(m, Team("random", team_seed), r);
    return analysis::trace::ReadRollout(file, "mem");
  };
  const analysis::trace::Rollout a = record(1), b = record(2);
  ASSERT_EQ(a.episodes.size(), b.episodes.size());
  int same_actions = 0, actions = 0;
  for (std::size_t k = 0; k < a.episodes.size(); ++k) {
    EXPECT_EQ(a.episodes[k].info.seed, b.episodes[k].info.seed);  // same layouts
    EXPECT_EQ(a.episodes[k].steps[0].robots[0].x, b.episodes[k].steps[0].robots[0].x);
    for (std::size_t t = 1; t < a.episodes[k].steps.size(); ++t) {
      for (std::size_t i = 0; i < a.episodes[k].steps[t].robots.size(); ++i) {
        ++actions;
        same_actions += a.episodes[k].steps[t].robots[i].cmd_discrete ==
                        b.episodes[k].steps[t].robots[i].cmd_discrete;
      }
    }
  }
  // Independent uniform draws over 9 actions agree about 1 time in 9.
  EXPECT_LT(same_actions, actions / 4) << same_actions << " of " << actions;
}

TEST(RunnerTest, LayoutFallbacksAreCounted) {
  // A spawn area too small for the bodies forces the reference layout in every episode.
  model::ScenarioSpec spec = model::LoadScenario("train");
  spec.task.episode_steps = 2;
  const model::Model normal = model::Compile(spec);
  RunOptions o;
  o.episodes = 4;
  EXPECT_EQ(RunEpisodes(normal, Team("greedy"), o).layout_fallbacks, 0);
  // Eight robots on a ring just wide enough for their reference spots, with large random
  // offsets: most draws overlap, so some episodes fall back to the reference layout.
  spec.robots.count = 8;
  spec.layout.robot_ring_radius_m = 0.45;
  spec.layout.robot_offset_max_m = 0.5;
  const model::Model crowded = model::Compile(spec);
  o.episodes = 16;
  const RunResult r = RunEpisodes(crowded, Team("greedy"), o);
  EXPECT_GT(r.layout_fallbacks, 0);
  EXPECT_LE(r.layout_fallbacks, 16);
}

// A shielded team's interventions are counted over the episodes' control steps, whatever the
// batches and recording; an unshielded team has none.
TEST(RunnerTest, ShieldInterventionsAreCountedPerRobotStep) {
  const model::Model m = model::Compile(model::LoadScenario("eval_3L2M1H_4R"));
  RunOptions o;
  o.episodes = 5;
  o.max_batch = 2;
  EXPECT_FALSE(RunEpisodes(m, Team("prioritized"), o).shield.has_value());
  policy::TeamSpec shielded = Team("prioritized");
  shielded.shield.enabled = true;
  const RunResult r = RunEpisodes(m, shielded, o);
  ASSERT_TRUE(r.shield.has_value());
  EXPECT_EQ(r.shield->robot_steps, 5LL * m.episode_steps * m.num_robots);
  EXPECT_GT(r.shield->replaced, 0);
  EXPECT_LT(r.shield->rate(), 1.0);
  long long by_condition = 0;  // every intervention has its binding condition
  for (long long n : r.shield->by_condition) by_condition += n;
  EXPECT_EQ(by_condition, r.shield->replaced + r.shield->fallback);
  EXPECT_EQ(r.shield->by_condition[0], 0);  // "none" binds nothing
  // Recording adds an Act per terminal state: not an intervention of the episodes.
  trace::EpisodeRecorder recorder({0, 3});
  o.observer = &recorder;
  const RunResult recorded = RunEpisodes(m, shielded, o);
  EXPECT_EQ(recorded.shield->robot_steps, r.shield->robot_steps);
  EXPECT_EQ(recorded.shield->replaced, r.shield->replaced);
}

}  // namespace
}  // namespace analysis

namespace analysis {
namespace {

// Collects what an observer receives, as a rollout file would hold it.
class Collect final : public trace::TraceObserver {
 public:
  void BeginTrace(const trace::RolloutHeader& header, const model::Model&,
                  const std::string& source) override {
    rollout.header = header;
    this->source = source;
    ++begun;
  }
  void BeginEpisode(const analysis::trace::EpisodeInfo& info, std::int64_t) override {
    rollout.episodes.push_back({info, {}, false});
  }
  void Step(int env, int episode, const analysis::trace::StepRecord& step, std::int64_t) override {
    Find(env, episode).steps.push_back(step);
  }
  void EndTrace(const trace::TraceEnd& e) override {
    end = e;
    ++ended;
  }
  void EndEpisode(int env, int episode, int steps, std::int64_t) override {
    analysis::trace::Episode& e = Find(env, episode);
    EXPECT_EQ(static_cast<int>(e.steps.size()), steps);
    e.complete = true;
  }
  analysis::trace::Episode& Find(int env, int episode) {
    for (analysis::trace::Episode& e : rollout.episodes) {
      if (e.info.env == env && e.info.episode == episode) return e;
    }
    ADD_FAILURE() << "record of an episode never begun";
    return rollout.episodes.front();
  }
  analysis::trace::Rollout rollout;
  std::string source;
  trace::TraceEnd end;
  int begun = 0, ended = 0;
};

TEST(RunnerTest, AnObserverGetsExactlyTheRecordsAWriterWrites) {
  const model::Model m = Train(30);
  RunOptions o;
  o.episodes = 5;
  o.max_batch = 2;
  std::stringstream file;
  analysis::trace::TraceWriter writer(file);
  Collect observed;
  trace::FanOut both({&writer, &observed});
  o.observer = &both;
  RunEpisodes(m, Team("prioritized"), o);
  analysis::trace::Rollout written = analysis::trace::ReadRollout(file, "mem");
  std::string why;
  EXPECT_TRUE(analysis::trace::SameRolloutData(written, observed.rollout, &why)) << why;
  EXPECT_EQ(observed.rollout.episodes.size(), 5u);
  EXPECT_EQ(observed.begun, 1);
  EXPECT_EQ(observed.ended, 1);
  EXPECT_EQ(observed.source, FreshSource(m, Team("prioritized"), o.seed));
  EXPECT_EQ(observed.end.episodes, 5);
  EXPECT_EQ(observed.end.steps, 5 * (m.episode_steps + 1));
  EXPECT_EQ(observed.end.error_kind, trace::TraceError::kNone);
  // Replaying the file gives the observer the same records again, on the same scenario.
  Collect replayed;
  const model::Model back = trace::CompileTraceScenario(written.header, "mem");
  EXPECT_EQ(back.fingerprint, m.fingerprint);
  trace::FeedRollout(written, back, "mem", replayed);
  EXPECT_TRUE(analysis::trace::SameRolloutData(written, replayed.rollout, &why)) << why;
}

TEST(RunnerTest, ATeamFactoryBuildsTheTeam) {
  const model::Model m = Train(10);
  RunOptions o;
  o.episodes = 3;
  int calls = 0;
  o.make_team = [&calls](const policy::TeamSpec& spec, const model::Model& model, int n) {
    ++calls;
    EXPECT_EQ(n, 3);
    return policy::MakeTeam(spec, model, n);
  };
  RunEpisodes(m, Team("greedy"), o);
  EXPECT_EQ(calls, 1);
  o.make_team = [](const policy::TeamSpec&, const model::Model&, int) {
    return std::unique_ptr<policy::TeamPolicy>();
  };
  EXPECT_THROW(RunEpisodes(m, Team("greedy"), o), std::logic_error);
}

// Completion time: the first state in which every transportable object is delivered, checked
// against the recorded delivery flags of the same run.
TEST(RunnerTest, CompletionTimeIsTheFirstStepWithEverythingDelivered) {
  model::ScenarioSpec spec = model::LoadScenario("eval_2L1M1H_3R");
  spec.objects = {.light = 2, .medium = 0, .heavy = 1};
  const model::Model m = model::Compile(spec);
  RunOptions o;
  o.episodes = 16;
  Collect observed;
  o.observer = &observed;
  const RunResult r = RunEpisodes(m, Team("greedy"), o);
  int completed = 0;
  for (int k = 0; k < o.episodes; ++k) {
    const analysis::trace::Episode& ep = observed.rollout.episodes[k];
    int first = -1;
    for (const analysis::trace::StepRecord& s : ep.steps) {
      bool all = true;
      for (int l = 0; l < m.num_objects; ++l) all = all && (ep.info.classes[l] == "heavy" || s.objects[l].delivered);
      if (all) {
        first = s.t;
        break;
      }
    }
    if (first < 0) {
      EXPECT_TRUE(std::isnan(r.outcomes[k].completion_s)) << k;
    } else {
      ++completed;
      EXPECT_NEAR(r.outcomes[k].completion_s, first * 0.1, 1e-6) << k;
    }
  }
  EXPECT_GT(completed, 0);  // greedy delivers two light objects in some episodes
  const TransportMetrics tm = ComputeMetrics(r.outcomes);
  EXPECT_EQ(tm.completed, completed);
  EXPECT_TRUE(std::isfinite(tm.completion_s.value));
}

}  // namespace
}  // namespace analysis
