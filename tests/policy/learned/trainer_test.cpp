// MAPPO trainer: an honest learning test on a tiny scenario, exact resume, and policy files.
#include "policy/learned/trainer.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <sys/resource.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <numeric>
#include <string>

#include "policy/learned/hierarchy.h"
#include "policy/learned/learned_team.h"
#include "policy/learned/observations.h"
#include "policy/learned/policy_file.h"
#include "policy/team_policy.h"
#include "sim/step.h"
#include "tests/common/model_fixtures.h"

namespace policy {
namespace {

namespace fs = std::filesystem;

fs::path TempDir(const std::string& name) {
  const fs::path p = fs::temp_directory_path() /
                     ("tihdp_trainer_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(p);
  fs::create_directories(p);
  return p;
}

// The memory estimate that `tihdp train` checks before it allocates: at least the rollout
// buffers' own size, linear in the environments, and far beyond any machine for the settings
// that died on a 10 GB allocation.
TEST(TrainingMemoryTest, EstimateCoversTheRolloutBuffersAndGrowsWithTheEnvironments) {
  const model::Model m = tihdp_testing::MakeModel(3, 2, 1, 1, 400);
  TrainConfig c;  // the defaults: 32 envs
  const double T = m.episode_steps, B = double(c.num_envs) * m.num_robots;
  const double obs_hi = HigherObsSize(c.method, c.obs, m.num_robots, m.num_objects);
  const double buffers = 4 * T * B * (obs_hi + LowerObsSize());  // the two observation buffers
  const double e32 = EstimateTrainingBytes(c, m);
  EXPECT_GT(e32, 2 * buffers);  // the update copies them with the critic inputs
  EXPECT_LT(e32, 2e9);          // the default run fits a small machine
  c.num_envs = 65536;
  const double e65536 = EstimateTrainingBytes(c, m);
  EXPECT_NEAR(e65536 / e32, 2048.0, 2048.0 * 0.05);
  EXPECT_GT(e65536, 10e9);
  // A permutation per epoch and layer: 1000 epochs cost more than 4.
  c.num_envs = 32;
  c.epochs = 1000;
  EXPECT_GT(EstimateTrainingBytes(c, m), e32 + 2.0 * 996 * (T / 10) * B * 8 * 0.99);
}

TrainConfig Tiny(Method method) {
  TrainConfig c;
  c.method = method;
  c.num_envs = 16;
  c.actor_hidden = {64, 64};
  c.lstm_size = 32;
  c.critic_hidden = {64, 64};
  c.epochs = 4;
  c.minibatches = 2;
  c.lr = 1e-3;
  c.seed = 3;
  return c;
}

// One robot, one light object, 100-step episodes: the lower layer's reward rewards driving
// toward the target (e_i) and pushing it goalward. A fresh actor is near-uniform (head gain
// 0.01), so iteration 1 measures the random policy; after 40 iterations (~15 s) the return must
// be far above it. A sign flip in the surrogate or the advantages drives it down instead.
long MinorPageFaults() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_minflt;
}

// COR has one definition (sim/transport.h): a scenario without a transportable object has
// none, so training on it is refused up front instead of logging a COR of 0.
TEST(TrainerTest, AScenarioWithoutATransportableObjectIsRefused) {
  const model::Model heavy_only = tihdp_testing::MakeModel(3, 0, 0, 2, 40);
  TrainConfig config;
  EXPECT_THAT([&] { MakeTrainer(heavy_only, config); },
              ::testing::ThrowsMessage<std::invalid_argument>(
                  ::testing::HasSubstr("cannot train on it: scenario 'test' has no transportable object")));
}

// Touches every page of [p, p + bytes) through a volatile pointer (so the writes stay).
void TouchPages(void* p, std::size_t bytes) {
  volatile char* c = static_cast<volatile char*>(p);
  for (std::size_t i = 0; i < bytes; i += 4096) c[i] = 1;
}

#if defined(__SANITIZE_ADDRESS__)
// The sanitizer stage: ASan's allocator replaces glibc's and refuses its settings (mallopt
// returns 0), which the function must report rather than claim.
TEST(KeepFreedMemoryTest, ReportsThatTheSanitizersAllocatorRefuses) {
  EXPECT_FALSE(KeepFreedMemoryForReuse());
}
#else
// After KeepFreedMemoryForReuse a freed 24 MiB block serves the next allocation of that size
// without page faults. With glibc's defaults (in a fresh process, as here: the block is its own
// mmap, unmapped on free) all of its 6144 pages fault again. In a child process, since the
// setting is process-wide.
TEST(KeepFreedMemoryTest, AFreedLargeBlockIsReusedWithoutPageFaults) {
  EXPECT_EXIT(
      {
        if (!KeepFreedMemoryForReuse()) std::_Exit(2);
        constexpr std::size_t kBytes = 24u << 20;
        void* first = std::malloc(kBytes);
        if (first == nullptr) std::_Exit(3);
        TouchPages(first, kBytes);
        std::free(first);
        void* again = std::malloc(kBytes);
        if (again == nullptr) std::_Exit(3);
        const long before = MinorPageFaults();
        TouchPages(again, kBytes);
        const long faults = MinorPageFaults() - before;
        std::free(again);
        std::_Exit(faults < 600 ? 0 : 1);  // a tenth of the block's pages
      },
      ::testing::ExitedWithCode(0), "");
}
#endif

TEST(TrainerTest, LowerLayerReturnRisesWellAboveTheRandomPolicy) {
  const model::Model m = tihdp_testing::MakeModel(1, 1, 0, 0, 100);
  TrainConfig c = Tiny(Method::kTihdp);
  c.obs.approach_bonus = 1.0f;  // the paper's reward: the margins below were measured with it
  c.obs.push_shaping = 0.0f;
  c.obs.delivery_bonus = 0.0f;
  std::unique_ptr<Trainer> trainer = MakeTrainer(m, c);
  const IterationLog first = trainer->RunIteration();
  std::vector<double> last;
  for (int k = 0; k < 40; ++k) {
    const IterationLog log = trainer->RunIteration();
    ASSERT_TRUE(std::isfinite(log.policy_loss[0]) && std::isfinite(log.value_loss[1]));
    if (k >= 35) last.push_back(log.return_lo);
  }
  const double late = std::accumulate(last.begin(), last.end(), 0.0) / last.size();
  // Random: about half of the steps approach the target (e_i = 1) -> ~50 per 100 steps.
  EXPECT_LT(first.return_lo, 70.0);
  EXPECT_GT(late, first.return_lo + 20.0) << "first " << first.return_lo << ", late " << late;
  EXPECT_EQ(trainer->iteration(), 41);
  EXPECT_EQ(trainer->env_steps(), 41LL * 16 * 100);
}

// The shipped reward (ObsConfig defaults: discounted push-point shaping, the delivery bonus
// once per object) on one robot and one light object, with the layout of `train`: the random
// policy delivers nothing, and within 45 iterations (288 k env-steps, ~20 s) the robot pushes
// its object into the goal in a quarter of the episodes (measured with this seed: COR 0.25
// over iterations 41-45, rising to 0.7-0.9 by iteration 70 in a full-size run; the paper's
// terms alone stay at 0, and with the shaping's sign flipped it stays at 0 too; BENCHMARKS.md
// "Learning to push"). The undiscounted shaping learned faster here (0.56-0.88) but made
// robots park behind undelivered objects once there were several (observations.h).
TEST(TrainerTest, ShippedRewardLearnsToDeliverOnOneRobotAndOneObject) {
  const model::Model m = tihdp_testing::MakeModel(1, 1, 0, 0, 400);
  TrainConfig c = Tiny(Method::kTihdp);
  c.minibatches = TrainConfig{}.minibatches;
  ASSERT_EQ(c.obs.push_shaping, ObsConfig{}.push_shaping);
  std::unique_ptr<Trainer> trainer = MakeTrainer(m, c);
  double early = 0, late = 0;
  for (int k = 1; k <= 45; ++k) {
    const IterationLog log = trainer->RunIteration();
    if (k <= 5) early += log.cor / 5;
    if (k > 40) late += log.cor / 5;
  }
  EXPECT_LT(early, 0.1);
  EXPECT_GT(late, 0.15) << "early " << early;
}

// A run resumed from a checkpoint continues bit for bit as the uninterrupted run.
TEST(TrainerTest, ResumeContinuesExactlyAsTheUninterruptedRun) {
  const model::Model m = tihdp_testing::MakeModel(2, 1, 1, 0, 40);
  const fs::path dir = TempDir("resume");
  TrainConfig c = Tiny(Method::kTihdp);
  c.num_envs = 4;
  std::unique_ptr<Trainer> a = MakeTrainer(m, c);
  a->RunIteration();
  a->SaveCheckpoint(dir / "checkpoint.pt");
  const IterationLog a2 = a->RunIteration();
  const IterationLog a3 = a->RunIteration();
  std::unique_ptr<Trainer> b = ResumeTrainer(m, dir / "checkpoint.pt");
  EXPECT_EQ(b->iteration(), 1);
  const IterationLog b2 = b->RunIteration();
  const IterationLog b3 = b->RunIteration();
  EXPECT_EQ(a2.return_lo, b2.return_lo);
  EXPECT_EQ(a2.policy_loss[0], b2.policy_loss[0]);
  EXPECT_EQ(a3.value_loss[1], b3.value_loss[1]);
  EXPECT_EQ(a3.return_hi, b3.return_hi);
  fs::remove_all(dir);
}

// With torch_threads >= 2 the two layers update side by side; every number comes out as one
// after the other on one thread (each layer's update touches only its own networks, and the
// minibatch orders are drawn before either starts).
TEST(TrainerTest, UpdatingTheLayersSideBySideChangesNoResult) {
  const model::Model m = tihdp_testing::MakeModel(2, 1, 1, 0, 40);
  for (const Method method : {Method::kTihdp, Method::kLocal}) {
    SCOPED_TRACE(std::string(ToString(method)));
    TrainConfig c = Tiny(method);
    c.num_envs = 4;
    c.minibatches = 2;
    std::unique_ptr<Trainer> one = MakeTrainer(m, c);
    c.torch_threads = 2;
    std::unique_ptr<Trainer> two = MakeTrainer(m, c);
    for (int it = 0; it < 3; ++it) {
      const IterationLog a = one->RunIteration(), b = two->RunIteration();
      for (int k = 0; k < 2; ++k) {
        EXPECT_EQ(a.policy_loss[k], b.policy_loss[k]) << "iteration " << it << " layer " << k;
        EXPECT_EQ(a.value_loss[k], b.value_loss[k]);
        EXPECT_EQ(a.entropy[k], b.entropy[k]);
        EXPECT_EQ(a.approx_kl[k], b.approx_kl[k]);
        EXPECT_EQ(a.explained_variance[k], b.explained_variance[k]);
      }
      EXPECT_EQ(a.return_hi, b.return_hi);
      EXPECT_EQ(a.return_lo, b.return_lo);
    }
  }
}

// Under the shield (TrainConfig::shield) a run trains as any other: its iterations are finite,
// and its checkpoint resumes with the shield on.
TEST(TrainerTest, TrainsUnderTheShield) {
  const model::Model m = tihdp_testing::MakeModel(2, 1, 1, 0, 40);
  TrainConfig c = Tiny(Method::kTihdp);
  c.num_envs = 4;
  c.shield = true;
  const fs::path dir = TempDir("shield");
  std::unique_ptr<Trainer> t = MakeTrainer(m, c);
  for (int k = 0; k < 2; ++k) {
    const IterationLog l = t->RunIteration();
    EXPECT_TRUE(std::isfinite(l.return_lo) && std::isfinite(l.policy_loss[1])) << k;
  }
  t->SaveCheckpoint(dir / "checkpoint.pt");
  EXPECT_TRUE(ResumeTrainer(m, dir / "checkpoint.pt")->config().shield);
  fs::remove_all(dir);
}

// TrainConfig::bootstrap_time_limit: the first iteration's rollout is the same with and
// without it (same seed, same initial policy); only the value targets change, where the time
// limit cuts the episode (V(s_T) instead of 0), so the critics' explained variance and value
// losses differ in both layers. Seeded fault it catches: the bootstrap value left at 0 (the
// time limit terminal again).
TEST(TrainerTest, BootstrappingAtTheTimeLimitChangesOnlyTheValueTargets) {
  const model::Model m = tihdp_testing::MakeModel(2, 1, 1, 0, 40);
  TrainConfig c = Tiny(Method::kTihdp);
  c.num_envs = 4;
  const IterationLog terminal = MakeTrainer(m, c)->RunIteration();
  c.bootstrap_time_limit = true;
  const IterationLog truncated = MakeTrainer(m, c)->RunIteration();
  EXPECT_EQ(truncated.return_hi, terminal.return_hi);
  EXPECT_EQ(truncated.return_lo, terminal.return_lo);
  EXPECT_EQ(truncated.cor, terminal.cor);
  for (int k = 0; k < 2; ++k) {
    SCOPED_TRACE(k);
    EXPECT_NE(truncated.explained_variance[k], terminal.explained_variance[k]);
    EXPECT_NE(truncated.value_loss[k], terminal.value_loss[k]);
    EXPECT_TRUE(std::isfinite(truncated.value_loss[k]));
  }
}

// TrainConfig::shield_penalty: the first iteration's rollout is the same with and without it
// (same seed, same initial policy), so the higher layer's return is equal and the lower
// layer's is lower by what the shield's interventions cost. Seeded fault: the penalty's sign
// flipped (caught).
TEST(TrainerTest, TheShieldPenaltyCostsTheLowerLayerItsInterventions) {
  const model::Model m = tihdp_testing::MakeModel(8, 1, 1, 0, 40);  // crowded: the shield acts
  TrainConfig c = Tiny(Method::kTihdp);
  c.num_envs = 4;
  c.shield = true;
  const IterationLog plain = MakeTrainer(m, c)->RunIteration();
  c.shield_penalty = 100.0;  // large: the tiny run has few interventions
  const IterationLog penalized = MakeTrainer(m, c)->RunIteration();
  EXPECT_EQ(penalized.return_hi, plain.return_hi);
  EXPECT_EQ(penalized.cor, plain.cor);
  EXPECT_LT(penalized.return_lo, plain.return_lo - 0.01);
}

TEST(TrainerTest, ResumeRejectsAnotherScenario) {
  const model::Model m = tihdp_testing::MakeModel(2, 1, 1, 0, 40);
  const fs::path dir = TempDir("other");
  TrainConfig c = Tiny(Method::kLocal);
  c.num_envs = 2;
  std::unique_ptr<Trainer> a = MakeTrainer(m, c);
  a->SaveCheckpoint(dir / "checkpoint.pt");
  const model::Model other = tihdp_testing::MakeModel(3, 1, 1, 0, 40);
  try {
    ResumeTrainer(other, dir / "checkpoint.pt");
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("N = 2"), std::string::npos) << e.what();
  }
  fs::remove_all(dir);
}

// Save -> load gives the same actions, and the learned team runs through the TeamPolicy API.
TEST(TrainerTest, PolicyFileRoundTripActsIdentically) {
  const model::Model m = tihdp_testing::MakeModel(3, 2, 1, 1, 40);
  const fs::path dir = TempDir("policy");
  for (Method method : {Method::kTihdp, Method::kTihdpNoCom, Method::kLocal, Method::kGlobal}) {
    TrainConfig c = Tiny(method);
    c.num_envs = 2;
    std::unique_ptr<Trainer> t = MakeTrainer(m, c);
    t->RunIteration();
    t->SavePolicy(dir / "policy.pt");
    const PolicyInfo info = ReadPolicyInfo(dir / "policy.pt");
    EXPECT_EQ(info.config.method, method);
    EXPECT_EQ(info.iteration, 1);
    TeamSpec spec;
    spec.name = "learned";
    spec.policy_file = (dir / "policy.pt").string();
    std::vector<int> first;
    for (int run = 0; run < 2; ++run) {
      auto team = MakeTeam(spec, m, 4);
      sim::BatchState s(m, {.num_envs = 4, .seed = 9});
      sim::ResetAll(m, s);
      const std::vector<int> envs = {0, 1, 2, 3};
      team->OnEpisodeStart(m, s, envs);
      sim::Actions act(s);
      std::vector<int> seen;
      for (int step = 0; step < 20; ++step) {
        team->Act(m, s, act);
        for (int e = 0; e < 4; ++e) {
          for (int i = 0; i < 3; ++i) {
            seen.push_back(act.discrete[s.R(e, i)]);
            seen.push_back(team->Target(e, i));
          }
        }
        sim::Step(m, s, act);
      }
      if (run == 0) first = seen;
      else EXPECT_EQ(first, seen) << ToString(method);
    }
  }
  fs::remove_all(dir);
}

TEST(TrainerTest, GlobalPolicyIsNotApplicableElsewhereAndBadFilesAreNamed) {
  const model::Model m = tihdp_testing::MakeModel(3, 2, 1, 1, 40);
  const fs::path dir = TempDir("global");
  TrainConfig c = Tiny(Method::kGlobal);
  c.num_envs = 2;
  std::unique_ptr<Trainer> t = MakeTrainer(m, c);
  t->SavePolicy(dir / "policy.pt");
  TeamSpec spec;
  spec.name = "learned";
  spec.policy_file = (dir / "policy.pt").string();
  const model::Model other = tihdp_testing::MakeModel(3, 3, 1, 1, 40);
  try {
    MakeTeam(spec, other, 1);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("not applicable"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("M = 5"), std::string::npos) << e.what();
  }
  { std::ofstream(dir / "junk.pt") << "not a torch file"; }
  spec.policy_file = (dir / "junk.pt").string();
  try {
    MakeTeam(spec, m, 1);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("junk.pt"), std::string::npos) << e.what();
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace policy
