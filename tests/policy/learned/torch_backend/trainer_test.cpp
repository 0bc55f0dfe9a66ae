// The trainer's curriculum start (TrainConfig::init_lower_from): the lower actor of another
// run's policy file, checked against this run's shape.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <torch/torch.h>
#include <unistd.h>

#include <filesystem>
#include <string>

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

}  // namespace
}  // namespace policy
