#pragma once
// MAPPO training of the learned policies on the batched simulator (centralized training,
// decentralized execution). Torch-free interface (pimpl): the command line and the tests see
// no torch headers.
//
// One iteration: one whole episode of `num_envs` environments with every network call batched
// over all robots of all environments, then GAE and `epochs` PPO epochs per layer
// (higher and lower layers learn at the same time, each with its actor, its centralized critic
// and its value normalizer).
#include <filesystem>
#include <memory>
#include <string>

#include "model/model.h"
#include "policy/learned/train_config.h"

namespace policy {

/// What one iteration measured (one row of the run's log.csv).
struct IterationLog {
  int iteration = 0;                ///< 1-based.
  long long env_steps = 0;          ///< Total after this iteration.
  double return_hi = 0;             ///< Mean undiscounted episode return of r_hi (per robot);
  double return_lo = 0;             ///< of r_lo; over episodes that ended in this iteration
  int episodes = 0;                 ///< (0 episodes: the last known value is repeated).
  double cor = 0;                   ///< COR of those episodes (NaN-free; last known if none).
  double tocr = 0;
  // Per layer: [0] higher, [1] lower.
  double policy_loss[2] = {0, 0};
  double value_loss[2] = {0, 0};
  double entropy[2] = {0, 0};
  double approx_kl[2] = {0, 0};
  double clip_fraction[2] = {0, 0};
  double explained_variance[2] = {0, 0};
  double env_steps_per_s = 0;       ///< Over the whole iteration.
  double rollout_s = 0;
  double update_s = 0;
  /// An imitation iteration (TrainConfig::imitation_iterations): the scripted higher layer
  /// chose the higher actions, so return and COR are those of its allocation (with the learned
  /// lower layer); policy_loss[0] is the higher actor's negative log-likelihood of its actions,
  /// approx_kl[0] and clip_fraction[0] are 0.
  bool imitation = false;
  /// Imitation only: the share of robot-steps in which the learned hierarchy, fed the scripted
  /// team's higher actions, chose the same target as the scripted team (1 = exactly; 0 in PPO
  /// iterations).
  double teacher_agreement = 0;
};

/// An estimate of the memory a training run of `config` on `model` holds at its peak, in
/// bytes: the rollout buffers ([T, E * N] observations, masks, actions, log-probabilities and
/// rewards of both layers, the critic state, the recurrent chunk states), the update's copies
/// of them in chunk layout with the critic inputs, one minibatch order per epoch and layer, and
/// the activations of a minibatch on each update worker; T = the scenario's episode_steps. A
/// rough count of the trainer's large tensors (not measured against its peak; the networks'
/// own weights and libtorch's ~0.3 GB are left out): for a check before any allocation that
/// refuses settings far beyond the machine (tihdp train), not for fine sizing.
/// @pre ValidateTrainConfig(config) passes.
double EstimateTrainingBytes(const TrainConfig& config, const model::Model& model);

/// The CSV header of log.csv and one row (same column order).
std::string IterationLogCsvHeader();
std::string IterationLogCsvRow(const IterationLog& log);

/// A training run. Made by MakeTrainer / ResumeTrainer; implemented in the torch backend
/// (policy/learned/backend.h), so this header and its callers need no torch.
class Trainer {
 public:
  virtual ~Trainer() = default;

  /// Runs one iteration (rollout + update).
  virtual IterationLog RunIteration() = 0;

  /// Writes the full training state atomically (temp file + rename): networks, optimizers,
  /// value normalizers, counters and every random stream.
  virtual void SaveCheckpoint(const std::filesystem::path& path) const = 0;
  /// Writes the policy file (actors + everything needed to run them) atomically.
  virtual void SavePolicy(const std::filesystem::path& path) const = 0;

  virtual const TrainConfig& config() const = 0;
  virtual int iteration() const = 0;
  virtual long long env_steps() const = 0;
};

/// Makes this process's allocator (glibc malloc) keep the memory it frees for reuse instead of
/// giving it back to the system: blocks up to 32 MiB (the most glibc allows) come from the heap
/// rather than from their own mmap, and the heap is not trimmed until 2 GiB of it are free.
/// The PPO update allocates and frees the same few-MiB tensors at every minibatch; with glibc's
/// defaults many of them went back to the system and returned as page faults (8 % of the
/// update's time in the kernel, measured with perf). Process-wide, so a program calls it once at
/// start: `tihdp train` and the training benchmark do (BENCHMARKS.md, "Training throughput").
/// Only speed changes, never a result. @returns false if the allocator refused a setting (or is
/// not glibc's); training then still works, slower.
bool KeepFreedMemoryForReuse();

/// A new run. @throws std::invalid_argument for a bad config or a model the method cannot
/// train on (e.g. chunk_length not dividing episode_steps, or a scenario without a transportable
/// object, whose COR is undefined: sim::NoCorReason); std::runtime_error if the torch backend
/// cannot be loaded.
std::unique_ptr<Trainer> MakeTrainer(const model::Model& model, const TrainConfig& config);

/// Continues from a checkpoint written by SaveCheckpoint, so that the resumed run continues
/// exactly as the uninterrupted one would have. @throws std::runtime_error naming the file and
/// what does not match (scenario, method, sizes); std::invalid_argument for a scenario without
/// a transportable object.
std::unique_ptr<Trainer> ResumeTrainer(const model::Model& model,
                                       const std::filesystem::path& checkpoint);

}  // namespace policy
