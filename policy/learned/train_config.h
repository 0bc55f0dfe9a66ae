#pragma once
// The one configuration of a MAPPO training run (CleanRL's Args, Drake's config structs):
// documented defaults, validated once, saved whole into every run folder
// (runs/NAME/train_config.json) and into every checkpoint and policy file. Torch-free.
//
// Defaults start from MAPPO's MPE settings (Yu et al. 2022: lr 7e-4, clip 0.2, gamma 0.99,
// GAE lambda 0.95, value normalization, Huber value loss, gradient-norm clip 10, recurrent
// chunks of 10); epochs and minibatches are chosen by measured learning per wall-clock second
// on this machine (BENCHMARKS.md, "Training").
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "policy/learned/observations.h"

namespace policy {

/// The four methods of the paper's Table III.
enum class Method {
  kTihdp,        ///< TIHDP with communication: K + 2 Bernoulli outputs -> priority layer.
  kTihdpNoCom,   ///< TIHDP without communication (sigma = 0 for every robot).
  kLocal,        ///< Two-layered-local: the higher layer picks one of its K nearest objects.
  kGlobal,       ///< Two-layered-global: sees all N robots and M objects, picks an object id.
};
std::string_view ToString(Method m);  ///< "tihdp", "tihdp-nocom", "local", "global".
/// @throws std::invalid_argument listing the known names.
Method ParseMethod(std::string_view s);

struct TrainConfig {
  Method method = Method::kTihdp;
  ObsConfig obs;
  double k_phi = 0.1;                    ///< Priority-layer time constant (Table II).

  // Networks (Table II): actors [256, 128, 64]; the higher actor adds an LSTM of lstm_size.
  std::vector<int> actor_hidden = {256, 128, 64};
  int lstm_size = 64;
  /// Centralized critics (feed-forward). [128, 128] rather than the actors' sizes: the update
  /// is GEMM-bound (BENCHMARKS.md) and a critic of [256, 128] cost 23 % more per sample.
  std::vector<int> critic_hidden = {128, 128};

  // Rollouts. An iteration is one whole episode (the scenario's episode_steps) of every
  // environment, laid out from (seed, iteration, env): checkpoints between iterations then need
  // no simulator state, and a resumed run continues exactly.
  int num_envs = 32;            ///< Environments stepped together.
  std::uint64_t seed = 1;       ///< Layouts, initial weights and action sampling.

  // PPO / MAPPO.
  double lr = 7e-4;             ///< Adam, actors and critics.
  double adam_eps = 1e-5;
  int epochs = 4;
  /// 8 rather than 2 (measured, BENCHMARKS.md "Learning to push"): on a one-robot, one-object
  /// scenario the return reached 9 (of about 10 for the whole push) in 25 iterations against
  /// 90 with 2, at the same seconds per iteration (the rows per epoch do not change).
  int minibatches = 8;
  double clip = 0.2;            ///< Policy ratio clip.
  double value_clip = 0.2;      ///< Clip of the value change (normalized units).
  double gamma = 0.99;
  double gae_lambda = 0.95;
  double entropy_coef = 0.01;
  double value_coef = 1.0;
  double huber_delta = 10.0;
  double max_grad_norm = 10.0;
  int chunk_length = 10;        ///< Recurrent training chunk (steps); divides episode_steps.
  bool value_norm = true;       ///< Running mean/variance normalization of value targets.
  /// The episode's time limit as what it is, a truncation (Pardo et al. 2018, "Time Limits in
  /// Reinforcement Learning"): the last step's advantage and value target bootstrap from the
  /// critics' value of the state the limit cut the episode at, instead of treating it as a
  /// terminal state of value 0 (which no observation could predict: none carries the time
  /// left). false (the default, and what every shipped policy was trained with): terminal.
  bool bootstrap_time_limit = false;

  // Budget and machine.
  long long total_env_steps = 20'000'000;  ///< Stop after this many env-steps.
  /// Threads of the update phase. 1: the four networks' PPO updates run one after the other
  /// on one thread; n >= 2: on two worker threads, each with n / 2 torch intra-op threads,
  /// each taking the next network's update (the higher actor first, then the lower actor, then
  /// the critics; their GEMMs are too small for intra-op threads: 2 of them sped the update up
  /// by 6 %, BENCHMARKS.md). The result does not depend on it. The rollout always runs torch on one
  /// thread: its per-step batches are small, and with two threads OpenMP's spinning workers
  /// made it 17x slower on this 2-core machine (measured).
  int torch_threads = 1;
  int sim_threads = 1;          ///< Simulator threads.
  int checkpoint_every = 1;     ///< Iterations between checkpoints.

