// The trainer's curriculum starts: the lower actor of another run's policy file
// (TrainConfig::init_lower_from), checked against this run's shape, a warm start from another
// run's checkpoint (TrainConfig::init_from), and imitation of the scripted allocation
// (TrainConfig::imitation_iterations).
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

// Every tensor of a serialized archive (entries and sub-archives, in key order), flat.
torch::Tensor Flat(torch::serialize::InputArchive& a) {
  std::vector<torch::Tensor> all;
  for (const std::string& key : a.keys()) {
    torch::Tensor t;
    torch::serialize::InputArchive sub;
    if (a.try_read(key, t)) {
      all.push_back(t.flatten().to(torch::kDouble));
    } else if (a.try_read(key, sub)) {
      all.push_back(Flat(sub));
    }
  }
  return all.empty() ? torch::zeros({0}, torch::kDouble) : torch::cat(all);
}

torch::Tensor Entry(const fs::path& checkpoint, const std::string& key) {
  torch::serialize::InputArchive a, sub;
  a.load_from(checkpoint.string());
  torch::Tensor t;
  if (a.try_read(key, t)) return t.flatten().to(torch::kDouble);
  a.read(key, sub);
  return Flat(sub);
}

// A warm start takes the checkpoint's actors, critics, optimizer states and value normalizers,
// and nothing of its progress: iteration and env-steps start at 0.
TEST_F(InitLowerTest, AWarmStartTakesEveryNetworkOfTheCheckpointButNotItsCounters) {
  const model::Model m = tihdp_testing::MakeModel(2, 1, 1, 0, 20);
  std::unique_ptr<Trainer> a = MakeTrainer(m, Small(3));
  for (int k = 0; k < 3; ++k) a->RunIteration();
  a->SaveCheckpoint(dir_ / "a.pt");
  a->SavePolicy(dir_ / "a_policy.pt");

  TrainConfig c = Small(5);
  c.init_from = (dir_ / "a.pt").string();
  c.imitation_iterations = 2;  // settings of the new run's own
  c.lr = 3e-4;
  std::unique_ptr<Trainer> b = MakeTrainer(m, c);
  EXPECT_EQ(b->iteration(), 0);
  EXPECT_EQ(b->env_steps(), 0);
  b->SaveCheckpoint(dir_ / "b.pt");
  b->SavePolicy(dir_ / "b_policy.pt");
  EXPECT_TRUE(torch::equal(LowerWeights(dir_ / "b_policy.pt"), LowerWeights(dir_ / "a_policy.pt")));
  for (const char* key : {"actor_hi", "actor_lo", "critic_hi", "critic_lo", "actor_opt_hi",
                          "actor_opt_lo", "critic_opt_hi", "critic_opt_lo", "value_norm_hi",
                          "value_norm_lo"}) {
    SCOPED_TRACE(key);
    const torch::Tensor ta = Entry(dir_ / "a.pt", key), tb = Entry(dir_ / "b.pt", key);
    ASSERT_GT(ta.numel(), 0);
    // libtorch keys an optimizer's per-parameter state by the tensor's address, so its entries
    // come back in another order: compare the optimizers' values as sorted sets.
    const bool optimizer = std::string(key).find("_opt_") != std::string::npos;
    EXPECT_TRUE(optimizer ? torch::equal(std::get<0>(ta.sort()), std::get<0>(tb.sort()))
                          : torch::equal(ta, tb));
  }
  // The optimizers keep this run's learning rate, not the checkpoint's (libtorch 1.13's
  // Optimizer::load restores only the per-parameter state; this guards a later version).
  for (const char* key : {"actor_opt_hi", "actor_opt_lo", "critic_opt_hi", "critic_opt_lo"}) {
    for (const fs::path& file : {dir_ / "a.pt", dir_ / "b.pt"}) {
      torch::serialize::InputArchive archive, opt, group, options;
      archive.load_from(file.string());
      archive.read(key, opt);
      torch::serialize::InputArchive groups;
      opt.read("param_groups", groups);  // libtorch nests "param_groups/0" in "param_groups"
      groups.read("param_groups/0", group);
      group.read("options", options);
      c10::IValue lr;
      options.read("lr", lr);
      EXPECT_EQ(lr.toDouble(), file == dir_ / "a.pt" ? Small(3).lr : 3e-4) << key << " " << file;
    }
  }
  // A fresh run of the same config differs (so the comparison above can fail).
  c.init_from.clear();
  MakeTrainer(m, c)->SaveCheckpoint(dir_ / "cold.pt");
  EXPECT_FALSE(torch::equal(Entry(dir_ / "a.pt", "critic_hi"), Entry(dir_ / "cold.pt", "critic_hi")));
  EXPECT_FALSE(torch::equal(Entry(dir_ / "a.pt", "value_norm_lo"),
                            Entry(dir_ / "cold.pt", "value_norm_lo")));
  // It trains on from there.
  EXPECT_NO_THROW(b->RunIteration());
  EXPECT_EQ(b->iteration(), 1);

  // With init_lower_from too, that file's lower actor replaces the checkpoint's, and the
  // checkpoint gives the rest.
  MakeTrainer(m, Small(7))->SavePolicy(dir_ / "other.pt");
  c.init_from = (dir_ / "a.pt").string();
  c.init_lower_from = (dir_ / "other.pt").string();
  MakeTrainer(m, c)->SaveCheckpoint(dir_ / "both.pt");
  EXPECT_TRUE(torch::equal(Entry(dir_ / "both.pt", "actor_lo"), Entry(dir_ / "other.pt", "actor_lo")));
  EXPECT_FALSE(torch::equal(Entry(dir_ / "both.pt", "actor_lo"), Entry(dir_ / "a.pt", "actor_lo")));
  EXPECT_TRUE(torch::equal(Entry(dir_ / "both.pt", "actor_hi"), Entry(dir_ / "a.pt", "actor_hi")));
  EXPECT_TRUE(torch::equal(Entry(dir_ / "both.pt", "critic_lo"), Entry(dir_ / "a.pt", "critic_lo")));
}

