#pragma once
// Team sizes from contact mechanics: how many robots an object needs is derived from the
// geometry and the forces, not read off a label.
//
// The planar problem. An object disc of radius r_o sits on the ground; its goal lies along +x.
// Robot j (a disc of radius r_r) touches it with its centre at
//     p_j = R (cos t_j, sin t_j),   R = r_o + r_r,
// and pushes along the contact normal, -(cos t_j, sin t_j), with a force f_j in [0, F] (F: the
// robot's traction limit). The normal passes through the object's centre, so no contact
// creates a torque. Robots must not overlap: |p_i - p_j| >= 2 r_r, i.e. on the circle of
// radius R the angular separation of any two robots is at least s = 2 asin(r_r / R) (with a
// required clearance c between robots, s = 2 asin((r_r + c / 2) / R)). At most
//     k_max = floor(2 pi / s) = floor(pi / asin(r_r / R))
// robots fit around the object (5 for the shipped 0.16 m robots and 0.15 m objects; 12 for the
// 0.5 m package of vmas_transport_like).
//
// The best arrangement of k robots maximises the net force along the goal,
//     G = sum_j f_j (-cos t_j),
// subject to non-overlap and, by default, lateral balance L = sum_j f_j (-sin t_j) = 0: the
// object's ground friction is isotropic Coulomb (sim/detail/solver.cpp: a 2-D disc limit
// mu m g), so a net force with a lateral part would move it off the line to the goal; "moves
// toward the goal" is taken to mean the net force points at the goal. For the shipped
// geometries the unconstrained optimum is symmetric (balanced) anyway, and both give the same
// G (tested); the option is there to check exactly that.
//
// The NLP (Ipopt 3.11, exact first and second derivatives, deterministic multi-start).
// Variables t_0..t_{k-1} in [0, 2 pi] and the normalised forces phi_j = f_j / F in [0, 1].
// Non-overlap is written on sorted angles: t_{j+1} - t_j >= s (j < k-1) and
// t_{k-1} - t_0 <= 2 pi - s (the gap across the wrap-around). This is exactly |p_i - p_j| >=
// 2 r_r for every pair (any non-overlapping arrangement has angle representatives in
// [0, 2 pi) that, sorted, satisfy it; chord length 2 R sin(d / 2) is increasing in the
// angular separation d <= pi), with k linear constraints instead of k (k - 1) / 2 nonconvex
// chord constraints, and without the k! relabelled copies of every local optimum; what stays
// nonconvex is the objective and the balance constraint, which the multi-start covers. Every
// solution Ipopt returns is re-checked against the chord form |p_i - p_j| >= 2 r_r before it
// is accepted.
//
// Closed form (used by the tests as a reference): the m robots that push sit as a tight
// symmetric arc around t = pi (gaps exactly s), each with full force F where its cos is
// positive; the others idle (f = 0) wherever they fit. So G(k) = F max_{m <= k} S(m),
// S(m) = sum_{j<m} max(0, cos((j - (m-1)/2) s)). Shipped robots and objects (s = 1.0848 rad,
// 62.2 degrees): G(1) = F = 10 N, G(2) = 2 F cos(s / 2) = 17.13 N, G(3) = F (1 + 2 cos s) =
// 19.34 N, G(4) = G(5) = G(3) (more robots only idle: the fourth and fifth would sit more
// than 90 degrees off the rear and pull backwards).
//
// Comparison with model::Model::class_robots_needed = ceil(mu m g / F) (1 / 2 / 8 for the
// shipped light / medium / heavy): light (3.92 N) needs 1 either way; medium (13.73 N) needs 2
// either way, since two robots side by side still deliver 17.13 N; heavy (78.48 N) is not
// movable by any team here (G never exceeds 19.34 N), where ceil says 8 robots. The counting
// rule also misses objects between 17.13 N and 19.34 N of friction (4.37 kg to 4.93 kg at
// mu = 0.4), which need 3 robots, not 2, and objects above 19.34 N, which need no finite
// team. Thresholds in mass at mu = 0.4, g = 9.81: 1 -> 2 robots at 2.548 kg, 2 -> 3 at
// 4.366 kg, 3 -> none at 4.930 kg.
//
// What the simulator says (tests/analysis/optimality/team_sizes_test.cpp, measured): robots
// placed as the NLP says, touching the object and heading at its centre at full speed, break
// it loose when the NLP says: for k = 1, 2, 3 the object moves at 0.99 of the threshold mass
// of the arrangement simulated (G / (mu g)) and not at 1.01; at masses 5 % either side of each
// threshold of DeriveTeamSize, k_l robots move it and k_l - 1 do not. Two limits of the
// model, both findings:
//  - Radial pushers (k >= 2) only break the object loose: they drive along fixed headings that
//    converge, so after the object has moved about 1.1 to 1.3 times their clearance they jam
//    against each other (5.7 mm and 6.6 mm of travel for k = 2, 3 with 5 mm clearance). Robots
//    placed exactly at the NLP's touching geometry (clearance 0) do not move it at all: the
//    pushing contacts settle up to contact_slop_m (2 mm) into the object, which presses the
//    neighbours into each other. The simulator tests therefore solve with
//    robot_clearance_m = 5 mm (G lower by 0.6 % for k = 2, 1.7 % for k = 3).
//  - The model is conservative for differential-drive robots that push along the goal
//    direction instead of the contact normal: their wheels do not slip sideways, so the
//    lateral part of the contact force is taken by the ground and each robot delivers its
//    full F along the goal wherever it touches the rear half of the object (measured: two
//    robots at the NLP's +-31 degree contacts, heading +x, move 5.0 kg (19.6 N) and not
//    5.2 kg (20.4 N), i.e. 2 F, not 17.13 N; three move 7.5 kg and not 7.8 kg, i.e. 3 F), and
//    such a team keeps pushing (over 1 m in 5 s). With these robots k_l is then
//    ceil(mu m g / F) as long as that many fit within 90 degrees of the rear. For the
//    shipped classes both rules give 1 / 2 / immovable (at most 3 robots fit within 90
//    degrees of the rear of a 0.15 m object, 30 N < 78.48 N).

