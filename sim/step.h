#pragma once
// Stepping and resetting a batch (the simulator's public entry points).
//
// Typical loop:
//   sim::BatchState state(model, {.num_envs = E, .seed = 1});
//   sim::ResetAll(model, state);
//   sim::Actions actions(state);
//   for (...) { policy.Act(model, state, actions); sim::Step(model, state, actions, &pool); }

#include <cstdint>

#include "model/model.h"
#include "sim/actions.h"
#include "sim/batch_state.h"
#include "sim/thread_pool.h"

namespace sim {

struct StepOptions {
  /// Envs whose episode ends in this step start a new random episode at the end of it; their
  /// done() flag stays set until the next Step, and final_delivered() keeps the ended episode's
  /// delivery flags. Without auto-reset, ended envs keep their terminal state and must be
  /// reset (ResetDone) before they are stepped again.
  bool auto_reset = true;
};

/// Advances every environment by one control step: applies the robot limits to `actions`,
/// runs the physics sub-steps, evaluates rewards and delivery, counts the step, flags ended
/// episodes and (optionally) resets them.
///
/// Every function here runs in the simulator's own floating-point mode (flush-to-zero,
/// denormals-are-zero, round to nearest; sim/fp_env.h) on every thread it uses, and gives the
/// caller back its exact MXCSR, also when it throws: results do not depend on the caller's
/// floating-point mode, and denormals cost nothing on any CPU.
/// @param pool threads to spread environment blocks over (nullptr: the calling thread only).
///        The result is bitwise identical for any thread count.
/// @throws std::invalid_argument if a command is NaN or infinite or a discrete action is out of
///         range (naming env and robot); std::logic_error if an environment was not reset or
///         is stepped past its end without a reset, or if state and model do not match (these
///         are checked before anything changes); std::runtime_error if the physics produced a
///         non-finite value (a simulator bug): the envs of the affected 8- or 16-env block
///         are kept as the physics left them (not counted, never silently reset) for
///         inspection, while the other blocks have completed the step.
void Step(const model::Model& model, BatchState& state, const Actions& actions,
          ThreadPool* pool = nullptr, const StepOptions& options = {});

/// Starts a new random episode in every environment (including padding).
void ResetAll(const model::Model& model, BatchState& state);

/// Starts a new random episode in every environment whose episode has ended.
void ResetDone(const model::Model& model, BatchState& state);

/// Starts a new random episode in `env`, its layout drawn from the env's own generator.
void ResetEnv(const model::Model& model, BatchState& state, int env);

/// Starts an episode in `env` whose layout is drawn from `episode_seed`: replays exactly the
/// episode that BatchState::episode_seed() reported.
void ResetEnvWithSeed(const model::Model& model, BatchState& state, int env,
                      std::uint64_t episode_seed);

/// Starts an episode in `env` from an explicit configuration (all velocities zero).
/// @throws std::invalid_argument naming the field if sizes are wrong or a value is not finite.
void SetConfiguration(const model::Model& model, BatchState& state, int env,
                      const Configuration& config);

/// The current configuration of `env` (poses, goals, classes), e.g. to save a worst case.
Configuration GetConfiguration(const BatchState& state, int env);

}  // namespace sim