  // Curriculum.
  /// A policy file whose robot-control (lower) actor gives this run's initial lower actor
  /// ("" = fresh weights): e.g. a lower layer first trained on one robot and one object, where
  /// its target never changes. Only the actor: the critics' inputs depend on N and M. The
  /// file's lower actor must have this run's shape (actor_hidden, and the same obs.pos_scale,
  /// which scales its inputs); MakeTrainer checks. A resumed run takes its weights from the
  /// checkpoint, so this records where the run started.
  std::string init_lower_from;
  /// A training checkpoint (another run's checkpoint.pt) whose actors, critics, optimizer
  /// states and value normalizers start this run ("" = fresh): a warm start, e.g. to go on
  /// from a trained run with another imitation teacher or PPO setting. A new run all the same:
  /// its iterations, env-steps and random streams start from 0 and this config's seed. The
  /// checkpoint must be of this scenario and of this run's method, actor_hidden, lstm_size,
  /// critic_hidden and obs (MakeTrainer checks and names what differs). With init_lower_from
  /// as well, that file's lower actor replaces the checkpoint's (e.g. one trained further on a
  /// curriculum scenario), and the checkpoint gives the rest.
  std::string init_from;
  /// Iterations, from the run's start, in which the scripted prioritized team's higher layer
  /// chooses the higher actions and the higher actor learns them by maximum likelihood instead
  /// of PPO (policy/learned/imitation.h; TIHDP methods only); the lower layer pushes and learns
  /// by PPO as in every iteration. 0 = none. Their log rows have imitation = 1, and their COR
  /// is that of the scripted allocation with the learned pushing.
  int imitation_iterations = 0;

  /// Train under the safety shield (policy/shield.h, its default settings): each step the
  /// environment runs the shielded commands, and the actors learn from the commands they chose
  /// (the shield is part of the environment, as it is at deployment with `--shield`).
  bool shield = false;
  /// Under the shield only: each robot-step's lower-layer reward loses shield_penalty times
  /// the distance from the command it chose to the one the shield sent,
  /// (dv / v_max)^2 + (dw / w_max)^2 (the shield's own measure; 0 when it passed), so that
  /// the robot-control layer learns commands the shield need not replace. 0 = none.
  double shield_penalty = 0;
};

/// Upper bounds of ValidateTrainConfig that keep one iteration bounded in time and memory.
inline constexpr int kMaxEpochs = 1000;
inline constexpr long long kMaxTotalEnvSteps = 1'000'000'000'000'000;  // 10^15

/// Checks every field: obs (ValidateObsConfig); k_phi, clip in (0, 1); gamma, gae_lambda in
/// [0, 1]; actor_hidden, critic_hidden non-empty with each size in [1, 4096]; lstm_size in
/// [1, 4096]; num_envs in [1, 65536]; minibatches in [1, num_envs] (the trainer splits
/// all (chunk, robot) sequences of an iteration at random); epochs in [1, kMaxEpochs];
/// total_env_steps in [1, kMaxTotalEnvSteps]; checkpoint_every in [1, 10^9]; chunk_length in
/// [1, 10^5] (the trainer checks that it divides the scenario's episode_steps); torch_threads,
/// sim_threads in [1, 256]; lr, adam_eps, value_clip, value_coef, huber_delta, max_grad_norm
/// finite and > 0; entropy_coef, shield_penalty finite and >= 0 (shield_penalty > 0 only with shield); imitation_iterations in [0, 10^9], and 0 unless the method is tihdp or tihdp-nocom. seed and
/// value_norm take any value.
/// @throws std::invalid_argument naming the field and the value, e.g.
///   "epochs = 0: must be >= 1".
void ValidateTrainConfig(const TrainConfig& config);

/// JSON (which is YAML) text of the config, every field, and back. FromJson rejects unknown
/// keys, keys given twice in one object and wrong types, naming `source` and the field; missing keys keep their defaults.
/// ToJson: pretty (2 spaces), fields in declaration order, method by name, obs as a nested
/// object, floats by their shortest decimal (0.4, not 0.4000000059604645). It does not
/// validate (a non-finite number is written as null, which FromJson then rejects).
/// FromJson: integers must be JSON integers that fit the field (5.0 is not an integer), any
/// JSON number is accepted for a floating-point field; the result is validated.
/// @throws std::invalid_argument starting with "<source>: ", e.g.
///   "cfg.json: unknown key \"obs.k_objectz\"", "cfg.json: duplicate key \"epochs\"",
///   "cfg.json: epochs: expected an integer, got string \"5\"",
///   "cfg.json: epochs = 0: must be >= 1".
std::string TrainConfigToJson(const TrainConfig& config);
TrainConfig TrainConfigFromJson(std::string_view text, std::string_view source);
/// FromJson without ValidateTrainConfig: the file's keys, names and types are checked, its
/// values are not (a config file that command-line flags complete, e.g. `train --config`
/// with shield_penalty and `--shield`; the caller validates the whole).
TrainConfig ReadTrainConfigJson(std::string_view text, std::string_view source);

}  // namespace policy
