#include "policy/learned/train_config.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <vector>

namespace policy {
namespace {

using ::testing::HasSubstr;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

template <typename F>
std::string Message(F&& f) {
  try {
    f();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "(no throw)";
}

std::string ValidateMessage(const TrainConfig& c) {
  return Message([&] { ValidateTrainConfig(c); });
}

std::string ParseMessage(const std::string& text) {
  return Message([&] { TrainConfigFromJson(text, "cfg.json"); });
}

// Every field differs from its default (and fits the bounds).
TrainConfig NonDefault() {
  TrainConfig c;
  c.method = Method::kTihdpNoCom;  // imitation_iterations needs a TIHDP method
  c.obs = {.j_robots = 4, .k_objects = 5, .pos_scale = 0.3f, .near_m = 0.35f,
           .approach_bonus = 0.25f,
           .push_shaping = 0.5f,
           .delivery_bonus = 2.5f};
  c.k_phi = 0.37;
  c.actor_hidden = {32, 16};
  c.lstm_size = 48;
  c.critic_hidden = {128, 64, 7};
  c.num_envs = 12;
  c.seed = 18'000'000'000'000'000'001ull;  // above int64's range
  c.lr = 3.3e-4;
  c.adam_eps = 2e-8;
  c.epochs = 7;
  c.minibatches = 3;
  c.clip = 0.15;
  c.value_clip = 0.3;
  c.gamma = 0.97;
  c.gae_lambda = 0.9;
  c.entropy_coef = 0.003;
  c.value_coef = 0.5;
  c.huber_delta = 4.5;
  c.max_grad_norm = 0.7;
  c.chunk_length = 20;
  c.value_norm = false;
  c.bootstrap_time_limit = true;
  c.total_env_steps = 5'000'000'000LL;  // above int's range
  c.torch_threads = 2;
  c.sim_threads = 3;
  c.checkpoint_every = 9;
  c.init_lower_from = "runs/one/policy.pt";
  c.init_from = "runs/a/checkpoint.pt";
  c.imitation_iterations = 40;
  c.shield = true;
  c.shield_penalty = 0.25;
  return c;
}

void ExpectSameConfig(const TrainConfig& a, const TrainConfig& b) {
  EXPECT_EQ(a.method, b.method);
  EXPECT_EQ(a.obs.j_robots, b.obs.j_robots);
  EXPECT_EQ(a.obs.k_objects, b.obs.k_objects);
  EXPECT_EQ(a.obs.pos_scale, b.obs.pos_scale);
  EXPECT_EQ(a.obs.near_m, b.obs.near_m);
  EXPECT_EQ(a.obs.approach_bonus, b.obs.approach_bonus);
  EXPECT_EQ(a.obs.push_shaping, b.obs.push_shaping);
  EXPECT_EQ(a.obs.delivery_bonus, b.obs.delivery_bonus);
  EXPECT_EQ(a.k_phi, b.k_phi);
  EXPECT_EQ(a.actor_hidden, b.actor_hidden);
  EXPECT_EQ(a.lstm_size, b.lstm_size);
  EXPECT_EQ(a.critic_hidden, b.critic_hidden);
  EXPECT_EQ(a.num_envs, b.num_envs);
  EXPECT_EQ(a.seed, b.seed);
  EXPECT_EQ(a.lr, b.lr);
  EXPECT_EQ(a.adam_eps, b.adam_eps);
  EXPECT_EQ(a.epochs, b.epochs);
  EXPECT_EQ(a.minibatches, b.minibatches);
  EXPECT_EQ(a.clip, b.clip);
  EXPECT_EQ(a.value_clip, b.value_clip);
  EXPECT_EQ(a.gamma, b.gamma);
  EXPECT_EQ(a.gae_lambda, b.gae_lambda);
  EXPECT_EQ(a.entropy_coef, b.entropy_coef);
  EXPECT_EQ(a.value_coef, b.value_coef);
  EXPECT_EQ(a.huber_delta, b.huber_delta);
  EXPECT_EQ(a.max_grad_norm, b.max_grad_norm);
  EXPECT_EQ(a.chunk_length, b.chunk_length);
  EXPECT_EQ(a.value_norm, b.value_norm);
  EXPECT_EQ(a.bootstrap_time_limit, b.bootstrap_time_limit);
  EXPECT_EQ(a.total_env_steps, b.total_env_steps);
  EXPECT_EQ(a.torch_threads, b.torch_threads);
  EXPECT_EQ(a.sim_threads, b.sim_threads);
  EXPECT_EQ(a.checkpoint_every, b.checkpoint_every);
  EXPECT_EQ(a.init_lower_from, b.init_lower_from);
  EXPECT_EQ(a.imitation_iterations, b.imitation_iterations);
  EXPECT_EQ(a.init_from, b.init_from);
  EXPECT_EQ(a.shield, b.shield);
  EXPECT_EQ(a.shield_penalty, b.shield_penalty);
}

TEST(MethodTest, NamesRoundTripAndUnknownListsKnown) {
  for (const Method m : {Method::kTihdp, Method::kTihdpNoCom, Method::kLocal, Method::kGlobal}) {
    EXPECT_EQ(ParseMethod(ToString(m)), m) << ToString(m);
  }
  EXPECT_EQ(ToString(Method::kTihdpNoCom), "tihdp-nocom");
  EXPECT_EQ(Message([] { ParseMethod("TIHDP"); }),
            "unknown method \"TIHDP\" (known: tihdp, tihdp-nocom, local, global)");
}

TEST(TrainConfigJsonTest, RoundTripsEveryField) {
  const TrainConfig c = NonDefault();
  ASSERT_NO_THROW(ValidateTrainConfig(c));
  const std::string text = TrainConfigToJson(c);
  ExpectSameConfig(TrainConfigFromJson(text, "cfg.json"), c);
  // And the defaults.
  ExpectSameConfig(TrainConfigFromJson(TrainConfigToJson(TrainConfig{}), "d"), TrainConfig{});
}

TEST(TrainConfigJsonTest, WritesEveryFieldReadably) {
  const std::string text = TrainConfigToJson(NonDefault());
  const nlohmann::json j = nlohmann::json::parse(text);
  EXPECT_EQ(j.size(), 32u);
  EXPECT_EQ(j.at("bootstrap_time_limit"), true);
  EXPECT_EQ(j.at("shield_penalty"), 0.25);
  EXPECT_EQ(j.at("shield"), true);
  EXPECT_EQ(j.at("init_from"), "runs/a/checkpoint.pt");
  EXPECT_EQ(j.at("method"), "tihdp-nocom");
  EXPECT_EQ(j.at("imitation_iterations"), 40);
  ASSERT_TRUE(j.at("obs").is_object());
  EXPECT_EQ(j.at("obs").size(), 7u);
  EXPECT_EQ(j.at("obs").at("k_objects"), 5);
  EXPECT_EQ(j.at("seed").get<std::uint64_t>(), 18'000'000'000'000'000'001ull);
  // Floats are written as their shortest decimal, pretty-printed.
  EXPECT_THAT(text, HasSubstr("\"pos_scale\": 0.3,\n    \"near_m\": 0.35,\n    \"approach_bonus\": 0.25,\n    \"push_shaping\": 0.5,\n    \"delivery_bonus\": 2.5\n"));
  EXPECT_THAT(text, HasSubstr("\n  \"lr\": 0.00033,\n"));
  EXPECT_THAT(text, HasSubstr("\"actor_hidden\": [\n    32,\n    16\n  ]"));
}

TEST(TrainConfigJsonTest, MissingKeysKeepDefaults) {
  ExpectSameConfig(TrainConfigFromJson("{}", "cfg.json"), TrainConfig{});
  const TrainConfig c =
      TrainConfigFromJson(R"({"lr": 0.001, "obs": {"k_objects": 4}, "seed": 5})", "cfg.json");
  TrainConfig want;
  want.lr = 0.001;
  want.obs.k_objects = 4;
  want.seed = 5;
  ExpectSameConfig(c, want);
}

// ReadTrainConfigJson checks keys and types but leaves the values to the caller (flags may
// complete them); FromJson validates the result.
TEST(TrainConfigJsonTest, ReadLeavesValidationToTheCaller) {
  const std::string text = R"({"shield_penalty": 0.1})";
  EXPECT_DOUBLE_EQ(ReadTrainConfigJson(text, "cfg.json").shield_penalty, 0.1);
  EXPECT_THAT(ParseMessage(text), HasSubstr("cfg.json: shield_penalty = 0.1"));
  EXPECT_THROW(ReadTrainConfigJson(R"({"shield_penalty": "high"})", "cfg.json"),
               std::invalid_argument);
  EXPECT_THROW(ReadTrainConfigJson(R"({"lrr": 1})", "cfg.json"), std::invalid_argument);
}

TEST(TrainConfigJsonTest, UnknownKeysNameSourceAndPath) {
  EXPECT_EQ(ParseMessage(R"({"obs": {"k_objectz": 3}})"),
            "cfg.json: unknown key \"obs.k_objectz\"");
  EXPECT_EQ(ParseMessage(R"({"lr": 0.001, "lrr": 0.001})"), "cfg.json: unknown key \"lrr\"");
}

// nlohmann's parser keeps the last of two equal keys: a config that says a field twice is
// refused instead of silently taking one of them.
TEST(TrainConfigJsonTest, DuplicateKeysAreRefusedNamingThePath) {
  EXPECT_EQ(ParseMessage(R"({"epochs": 2, "lr": 0.001, "epochs": 3})"),
            "cfg.json: duplicate key \"epochs\"");
  EXPECT_EQ(ParseMessage(R"({"obs": {"k_objects": 3, "j_robots": 2, "k_objects": 4}})"),
            "cfg.json: duplicate key \"obs.k_objects\"");
  // The same name in two objects is not a duplicate.
  EXPECT_EQ(ParseMessage(R"({"obs": {"k_objects": 3}, "epochs": 2})"), "(no throw)");
}

TEST(TrainConfigJsonTest, WrongTypesNameFieldAndExpectedType) {
  EXPECT_EQ(ParseMessage(R"({"epochs": "5"})"),
            "cfg.json: epochs: expected an integer, got string \"5\"");
  EXPECT_EQ(ParseMessage(R"({"epochs": 5.5})"),
            "cfg.json: epochs: expected an integer, got number 5.5");
  EXPECT_EQ(ParseMessage(R"({"obs": {"pos_scale": true}})"),
            "cfg.json: obs.pos_scale: expected a number, got boolean true");
  EXPECT_EQ(ParseMessage(R"({"value_norm": 1})"),
            "cfg.json: value_norm: expected a boolean, got number 1");
  EXPECT_EQ(ParseMessage(R"({"actor_hidden": [64, 2.5]})"),
            "cfg.json: actor_hidden[1]: expected an integer, got number 2.5");
  EXPECT_EQ(ParseMessage(R"({"critic_hidden": 64})"),
            "cfg.json: critic_hidden: expected an array of integers, got number 64");
  EXPECT_EQ(ParseMessage(R"({"method": 1})"), "cfg.json: method: expected a string, got number 1");
  EXPECT_EQ(ParseMessage(R"({"init_lower_from": 3})"),
            "cfg.json: init_lower_from: expected a string, got number 3");
  EXPECT_EQ(ParseMessage(R"({"obs": [1]})"), "cfg.json: obs: expected an object");
  EXPECT_EQ(ParseMessage("[1, 2]"), "cfg.json: (top level): expected an object");
  EXPECT_EQ(ParseMessage(R"({"seed": -1})"),
            "cfg.json: seed: expected a non-negative integer, got number -1");
  EXPECT_EQ(ParseMessage(R"({"num_envs": 4294967296})"),
            "cfg.json: num_envs: expected an integer in range, got number 4294967296");
  EXPECT_EQ(ParseMessage(R"({"method": "ppo"})"),
            "cfg.json: method: unknown method \"ppo\" (known: tihdp, tihdp-nocom, local, global)");
  EXPECT_THAT(ParseMessage(R"({"lr": )"), HasSubstr("cfg.json: invalid JSON: "));
}

TEST(TrainConfigJsonTest, ResultIsValidated) {
  EXPECT_EQ(ParseMessage(R"({"epochs": 0})"), "cfg.json: epochs = 0: must be in [1, 1000]");
  EXPECT_EQ(ParseMessage(R"({"obs": {"k_objects": 0}})"),
            "cfg.json: obs.k_objects = 0: must be in [1, 16]");
}

TEST(ValidateTrainConfigTest, DefaultsAreValid) { EXPECT_NO_THROW(ValidateTrainConfig({})); }

struct Bound {
  std::function<void(TrainConfig&)> edit;
  std::string message;  ///< "" if the edited config is valid (an accepted edge value).
};

TEST(ValidateTrainConfigTest, EveryBound) {
  using C = TrainConfig&;
  const std::vector<Bound> bounds = {
      {[](C c) { c.obs.j_robots = 0; }, "obs.j_robots = 0: must be in [1, 16]"},
      {[](C c) { c.k_phi = 0; }, "k_phi = 0: must be in (0, 1)"},
      {[](C c) { c.k_phi = 1; }, "k_phi = 1: must be in (0, 1)"},
      {[](C c) { c.k_phi = kNaN; }, "k_phi = nan: must be in (0, 1)"},
      {[](C c) { c.k_phi = 0.999; }, ""},
      {[](C c) { c.actor_hidden = {}; }, "actor_hidden = []: must have at least one layer"},
      {[](C c) { c.actor_hidden = {64, 0}; }, "actor_hidden[1] = 0: must be in [1, 4096]"},
      {[](C c) { c.actor_hidden = {4097}; }, "actor_hidden[0] = 4097: must be in [1, 4096]"},
      {[](C c) { c.actor_hidden = {4096, 1}; }, ""},
      {[](C c) { c.critic_hidden = {}; }, "critic_hidden = []: must have at least one layer"},
      {[](C c) { c.critic_hidden = {-3}; }, "critic_hidden[0] = -3: must be in [1, 4096]"},
      {[](C c) { c.lstm_size = 0; }, "lstm_size = 0: must be in [1, 4096]"},
      {[](C c) { c.lstm_size = 4097; }, "lstm_size = 4097: must be in [1, 4096]"},
      {[](C c) { c.lstm_size = 4096; }, ""},
      {[](C c) { c.num_envs = 0; }, "num_envs = 0: must be in [1, 65536]"},
      {[](C c) { c.num_envs = 65537; }, "num_envs = 65537: must be in [1, 65536]"},
      {[](C c) { c.num_envs = 65536; }, ""},
      {[](C c) { c.lr = 0; }, "lr = 0: must be finite and > 0"},
      {[](C c) { c.lr = kInf; }, "lr = inf: must be finite and > 0"},
      {[](C c) { c.lr = -0.5; }, "lr = -0.5: must be finite and > 0"},
      {[](C c) { c.lr = -7e-4; }, "lr = -7e-04: must be finite and > 0"},
      {[](C c) { c.adam_eps = 0; }, "adam_eps = 0: must be finite and > 0"},
      {[](C c) { c.epochs = 0; }, "epochs = 0: must be in [1, 1000]"},
      {[](C c) { c.epochs = 1001; }, "epochs = 1001: must be in [1, 1000]"},
      {[](C c) { c.epochs = 1000000000; }, "epochs = 1000000000: must be in [1, 1000]"},
      {[](C c) { c.epochs = 1000; }, ""},
      {[](C c) { c.minibatches = 0; },
       "minibatches = 0: must be in [1, num_envs = 32] (at least one episode's chunks of every robot per minibatch)"},
      {[](C c) { c.minibatches = 33; },
       "minibatches = 33: must be in [1, num_envs = 32] (at least one episode's chunks of every robot per minibatch)"},
      {[](C c) { c.minibatches = 32; }, ""},
      {[](C c) { c.clip = 0; }, "clip = 0: must be in (0, 1)"},
      {[](C c) { c.clip = 1; }, "clip = 1: must be in (0, 1)"},
      {[](C c) { c.value_clip = 0; }, "value_clip = 0: must be finite and > 0"},
      {[](C c) { c.gamma = 1.01; }, "gamma = 1.01: must be in [0, 1]"},
      {[](C c) { c.gamma = -0.1; }, "gamma = -0.1: must be in [0, 1]"},
      {[](C c) { c.gamma = 1; }, ""},
      {[](C c) { c.gamma = 0; }, ""},
      {[](C c) { c.gae_lambda = kNaN; }, "gae_lambda = nan: must be in [0, 1]"},
      {[](C c) { c.gae_lambda = 1.5; }, "gae_lambda = 1.5: must be in [0, 1]"},
      {[](C c) { c.entropy_coef = -0.01; }, "entropy_coef = -0.01: must be finite and >= 0"},
      {[](C c) { c.entropy_coef = 0; }, ""},
      {[](C c) { c.value_coef = 0; }, "value_coef = 0: must be finite and > 0"},
      {[](C c) { c.huber_delta = -1; }, "huber_delta = -1: must be finite and > 0"},
      {[](C c) { c.max_grad_norm = kNaN; }, "max_grad_norm = nan: must be finite and > 0"},
      {[](C c) { c.chunk_length = 0; }, "chunk_length = 0: must be in [1, 100000]"},
      {[](C c) { c.chunk_length = 100001; }, "chunk_length = 100001: must be in [1, 100000]"},
      {[](C c) { c.chunk_length = 100; }, ""},
      {[](C c) { c.total_env_steps = 0; }, "total_env_steps = 0: must be in [1, 1000000000000000]"},
      {[](C c) { c.total_env_steps = kMaxTotalEnvSteps + 1; },
       "total_env_steps = 1000000000000001: must be in [1, 1000000000000000]"},
      {[](C c) { c.torch_threads = 0; }, "torch_threads = 0: must be in [1, 256]"},
      {[](C c) { c.torch_threads = 257; }, "torch_threads = 257: must be in [1, 256]"},
      {[](C c) { c.sim_threads = 0; }, "sim_threads = 0: must be in [1, 256]"},
      {[](C c) { c.sim_threads = 257; }, "sim_threads = 257: must be in [1, 256]"},
      {[](C c) { c.sim_threads = 256; }, ""},
      {[](C c) { c.checkpoint_every = 0; }, "checkpoint_every = 0: must be in [1, 1000000000]"},
      {[](C c) {
         c.init_from = "a/checkpoint.pt";
         c.init_lower_from = "b/policy.pt";
       },
       ""},
      {[](C c) { c.init_from = "a/checkpoint.pt"; }, ""},
      {[](C c) { c.imitation_iterations = -1; },
       "imitation_iterations = -1: must be in [0, 1000000000]"},
      {[](C c) { c.imitation_iterations = 5; }, ""},
      {[](C c) { c.shield_penalty = 0.5; },
       "shield_penalty = 0.5 without shield: the penalty is on the shield's interventions (set "
       "shield true)"},
      {[](C c) {
         c.shield = true;
         c.shield_penalty = -1;
       },
       "shield_penalty = -1: must be finite and >= 0"},
      {[](C c) {
         c.shield = true;
         c.shield_penalty = 0.5;
       },
       ""},
      {[](C c) {
         c.method = Method::kTihdpNoCom;
         c.imitation_iterations = 5;
       },
       ""},
      {[](C c) {
         c.method = Method::kLocal;
         c.imitation_iterations = 5;
       },
       "imitation_iterations = 5 with method local: the scripted prioritized team acts in the "
       "TIHDP action space only (tihdp, tihdp-nocom)"},
      {[](C c) {
         c.method = Method::kGlobal;
         c.imitation_iterations = 0;
       },
       ""},
  };
  for (std::size_t q = 0; q < bounds.size(); ++q) {
    TrainConfig c;
    bounds[q].edit(c);
    const std::string got = ValidateMessage(c);
    EXPECT_EQ(got, bounds[q].message.empty() ? "(no throw)" : bounds[q].message) << "case " << q;
  }
}

}  // namespace
}  // namespace policy
