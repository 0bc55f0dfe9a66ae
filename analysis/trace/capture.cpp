#include "analysis/trace/capture.h"

#include <cmath>

#include "model/spec_yaml.h"
#include "sim/provenance.h"
#include "policy/team_policy.h"

namespace analysis::trace {

RecordedPriority RecordedPriorityOf(const policy::TeamSpec& team) {
  const policy::TeamKind* kind = policy::FindTeamKind(team.name);
  const bool layer = kind != nullptr && kind->priority_layer;
  return RecordedPriority{.layer = layer, .k_phi = layer, .communication = layer};
}

RolloutHeader MakeRolloutHeader(const model::Model& m, const policy::TeamSpec& team,
                                std::uint64_t seed) {
  RolloutHeader h;
  h.scenario_name = m.spec.name;
  h.scenario_yaml = model::SaveSpecToString(m.spec);
  h.team = team;
  h.team_priority = RecordedPriorityOf(team);
  h.seed = seed;
  h.producer = sim::ThisBuild();
  h.num_robots = m.num_robots;
  h.num_objects = m.num_objects;
  h.control_period_s = m.control_dt_s;
  h.goal_radius_m = m.goal_radius_m;
  h.robot_radius_m = m.robot_radius_m;
  h.object_radius_m = m.object_radius_m;
  h.arena_half_extent_m = m.arena_half_extent_m;
  return h;
}

EpisodeInfo CaptureEpisodeInfo(const model::Model& m, const sim::BatchState& s, int env, int episode) {
  EpisodeInfo info;
  info.env = env;
  info.episode = episode;
  info.seed = s.episode_seed(env);
  for (int l = 0; l < s.num_objects(); ++l) {
    const model::WeightClass c = s.true_class(env, l);
    info.classes.emplace_back(model::ToString(c));
    info.masses_kg.push_back(m.class_mass_kg[static_cast<int>(c)]);
    info.goal_x.push_back(s.goal_x(env, l));
    info.goal_y.push_back(s.goal_y(env, l));
  }
  return info;
}

StepRecord CaptureStep(const sim::BatchState& s, int env) {
  StepRecord r;
  r.t = s.step_in_episode(env);
  r.robots.resize(s.num_robots());
  for (int i = 0; i < s.num_robots(); ++i) {
    RobotFrame& f = r.robots[i];
    f.x = s.robot_x(env, i);
    f.y = s.robot_y(env, i);
    f.theta = s.robot_theta(env, i);
    f.vx = s.robot_vx(env, i);
    f.vy = s.robot_vy(env, i);
    f.omega = s.robot_omega(env, i);
    f.cmd_v = s.applied_v(env, i);
    f.cmd_omega = s.applied_omega(env, i);
    f.cmd_discrete = s.applied_discrete(env, i);
  }
  r.objects.resize(s.num_objects());
  for (int l = 0; l < s.num_objects(); ++l) {
    ObjectFrame& f = r.objects[l];
    f.x = s.object_x(env, l);
    f.y = s.object_y(env, l);
    f.theta = std::remainder(static_cast<double>(s.object_theta(env, l)), 2 * M_PI);
    f.vx = s.object_vx(env, l);
    f.vy = s.object_vy(env, l);
    f.omega = s.object_omega(env, l);
    f.delivered = s.delivered(env, l);
    f.reward = s.reward(env, l);
  }
  return r;
}

}  // namespace analysis::trace
