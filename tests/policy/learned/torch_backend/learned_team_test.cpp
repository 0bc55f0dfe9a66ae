// The learned team (policy/learned/torch_backend/learned_team.cpp) through the public API:
// its recurrent state, its layers' state and its random streams are reset per environment on
// OnEpisodeStart, and its team seed draws its robot-control commands.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <set>
#include <vector>

#include "policy/learned/trainer.h"
#include "policy/team_policy.h"
#include "policy/team_spec.h"
#include "sim/step.h"
#include "tests/common/model_fixtures.h"

namespace policy {
namespace {

namespace fs = std::filesystem;

// Per step of one env: every robot's discrete action and target.
using Trace = std::vector<std::vector<int>>;

void Record(TeamPolicy& team, const sim::BatchState& s, const sim::Actions& act, int env,
            int robots, Trace& out) {
  std::vector<int> row;
  for (int i = 0; i < robots; ++i) {
    row.push_back(act.discrete[s.R(env, i)]);
    row.push_back(team.Target(env, i));
  }
  out.push_back(row);
}

// An untrained policy of small networks (its file is written in well under a second).
TrainConfig SmallConfig(Method method) {
  TrainConfig c;
  c.method = method;
  c.num_envs = 2;
  c.minibatches = 1;
  c.actor_hidden = {32, 32};
  c.lstm_size = 16;
  c.critic_hidden = {32};
  return c;
}

// Env 1 is restarted (ResetEnvWithSeed to env 0's first episode + OnEpisodeStart({1})) after
// K steps: its next K actions must replay env 0's first K exactly (the LSTM rows of env 1
// start from zero again), while env 0 acts as in a run without the restart.
TEST(LearnedTeamTest, OnEpisodeStartResetsTheRecurrentStateOfThoseEnvsOnly) {
  const model::Model m = tihdp_testing::MakeModel(3, 2, 1, 1, 200);
  const fs::path dir = fs::temp_directory_path() /
                       ("tihdp_learned_team_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  for (Method method : {Method::kTihdp, Method::kLocal}) {
    std::unique_ptr<Trainer> trainer = MakeTrainer(m, SmallConfig(method));
    trainer->SavePolicy(dir / "policy.pt");
    TeamSpec spec;
    spec.name = "learned";
    spec.policy_file = (dir / "policy.pt").string();
    constexpr int K = 25;
    const std::vector<int> both = {0, 1}, one = {1};
    Trace with_restart[2], reference0;
    for (int run = 0; run < 2; ++run) {
      std::unique_ptr<TeamPolicy> team = MakeTeam(spec, m, 2);
      sim::BatchState s(m, {.num_envs = 2, .seed = 5});
      sim::ResetAll(m, s);
      const std::uint64_t seed0 = s.episode_seed(0);
      ASSERT_NE(seed0, s.episode_seed(1));
      team->OnEpisodeStart(m, s, both);
      sim::Actions act(s);
      for (int step = 0; step < 2 * K; ++step) {
        if (run == 0 && step == K) {
          sim::ResetEnvWithSeed(m, s, 1, seed0);
          team->OnEpisodeStart(m, s, one);
        }
        team->Act(m, s, act);
        if (run == 0) {
          for (int e = 0; e < 2; ++e) Record(*team, s, act, e, 3, with_restart[e]);
        } else {
          Record(*team, s, act, 0, 3, reference0);
        }
        sim::Step(m, s, act, nullptr, {.auto_reset = false});
      }
    }
    const std::string name(ToString(method));
    // Env 0 is untouched by env 1's restart.
    EXPECT_EQ(with_restart[0], reference0) << name;
    // Env 1 after its restart replays env 0's first K steps.
    const Trace first0(with_restart[0].begin(), with_restart[0].begin() + K);
    const Trace after1(with_restart[1].begin() + K, with_restart[1].end());
    EXPECT_EQ(after1, first0) << name;
    // The replay is not trivially constant.
    EXPECT_GT(std::set<std::vector<int>>(first0.begin(), first0.end()).size(), 1u) << name;
  }
  fs::remove_all(dir);
}

// The robot-control layer samples its commands from the team seed's streams: the same seed acts
// the same, another seed otherwise (with the same networks, layouts and targets to start).
TEST(LearnedTeamTest, TheTeamSeedDrawsTheRobotControlCommands) {
  const model::Model m = tihdp_testing::MakeModel(3, 2, 1, 1, 200);
  const fs::path dir = fs::temp_directory_path() /
                       ("tihdp_learned_team_seed_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  MakeTrainer(m, SmallConfig(Method::kTihdp))->SavePolicy(dir / "policy.pt");
  const auto run = [&](std::uint64_t team_seed) {
    TeamSpec spec;
    spec.name = "learned";
    spec.policy_file = (dir / "policy.pt").string();
    spec.seed = team_seed;
    std::unique_ptr<TeamPolicy> team = MakeTeam(spec, m, 1);
    sim::BatchState s(m, {.num_envs = 1, .seed = 5});
    sim::ResetAll(m, s);
    team->OnEpisodeStart(m, s, std::vector<int>{0});
    sim::Actions act(s);
    Trace trace;
    for (int step = 0; step < 20; ++step) {
      team->Act(m, s, act);
      Record(*team, s, act, 0, 3, trace);
      sim::Step(m, s, act, nullptr, {.auto_reset = false});
    }
    return trace;
  };
  const Trace a = run(1);
  EXPECT_EQ(run(1), a);
  EXPECT_NE(run(2), a);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace policy