TEST_F(InitLowerTest, AWarmStartFromAMismatchingFileIsBadInputNamingWhatDiffers) {
  const model::Model m = tihdp_testing::MakeModel(2, 1, 1, 0, 20);
  std::unique_ptr<Trainer> a = MakeTrainer(m, Small(3));
  a->SaveCheckpoint(dir_ / "a.pt");
  a->SavePolicy(dir_ / "a_policy.pt");
  auto message = [&](const model::Model& model, TrainConfig c) -> std::string {
    try {
      MakeTrainer(model, c);
    } catch (const std::invalid_argument& e) {
      return e.what();
    }
    return "(no throw)";
  };
  const std::string what = "init_from '" + (dir_ / "a.pt").string() + "': ";
  TrainConfig c = Small(3);
  c.init_from = (dir_ / "a.pt").string();
  c.method = Method::kTihdpNoCom;
  EXPECT_THAT(message(m, c), HasSubstr(what + "its method is tihdp, this run's tihdp-nocom"));
  c = Small(3);
  c.init_from = (dir_ / "a.pt").string();
  c.critic_hidden = {32};
  EXPECT_THAT(message(m, c), HasSubstr(what + "its critic_hidden is [16], this run's [32]"));
  c = Small(3);
  c.init_from = (dir_ / "a.pt").string();
  c.obs.delivery_bonus = 1.0f;
  EXPECT_THAT(message(m, c), HasSubstr(what + "its obs.delivery_bonus is"));
  c = Small(3);
  c.init_from = (dir_ / "a.pt").string();
  EXPECT_THAT(message(tihdp_testing::MakeModel(3, 1, 1, 0, 20), c), HasSubstr(what));
  c.init_from = (dir_ / "a_policy.pt").string();
  EXPECT_THAT(message(m, c), HasSubstr("a policy file, not a training checkpoint"));
  c.init_from = (dir_ / "missing.pt").string();
  EXPECT_THAT(message(m, c), HasSubstr("init_from '" + (dir_ / "missing.pt").string() + "'"));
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
