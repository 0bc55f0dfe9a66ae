#pragma once
// The oracle: a team that knows the weights. It derives each class's coalition size from
// contact mechanics (team_sizes.h), plans the whole episode as a time-extended plan (plan.h,
// time model time_model.h), and drives every robot with the scripted push controller
// (policy/push_controller.h) to the first undelivered object of its list, side by side with
// its coalition. It replans from the current state when an object is delivered and when a push
// fails (a complete coalition pushes and the object does not move for stall_steps); an object
// whose push failed max_failures times is left out for the rest of the episode.
//
// It is not a policy the paper's robots could run (they do not see weights): its COR, TOCR and
// completion times are the ceiling that evaluations show beside the other teams. Built through
// analysis::optimality::MakeAnyTeam (team name "oracle"), like every team a TeamPolicy.

#include <array>
#include <vector>

#include "analysis/optimality/plan.h"
#include "analysis/optimality/time_model.h"
#include "policy/push_controller.h"
#include "policy/team_policy.h"

namespace analysis::optimality {

struct OracleParams {
  PlanOptions plan;                ///< Per (re)plan; the paper's sizes solve in milliseconds.
  policy::PushParams push;         ///< The lower layer (the scripted teams' controller).
  float stall_speed_mps = 0.02f;   ///< Object slower than this while its coalition pushes: stalled.
  int stall_steps = 30;            ///< 3 s stalled: the push failed, replan.
  int max_failures = 2;            ///< Failed pushes after which an object is left out.
};

class OracleTeam final : public policy::TeamPolicy {
 public:
  /// @throws std::invalid_argument if num_envs < 1.
  OracleTeam(const model::Model& model, int num_envs, OracleParams params = {});
  std::string name() const override { return "oracle"; }
  void OnEpisodeStart(const model::Model& model, const sim::BatchState& state,
                      std::span<const int> envs) override;
  void Act(const model::Model& model, const sim::BatchState& state, sim::Actions& actions) override;
  int Target(int env, int robot) const override { return target_[Index(env, robot)]; }

  /// The coalition size per weight class the oracle plans with (0: immovable).
  const std::array<int, model::kNumWeightClasses>& robots_needed() const { return robots_needed_; }
  /// The plan env `env` follows (from its last replan) and how many plans it made this episode.
  const Plan& plan(int env) const { return envs_[static_cast<std::size_t>(env)].plan; }
  int plans_made(int env) const { return envs_[static_cast<std::size_t>(env)].plans; }

 private:
  struct EnvState {
    Plan plan;
    std::vector<unsigned char> delivered_at_plan;  ///< M: delivery flags the plan started from.
    std::vector<int> failures;                     ///< M: failed pushes this episode.
    std::vector<int> stall;                        ///< M: steps stalled under a full coalition.
    std::vector<int> coalition_of;  ///< Robot -> index of its current task in plan.tasks, -1.
    /// Per task: its members from right to left across the push line (lane order). Chosen
    /// from where they are while nobody pushes it yet, then kept, so that robots never have
    /// to cross each other to reach their side.
    std::vector<std::vector<int>> lanes;
    int plans = 0;
  };
  std::size_t Index(int env, int robot) const {
    return static_cast<std::size_t>(env) * num_robots_ + robot;
  }
  void Replan(const model::Model& m, const sim::BatchState& s, int env);
  /// Each robot's current task: the first planned object of its list not yet delivered.
  void AssignTargets(const sim::BatchState& s, int env);
  /// Updates the lane order of task k of env (see EnvState::lanes).
  void OrderLanes(const sim::BatchState& s, int env, std::size_t k);

  OracleParams params_;
  int num_robots_, num_objects_;
  std::array<int, model::kNumWeightClasses> robots_needed_{};  // before time_model_: it uses them
  TimeModel time_model_;
  std::vector<EnvState> envs_;
  std::vector<int> target_;
  std::vector<policy::PushState> push_;
};

}  // namespace analysis::optimality
