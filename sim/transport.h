#pragma once
// The paper's transport metrics, per episode, in one definition (Section V-D): COR, the
// Completed Object Ratio, is the fraction of an episode's transportable objects delivered at its
// end; an episode is complete (TOCR counts it) when all of them are. "Transportable" is physics
// (model::Model::class_transportable: a class whose stiction the whole team can overcome pushing
// straight); heavy objects are not, as in the paper. Evaluation (analysis/run/metrics.h), the
// trainer's logs (policy/learned) and the optimality report all count through here.
//
// A scenario without any transportable object has no COR (0/0): it is rejected, not scored 0.
// Which classes are transportable is fixed per scenario, so every one of its episodes has the
// same number of transportable objects (model::Model::num_transportable).

#include <span>

#include "model/model.h"
#include "sim/batch_state.h"

namespace sim {

struct TransportCount {
  int transportable = 0;  ///< Objects whose class is transportable.
  int delivered = 0;      ///< Of those, delivered now.
  /// Every transportable object is delivered (false without any).
  bool complete() const { return transportable > 0 && delivered == transportable; }
};

/// The count for objects of `classes` with `delivered` flags (same size; non-zero: delivered).
/// @throws std::invalid_argument if the sizes differ.
TransportCount CountTransport(const model::Model& model, std::span<const model::WeightClass> classes,
                              std::span<const unsigned char> delivered);

/// The count for environment `env` of `state` now.
TransportCount CountTransport(const model::Model& model, const BatchState& state, int env);

/// COR of one episode at its end: delivered / transportable.
/// @throws std::invalid_argument "no transportable object: COR is undefined" if there is none.
double EpisodeCor(const TransportCount& count);

/// Why `model` cannot be scored with COR, or "" if it can: a scenario whose objects are all
/// too heavy for its team.
std::string NoCorReason(const model::Model& model);

}  // namespace sim