#include <array>
#include <string>
#include <vector>

#include "model/model.h"

namespace analysis::optimality {

/// The geometry and force limit of one robot-object pairing: radii and force positive and
/// finite, clearance >= 0 and finite, max_ipopt_iterations >= 1.
struct ArrangementParams {
  double object_radius_m = 0.15;
  double robot_radius_m = 0.16;
  double max_force_n = 10.0;      ///< F: the most one robot pushes (its traction limit).
  /// Extra gap required between neighbouring robots, >= 0: |p_i - p_j| >= 2 r_r + clearance.
  /// 0 is the ideal rigid geometry; see the file comment for why a simulator needs a few mm.
  double robot_clearance_m = 0.0;
  /// Require sum_j f_j sin t_j = 0 (net force exactly along the goal); see the file comment.
  bool balance_lateral = true;
  /// Ipopt's max_iter per start, >= 1 (the solves here take 10 to 40 iterations).
  int max_ipopt_iterations = 500;
};

/// The best arrangement of k robots found by the NLP.
struct ContactArrangement {
  int k = 0;
  /// The most robots that fit around the object (k_max); k > k_max is infeasible.
  int k_max = 0;
  /// False if k > k_max, or if no start of the multi-start ended at an accepted solution
  /// (Ipopt succeeded or reached its acceptable level, and the chord check passed); then the
  /// vectors are empty and the forces 0.
  bool feasible = false;
  /// Robot j's centre is at (r_o + r_r) (cos t_j, sin t_j) from the object's centre, t_j in
  /// (-pi, pi], sorted by angle; the goal is along +x (t = pi is straight behind).
  std::vector<double> contact_angle_rad;
  /// f_j in [0, F] along -(cos t_j, sin t_j); 0 marks an idle robot.
  std::vector<double> force_n;
  double goal_force_n = 0;     ///< sum_j f_j (-cos t_j): net force along the goal direction.
  double lateral_force_n = 0;  ///< sum_j f_j (-sin t_j): net force across it.
  /// Ipopt's ApplicationReturnStatus (IpReturnCodes_inc.h; 0 = Solve_Succeeded) of the start
  /// that produced the result; for a failure the last start's; -1000 if Ipopt was not run
  /// (k > k_max).
  int ipopt_status = -1000;
  std::string ipopt_message;   ///< Status name and how many starts were accepted, or why not.
  int starts = 0;              ///< Starts run.
  int starts_accepted = 0;     ///< Starts that ended at an accepted solution.
};

/// The smallest team that moves an object.
struct TeamSize {
  /// The smallest k <= k_max whose best arrangement's goal force exceeds the friction
  /// (strictly); 0 if no k <= min(k_max, max_team) does (immovable for any team searched).
  int robots_needed = 0;
  double friction_n = 0;           ///< The static friction that had to be exceeded (mu m g).
  int k_max = 0;                   ///< Robots that fit around the object.
  int k_searched = 0;              ///< The largest k tried: min(k_max, max_team).
  /// For robots_needed > 0 its arrangement; else the strongest arrangement searched.
  ContactArrangement arrangement;
};

/// k_max = floor(pi / asin(r_r / (r_o + r_r))), with a relative tolerance of 1e-9 so that
/// exactly fitting rings count (r_r = r_o gives 6, not 5 by rounding).
/// @throws std::invalid_argument as BestArrangement.
int MaxRobotsAround(const ArrangementParams& p);

/// The best arrangement of `k` robots (see the file comment). A failed solve is reported in
/// the result (feasible = false, ipopt_status, ipopt_message), never thrown.
/// @pre nothing; bad input throws.
/// @throws std::invalid_argument naming the field and the value if a radius or the force is
///         not positive and finite, or if k < 1.
ContactArrangement BestArrangement(const ArrangementParams& p, int k);

/// Tries k = 1, 2, ..., min(k_max, max_team) and returns the first that moves an object held by
/// `friction_force_n` of static friction.
/// @throws std::invalid_argument as BestArrangement, or naming friction_force_n (negative or
///         not finite) or max_team (< 1).
TeamSize DeriveTeamSize(const ArrangementParams& p, double friction_force_n, int max_team = 32);

/// robots_needed per weight class of `m` (indexed by model::WeightClass), from
/// m.object_radius_m, m.robot_radius_m, m.spec.robots.max_push_force_n and
/// m.class_friction_force_n; 0 means no team of any size moves the class. Independent of
/// m.num_robots (compare with it to know whether this scenario's team can). See the file
/// comment for how it compares with m.class_robots_needed.
/// @throws std::invalid_argument as DeriveTeamSize.
std::array<int, model::kNumWeightClasses> DeriveTeamSizes(const model::Model& m);

/// The same, with the arrangements (for reports).
std::array<TeamSize, model::kNumWeightClasses> DeriveTeamSizesDetailed(const model::Model& m);

namespace detail {
/// Largest absolute difference between the NLP's analytic derivatives (objective gradient,
/// constraint Jacobian, Hessian of the Lagrangian with multipliers `sigma`, `lambda`) and
/// central finite differences at x = [t, phi] (size 2k), for tests.
/// @throws std::invalid_argument as BestArrangement, or if x or lambda have the wrong size.
double MaxDerivativeError(const ArrangementParams& p, int k, const std::vector<double>& x,
                          double sigma, const std::vector<double>& lambda);
/// Number of constraints of the NLP for k robots (the size lambda must have).
int NumConstraints(const ArrangementParams& p, int k);
}  // namespace detail

}  // namespace analysis::optimality
