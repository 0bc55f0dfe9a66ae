#pragma once
// The bookkeeping between the higher (task allocation) and the lower (robot control) networks
// of every learned method, for a batch of environments; torch-free, shared by the trainer and
// the learned TeamPolicy so that training and execution run exactly the same layers.
//
// Per control step:
//   BuildHigher  rows o_hi for every robot of every env, and the mask of valid outputs;
//   Apply        the sampled higher actions -> each robot's target l*_i:
//                  tihdp / tihdp-nocom: K + 2 bits [c_1..c_K (1 -> +1, 0 -> -1), alpha, beta]
//                    go through the priority layer (policy::UpdatePriorities, projected
//                    variant, k_phi; sigma = 0 without communication), l*_i = argmax phi_i;
//                  local:  one index into the robot's K nearest undelivered objects;
//                  global: one object id;
//   BuildLower   rows o_lo for every robot, on its target.
// Rows are indexed env * N + robot.
#include <span>
#include <vector>

#include "model/model.h"
#include "policy/learned/observations.h"
#include "policy/learned/train_config.h"
#include "policy/priority_layer.h"
#include "sim/batch_state.h"

namespace policy {

/// Higher-layer outputs: K + 2 Bernoulli (tihdp, tihdp-nocom), K categories (local) or M
/// categories (global).
int HigherOutputs(Method method, const ObsConfig& obs, int num_objects);
/// Whether the higher actions are independent bits (TIHDP) or one category.
bool HigherIsBernoulli(Method method);
/// Size of a higher row: the local layout, or the global one for kGlobal.
int HigherObsSize(Method method, const ObsConfig& obs, int num_robots, int num_objects);
/// Integers per robot in the higher action: K + 2 bits or 1 index.
int HigherActionWidth(Method method, const ObsConfig& obs);

class Hierarchy {
 public:
  /// `priority`: k_phi and communication (ANDed with the method: only kTihdp communicates);
  /// the variant must be kProjected (the paper's can yield NaN priorities, see
  /// policy/priority_layer.h, which no network was trained on).
  /// @throws std::invalid_argument for sizes < 1, a bad ObsConfig or the paper variant.
  Hierarchy(Method method, const ObsConfig& obs, const PriorityConfig& priority, int num_envs,
            int num_robots, int num_objects);

  /// New episodes in `envs`: uniform priorities over undelivered objects, targets from them.
  void Reset(const sim::BatchState& state, std::span<const int> envs);

  /// Fills `obs` [(E*N) x HigherObsSize] and `mask` [(E*N) x HigherOutputs] (1 valid, 0 not:
  /// empty slots, delivered objects, and alpha/beta without communication). A categorical row
  /// with nothing valid (every object delivered) gets output 0 valid, and Apply ignores it.
  void BuildHigher(const model::Model& model, const sim::BatchState& state, std::span<float> obs,
                   std::span<float> mask);

  /// Applies `actions` [(E*N) x HigherActionWidth] (from the rows BuildHigher made last).
  void Apply(const sim::BatchState& state, std::span<const int> actions);

  /// Fills `obs` [(E*N) x LowerObsSize()] for the current targets.
  void BuildLower(const model::Model& model, const sim::BatchState& state, std::span<float> obs);

  int target(int env, int robot) const { return target_[Row(env, robot)]; }
  std::span<const double> phi(int env, int robot) const {
    return {&phi_[Row(env, robot) * num_objects_], static_cast<std::size_t>(num_objects_)};
  }
  /// The object ids of the K slots of the last BuildHigher (-1: empty slot); TIHDP and local.
  std::span<const int> slots(int env, int robot) const {
    return {&ids_[Row(env, robot) * obs_.k_objects], static_cast<std::size_t>(obs_.k_objects)};
  }
  int alpha(int env, int robot) const { return alpha_[Row(env, robot)]; }
  int beta(int env, int robot) const { return beta_[Row(env, robot)]; }
  /// c_i in {-1, 1}^K of the last Apply (TIHDP), empty otherwise.
  std::vector<int> commands(int env, int robot) const;

  Method method() const { return method_; }
  int num_envs() const { return num_envs_; }
  int num_robots() const { return num_robots_; }
  int num_objects() const { return num_objects_; }

 private:
  std::size_t Row(int env, int robot) const {
    return static_cast<std::size_t>(env) * num_robots_ + robot;
  }
  Method method_;
  ObsConfig obs_;
  PriorityConfig priority_;
  int num_envs_, num_robots_, num_objects_;
  std::vector<double> phi_;       // (E*N) x M
  std::vector<int> target_, alpha_, beta_;
  std::vector<int> ids_;          // (E*N) x K: the K slots of the last BuildHigher
  std::vector<int> c_;            // (E*N) x K
  PriorityInput in_;              // scratch
};

}  // namespace policy
