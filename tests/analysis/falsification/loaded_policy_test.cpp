// A policy is loaded once (policy/learned/loaded_policy.h): episodes and the falsifier, which
// build a team per run and per candidate, run a learned team from the loaded policy after its
// file is gone, so none of them opens the file again.

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <string>

#include "analysis/falsification/falsifier.h"
#include "analysis/run/runner.h"
#include "model/spec_yaml.h"
#include "policy/learned/loaded_policy.h"
#include "policy/learned/trainer.h"

namespace analysis::falsification {
namespace {

namespace fs = std::filesystem;
namespace spec = analysis::specifications;

model::Model Tiny() {
  return model::Compile(model::LoadSpecFromString(
      "version: 1\nname: tiny_1L1M_2R\nrobots: {count: 2}\nobjects: {light: 1, medium: 1}\n"
      "task: {episode_steps: 20}\n",
      "tiny.yaml"));
}

TEST(LoadedPolicy, EpisodesAndTheFalsifierRunAfterTheFileIsGone) {
  const model::Model m = Tiny();
  policy::TrainConfig c;
  c.actor_hidden = {8};
  c.lstm_size = 4;
  c.critic_hidden = {8};
  c.num_envs = 2;
  c.minibatches = 1;
  const fs::path file =
      fs::temp_directory_path() / ("tihdp_loaded_once_" + std::to_string(::getpid()) + ".pt");
  policy::MakeTrainer(m, c)->SavePolicy(file);

  policy::TeamSpec team;
  team.name = "learned";
  team.policy_file = file.string();
  team.policy = policy::LoadPolicy(file);
  ASSERT_TRUE(fs::remove(file));

  RunOptions run;
  run.episodes = 3;
  run.max_batch = 2;
  const RunResult r = RunEpisodes(m, team, run);
  EXPECT_EQ(r.outcomes.size(), 3u);

  FalsifyOptions o;
  o.spec = "robot_clearance";
  o.search.budget = 3;
  const FalsificationReport f =
      Falsify(m, team, spec::LoadSpecifications("default"), o, run);
  ASSERT_TRUE(f.optimizer);
  EXPECT_EQ(f.optimizer->rollouts, 3);
  EXPECT_EQ(f.replay_robustness, f.worst_robustness);

  // Without the loaded policy the team would read the file, which is gone: the test above
  // proves something.
  policy::TeamSpec unloaded = team;
  unloaded.policy = nullptr;
  EXPECT_THROW(RunEpisodes(m, unloaded, run), std::invalid_argument);
}

TEST(LoadedPolicy, ASpecWhoseLoadedPolicyIsAnotherFileIsRefused) {
  const model::Model m = Tiny();
  policy::TrainConfig c;
  c.actor_hidden = {8};
  c.lstm_size = 4;
  c.critic_hidden = {8};
  c.num_envs = 2;
  c.minibatches = 1;
  const fs::path file =
      fs::temp_directory_path() / ("tihdp_loaded_other_" + std::to_string(::getpid()) + ".pt");
  policy::MakeTrainer(m, c)->SavePolicy(file);
  policy::TeamSpec team;
  team.name = "learned";
  team.policy_file = "other.pt";
  team.policy = policy::LoadPolicy(file);
  fs::remove(file);
  try {
    policy::ValidateTeamSpec(team);
    ADD_FAILURE() << "accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("policy file 'other.pt', but the loaded policy is '" +
                                               file.string() + "'"));
  }
}

}  // namespace
}  // namespace analysis::falsification
