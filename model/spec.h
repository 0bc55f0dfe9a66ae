#pragma once
// The editable scenario description (MuJoCo's mjSpec, Drake's config structs).
//
// A ScenarioSpec is plain data with documented defaults. It is loaded from YAML
// (model/spec_yaml.h), may be edited in code, and is compiled once into an immutable,
// validated model::Model (model/model.h). Every field below that has a default is optional
// in YAML; `tihdp scenario show NAME` prints the fully resolved spec so no default is hidden.
// Units are SI and named in the field.
//
// Solver limits. Besides sign and magnitude ranges (model/validate.cpp), the fields below are
// bounded together by what the simulator (sim/detail/solver.cpp: sequential impulses with
// speculative contacts, sub-step h = control_period_s / substeps) stays stable and accurate
// for. Each bound is derived at the field it names; `tihdp scenario check` reports the first
// one violated with file, line, field and the numbers:
//   (T) tunnelling     (2 max_speed_mps + max_correction_speed_mps) h <= speculative_margin_m
//   (R) rotation       max_yaw_rate_radps h <= 0.5 rad
//   (A) motor authority max_push_force_n h / mass_kg <= 2 max_speed_mps
//   (M) margin         speculative_margin_m <= min(collision_radius_m, objects.radius_m)
//   (S) slop           contact_slop_m <= 5 mm
//   (W) wheels         wheel_track_m <= 2 collision_radius_m
// The train scenario's values: (T) 0.0255 <= 0.05 m, (R) 0.0455 rad, (A) 0.139 <= 0.52 m/s.

#include <map>
#include <optional>
#include <string>
#include <vector>

