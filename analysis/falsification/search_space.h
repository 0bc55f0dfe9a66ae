#pragma once
// The space a falsifier searches: a scenario's spawn region as a box of real parameters.
//
// The random layout (sim/layout.h) puts robot i at angle phase_R + 2 pi i / N on its ring and
// moves it by up to offset_max in one of four directions (radially out or in, tangentially left
// or right); objects likewise on theirs, each goal on the goal ring at its object's angle. The
// search space is the convex hull of that support, so that every layout the random draw can
// produce is in it and nothing far outside is:
//  - the ring phases phase_R, phase_O in [0, 2 pi] (if layout.random_ring_phase);
//  - per robot and per object an offset (radial, tangential) in the L1 ball of radius
//    offset_max, written as a square (u, v) in [-1, 1]^2 through the linear map
//    radial = offset_max (u + v) / 2, tangential = offset_max (u - v) / 2 (|r| + |t| = offset_max
//    max(|u|, |v|): the square maps onto the ball exactly);
//  - per robot a heading in [-pi, pi] (if layout.random_heading; else radially outward);
//  - the weight classes' assignment to objects (if layout.shuffle_classes) as random keys: one
//    key in [0, 1] per object, the object with the k-th smallest key gets base class k;
//  - optionally, per weight class present, a mass scale in [1 - f, 1 + f] (mass perturbation f).
// A point whose bodies come closer than the layout's 1 cm clearance is infeasible (the random
// layout rejects it too); Decode reports by how much.

#include <array>
#include <string>
#include <vector>

#include "model/model.h"
#include "model/spec.h"
#include "sim/batch_state.h"

namespace analysis::falsification {

struct SearchSpaceOptions {
  /// Class masses are scaled by a factor in [1 - f, 1 + f]; 0: masses as in the scenario.
  /// In [0, 0.9].
  double mass_perturbation = 0.0;
};

struct Dimension {
  std::string name;  ///< "phase_robots", "robot0.u", "robot0.heading", "object2.key", "mass.light"
  double lo = 0, hi = 0;
};

/// One decoded point.
struct Candidate {
  sim::Configuration config;
  std::array<double, model::kNumWeightClasses> mass_scale{1.0, 1.0, 1.0};
  /// How far the closest pair of bodies is inside the 1 cm clearance (m); 0: feasible.
  double overlap_m = 0;
  bool feasible() const { return overlap_m <= 0; }
};

class SearchSpace {
 public:
  /// @throws std::invalid_argument if the options are out of range or the scenario already has
  ///   an explicit initial configuration (there is no spawn region to search).
  SearchSpace(const model::Model& model, const SearchSpaceOptions& options = {});

  int size() const { return static_cast<int>(dims_.size()); }
  const std::vector<Dimension>& dimensions() const { return dims_; }
  std::vector<double> lower() const;
  std::vector<double> upper() const;

  /// The layout of point `x`. @throws std::invalid_argument if x has the wrong size, a value
  /// is not finite or lies outside its bounds (naming the dimension).
  Candidate Decode(const std::vector<double>& x) const;

  /// The scenario that starts every episode at `candidate` (its initial section set, masses
  /// scaled, name and description given); it compiles to a model that replays it exactly.
  model::ScenarioSpec Scenario(const Candidate& candidate, const std::string& name,
                               const std::string& description) const;

 private:
  const model::Model& model_;
  SearchSpaceOptions options_;
  std::vector<Dimension> dims_;
  int phase_r_ = -1, phase_o_ = -1;   ///< Index of the phase dimensions, -1 if fixed at 0.
  int robots_ = 0, headings_ = -1, objects_ = 0, keys_ = -1, masses_ = -1;
  std::vector<int> mass_classes_;     ///< Classes with a mass dimension, in order.
};

}  // namespace analysis::falsification
