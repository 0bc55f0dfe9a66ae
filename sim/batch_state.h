#pragma once
// The mutable state of E environments stepped together (MuJoCo's mjData, for a batch).
//
// Struct-of-arrays: every per-entity quantity is one array indexed [entity * padded_envs + env],
// so kLanes consecutive environments of one entity are one aligned vector. padded_envs rounds
// E up to a multiple of kLanes; the padding environments are simulated like the others (so the
// vector code never has a remainder path that could round differently) and never reported.
// Each environment has its own random generator; nothing depends on which thread steps it.
//
// Hot data (poses, velocities, warm-start impulses) is here; what policies read has accessors.
// Fields are public for the simulator's stages; callers outside sim/ should treat them as
// read-only and change state only through sim/step.h.

#include <cstdint>
#include <memory>
#include <vector>

#include "model/model.h"
#include "sim/aligned.h"
#include "sim/rng.h"

namespace sim {

// Environments per vector block: 8 (AVX2, the default) or 16 (AVX-512), set by the build
// (CMake option TIHDP_LANES, a public compile definition of tihdp_sim). Either width gives
// the same bits per environment; padding envs (never reported) differ.
#ifndef TIHDP_LANES
#define TIHDP_LANES 8
#endif
inline constexpr int kLanes = TIHDP_LANES;
static_assert(kLanes == 8 || kLanes == 16, "TIHDP_LANES must be 8 or 16");

struct BatchOptions {
  int num_envs = 1;        ///< E >= 1.
  std::uint64_t seed = 0;  ///< Environment e draws its episodes from DeriveSeed(seed, e).
};

/// An explicit episode start for one environment (instead of the random layout), e.g. a test
/// fixture or a worst case found by a falsifier. Sizes N (robots) and M (objects).
struct Configuration {
  std::vector<double> robot_x, robot_y, robot_theta;
  std::vector<double> object_x, object_y;
  std::vector<double> goal_x, goal_y;
  std::vector<model::WeightClass> classes;
};

namespace detail {
struct Scratch;
}

class BatchState {
 public:
  /// Allocates the batch; environments start un-reset (call ResetAll in sim/step.h).
  /// @throws std::invalid_argument if options.num_envs < 1.
  BatchState(const model::Model& model, const BatchOptions& options);
  ~BatchState();
  BatchState(BatchState&&) noexcept;
  BatchState& operator=(BatchState&&) noexcept;

  int num_envs() const { return num_envs_; }
  int padded_envs() const { return padded_; }
  int num_blocks() const { return padded_ / kLanes; }
  int num_robots() const { return num_robots_; }
  int num_objects() const { return num_objects_; }
  std::uint64_t seed() const { return seed_; }

  /// Demand (always on) that this state was made for `model`; throws std::logic_error if not.
  void CheckModel(const model::Model& model) const;

  std::size_t R(int env, int i) const { return static_cast<std::size_t>(i) * padded_ + env; }

  // --- Accessors for policies and recorders (world frame, SI units). ---
  float robot_x(int env, int i) const { return rx[R(env, i)]; }
  float robot_y(int env, int i) const { return ry[R(env, i)]; }
  float robot_cos(int env, int i) const { return rc[R(env, i)]; }
  float robot_sin(int env, int i) const { return rs[R(env, i)]; }
  double robot_theta(int env, int i) const;  ///< atan2(sin, cos), in (-pi, pi].
  float robot_vx(int env, int i) const { return rvx[R(env, i)]; }
  float robot_vy(int env, int i) const { return rvy[R(env, i)]; }
  float robot_omega(int env, int i) const { return rw[R(env, i)]; }
  float object_x(int env, int l) const { return ox[R(env, l)]; }
  float object_y(int env, int l) const { return oy[R(env, l)]; }
  float object_theta(int env, int l) const { return oth[R(env, l)]; }
  float object_vx(int env, int l) const { return ovx[R(env, l)]; }
  float object_vy(int env, int l) const { return ovy[R(env, l)]; }
  float object_omega(int env, int l) const { return ow[R(env, l)]; }
  float goal_x(int env, int l) const { return gx[R(env, l)]; }
  float goal_y(int env, int l) const { return gy[R(env, l)]; }
  bool delivered(int env, int l) const { return delivered_[R(env, l)] != 0; }
  float reward(int env, int l) const { return reward_[R(env, l)]; }
  /// True weight class: for analysis only. Policies must not read it (the paper's robots
  /// cannot observe weight).
  model::WeightClass true_class(int env, int l) const {
    return static_cast<model::WeightClass>(oclass[R(env, l)]);
  }
  float applied_v(int env, int i) const { return cmd_v[R(env, i)]; }
  float applied_omega(int env, int i) const { return cmd_w[R(env, i)]; }
  int applied_discrete(int env, int i) const { return cmd_d[R(env, i)]; }