namespace model {

/// TurtleBot3 Waffle Pi defaults (ROBOTIS e-manual: 0.26 m/s, 1.82 rad/s, 1.8 kg,
/// 281 mm x 306 mm footprint, 287 mm wheel separation).
struct RobotSpec {
  int count = 0;                        ///< Required, >= 1.
  /// Top linear speed (also the wheel speed limit). (T): speculative contacts are created at
  /// the start of a sub-step for pairs closer than the margin; two robots driving head-on close
  /// at 2 v_max (objects move no faster than what pushes them), and the push-out separates at
  /// most at max_correction_speed, so a pair that is not yet a contact cannot meet within the
  /// sub-step iff (2 v_max + max_correction_speed) h <= margin.
  double max_speed_mps = 0.26;
  /// Top yaw rate. (R): a robot moves along its start-of-sub-step heading for the whole
  /// sub-step while it turns by w h, and its contacts' effective masses are taken at that
  /// heading; the chord misses the arc sideways by v h (w h) / 2, a quarter of the sub-step's
  /// travel at w h = 0.5 rad (29 degrees), which is the bound. (The rotation itself is exact
  /// for any angle.)
  double max_yaw_rate_radps = 1.82;
  /// (A): full traction changes the robot's speed by F h / m in one sub-step. The wheel rows
  /// are solved before the contacts in each iteration; a motor that can do more than a full
  /// reversal (2 v_max) in one sub-step is never held back by its own robot's inertia, only by
  /// the contacts, which then must take back up to F h / m per iteration through chains of
  /// heavier bodies. Measured (eval_3L2M1H_4R with 4 robots, greedy and prioritized, 64
  /// episodes each): mass 0.5 kg (ratio 1.9) keeps overlaps below 5.5 mm; 0.1 kg (ratio 9.6)
  /// reached 10.1 mm and 1 g 10.3 mm in 605 steps (> the 1 cm bound of monitor P4).
  double mass_kg = 1.8;
  double footprint_length_m = 0.281;    ///< Along the heading; sets the yaw inertia.
  double footprint_width_m = 0.306;     ///< Across the heading; sets the yaw inertia.
  /// Radius of the collision disc. Between the footprint's inscribed (0.140 m) and
  /// circumscribed (0.208 m) circles.
  double collision_radius_m = 0.16;
  /// Distance between the two drive wheels. (W): at most the collision disc's diameter (the
  /// wheels sit under the robot). Any narrower track is fine: both wheels are solved together
  /// exactly, so a 1 cm track still turns at exactly the yaw-rate limit (one wheel after the
  /// other converged so slowly there that robots overshot it, 1.92 for 1.82 rad/s).
  double wheel_track_m = 0.287;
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
  /// Object masses have no solver bound beyond magnitude: objects are moved only through
  /// contacts and held by friction (no motor of their own), and mass ratios to the robots do
  /// not break the contacts (measured, eval_3L2M1H_4R, 64 episodes: a 0.01 kg light class and
  /// a 1000 kg heavy class keep overlaps below 2.8 mm). Sequential impulses do converge slowly
  /// on chains with large ratios, but only heavy objects sit in such chains, and they do not
  /// move. What bounds the robot's side is its motor, see RobotSpec::mass_kg.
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
  /// 10 Hz control. With PhysicsSpec::substeps it sets the sub-step h, which (T), (R) and (A)
  /// bound from above (e.g. 10000 s is rejected: two robots would close 650 m per sub-step).
  double control_period_s = 0.1;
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
  int substeps = 4;                     ///< Physics sub-steps per control step; see (T), (R), (A).
  int solver_iterations = 4;            ///< Velocity iterations per sub-step (with bias), >= 1.
  /// Iterations after the position update, without push-out bias; 0 is allowed. They remove
  /// the push-out velocity again (Box2D v3's relax); with 0 it stays (Catto 2005's plain
  /// Baumgarte). No lateral slip does not depend on them: a robot's velocity is along its
  /// heading by construction (measured with 0: lateral speed 1e-8 m/s, overlaps < 3.2 mm).
  int relax_iterations = 1;
  /// Only sets the friction limits mu m g (impulses mu m g h per sub-step, any magnitude is
  /// stable: friction is a clamp). The friction-stop displacement term of the integrator is
  /// mu g h^2 / 2 per sub-step and is clipped so that no contact closes past touching.
  double gravity_mps2 = 9.81;
  /// Coulomb coefficient at disc-disc and wall contacts; any value >= 0 (a clamp on the
  /// tangential impulse, stable for any bound).
  double contact_friction = 0.3;
  /// Penetration tolerated before correction. (S): resting and pushing contacts settle this
  /// deep, so it must leave room below the 1 cm penetration bound (monitor P4) for contacts
  /// being driven in (measured with 2 mm: up to 2.8 mm over the shipped scenarios and teams,
  /// 6.1 mm with 8 robots over 512 episodes): at most 5 mm.
  double contact_slop_m = 0.002;
  /// Baumgarte factor (fraction corrected per sub-step), in (0, 1]: 0 never pushes out, above
  /// 1 overshoots (the push-out closes more than the penetration in one sub-step).
  double position_correction = 0.3;
  /// Cap on the push-out speed, > 0 (0 never pushes out); part of (T): bodies pushed apart
  /// also move within the sub-step.
  double max_correction_speed_mps = 0.5;
  /// Contacts are considered from this separation on, > 0: (T) from below; (M) from above:
  /// a contact's normal is the start positions' line of centres, which stays a valid
  /// description of the pair only while the gap is small against the discs.
  double speculative_margin_m = 0.05;
};

/// One robot of an explicit initial configuration (world frame; heading in [-pi, pi]).
struct InitialRobot {
  double x_m = 0, y_m = 0, theta_rad = 0;
};

/// One object of an explicit initial configuration, with its goal and its true weight class.
struct InitialObject {
  double x_m = 0, y_m = 0;
  double goal_x_m = 0, goal_y_m = 0;
  std::string weight_class;             ///< "light", "medium" or "heavy".
};

/// An explicit start for every episode, instead of the random layout: a test fixture, or the
/// worst case a falsifier found (analysis/falsification), which then replays exactly (values
/// are written in shortest round-trip form). Velocities start at zero. Validated: one entry per
/// robot and per object, the classes' counts equal to objects.light/medium/heavy, every body
/// and goal inside the walls, no two bodies overlapping.
struct InitialSpec {
  std::vector<InitialRobot> robots;     ///< Robot i, size robots.count.
  std::vector<InitialObject> objects;   ///< Object id l, size light + medium + heavy.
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
  /// Optional; empty: every episode is drawn from the random layout.
  std::optional<InitialSpec> initial;
  SourceInfo source;                    ///< Not serialized.
};

}  // namespace model
