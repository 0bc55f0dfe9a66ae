#pragma once
// Capturing trace records (analysis/trace/rollout.h) from a simulator batch: what a run hands
// to its observers and writers.

#include <cstdint>

#include "analysis/trace/rollout.h"
#include "model/model.h"
#include "policy/team_spec.h"
#include "sim/batch_state.h"

namespace analysis::trace {

/// The header of a run of `team` on `model` with run seed `seed`: the scenario (name and
/// resolved YAML), sizes and geometry from the model, the whole team spec, and this build and
/// machine as the producer.
RolloutHeader MakeRolloutHeader(const model::Model& model, const policy::TeamSpec& team,
                                std::uint64_t seed);

/// The static facts of the episode currently running in `env` (goals, true classes, masses).
EpisodeInfo CaptureEpisodeInfo(const model::Model& model, const sim::BatchState& state, int env,
                               int episode);

/// The current state of `env` as a step record (t = steps done in the episode); internals
/// are left empty for the caller to fill.
StepRecord CaptureStep(const sim::BatchState& state, int env);

}  // namespace analysis::trace
