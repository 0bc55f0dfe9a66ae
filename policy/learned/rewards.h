#pragma once
// The rewards, in one room. The environment's reward is the paper's equation (1), r_l: each
// object's velocity toward its goal, computed by the simulator's task layer every step
// (sim/detail/solver.cpp, read as sim::BatchState::reward; the runtime monitor T2 checks every
// recorded value against it). The learned layers are trained on:
//   higher layer  r_hi = sum_l r_l                                       (HigherReward)
//   lower layer   r_lo_i = r_{l*_i} + min(0, r_nearest) + w e_i          (LowerReward)
//                        + the delivery bonus, once per object and episode (LowerStepReward,
//                          FirstDeliveries)
//                        + the push-point shaping F_t                    (PushShaping, added by
//                          the trainer once the next step's targets are known)
// The weights are fields of ObsConfig (near_m, approach_bonus, push_shaping, delivery_bonus),
// documented there with the measurements behind them. Torch-free.

#include <cstddef>
#include <vector>

#include "model/model.h"
#include "policy/learned/observations.h"
#include "sim/batch_state.h"

namespace policy {

/// r_hi: sum over every object of r_l (the object's velocity toward its goal, from the last
/// Step), the same for every robot of `env`.
float HigherReward(const sim::BatchState& state, int env);

/// r_lo_i = r_{l*_i} + min(0, r_nearest) + approach_bonus * e_i (paper, Section IV-B, with
/// approach_bonus = 1): r_nearest is the reward
/// of the object nearest to the robot other than its target (the same object as the lower
/// row's last slot; none when M == 1 with a target: the term is 0); e_i = 1 if
/// v_i . (z_{l*} - x_i) > 0 or ||z_{l*} - x_i|| < near_m, else 0, with v_i the robot's world
/// velocity (robot_vx, robot_vy), not its command. With no target (-1: every object
/// delivered) r_{l*} = 0 and e_i = 1: a robot with nothing left to do keeps the bonus, so that
/// finishing the work never pays less than hovering near an undelivered object. The delivery
/// bonus is added by the caller (FirstDeliveries below).
float LowerReward(const sim::BatchState& state, const ObsConfig& config, int env, int robot,
                  int target);

/// Which objects reach their goal for the first time in their episode. The simulator's
/// delivered flag is the distance test of the current step (an object pushed out of its goal
/// is undelivered again); this latches it per (env, object) until Reset.
class FirstDeliveries {
 public:
  FirstDeliveries(int num_envs, int num_objects);
  /// A new episode in `env`: nothing delivered yet. Objects that start inside their goal
  /// count as delivered already (they never pay).
  void Reset(const sim::BatchState& state, int env);
  /// After a Step: marks the objects of `env` delivered now and never before in the episode;
  /// `first(env, l)` is then true for those, until the next Update.
  void Update(const sim::BatchState& state, int env);
  bool first(int env, int l) const { return first_[Index(env, l)] != 0; }

 private:
  std::size_t Index(int env, int l) const;
  void CheckState(const char* fn, const sim::BatchState& state, int env) const;
  int num_envs_, num_objects_;
  std::vector<unsigned char> ever_, first_;
};

/// The push point of object `target` for a robot: the point behind the object on the line
/// from its goal through its centre, at the contact distance (robot collision radius + object
/// radius), b = z_l - (r_robot + r_object) (z*_l - z_l) / ||z*_l - z_l||. A robot standing there
/// and driving forward pushes the object straight at its goal.
///
/// PushPointDistance returns ||b - x_i||, and 0 where the task of the robot is done: no target
/// (-1), a delivered target, or an object within 1 mm of its goal (no direction). 0 there,
/// not "undefined", so that pushing an object out of its goal costs what putting it in paid
/// (a version that skipped those steps let a robot farm the approach to the push point by
/// pushing its object out of the goal and back).
///
/// The training reward r_lo adds the shaping term (ObsConfig::push_shaping = w_s)
///   F_t = gamma Phi(s_{t+1}, l_{t+1}) - Phi(s_t, l_t),  Phi = -w_s d / dt,
///       = w_s (d(s_t, l_t) - gamma d(s_{t+1}, l_{t+1})) / dt
/// to step t, d the distance to the push point of the robot's target, measured from the state
/// and target of step t to those of step t + 1 (the trainer adds it once the next targets are
/// applied; the last step uses its own targets), gamma the run's discount. Its discounted sum
/// over any path is gamma^n Phi_n - Phi_0, fixed by the ends, so it changes no optimal policy
/// (Ng et al. 1999) and no loop of states and targets earns anything.
///
/// The discount matters. A first version used gamma = 1 here (w_s (d_t - d_{t+1}) / dt) while
/// PPO discounts with 0.99; its discounted sum then favoured states of small d, and the
/// smallest is to stand at the push point of an object that is never delivered: a delivery
/// switches the robot to its next target, d jumps from 0 to metres and the -w_s d / dt charged
/// at once outweighed the later, discounted refund and the delivery bonus. Robots pushed light
/// objects to 0.17-0.25 m of their goals on `train` and parked behind them (seen in rollouts;
/// on one robot, whose target then becomes "none" with d = 0, it did not show).
/// Two other earlier versions were farmed (measured on one robot and one object: the return
/// rose by half or more while COR fell from 0.8 to 0.3): the closing speed on b relative to the
/// object, which ignores the turning of the goal direction, and a difference taken with the
/// step's own target at both ends, which paid a robot for re-approaching its object after
/// pushing it out of its goal while it had no target. Divided by dt so that it has the units of
/// r_l (m/s).
float PushPointDistance(const model::Model& model, const sim::BatchState& state, int env,
                        int robot, int target);

/// F above, with discount `gamma` (TrainConfig::gamma).
/// @throws std::invalid_argument for gamma outside [0, 1] or dt_s not positive and finite.
float PushShaping(const ObsConfig& config, float distance_before, float distance_after,
                  float dt_s, float gamma);

/// r_lo of one robot for one training step: LowerReward plus ObsConfig::delivery_bonus when
/// `first_delivery` (its target reached its goal for the first time in the episode in this
/// step: FirstDeliveries::first). The push shaping is added separately (PushShaping).
float LowerStepReward(const sim::BatchState& state, const ObsConfig& config, int env, int robot,
                      int target, bool first_delivery);

}  // namespace policy
