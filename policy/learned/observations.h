#pragma once
// Observations of the learned policies (paper, Section IV), torch-free; their rewards are in
// policy/learned/rewards.h.
//
// Every builder writes plain floats into a caller-owned row, so the same code feeds training
// (rows of all robots of all environments, one batched network call) and execution.
//
// Frames and scales. Positions and velocities are expressed in the observing robot's own frame
// (x forward, y left, origin at the robot): p_R = R(theta)^T (p_W - x_W), v_R = R(theta)^T v_W.
// Positions are multiplied by ObsConfig::pos_scale (1/m), velocities by 1 / max_speed_mps, so
// that the inputs are O(1). A "slot" that has no entity (fewer than J other robots, fewer than
// K undelivered objects) is all zeros with its presence flag 0.
//
// Row layouts (sizes from the functions below):
//   own command u_i  [v / v_max, omega / omega_max]                    (kOwnFeatures = 2)
//   robot slot       [present, px, py, vx, vy]                          (kRobotSlot = 5)
//   object slot      [present, px, py, goal px, goal py, vx, vy]        (kObjectSlot = 7)
//
//   higher, local (TIHDP and two-layered-local): [u_i, J robot slots, K object slots]
//     the J nearest other robots and the K nearest undelivered objects, nearest first
//     (ties: lower index first).
//   higher, global (two-layered-global): [u_i, N-1 robot slots, M object slots]
//     every other robot in index order and every object in id order; a delivered object's
//     slot has present = 0 but keeps its position (the global policy sees everything).
//   lower: [u_i, nearest other robot slot, target object slot (l*_i), nearest other object
//     slot (position, velocity; goal fields 0)]; with no target (every object delivered) the
//     target slot is zeros with present 0. The nearest other object is the nearest object
//     other than the target, delivered or not (with no target: the nearest object); none
//     (M == 1 with a target) leaves its slot zeros with present 0. N == 1: robot slot zeros.
//   critic (centralized state, training only): [step / episode_steps, every robot
//     (x, y, cos, sin, vx, vy) in the world frame, every object (x, y, goal x, goal y, vx, vy,
//     delivered)], world positions scaled by pos_scale and velocities by 1 / max_speed_mps,
//     followed by the robot's own row of the layer the critic belongs to (MAPPO's
//     agent-specific global state; the caller appends it, BuildCriticState writes the shared
//     part only).
//
// "Nearest" is by the Euclidean distance between centres in the world frame (squared, in
// float), ties broken by the lower index. Speed: the builders allocate nothing; they select the
// nearest entities into fixed-size arrays (hence J, K <= kMaxObsSlots), O((N + M) K) per row.
// Every builder checks (always on, a few integer compares) that the state belongs to the model,
// that env, robot and target are in range, J and K are in [1, kMaxObsSlots] and the spans
// have the documented sizes, and throws std::invalid_argument otherwise; pos_scale and near_m
// are the caller's to validate (ValidateObsConfig).
#include <span>
#include <vector>

#include "model/model.h"
#include "sim/batch_state.h"

