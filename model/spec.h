#pragma once
// The editable scenario description (MuJoCo's mjSpec, Drake's config structs).
//
// A ScenarioSpec is plain data with documented defaults. It is loaded from YAML
// (model/spec_yaml.h), may be edited in code, and is compiled once into an immutable,
// validated model::Model (model/model.h). Every field below that has a default is optional
// in YAML; `tihdp scenario show NAME` prints the fully resolved spec so no default is hidden.
// Units are SI and named in the field.

#include <map>
#include <string>

namespace model {

/// TurtleBot3 Waffle Pi defaults (ROBOTIS e-manual: 0.26 m/s, 1.82 rad/s, 1.8 kg,
/// 281 mm x 306 mm footprint, 287 mm wheel separation).
struct RobotSpec {
  int count = 0;                        ///< Required, >= 1.
  double max_speed_mps = 0.26;          ///< Top linear speed (also the wheel speed limit).
  double max_yaw_rate_radps = 1.82;     ///< Top yaw rate.
  double mass_kg = 1.8;
  double footprint_length_m = 0.281;    ///< Along the heading; sets the yaw inertia.
  double footprint_width_m = 0.306;     ///< Across the heading; sets the yaw inertia.
  /// Radius of the collision disc. Between the footprint's inscribed (0.140 m) and
  /// circumscribed (0.208 m) circles.
  double collision_radius_m = 0.16;
  double wheel_track_m = 0.287;         ///< Distance between the two drive wheels.
  /// Traction limit of the whole robot: the two wheels together push at most this hard,
  /// each wheel at most half of it.
  double max_push_force_n = 10.0;
};

/// Disc-shaped objects of three weight classes. Object ids 0..M-1 are assigned light first,
/// then medium, then heavy (before any per-episode shuffle, see LayoutSpec::shuffle_classes).
struct ObjectSpec {
  int light = 0;                        ///< Number of light objects (one robot moves one).
  int medium = 0;                       ///< Number of medium objects (two robots are needed).
  int heavy = 0;                        ///< Number of heavy objects (immovable by the team).
  double radius_m = 0.15;
  double light_mass_kg = 1.0;
  double medium_mass_kg = 3.5;
  double heavy_mass_kg = 20.0;
  /// Coulomb coefficient between objects and the ground (static = kinetic): a push below
  /// mu*m*g moves nothing.
  double ground_friction = 0.4;
};

struct TaskSpec {
  double goal_radius_m = 0.1;           ///< D: delivered iff ||z_l - z*_l|| <= D.
  int episode_steps = 400;              ///< Control steps per episode.
  double control_period_s = 0.1;        ///< 10 Hz control.
};

/// The paper's circular layout (Fig. 3b): robots near a ring of radius 1 m, objects near a
/// ring of 2 m, each object's goal on a ring of 3 m, inside a square arena with walls.
struct LayoutSpec {
  double robot_ring_radius_m = 1.0;
  double robot_offset_max_m = 0.5;      ///< Offset up to this, front/back/left/right.
  double object_ring_radius_m = 2.0;
  double object_offset_max_m = 0.3;
  double goal_ring_radius_m = 3.0;      ///< Goal l sits at object l's reference angle.
  double arena_half_extent_m = 4.0;     ///< Walls at x, y = +-this.
  bool random_ring_phase = true;        ///< Rotate each ring by a random angle per episode.
  bool random_heading = true;           ///< Uniform initial robot headings (else outward).
  bool shuffle_classes = true;          ///< Permute the weight classes over object ids.
};

struct PhysicsSpec {
  int substeps = 4;                     ///< Physics sub-steps per control step.
  int solver_iterations = 4;            ///< Velocity iterations per sub-step (with bias).
  int relax_iterations = 1;             ///< Iterations after position update (no bias).
  double gravity_mps2 = 9.81;
  double contact_friction = 0.3;        ///< Coulomb coefficient at disc-disc and wall contacts.
  double contact_slop_m = 0.002;        ///< Penetration tolerated before correction.
  double position_correction = 0.3;     ///< Baumgarte factor (fraction corrected per sub-step).
  double max_correction_speed_mps = 0.5;///< Cap on the push-out speed.
  double speculative_margin_m = 0.05;   ///< Contacts are considered from this separation on.
};

/// Where a spec came from: used to name file and line in error messages.
struct SourceInfo {
  std::string name;                     ///< File path, or "<builtin:NAME>", or "<string>".
  std::map<std::string, int> line_of;   ///< Field path ("robots.count") -> 1-based line.
};

struct ScenarioSpec {
  int version = 1;                      ///< Format version; only 1 exists.
  /// Required. 1 to 64 bytes of letters a-z A-Z, digits, '.', '_' and '-', not starting with
  /// '.' or '-': the name becomes part of output file names (`tihdp rollout` writes
  /// out/rollouts/NAME-TEAM-seedN.jsonl), so it must be safe as a file name everywhere.
  std::string name;
  /// Free text, at most 4096 bytes of well-formed UTF-8 (no overlong forms, surrogates or code
  /// points above U+10FFFF: it is written into JSON). No control characters (U+0000..U+001F,
  /// U+007F..U+009F) except newline and tab, which multi-line descriptions need.
  std::string description;
  RobotSpec robots;
  ObjectSpec objects;
  TaskSpec task;
  LayoutSpec layout;
  PhysicsSpec physics;
  SourceInfo source;                    ///< Not serialized.
};

}  // namespace model
