#pragma once
// A safety shield under any team: a decentralized discrete-time barrier filter on each robot's
// command (safety barrier certificates, Wang, Ames & Egerstedt 2017, in discrete time).
//
// Barrier functions. For a pair (A, B) of bodies with gap g (centre distance minus radii;
// walls: distance to the wall's inner face minus the radius) and required clearance c,
// h = g - c. The safe set is h >= 0 for every pair below; a robot's own target is exempt
// (pushing is contact by design), but contact with it must be slow (the impact condition).
//   robot - robot                 c = clearance_robot_m      (5 cm spec + margin)
//   robot - object not its target c = clearance_object_m
//   robot - wall                  c = clearance_wall_m
//   pushed object - other bodies  c = clearance_object_m (walls: clearance_wall_m)
// An object the robot has touched since it was its target (a push that ends: ShieldMemory) is
// "released": exempt from its clearance barrier until they are release_gap_m apart (1 mm), as
// the audit, the signals and monitor S1 exempt it; its impact condition still holds, and the
// robot may turn away or leave but not push it on (its path must not approach it) while
// another body or a wall is within the reach of a push (gap c + 2 A / gamma, A the step's
// reach): a released object is nobody's pushed object, so no condition guards what it hits.
// A robot "pushes" its target when their gap is within push_contact_m; the object then moves
// with the robot (its predicted displacement: the robot's along the line of centres, plus the
// distance it can slide on its current speed, |v|^2 / (2 mu g)).
//
// Condition. Each control step robot i predicts, for a candidate command, its own path over the
// step as the simulator integrates it (per physics sub-step: the two wheels' speeds track the
// command's with an impulse of at most F_w h each, coupled through the robot's mass and yaw
// inertia; then the position along the heading; then the heading) and takes its share of every pair it is part of: the
// largest approach of its body (or its pushed object) towards B after any of the step's
// sub-steps (the path is straight between them and an approach is linear, or monotone, along
// each straight piece, so none is larger in between), a_A, must satisfy
//   a_A <= (gamma / 2) h     if B can move (a robot or an object: B's robot takes the other half)
//   a_A <= gamma h           if B is a wall.
// Then, by Cauchy-Schwarz (|p + d| >= u . (p + d) for the unit u along p), the gap after the
// step is at least g - a_A - a_B, so h' >= (1 - gamma) h: the safe set is forward invariant and
// a state outside it (h < 0) is driven back (the condition then asks for a retreat). The lemma
// is proved with Z3 (analysis/proofs) and the invariant is checked by runtime monitor S1.
// Impact: for every body within impact_band_m after the step (its own target included; an
// object's own motion over the step, at its velocity now, counts towards the gap), the
// robot's end-of-step velocity relative to B's current velocity must be at most
// S = max_impact_speed_mps; so must the pushed object's (its velocity along the line of
// centres becoming the robot's) relative to every body it may touch, a co-pusher included.
// A robot that already touches the object it pushes (gap within release_gap_m) does not
// strike it by pushing harder: the contact keeps their closing speed along the line of
// centres at 0 (the object takes the robot's speed, or stops the robot), so that component is
// left out of both velocities; sliding past it and retreating count. Arriving is an impact.
// When another robot may change B's velocity too (B is a robot, or an object another sensed
// robot touches), the budget is also split: the end velocity within S / 2 of the pair's mean
// velocity now. B's side asks the same with the roles swapped, so by the triangle inequality
// the two end velocities differ by at most S; if B's side cannot keep its half (a pusher in a
// fallback), the first condition still bounds them by S plus B's change.
//
// Decentralized: robot i uses only its own state and command, its own target (from its team),
// the bodies whose gap to it is within sensing_radius_m (their positions and velocities: what
// a lidar and tracking give) and the arena's walls (the map).
//
// Choice. Candidates are the team's command, its speed scaled down (8 steps, turn kept), and a
// grid of 17 speeds x 5 yaw rates; each is first limited as the simulator limits it
// (sim::ApplyLimits). The shield sends the feasible candidate closest to the team's command
// ((dv / v_max)^2 + (dw / w_max)^2); the team's own command when it is feasible (no
// intervention). Fallback when none is feasible (e.g. a state pushed outside the safe set by
// contact physics): the candidate whose worst condition is least violated, ties to the closest.

#include <array>
#include <cstdint>
#include <limits>
#include <span>
#include <string>
#include <vector>

#include "model/model.h"
#include "policy/internals.h"
#include "sim/actions.h"
#include "sim/batch_state.h"