namespace policy {

inline constexpr int kOwnFeatures = 2;
inline constexpr int kRobotSlot = 5;
inline constexpr int kObjectSlot = 7;
inline constexpr int kCriticRobot = 6;
inline constexpr int kCriticObject = 7;

struct ObsConfig {
  int j_robots = 2;         ///< J: other robots the higher layer sees, in [1, 16].
  int k_objects = 3;        ///< K: undelivered objects the higher layer sees, in [1, 16].
  float pos_scale = 0.5f;   ///< 1/m: positions are multiplied by this (arena +-4 m -> +-2).
  /// E (m): robot-to-target distance within which the control reward's bonus e_i = 1 applies
  /// (paper, Section IV-B). 0.4 m = robot radius 0.16 + object radius 0.15 + 9 cm: in contact
  /// or about to be.
  float near_m = 0.4f;
  /// Weight w of the bonus in r_lo = r_{l*} + min(0, r_nearest) + w e_i. The paper's reward is
  /// w = 1; 0.1 here, a measured deviation: with w = 1 the bonus (1 per step for approaching
  /// or being near the target) dwarfs r_l (at most 0.26 per step at the robot's top speed),
  /// and in the first 27 minutes (1.6 M env-steps) of a TIHDP run on `train` the control
  /// return saturated at 390 of 400 while COR stayed at 0.02: the robots learned to stay near
  /// their target, not to push it. With w = 0.1 pushing at full speed earns 2.6 times the bonus.
  float approach_bonus = 0.1f;
  /// Weight w_s of the push-point shaping term added to r_lo during training (PushShaping
  /// below; not in the paper; 0 turns it off). The paper's r_lo pays for the target's motion
  /// toward its goal but not for getting behind the target first, and a robot that drives
  /// straight at a disc pushes it along the line of centres, goalward or not; measured on a
  /// one-robot, one-light-object scenario (BENCHMARKS.md, "Learning to push"), the shaping
  /// raised the object's progress at 0.3 M env-steps from 0.2 to 0.5 m (return hi 2.0 -> 5.3).
  float push_shaping = 1.0f;
  /// Reward added to r_lo in the step the robot's target reaches its goal for the first time
  /// in the episode (FirstDeliveries; not in the paper, whose r_l pays only for velocity toward
  /// the goal). Measured: without it, a robot on a one-robot, one-light-object scenario pushed
  /// its object to 4-7 cm outside the 0.1 m goal and stopped there, because delivering ended
  /// the near-target bonus e_i (BENCHMARKS.md, "Learning to push"). Once per object and episode:
  /// the simulator's delivered flag is not latched, and a bonus paid on every entry was farmed
  /// by pushing the object out of its goal and back.
  float delivery_bonus = 5.0f;
};

/// Upper bound of J and K: the builders select the nearest entities into fixed-size arrays on
/// the stack (no heap allocation per call).
inline constexpr int kMaxObsSlots = 16;

/// @throws std::invalid_argument naming the field and the value if J or K is outside
///   [1, kMaxObsSlots], pos_scale or near_m is not finite and > 0, or approach_bonus is not
///   finite and >= 0
///   (e.g. "obs.k_objects = 0: must be in [1, 16]").
void ValidateObsConfig(const ObsConfig& config);

int HigherLocalObsSize(const ObsConfig& config);                 ///< 2 + 5J + 7K
int HigherGlobalObsSize(int num_robots, int num_objects);        ///< 2 + 5(N-1) + 7M
int LowerObsSize();                                              ///< 2 + 5 + 7 + 7
int CriticStateSize(int num_robots, int num_objects);            ///< 1 + 6N + 7M (shared part)

/// Higher-layer row of robot `robot` in `env` (local variant) and the ids of the K object
/// slots (-1 for an empty slot), nearest first.
/// @pre row.size() == HigherLocalObsSize(config), ids.size() == config.k_objects.
void BuildHigherLocalObs(const model::Model& model, const sim::BatchState& state,
                         const ObsConfig& config, int env, int robot, std::span<float> row,
                         std::span<int> ids);

/// Higher-layer row of the global variant. @pre row.size() == HigherGlobalObsSize(N, M).
void BuildHigherGlobalObs(const model::Model& model, const sim::BatchState& state,
                          const ObsConfig& config, int env, int robot, std::span<float> row);

/// Lower-layer row for robot `robot` working on object `target` (-1: none).
/// @pre row.size() == LowerObsSize().
void BuildLowerObs(const model::Model& model, const sim::BatchState& state,
                   const ObsConfig& config, int env, int robot, int target,
                   std::span<float> row);

/// The shared part of the critic's input for `env`. @pre row.size() == CriticStateSize(N, M).
void BuildCriticState(const model::Model& model, const sim::BatchState& state,
                      const ObsConfig& config, int env, std::span<float> row);

/// The object nearest to robot `robot` of `env` other than `skip` (-1: none is skipped), ties
/// by lower index; -1 if there is no other object. The lower row's last slot, and the object
/// whose negative reward r_lo charges (policy/learned/rewards.h).
int NearestObjectExcept(const sim::BatchState& state, int env, int robot, int skip);

// The rewards the learned layers are trained with: policy/learned/rewards.h.

}  // namespace policy
