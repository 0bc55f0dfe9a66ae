#include "analysis/optimality/oracle_team.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "analysis/optimality/team_sizes.h"

namespace analysis::optimality {
namespace {
float LaneOffset(const model::Model& m, int rank, int n);
}  // namespace

OracleTeam::OracleTeam(const model::Model& model, int num_envs, OracleParams params)
    : params_(params),
      num_robots_(model.num_robots),
      num_objects_(model.num_objects),
      robots_needed_(DeriveTeamSizes(model)),
      time_model_(CalibratedTimeModel(model, robots_needed_)) {
  if (num_envs < 1) throw std::invalid_argument("OracleTeam: num_envs must be >= 1");
  envs_.resize(static_cast<std::size_t>(num_envs));
  target_.assign(static_cast<std::size_t>(num_envs) * num_robots_, -1);
  push_.resize(target_.size());
}

void OracleTeam::OnEpisodeStart(const model::Model& m, const sim::BatchState& s,
                                std::span<const int> envs) {
  for (int e : envs) {
    EnvState& es = envs_.at(static_cast<std::size_t>(e));
    es = EnvState{};
    es.failures.assign(num_objects_, 0);
    es.stall.assign(num_objects_, 0);
    for (int i = 0; i < num_robots_; ++i) {
      target_[Index(e, i)] = -1;
      push_[Index(e, i)] = {};
    }
    Replan(m, s, e);
  }
}

void OracleTeam::Replan(const model::Model& m, const sim::BatchState& s, int env) {
  EnvState& es = envs_[static_cast<std::size_t>(env)];
  PlanProblem problem = BuildPlanProblem(time_model_, m, s, env, robots_needed_);
  for (int l = 0; l < num_objects_; ++l) {
    if (es.failures[l] >= params_.max_failures) problem.robots_needed[l] = 0;
  }
  es.plan = SolveTimeExtendedPlan(problem, params_.plan);
  // Without a plan (a solver error, which the plan tests rule out for these sizes) the robots
  // stop rather than guess: the evaluation then shows the oracle failing, not a silent
  // fallback to another team.
  if (es.plan.info.status != SolveStatus::kOptimal && es.plan.info.status != SolveStatus::kFeasible) {
    es.plan.robot_sequence.assign(num_robots_, {});
    es.plan.tasks.clear();
  }
  es.delivered_at_plan.assign(num_objects_, 0);
  for (int l = 0; l < num_objects_; ++l) es.delivered_at_plan[l] = s.delivered(env, l);
  es.stall.assign(num_objects_, 0);
  es.lanes.clear();
  for (const PlannedTask& task : es.plan.tasks) es.lanes.push_back(task.robots);
  ++es.plans;
  AssignTargets(s, env);
}

void OracleTeam::AssignTargets(const sim::BatchState& s, int env) {
  EnvState& es = envs_[static_cast<std::size_t>(env)];
  es.coalition_of.assign(num_robots_, -1);
  for (int i = 0; i < num_robots_; ++i) {
    int target = -1;
    if (static_cast<std::size_t>(i) < es.plan.robot_sequence.size()) {
      for (int l : es.plan.robot_sequence[i]) {
        if (!s.delivered(env, l) && es.failures[l] < params_.max_failures) {
          target = l;
          break;
        }
      }
    }
    for (std::size_t k = 0; k < es.plan.tasks.size() && target >= 0; ++k) {
      if (es.plan.tasks[k].object == target) es.coalition_of[i] = static_cast<int>(k);
    }
    const std::size_t idx = Index(env, i);
    if (target_[idx] != target) push_[idx] = {};
    target_[idx] = target;
  }
}

namespace {
// Co-pushers stand 2 cm inside the shield's safe set, not on its boundary, where the shield
// lets neither approach the other at all and every steering correction of the pair became an
// intervention (under the shield the oracle lost 0.08-0.11 COR on three of the four Table III
// rows). Picked on validation seed 7 (128 episodes per Table III row, under the shield: mean
// COR 0.800 / 0.830 / 0.839 / 0.840 at 0 / 1 / 2 / 3 cm); without the shield it moves the
// oracle's COR by at most 0.004 (README figures).
constexpr float kCoPushSlackM = 0.02f;

// Coalition members push side by side, as the prioritized team's robots do: rank r of n in
// lane order (right to left across the push line) gets the lateral offset
// (r - (n - 1) / 2) * policy::CoPushSpacing (two radii, the safety clearance and the slack).
// (The prioritized team ranks by robot id, so two of its robots may have to cross each other's
// path to reach their sides, and then block each other.)
float LaneOffset(const model::Model& m, int rank, int n) {
  return (static_cast<float>(rank) - 0.5f * static_cast<float>(n - 1)) *
         policy::CoPushSpacing(m, kCoPushSlackM);
}
}  // namespace

void OracleTeam::OrderLanes(const sim::BatchState& s, int env, std::size_t k) {
  EnvState& es = envs_[static_cast<std::size_t>(env)];
  std::vector<int>& lane = es.lanes[k];
  const int l = es.plan.tasks[k].object;
  for (int i : lane) {
    if (target_[Index(env, i)] == l && push_[Index(env, i)].pushing) return;  // keep it
  }
  const float zx = s.object_x(env, l), zy = s.object_y(env, l);
  float ux = s.goal_x(env, l) - zx, uy = s.goal_y(env, l) - zy;
  const float n = std::hypot(ux, uy);
  if (n < 1e-6f) return;
  ux /= n;
  uy /= n;
  // Signed distance to the left of the object-goal line (the push controller's positive
  // lateral offset); ties by robot id, so the order is deterministic.
  const auto left = [&](int i) { return -(s.robot_x(env, i) - zx) * uy + (s.robot_y(env, i) - zy) * ux; };
  std::stable_sort(lane.begin(), lane.end(), [&](int a, int b) { return left(a) < left(b); });
}

void OracleTeam::Act(const model::Model& m, const sim::BatchState& s, sim::Actions& actions) {
  if (static_cast<std::size_t>(s.num_envs()) > envs_.size()) {
    throw std::logic_error("OracleTeam: built for fewer environments than the batch has");
  }
  for (int e = 0; e < s.num_envs(); ++e) {
    EnvState& es = envs_[static_cast<std::size_t>(e)];
    bool replan = false;
    for (int l = 0; l < num_objects_; ++l) {
      replan = replan || (s.delivered(e, l) != (es.delivered_at_plan[l] != 0));
    }
    if (!replan) {
      // A push fails when the whole planned coalition is at the object, pushing, and it does
      // not move: something the plan did not foresee (another object or a wall in the way).
      for (const PlannedTask& task : es.plan.tasks) {
        const int l = task.object;
        bool all_pushing = !task.robots.empty() && !s.delivered(e, l);
        for (int i : task.robots) {
          all_pushing = all_pushing && target_[Index(e, i)] == l && push_[Index(e, i)].pushing;
        }
        const float speed = std::hypot(s.object_vx(e, l), s.object_vy(e, l));
        es.stall[l] = (all_pushing && speed < params_.stall_speed_mps) ? es.stall[l] + 1 : 0;
        if (es.stall[l] >= params_.stall_steps) {
          ++es.failures[l];
          replan = true;
        }
      }
    }
    if (replan) Replan(m, s, e);
    // Lanes and the shared steering point of every coalition (policy::CoalitionAim).
    const std::size_t tasks = es.plan.tasks.size();
    std::vector<policy::CoalitionAim> aims(tasks);
    for (std::size_t k = 0; k < tasks; ++k) {
      if (es.lanes[k].size() < 2) continue;
      OrderLanes(s, e, k);
      const int l = es.plan.tasks[k].object;
      const int n = static_cast<int>(es.lanes[k].size());
      bool all_pushing = true;
      for (int r = 0; r < n; ++r) {
        const int i = es.lanes[k][r];
        float vx = 0, vy = 0;
        policy::VirtualPushPosition(m, s, e, i, l, LaneOffset(m, r, n), vx, vy);
        aims[k].x += vx / n;
        aims[k].y += vy / n;
        all_pushing = all_pushing && target_[Index(e, i)] == l && push_[Index(e, i)].pushing;
      }
      aims[k].hold = !all_pushing;
    }
    for (int i = 0; i < num_robots_; ++i) {
      const std::size_t idx = Index(e, i);
      const int k = es.coalition_of[i];
      if (target_[idx] < 0 || k < 0) {
        actions.SetContinuous(e, i, 0, 0);
        continue;
      }
      const std::vector<int>& members = es.lanes[static_cast<std::size_t>(k)];
      const int n = static_cast<int>(members.size());
      int rank = 0;
      while (rank < n && members[rank] != i) ++rank;
      const sim::Command cmd =
          policy::PushObject(m, s, e, i, target_[idx], params_.push, push_[idx], LaneOffset(m, rank, n),
                             n > 1 ? &aims[static_cast<std::size_t>(k)] : nullptr);
      actions.SetContinuous(e, i, cmd.v_mps, cmd.omega_radps);
    }
  }
}

}  // namespace analysis::optimality