namespace policy {

struct ShieldConfig {
  bool enabled = false;
  double sensing_radius_m = 1.0;       ///< Gap within which a robot senses a body.
  double gamma = 0.5;                  ///< Barrier rate in (0, 1].
  double clearance_robot_m = 0.06;     ///< sim::kSafetyClearanceM (0.05) + 1 cm.
  double clearance_object_m = 0.02;    ///< Non-target objects; a pushed object's others.
  double clearance_wall_m = 0.06;      ///< Walls (the wall spec asks 0.05).
  double push_contact_m = 0.02;        ///< Gap within which a robot pushes its target.
  /// Gap within which two bodies touch: a released object (ShieldMemory) stays exempt within
  /// it, and a robot pushes its target within it without striking it (the impact condition).
  /// The collision audit's contact tolerance (sim::kContactToleranceM).
  double release_gap_m = 0.001;
  double impact_band_m = 0.02;         ///< Gap within which the impact condition holds.
  double max_impact_speed_mps = 0.15;  ///< The impact spec asks <= 0.2 m/s.
};

/// @throws std::invalid_argument naming the field, for a value out of range (gamma in (0, 1],
///   radii and clearances finite and >= 0, sensing_radius_m > the largest clearance).
void ValidateShieldConfig(const ShieldConfig& config);

/// "shield (gamma 0.5, sensing 1 m)" for Describe; "" when disabled.
std::string DescribeShield(const ShieldConfig& config);

/// A command's smallest condition slack and the condition it belongs to.
struct ShieldSlack {
  double slack = std::numeric_limits<double>::infinity();  ///< m; >= 0: feasible.
  ShieldCondition condition = ShieldCondition::kNone;
};

/// The distance between two commands by which the shield picks its replacement (the
/// closest feasible candidate) and training prices an intervention (TrainConfig::
/// shield_penalty): (dv / v_max)^2 + (dw / w_max)^2, the model's speed and yaw-rate limits.
double ShieldDistance(const model::Model& model, sim::Command a, sim::Command b);

namespace detail {
/// The most physics sub-steps per control step that the shield predicts (model validation's
/// bound): the predicted path holds the robot's position after each.
inline constexpr int kShieldMaxSubsteps = 100;

/// The drive as the simulator's motor model has it (sim/detail/solver.cpp, SolveRobot): each
/// wheel's speed (v -+ b w) tracks the command's with an impulse of at most F_w h per
/// sub-step; the two wheels share the robot's mass and yaw inertia (wheel impulses change the
/// wheel speeds by K = [[a, c], [c, a]], a = 1/m + b^2/I, c = 1/m - b^2/I), so a turn that
/// needs one wheel's whole force leaves less of it to brake with.
struct ShieldDrive {
  double a = 0, c = 0, limit = 0, half_track = 0, h = 0;  // limit: F_w h
  int substeps = 1;
};
}  // namespace detail

/// What each robot remembers between control steps, for the shield: its previous target and
/// the objects it has touched since they were its target. A push that ends (the team gives the
/// robot another target while it touches the object) leaves the robot inside the object's
/// clearance; such a "released" object is exempt from the clearance barrier until the two are
/// more than release_gap_m apart, as the audit, the signals and monitor S1 exempt it (its
/// impact condition still holds). Decentralized: a robot's own memory. One per batch of
/// environments; ResetEnv at every episode start.
class ShieldMemory {
 public:
  /// Sizes the memory for `num_envs` x `num_robots` x `num_objects`, cleared, unless it has
  /// that size already (then it keeps what it holds).
  void Prepare(int num_envs, int num_robots, int num_objects);
  /// Forgets environment `env` (an episode starts there). A no-op before the first Prepare.
  void ResetEnv(int env);

 private:
  friend class Shield;
  int envs_ = 0, robots_ = 0, objects_ = 0;
  std::vector<int> previous_target_;  ///< [env * N + robot]; -1: none
  std::vector<unsigned char> held_;   ///< [(env * N + robot) * M + object]
};

/// The filter. Stateless between steps but for its scratch space; what the robots remember
/// lives in a ShieldMemory that the caller keeps.
class Shield {
 public:
  Shield(const model::Model& model, ShieldConfig config);

  /// Replaces in `actions` every robot's command of environments [0, state.num_envs()) that
  /// breaks a condition (see the file comment) by a continuous command. `targets[env * N + i]`
  /// is robot i's target (-1: none), as its team chose it for this step. `decisions`, if not
  /// null, gets one ShieldDecision per (env, robot) ([env * N + i]). `memory` is read and
  /// updated (ShieldMemory::Prepare is called for the batch).
  void Filter(const sim::BatchState& state, std::span<const int> targets, sim::Actions& actions,
              std::vector<ShieldDecision>* decisions, ShieldMemory& memory) const;

