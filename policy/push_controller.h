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
  /// Push-mode overcorrection of coalition members (with a CoalitionAim): they aim straight
  /// through the object centre from their shared point. Measured with the oracle team
  /// (`tihdp eval -t oracle -n 64`, COR on the four evaluation scenarios): 0 gives
  /// 0.958/0.980/0.684/0.941, 0.5 0.948/0.906/0.603/0.778, 1 0.906/0.840/0.588/0.713, and the
  /// single robot's 3 0.865/0.766/0.569/0.628: a pair that over-corrects turns the object
  /// away, loses contact and re-approaches.
  float coalition_overcorrect = 0.0f;
};

/// Per-robot controller memory (reset it when the robot changes object or episode).
struct PushState {
  bool pushing = false;  ///< In contact behind the object and pushing (vs approaching).
};

/// How the members of a coalition push one object together (the oracle's coalitions): every
/// member steers by the same point, the mean of the members' positions shifted back onto the
/// object-goal line, so they stay parallel instead of each correcting its own error; and a
/// member in place waits (holds still) until every member is in place.
struct CoalitionAim {
  float x = 0, y = 0;  ///< The shared steering point (world frame, m).
  bool hold = false;   ///< Not every member is pushing yet: wait in place.
};

/// Centre spacing (m) of robots that push one object side by side: two robot radii plus the
/// safety shield's robot clearance (ShieldConfig::clearance_robot_m: the 5 cm of the
/// robot_clearance specification and 1 cm of margin) plus `slack_m` >= 0, so that co-pushers
/// keep the clearance (tests/sim/cooperative_push_test.cpp: two robots 6 and 8 cm apart still
/// move a medium object). On the shield's boundary (slack 0) the shield lets neither co-pusher
/// approach the other at all; a team chooses its slack (the oracle 2 cm, prioritized none).
/// Rank r of n co-pushers gets the lateral offset (r - (n - 1) / 2) * this.
float CoPushSpacing(const model::Model& m, float slack_m);

/// The command that moves robot `robot` of `env` toward pushing object `target` to its goal.
/// `lateral_offset_m` shifts the pushing position sideways (left of the object-goal line for
/// positive values), so that two robots can push one object side by side. With `aim`, the
/// robot pushes as a member of a coalition (CoalitionAim).
/// @pre 0 <= target < num_objects.
sim::Command PushObject(const model::Model& m, const sim::BatchState& s, int env, int robot,
                        int target, const PushParams& params, PushState& state,
                        float lateral_offset_m = 0.0f, const CoalitionAim* aim = nullptr);

/// The point robot `robot` steers by when it pushes `target` with `lateral_offset_m`: its
/// position shifted back onto the object-goal line (the mean of these over a coalition is its
/// CoalitionAim).
void VirtualPushPosition(const model::Model& m, const sim::BatchState& s, int env, int robot, int target,
                         float lateral_offset_m, float& x, float& y);

}  // namespace policy
