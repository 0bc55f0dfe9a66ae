#include "model/model.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "model/spec_yaml.h"

namespace model {

std::string_view ToString(WeightClass c) {
  switch (c) {
    case WeightClass::kLight: return "light";
    case WeightClass::kMedium: return "medium";
    case WeightClass::kHeavy: return "heavy";
  }
  return "?";
}

namespace {
std::uint64_t Fnv1a(std::string_view s) {
  std::uint64_t h = 1469598103934665603ull;
  for (unsigned char ch : s) {
    h ^= ch;
    h *= 1099511628211ull;
  }
  return h;
}
}  // namespace

Model Compile(const ScenarioSpec& spec) {
  Validate(spec);
  Model m{};
  m.spec = spec;
  m.fingerprint = Fnv1a(SaveSpecToString(spec));
  const RobotSpec& r = spec.robots;
  const ObjectSpec& o = spec.objects;
  const PhysicsSpec& p = spec.physics;

  m.num_robots = r.count;
  m.num_objects = o.light + o.medium + o.heavy;
  m.num_bodies = m.num_robots + m.num_objects;

  m.robot_radius_m = static_cast<float>(r.collision_radius_m);
  m.robot_mass_kg = static_cast<float>(r.mass_kg);
  m.robot_inv_mass = static_cast<float>(1.0 / r.mass_kg);
  const double inertia = r.mass_kg *
      (r.footprint_length_m * r.footprint_length_m + r.footprint_width_m * r.footprint_width_m) /
      12.0;
  m.robot_yaw_inertia_kgm2 = static_cast<float>(inertia);
  m.robot_inv_inertia = static_cast<float>(1.0 / inertia);
  m.half_track_m = static_cast<float>(r.wheel_track_m / 2.0);
  m.wheel_force_max_n = static_cast<float>(r.max_push_force_n / 2.0);
  m.max_speed_mps = static_cast<float>(r.max_speed_mps);
  m.max_yaw_rate_radps = static_cast<float>(r.max_yaw_rate_radps);

  m.object_radius_m = static_cast<float>(o.radius_m);
  const double masses[kNumWeightClasses] = {o.light_mass_kg, o.medium_mass_kg, o.heavy_mass_kg};
  for (int c = 0; c < kNumWeightClasses; ++c) {
    const double mass = masses[c];
    const double friction = o.ground_friction * mass * p.gravity_mps2;
    m.class_mass_kg[c] = static_cast<float>(mass);
    m.class_inv_mass[c] = static_cast<float>(1.0 / mass);
    m.class_inv_inertia[c] = static_cast<float>(2.0 / (mass * o.radius_m * o.radius_m));
    m.class_friction_force_n[c] = static_cast<float>(friction);
    m.class_friction_torque_nm[c] = static_cast<float>(2.0 / 3.0 * friction * o.radius_m);
    // A team of k robots pushing straight delivers at most k * F_push.
    const double ratio = friction / r.max_push_force_n;
    // Validate bounds the ratio (<= 1e6); the clamp keeps the int conversion defined anyway.
    const double ceiled = std::ceil(std::min(ratio, 1e9) - 1e-9);
    const int needed = ceiled < 1 ? 1 : static_cast<int>(ceiled);
    m.class_robots_needed[c] = needed;
    m.class_transportable[c] = needed <= r.count;
  }
  m.base_classes.reserve(m.num_objects);
  for (int i = 0; i < o.light; ++i) m.base_classes.push_back(WeightClass::kLight);
  for (int i = 0; i < o.medium; ++i) m.base_classes.push_back(WeightClass::kMedium);
  for (int i = 0; i < o.heavy; ++i) m.base_classes.push_back(WeightClass::kHeavy);
  m.num_transportable = 0;
  for (WeightClass c : m.base_classes) {
    if (m.class_transportable[static_cast<int>(c)]) ++m.num_transportable;
  }

  m.goal_radius_m = static_cast<float>(spec.task.goal_radius_m);
  m.episode_steps = spec.task.episode_steps;
  m.control_dt_s = static_cast<float>(spec.task.control_period_s);
  m.substeps = p.substeps;
  m.substep_dt_s = static_cast<float>(spec.task.control_period_s / p.substeps);

  m.solver_iterations = p.solver_iterations;
  m.relax_iterations = p.relax_iterations;
  m.contact_friction = static_cast<float>(p.contact_friction);
  m.contact_slop_m = static_cast<float>(p.contact_slop_m);
  m.position_correction = static_cast<float>(p.position_correction);
  m.max_correction_speed_mps = static_cast<float>(p.max_correction_speed_mps);
  m.speculative_margin_m = static_cast<float>(p.speculative_margin_m);

  m.arena_half_extent_m = static_cast<float>(spec.layout.arena_half_extent_m);
  m.layout = spec.layout;
  return m;
}

}  // namespace model
