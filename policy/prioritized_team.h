#pragma once
// A scripted TIHDP team: the paper's three layers with the learned policies replaced by rules,
// so the priority layer and its communication run (and can be audited) before anything is
// trained.
//
//  higher layer (scripted, local): robot i sees its K nearest undelivered objects; it emits
//    c = +1 for the one it prefers and -1 for the others. It prefers the object it is pushing
//    while that makes progress (or the stall is young); a free robot prefers an object that
//    another robot requested help with (last step's alpha and target of the others; if that
//    object is out of view it emits -1 for all neighbours, so only the request raises a
//    priority); otherwise the nearest object it has not given up on. When it pushes its target
//    and the object does not move for `stall_request_steps`, it requests help (alpha = 1);
//    after `stall_abandon_steps` it gives up on that object for the episode. It responds to
//    requests (beta = 1) whenever it is not busy pushing.
//  intermediate layer: policy::UpdatePriorities (paper or projected variant, k_phi,
//    communication on/off), which picks the target l*_i = argmax phi_i.
//  lower layer: policy::PushObject on l*_i.
// Robots do not know weights: a medium object stalls one robot and gets help through a
// request; a heavy one stalls everyone and is eventually abandoned.

#include <span>
#include <vector>

#include "policy/priority_layer.h"
#include "policy/push_controller.h"
#include "policy/team_policy.h"

namespace policy {

struct PrioritizedParams {
  int k_nearest = 3;                ///< K, the objects the higher layer sees.
  float stall_speed_mps = 0.02f;    ///< Target slower than this while pushed: stalled.
  int stall_request_steps = 10;     ///< 1 s stalled: request help.
  int stall_abandon_steps = 120;    ///< 12 s stalled: give up on the object.
  PushParams push;
};

class PrioritizedTeam final : public TeamPolicy {
 public:
  PrioritizedTeam(const model::Model& model, int num_envs, const PriorityConfig& config,
                  PrioritizedParams params = {});
  std::string name() const override { return "prioritized"; }
  void OnEpisodeStart(const model::Model& model, const sim::BatchState& state,
                      std::span<const int> envs) override;
  void Act(const model::Model& model, const sim::BatchState& state, sim::Actions& actions) override;
  int Target(int env, int robot) const override { return target_[Index(env, robot)]; }
  bool HasInternals() const override { return true; }
  void GetInternals(int env, int robot, policy::RobotInternals& out) const override;
  /// The higher layer's commands of the last Act mapped onto object ids (cbar_i, M values in
  /// {-1, 0, 1}: 0 for an object out of its K-nearest view), e.g. to label the slots of a
  /// learned higher layer that imitates this team (policy/learned/imitation.h).
  std::span<const int> CommandsById(int env, int robot) const {
    return {&cbar_[Index(env, robot) * num_objects_], static_cast<std::size_t>(num_objects_)};
  }

 private:
  std::size_t Index(int env, int robot) const {
    return static_cast<std::size_t>(env) * num_robots_ + robot;
  }
  void HigherLayer(const model::Model& m, const sim::BatchState& s, int env, int robot,
                   std::vector<int>& cbar_row);

  PriorityConfig config_;
  PrioritizedParams params_;
  int num_robots_, num_objects_;
  // Per env x robot (x object for phi and abandoned).
  std::vector<double> phi_;
  std::vector<int> target_, alpha_, beta_, stall_;
  std::vector<std::vector<int>> c_;
  std::vector<unsigned char> abandoned_;
  std::vector<int> cbar_;  // env x robot x object: the last Act's cbar rows
  std::vector<PushState> push_;
};

}  // namespace policy
