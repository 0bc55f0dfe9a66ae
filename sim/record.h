#pragma once
// Capturing rollout records (sim/rollout.h) from a batch.

#include "model/model.h"
#include "sim/batch_state.h"
#include "sim/rollout.h"

namespace sim {

/// Header fields that come from the model (scenario name and YAML, sizes, geometry) and the
/// producer (this build and machine); the caller fills the team and the seed.
RolloutHeader MakeRolloutHeader(const model::Model& model);

/// The static facts of the episode currently running in `env` (goals, true classes, masses).
EpisodeInfo CaptureEpisodeInfo(const model::Model& model, const BatchState& state, int env,
                               int episode);

/// The current state of `env` as a step record (t = steps done in the episode); internals
/// are left empty for the caller to fill.
StepRecord CaptureStep(const BatchState& state, int env);

}  // namespace sim