  int step_in_episode(int env) const { return t[env]; }   ///< Control steps done.
  int episode_index(int env) const { return episode[env]; }  ///< Episodes started, minus 1.
  std::uint64_t episode_seed(int env) const { return ep_seed[env]; }
  /// The episode ended during the last Step (with auto-reset, the state already holds the
  /// next episode and final_delivered holds the ended one's delivery flags).
  bool done(int env) const { return done_[env] != 0; }
  bool final_delivered(int env, int l) const { return final_delivered_[R(env, l)] != 0; }
  /// Deepest contact penetration seen during the last Step's sub-steps (m, >= 0).
  float max_penetration(int env) const { return max_pen[env]; }
  /// Episodes whose random layout fell back to the reference layout (zero offsets).
  int layout_fallbacks(int env) const { return fallbacks[env]; }

  // --- Storage, [entity * padded_envs + env] unless noted. ---
  // Robots (N): position, heading as a unit vector (cos, sin), world velocity, yaw rate.
  AlignedVector<float> rx, ry, rc, rs, rvx, rvy, rw;
  // Objects (M): position, angle, velocity, spin; per-episode physical parameters.
  AlignedVector<float> ox, oy, oth, ovx, ovy, ow;
  AlignedVector<float> o_inv_mass, o_inv_inertia, o_fric_force, o_fric_torque;
  std::vector<std::uint8_t> oclass;
  AlignedVector<float> gx, gy;
  // Commands applied in the last step (after limits).
  AlignedVector<float> cmd_v, cmd_w;
  std::vector<std::int8_t> cmd_d;
  // Warm-start impulses (N s): wheels (N; no lateral one: robots cannot slide sideways by
  // construction, sim/detail/solver.cpp), ground friction (M), contacts.
  AlignedVector<float> imp_wheel_l, imp_wheel_r;
  AlignedVector<float> imp_fric_x, imp_fric_y, imp_fric_w;
  AlignedVector<float> imp_pair_n, imp_pair_t;  ///< [pair * padded + env], pairs a < b.
  AlignedVector<float> imp_wall_n, imp_wall_t;  ///< [(body * 4 + wall) * padded + env].
  // Task layer (M).
  std::vector<std::uint8_t> delivered_, final_delivered_;
  AlignedVector<float> reward_;
  // Per environment [env].
  std::vector<int> t, episode, fallbacks;
  std::vector<std::uint64_t> ep_seed;
  std::vector<std::uint8_t> done_;
  std::vector<float> max_pen;
  std::vector<Pcg32> rng;  ///< Draws the seed of each new episode.

  /// Per-thread solver scratch, grown on demand by Step.
  std::vector<std::unique_ptr<detail::Scratch>> scratch;

 private:
  int num_envs_;
  int padded_;
  int num_robots_;
  int num_objects_;
  std::uint64_t seed_;
  std::uint64_t fingerprint_;
};

/// FNV-1a hash over the full dynamic state of environments [0, num_envs) (padding excluded):
/// equal hashes after the same steps mean bitwise-identical trajectories.
std::uint64_t StateHash(const BatchState& state);

}  // namespace sim
