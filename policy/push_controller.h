#pragma once
// A scripted robot controller for one chosen object: drive to the point behind it on the
// object-goal line (detouring around it if the robot starts on the wrong side), then push it
// along the line, steering so the contact point moves the object back onto the line.
// Shared by the scripted teams (greedy, prioritized) as their lower layer.

#include "model/model.h"
#include "sim/actions.h"
#include "sim/batch_state.h"

namespace policy {

struct PushParams {
  float standoff_m = 0.08f;      ///< Gap between robot and object at the approach point.
  float heading_gain = 6.0f;     ///< omega = gain * heading error.
  float push_overcorrect = 3.0f; ///< Push-mode steering: extra turn per rad of line error.
  // Gains tuned on eval_2L1M1H_3R (128 episodes, greedy team): light objects delivered 0.72
  // with (gain 3, overcorrect 1), 0.88 with (6, 3); higher overcorrection oscillates.
};

/// Per-robot controller memory (reset it when the robot changes object or episode).
struct PushState {
  bool pushing = false;  ///< In contact behind the object and pushing (vs approaching).
};

/// The command that moves robot `robot` of `env` toward pushing object `target` to its goal.
/// `lateral_offset_m` shifts the pushing position sideways (left of the object-goal line for
/// positive values), so that two robots can push one object side by side.
/// @pre 0 <= target < num_objects.
sim::Command PushObject(const model::Model& m, const sim::BatchState& s, int env, int robot,
                        int target, const PushParams& params, PushState& state,
                        float lateral_offset_m = 0.0f);

}  // namespace policy
