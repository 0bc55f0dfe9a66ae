#pragma once
// The compiled, validated, immutable scenario (MuJoCo's mjModel; Drake's "context-free" data).
//
// Produced only by Compile(); everything downstream holds `const Model&`. Derived physical
// quantities (inverse masses, friction limits, robots needed per weight class) are computed
// here once, in float where the simulator uses them. The simulator works in float: positions
// within an 8 m arena keep sub-micrometre resolution.

#include <array>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "model/spec.h"

namespace model {

enum class WeightClass : std::uint8_t { kLight = 0, kMedium = 1, kHeavy = 2 };
inline constexpr int kNumWeightClasses = 3;
std::string_view ToString(WeightClass c);

struct Model {
  ScenarioSpec spec;          ///< The spec this model was compiled from (resolved defaults).
  std::uint64_t fingerprint;  ///< Hash of the resolved spec; data checks it belongs to us.

  int num_robots;
  int num_objects;
  int num_bodies;             ///< Robots first (0..N-1), then objects (N..N+M-1).

  // Robots (identical). Body frame: x forward, y left; wheels at y = +-half_track.
  float robot_radius_m;
  float robot_mass_kg;
  float robot_inv_mass;
  float robot_yaw_inertia_kgm2;  ///< Footprint box: m (L^2 + W^2) / 12.
  float robot_inv_inertia;
  float half_track_m;
  float wheel_force_max_n;       ///< Per wheel: max_push_force_n / 2.
  float max_speed_mps;
  float max_yaw_rate_radps;

  // Objects: discs, per weight class (indexed by WeightClass).
  float object_radius_m;
  std::array<float, kNumWeightClasses> class_mass_kg;
  std::array<float, kNumWeightClasses> class_inv_mass;
  std::array<float, kNumWeightClasses> class_inv_inertia;     ///< Disc: 2 / (m r^2).
  std::array<float, kNumWeightClasses> class_friction_force_n;  ///< mu m g.
  /// Max ground friction torque: (2/3) mu m g r (uniform pressure under a disc).
  std::array<float, kNumWeightClasses> class_friction_torque_nm;
  /// Robots needed to overcome stiction pushing straight: ceil(mu m g / F_push).
  std::array<int, kNumWeightClasses> class_robots_needed;
  /// The class can be moved by this scenario's team (robots needed <= N).
  std::array<bool, kNumWeightClasses> class_transportable;
  std::vector<WeightClass> base_classes;  ///< Size M, light then medium then heavy.
  int num_transportable;                  ///< Objects whose class is transportable.

  // Task.
  float goal_radius_m;
  int episode_steps;
  float control_dt_s;
  int substeps;
  float substep_dt_s;

  // Solver.
  int solver_iterations;
  int relax_iterations;
  float contact_friction;
  float contact_slop_m;
  float position_correction;
  float max_correction_speed_mps;
  float speculative_margin_m;

  // Layout and arena.
  float arena_half_extent_m;
  LayoutSpec layout;
};

/// Validates `spec` and compiles it.
/// @throws SpecError naming the source, the field path and the reason for the first problem.
Model Compile(const ScenarioSpec& spec);

/// The checks Compile runs, without compiling (model/validate.cpp).
/// @throws SpecError as Compile does.
void Validate(const ScenarioSpec& spec);

}  // namespace model
