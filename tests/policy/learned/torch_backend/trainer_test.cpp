// The trainer's curriculum starts: the lower actor of another run's policy file
// (TrainConfig::init_lower_from), checked against this run's shape, and imitation of the
// scripted allocation (TrainConfig::imitation_iterations).
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <torch/torch.h>
#include <unistd.h>

#include <filesystem>
#include <string>
#include <vector>

#include "policy/learned/policy_file.h"
#include "policy/learned/torch_backend/nets.h"
#include "policy/learned/trainer.h"
#include "tests/common/model_fixtures.h"

namespace policy {
namespace {

using ::testing::HasSubstr;
namespace fs = std::filesystem;

class InitLowerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("tihdp_init_lower_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  static TrainConfig Small(std::uint64_t seed) {
    TrainConfig c;
    c.num_envs = 2;
    c.minibatches = 1;
    c.epochs = 1;
    c.actor_hidden = {16, 8};
    c.lstm_size = 8;
    c.critic_hidden = {16};
    c.seed = seed;
    return c;
  }

  // The lower actor of a policy file, as one flat vector of its parameters and buffers.
  static torch::Tensor LowerWeights(const fs::path& file) {
    PolicyInfo info;
    nets::PolicyNetworks n = nets::ReadPolicy(file, info);
    std::vector<torch::Tensor> all;
    for (const auto& p : n.lo->named_parameters()) all.push_back(p.value().flatten());
    for (const auto& b : n.lo->named_buffers()) all.push_back(b.value().flatten().to(torch::kFloat));
    return torch::cat(all);
  }

  fs::path dir_;
};

// A lower layer trained on one robot and one object starts a run on 3 robots and 4 objects:
// that run's policy file holds exactly the source's lower actor, and its own higher actor.
TEST_F(InitLowerTest, TheRunStartsFromTheFilesLowerActor) {
  const model::Model one = tihdp_testing::MakeModel(1, 1, 0, 0, 20);
  std::unique_ptr<Trainer> a = MakeTrainer(one, Small(3));
  for (int k = 0; k < 3; ++k) a->RunIteration();  // weights away from any fresh init
  a->SavePolicy(dir_ / "one.pt");

  const model::Model big = tihdp_testing::MakeModel(3, 2, 1, 1, 20);
  TrainConfig c = Small(5);
  c.init_lower_from = (dir_ / "one.pt").string();
  MakeTrainer(big, c)->SavePolicy(dir_ / "warm.pt");
  c.init_lower_from.clear();
  MakeTrainer(big, c)->SavePolicy(dir_ / "cold.pt");

  const torch::Tensor src = LowerWeights(dir_ / "one.pt");
  EXPECT_TRUE(torch::equal(LowerWeights(dir_ / "warm.pt"), src));
  EXPECT_FALSE(torch::equal(LowerWeights(dir_ / "cold.pt"), src));
  EXPECT_EQ(ReadPolicyInfo(dir_ / "warm.pt").config.init_lower_from, (dir_ / "one.pt").string());
}

// A resumed run takes its weights from the checkpoint: the start file may be gone (a run
// folder copied to another machine).
TEST_F(InitLowerTest, AResumedRunNeedsNoStartFile) {
  const model::Model one = tihdp_testing::MakeModel(1, 1, 0, 0, 20);
  MakeTrainer(one, Small(3))->SavePolicy(dir_ / "one.pt");
  TrainConfig c = Small(5);
  c.init_lower_from = (dir_ / "one.pt").string();
  std::unique_ptr<Trainer> a = MakeTrainer(one, c);
  a->RunIteration();
  a->SaveCheckpoint(dir_ / "checkpoint.pt");
  fs::remove(dir_ / "one.pt");
  std::unique_ptr<Trainer> b = ResumeTrainer(one, dir_ / "checkpoint.pt");
  EXPECT_EQ(b->iteration(), 1);
  EXPECT_EQ(b->config().init_lower_from, c.init_lower_from);
}

TEST_F(InitLowerTest, AMismatchingOrMissingFileIsBadInputNamingWhatDiffers) {
  const model::Model m = tihdp_testing::MakeModel(1, 1, 0, 0, 20);
  MakeTrainer(m, Small(3))->SavePolicy(dir_ / "small.pt");
  auto message = [&](TrainConfig c) -> std::string {
    try {
      MakeTrainer(m, c);
    } catch (const std::invalid_argument& e) {
      return e.what();
    }
    return "(no throw)";
  };
  TrainConfig c = Small(3);
  c.init_lower_from = (dir_ / "small.pt").string();
  c.actor_hidden = {16, 16};
  EXPECT_THAT(message(c), HasSubstr("its actors are [16, 8], this run's [16, 16]"));
  c = Small(3);
  c.init_lower_from = (dir_ / "small.pt").string();
  c.obs.pos_scale = 0.25f;
  EXPECT_THAT(message(c), HasSubstr("obs.pos_scale"));
  c = Small(3);
  c.init_lower_from = (dir_ / "missing.pt").string();
  EXPECT_THAT(message(c), HasSubstr("init_lower_from '" + (dir_ / "missing.pt").string() + "'"));
}

// Imitation iterations fit the higher actor to the scripted allocation (its negative
// log-likelihood falls well below that of the initial, near-uniform bits) while the hierarchy
// follows the scripted targets exactly; PPO takes over after them.
TEST(ImitationTest, TheHigherActorLearnsTheScriptedAllocationThenPpoTakesOver) {
  const model::Model m = tihdp_testing::MakeModel(2, 2, 0, 0, 40);
  TrainConfig c;
  c.num_envs = 4;
  c.minibatches = 2;
  c.actor_hidden = {32, 32};
  c.lstm_size = 16;
  c.critic_hidden = {32};
  c.imitation_iterations = 10;
  std::unique_ptr<Trainer> t = MakeTrainer(m, c);
  std::vector<IterationLog> logs;
  for (int q = 0; q < 11; ++q) logs.push_back(t->RunIteration());
  for (int q = 0; q < 10; ++q) {
    EXPECT_TRUE(logs[q].imitation) << q;
    EXPECT_EQ(logs[q].teacher_agreement, 1.0) << q;
    EXPECT_EQ(logs[q].approx_kl[0], 0.0) << q;
    EXPECT_GT(logs[q].approx_kl[1], 0.0) << q;  // the lower layer runs PPO throughout
  }
  // K + 2 = 5 bits near p = 0.5 at the start: about 5 ln 2 = 3.5 nats.
  EXPECT_GT(logs[0].policy_loss[0], 2.5);
  EXPECT_LT(logs[9].policy_loss[0], 0.6 * logs[0].policy_loss[0]);
  EXPECT_FALSE(logs[10].imitation);
  EXPECT_EQ(logs[10].teacher_agreement, 0.0);
  EXPECT_GT(logs[10].approx_kl[0], 0.0);
}

}  // namespace
}  // namespace policy
