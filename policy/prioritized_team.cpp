#include "policy/prioritized_team.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace policy {
namespace {

// Co-pushers on the shield's boundary (no slack, unlike the oracle's 2 cm): with 1 and 2 cm
// this team delivered 2 and 0 of 32 medium objects of the two-robot test
// (PrioritizedTeamTest.RequestsBringASecondRobotToAMediumObject; >= 3 without), and the shield
// costs it at most 0.018 COR without any.
constexpr float kCoPushSlackM = 0.0f;

}  // namespace

PrioritizedTeam::PrioritizedTeam(const model::Model& m, int num_envs,
                                 const PriorityConfig& config, PrioritizedParams params)
    : config_(config),
      params_(params),
      num_robots_(m.num_robots),
      num_objects_(m.num_objects) {
  if (params_.k_nearest < 1) throw std::invalid_argument("PrioritizedTeam: k_nearest must be >= 1");
  const std::size_t robots = static_cast<std::size_t>(num_envs) * num_robots_;
  phi_.assign(robots * num_objects_, 0.0);
  target_.assign(robots, -1);
  alpha_.assign(robots, 0);
  beta_.assign(robots, 0);
  stall_.assign(robots, 0);
  c_.assign(robots, {});
  abandoned_.assign(robots * num_objects_, 0);
  cbar_.assign(robots * num_objects_, 0);
  push_.assign(robots, {});
}

void PrioritizedTeam::OnEpisodeStart(const model::Model& m, const sim::BatchState& s,
                                     std::span<const int> envs) {
  std::vector<unsigned char> delivered(m.num_objects);
  for (int e : envs) {
    for (int l = 0; l < m.num_objects; ++l) delivered[l] = s.delivered(e, l);
    const PriorityOutput init = InitialPriorities(num_robots_, delivered);
    for (int i = 0; i < num_robots_; ++i) {
      const std::size_t k = Index(e, i);
      std::copy_n(&init.phi[static_cast<std::size_t>(i) * num_objects_], num_objects_,
                  &phi_[k * num_objects_]);
      target_[k] = init.target[i];
      alpha_[k] = beta_[k] = stall_[k] = 0;
      c_[k].clear();
      std::fill_n(&abandoned_[k * num_objects_], num_objects_, 0);
      std::fill_n(&cbar_[k * num_objects_], num_objects_, 0);
      push_[k] = {};
    }
  }
}

void PrioritizedTeam::HigherLayer(const model::Model& m, const sim::BatchState& s, int e, int i,
                                  std::vector<int>& cbar_row) {
  const std::size_t k = Index(e, i);
  const float x = s.robot_x(e, i), y = s.robot_y(e, i);
  // K nearest undelivered objects (ties: lower id first), padded with -1.
  std::vector<std::pair<float, int>> near;
  for (int l = 0; l < m.num_objects; ++l) {
    if (!s.delivered(e, l)) near.emplace_back(std::hypot(s.object_x(e, l) - x, s.object_y(e, l) - y), l);
  }
  std::sort(near.begin(), near.end());
  const int K = params_.k_nearest;
  std::vector<int> ids(K, -1);
  for (int j = 0; j < K && j < static_cast<int>(near.size()); ++j) ids[j] = near[j].second;

  // Stall bookkeeping on the current target.
  const int t = target_[k];
  const bool pushing = t >= 0 && push_[k].pushing;
  const bool moving = t >= 0 && std::hypot(s.object_vx(e, t), s.object_vy(e, t)) >= params_.stall_speed_mps;
  stall_[k] = pushing && !moving ? stall_[k] + 1 : 0;
  if (t >= 0 && stall_[k] >= params_.stall_abandon_steps) {
    abandoned_[k * num_objects_ + t] = 1;
    stall_[k] = 0;
  }
  const bool gave_up_t = t >= 0 && abandoned_[k * num_objects_ + t];
  // Busy: pushing the target (while it moves or the stall is young), or about to.
  const bool near_target =
      t >= 0 && std::hypot(s.object_x(e, t) - x, s.object_y(e, t) - y) < 0.6f;
  const bool busy = t >= 0 && !gave_up_t && (pushing ? (moving || stall_[k] > 0) : near_target);
  // A request by another robot (from the signals of the last step), nearest first.
  int requested = -1;
  float requested_d = 0;
  for (int j = 0; j < num_robots_; ++j) {
    const std::size_t kj = Index(e, j);
    const int r = target_[kj];
    if (j == i || !alpha_[kj] || r < 0 || s.delivered(e, r) || abandoned_[k * num_objects_ + r]) {
      continue;
    }
    const float d = std::hypot(s.object_x(e, r) - x, s.object_y(e, r) - y);
    if (requested < 0 || d < requested_d) {
      requested = r;
      requested_d = d;
    }
  }
  // Preferred object: (1) the target it is pushing, while that makes progress or the stall is
  // young; (2) if free, an object another robot requests help with (if it is out of view, all
  // neighbours get -1, so that only the request raises a priority); (3) the nearest neighbour
  // it has not given up on; (4) the nearest neighbour.
  int preferred = -1;
  bool all_down = false;
  if (busy) {
    preferred = t;
  } else if (requested >= 0 && config_.communication) {
    preferred = requested;
    all_down = std::find(ids.begin(), ids.end(), requested) == ids.end();
  }
  for (int j = 0; j < K && preferred < 0; ++j) {
    if (ids[j] >= 0 && !abandoned_[k * num_objects_ + ids[j]]) preferred = ids[j];
  }
  if (preferred < 0) preferred = ids[0];
  std::vector<int>& c = c_[k];
  c.assign(K, -1);
  for (int j = 0; j < K && !all_down; ++j) {
    if (ids[j] >= 0 && ids[j] == preferred) c[j] = 1;
  }
  // MapCommands rejects padding commands other than +-1, and skips padded ids.
  cbar_row = MapCommands(m.num_objects, ids, c);
  alpha_[k] = stall_[k] >= params_.stall_request_steps ? 1 : 0;
  beta_[k] = busy ? 0 : 1;
}

