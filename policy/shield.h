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
// A robot "pushes" its target when their gap is within push_contact_m; the object then moves
// with the robot (its predicted displacement: the robot's along the line of centres, plus the
// distance it can slide on its current speed, |v|^2 / (2 mu g)).
//
// Condition. Each control step robot i predicts, for a candidate command, its own path over the
// step (its speed and yaw rate ramp from their current values to the command at the motor's
// limits: F / m and F (track / 2) / I) and takes its share of every pair it is part of: the
// largest approach of its body (or its pushed object) towards B at any of the step's
// sub-samples, a_A, must satisfy
//   a_A <= (gamma / 2) h     if B can move (a robot or an object: B's robot takes the other half)
//   a_A <= gamma h           if B is a wall.
// Then, by Cauchy-Schwarz (|p + d| >= u . (p + d) for the unit u along p), the gap after the
// step is at least g - a_A - a_B, so h' >= (1 - gamma) h: the safe set is forward invariant and
// a state outside it (h < 0) is driven back (the condition then asks for a retreat). The lemma
// is proved with Z3 (analysis/proofs) and the invariant is checked by runtime monitor S1.
// Impact: for every body within impact_band_m after the step (its own target included), the
// robot's end-of-step velocity relative to B's current velocity must be at most
// max_impact_speed_mps; so must the pushed object's (its velocity along the line of centres
// becoming the robot's) relative to every body it may touch, a co-pusher included.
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

/// The filter. Stateless between steps but for its scratch space.
class Shield {
 public:
  Shield(const model::Model& model, ShieldConfig config);

  /// Replaces in `actions` every robot's command of environments [0, state.num_envs()) that
  /// breaks a condition (see the file comment) by a continuous command. `targets[env * N + i]`
  /// is robot i's target (-1: none), as its team chose it for this step. `decisions`, if not
  /// null, gets one ShieldDecision per (env, robot) ([env * N + i]).
  void Filter(const sim::BatchState& state, std::span<const int> targets, sim::Actions& actions,
              std::vector<ShieldDecision>* decisions) const;

  const ShieldConfig& config() const { return config_; }

 private:
  struct Body {
    double x, y, vx, vy, r;
    bool robot;
    int index;  // robot or object index
  };
  struct Neighbourhood {
    std::vector<Body> bodies;  // sensed, the robot itself excluded
    int pushed = -1;           // index into bodies of the pushed object, or -1
    int target = -1;           // index into bodies of the target, or -1
  };
  void Sense(const sim::BatchState& state, std::span<const int> targets, int env, int robot,
             Neighbourhood& n) const;
  /// The smallest condition slack (m; the impact condition's speed margin times the control
  /// period) of the limited command for `robot`: >= 0 iff it is feasible.
  ShieldSlack SlackOf(const sim::BatchState& state, int env, int robot, const Neighbourhood& n,
                      sim::Command limited) const;

  const model::Model* model_;
  ShieldConfig config_;
};

}  // namespace policy
