#pragma once
// TIHDP's intermediate layer: dynamic task priorities with global request/response
// communication (paper, Section IV-B "Dynamic Task Priority").
//
// Each robot i keeps phi_i in R^M. One update, for all robots of one environment at once:
//   request   d_i^l   = 1 iff alpha_i = 1 and l = l*_i (l*_i: the target before the update)
//   response  sigma_i = beta_i                   (0 for every robot without communication)
//   update    phi'_i^l = 0                                     if object l is delivered
//                      = (1 - k) phi_i^l + k (cbar_i^l + sigma_i * sum_{j=1..N} d_j^l)  otherwise
//   normalize phi_i^l  = phi'_i^l / sum_m phi'_i^m
//   target    l*_i     = argmax_l phi_i^l
// The sum over j runs over all N robots, the robot's own request included, as the equation
// is written (j = 1..N): a robot that requests and responds raises its own target too.
//
// Variants:
//   kPaper      the equations exactly as written, in IEEE arithmetic. phi' can go negative
//               (cbar = -1), and the normalization can divide by zero or by a negative sum:
//               the results may be negative or non-finite. That is the point: the toolkit
//               shows these violations with concrete inputs (tests, monitors, Z3).
//   kProjected  phi' is clamped at 0 before normalizing; if the clamped sum is 0, phi is
//               uniform over the undelivered objects; if every object is delivered, phi = 0
//               and there is no target (-1).
// Tie-breaking of the argmax: the lowest object index among the maximal entries; entries
// that are NaN never win; if no entry is finite (or M = 0) the target is -1. In kProjected
// the argmax is restricted to undelivered objects (it always is one: they hold all the mass).
//
// cbar_i maps robot i's K commands c_i for its K nearest undelivered objects onto object ids
// (MapCommands); it is 0 for every other object.

#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace policy {

enum class PriorityVariant { kPaper, kProjected };

std::string_view ToString(PriorityVariant v);
/// @throws std::invalid_argument for anything but "paper" or "projected".
PriorityVariant ParsePriorityVariant(std::string_view s);

struct PriorityConfig {
  PriorityVariant variant = PriorityVariant::kProjected;
  double k_phi = 0.1;          ///< Time constant, Table II; must lie in (0, 1).
  bool communication = true;   ///< false: sigma = 0 for every robot (the paper's "w/o com").
};

/// The inputs of one update for one environment with N robots and M objects.
/// Matrices are row-major [robot * M + object].
struct PriorityInput {
  int num_robots = 0;
  int num_objects = 0;
  std::vector<double> phi;        ///< N x M, the priorities before the update.
  std::vector<int> target;        ///< N, l*_i before the update (-1: none, then no request).
  std::vector<int> cbar;          ///< N x M, in {-1, 0, 1}.
  std::vector<int> alpha;         ///< N, request outputs in {0, 1}.
  std::vector<int> beta;          ///< N, response outputs in {0, 1}.
  std::vector<unsigned char> delivered;  ///< M, 1 if ||z_l - z*_l|| <= D.
};

struct PriorityOutput {
  std::vector<double> phi_raw;    ///< N x M, phi' (before normalization).
  std::vector<double> phi;        ///< N x M, after normalization.
  std::vector<int> target;        ///< N, l*_i after the update.
  std::vector<int> requests;      ///< M, sum_j d_j^l.
};

/// One update of every robot's priorities.
/// @throws std::invalid_argument naming the field and index for sizes that do not match,
///   cbar/alpha/beta/delivered outside their sets, a target outside [-1, M), k_phi outside
///   (0, 1), or a NaN or infinite phi entry (rejected at the API boundary, not propagated).
PriorityOutput UpdatePriorities(const PriorityConfig& config, const PriorityInput& in);

/// The initial priorities: uniform over the undelivered objects (0 for delivered ones), and
/// the resulting targets; all zero with target -1 if every object is delivered.
PriorityOutput InitialPriorities(int num_robots, std::span<const unsigned char> delivered);

/// The paper's target rule on one robot's row (see the tie-breaking note above).
/// If `delivered` is non-empty, only undelivered objects are eligible.
int ArgmaxTarget(std::span<const double> phi_row, std::span<const unsigned char> delivered = {});

/// cbar for one robot: cbar[ids[k]] = c[k] for the K neighbours (ids[k] = -1: padding, skipped).
/// @throws std::invalid_argument if sizes differ, an id is out of range or repeated, or a
///   command is not -1 or 1.
std::vector<int> MapCommands(int num_objects, std::span<const int> ids, std::span<const int> c);

}  // namespace policy