void PrioritizedTeam::Act(const model::Model& m, const sim::BatchState& s, sim::Actions& actions) {
  if (static_cast<std::size_t>(s.num_envs()) * num_robots_ > target_.size()) {
    throw std::logic_error("PrioritizedTeam: built for fewer environments than the batch has");
  }
  const int N = num_robots_, M = num_objects_;
  PriorityInput in;
  in.num_robots = N;
  in.num_objects = M;
  std::vector<int> row;
  for (int e = 0; e < s.num_envs(); ++e) {
    in.phi.assign(&phi_[Index(e, 0) * M], &phi_[Index(e, 0) * M] + static_cast<std::size_t>(N) * M);
    in.target.assign(&target_[Index(e, 0)], &target_[Index(e, 0)] + N);
    in.cbar.assign(static_cast<std::size_t>(N) * M, 0);
    in.alpha.assign(N, 0);
    in.beta.assign(N, 0);
    in.delivered.assign(M, 0);
    for (int l = 0; l < M; ++l) in.delivered[l] = s.delivered(e, l);
    for (int i = 0; i < N; ++i) {
      HigherLayer(m, s, e, i, row);
      std::copy(row.begin(), row.end(), &in.cbar[static_cast<std::size_t>(i) * M]);
      std::copy(row.begin(), row.end(), &cbar_[Index(e, i) * M]);
      in.alpha[i] = alpha_[Index(e, i)];
      in.beta[i] = beta_[Index(e, i)];
    }
    // The paper variant can produce non-finite priorities, which the layer rejects as input:
    // once that happened the robot keeps its last finite-free state visible to the monitors
    // (the rollout records the non-finite values) and stops (target -1).
    bool finite = true;
    for (double v : in.phi) finite = finite && std::isfinite(v);
    if (!finite) {
      for (int i = 0; i < N; ++i) {
        target_[Index(e, i)] = -1;
        actions.SetContinuous(e, i, 0, 0);
      }
      continue;
    }
    const PriorityOutput out = UpdatePriorities(config_, in);
    std::copy(out.phi.begin(), out.phi.end(), &phi_[Index(e, 0) * M]);
    for (int i = 0; i < N; ++i) {
      const std::size_t k = Index(e, i);
      if (out.target[i] != target_[k]) push_[k] = {};
      target_[k] = out.target[i];
    }
    for (int i = 0; i < N; ++i) {
      const std::size_t k = Index(e, i);
      if (target_[k] < 0) {
        actions.SetContinuous(e, i, 0, 0);
        continue;
      }
      // Robots sharing a target push side by side (CoPushSpacing).
      int n = 0, rank = 0;
      for (int j = 0; j < N; ++j) {
        if (target_[Index(e, j)] != target_[k]) continue;
        if (j < i) ++rank;
        ++n;
      }
      const float offset = (rank - 0.5f * (n - 1)) * CoPushSpacing(m, kCoPushSlackM);
      const sim::Command cmd = PushObject(m, s, e, i, target_[k], params_.push, push_[k], offset);
      actions.SetContinuous(e, i, cmd.v_mps, cmd.omega_radps);
    }
  }
}

void PrioritizedTeam::GetInternals(int env, int robot, policy::RobotInternals& out) const {
  const std::size_t k = Index(env, robot);
  out.priority.assign(&phi_[k * num_objects_], &phi_[k * num_objects_] + num_objects_);
  out.target = target_[k];
  out.alpha = alpha_[k];
  out.beta = beta_[k];
  out.c = c_[k];
}

}  // namespace policy