  /// The candidates Filter tries when `want` (already limited) breaks a condition, in the
  /// order that breaks ties: `want` scaled down (7/8 to 0, its yaw rate kept), then the grid.
  std::vector<sim::Command> Candidates(sim::Command want) const;

  /// The smallest condition slack of `command` (taken as it is: Filter's candidates are within
  /// the simulator's limits, sim::ApplyLimits) for robot `robot` of environment `env`, as
  /// Filter would judge it with `memory` before its call, but
  /// evaluated on its own (nothing shared with other commands): the reference Filter's
  /// decisions are tested against. Leaves `memory` unchanged.
  ShieldSlack Evaluate(const sim::BatchState& state, std::span<const int> targets, int env,
                       int robot, const ShieldMemory& memory, sim::Command command) const;

  /// Where robot `robot` of environment `env` ends the control step under `command` (taken as
  /// it is), by the shield's prediction: (x, y). What the tests hold against the simulator.
  std::array<double, 2> PredictEnd(const sim::BatchState& state, int env, int robot,
                                   sim::Command command) const;

  const ShieldConfig& config() const { return config_; }

 private:
  struct Body {
    double x, y, vx, vy, r;
    bool robot;
    int index;              // robot or object index
    bool released = false;  // an object touched since it was the target (ShieldMemory)
    bool push_ok = false;   // released, and nothing within its reach: it may be pushed on
    // Another body's motion may change it within the step: a robot, or an object that another
    // sensed robot touches (within push_contact_m). Its impact condition is then split.
    bool shared = false;
    // What every candidate command shares (Sense computes it once per robot and step): the unit
    // vector from the robot to the body and their gap; from the pushed object to the body,
    // and their gap (when the robot pushes one).
    double d = 0;  // centre distance to the robot
    double ux = 0, uy = 0, gap = 0;
    double lux = 0, luy = 0, lgap = 0;
  };
  struct Neighbourhood {
    std::vector<Body> bodies;  // sensed, the robot itself excluded
    int pushed = -1;           // index into bodies of the pushed object, or -1
    int target = -1;           // index into bodies of the target, or -1
    // The robot's own state: position, unit heading, speed along it, yaw rate, and its
    // velocity as the other robots sense it.
    double x = 0, y = 0, cos_t = 1, sin_t = 0, v = 0, omega = 0, vx = 0, vy = 0;
    // The pushed object: the line of centres (unnormalized, and its length) and its slide.
    double push_x = 0, push_y = 0, push_len = 1, slide = 0;
    // Walls that no command can bring within reach (their conditions then hold with slack).
    bool walls_far = false, pushed_walls_far = false;
  };
  /// Candidates' list, into `out` (its storage reused).
  void FillCandidates(sim::Command want, std::vector<sim::Command>& out) const;
  /// Each candidate's distance to `want` (as Filter ranks them), into `out`: (cost, index).
  void RankCandidates(sim::Command want, std::span<const sim::Command> candidates,
                      std::vector<std::pair<double, int>>& out) const;
  /// The least violating command of `order` (closest first; ties: the earlier): the fallback
  /// when none is feasible.
  sim::Command Fallback(const Neighbourhood& n, std::span<const sim::Command> order) const;
  /// Also updates the robot's held objects in `memory` (not its previous target: Filter does).
  void Sense(const sim::BatchState& state, std::span<const int> targets, int env, int robot,
             ShieldMemory& memory, Neighbourhood& n) const;
  /// The smallest condition slack (m; the impact condition's speed margin times the control
  /// period) of the limited command for the robot of `n`: >= 0 iff it is feasible. It may
  /// stop as soon as the smallest slack so far is below `floor`, returning that partial one
  /// (below `floor` too, and no smaller than the true one): the search that only asks "is it
  /// feasible?" passes 0 and spares the remaining conditions of an infeasible command.
  ShieldSlack SlackOf(const Neighbourhood& n, sim::Command limited,
                      double floor = -std::numeric_limits<double>::infinity()) const;

  const model::Model* model_;
  ShieldConfig config_;
  detail::ShieldDrive drive_;  // the model's, built once
  std::vector<sim::Command> grid_;  // the 17 x 5 candidates, limited as the simulator limits them
  /// For each discrete action's command (limited): its candidates, closest first (ties: the
  /// list's order), so that a discrete team's replacements need no ranking.
  std::array<std::vector<sim::Command>, sim::kNumDiscreteActions> discrete_order_;
};

}  // namespace policy
