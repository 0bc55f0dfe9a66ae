#pragma once
// The paper's random initial layout (Fig. 3b), drawn from a seeded generator.

#include "model/model.h"
#include "sim/batch_state.h"
#include "sim/rng.h"

namespace sim {

/// Draws a layout:
///  - robot i's reference point is at angle phase_R + 2 pi i / N on the robot ring, object
///    l's at phase_O + 2 pi l / M on the object ring (phases uniform in [0, 2 pi) if
///    layout.random_ring_phase, else 0); goal l is on the goal ring at object l's reference
///    angle;
///  - each robot (object) is then moved by a distance uniform in [0, offset_max] in one of four
///    directions chosen uniformly: front (radially outward), back, left or right (tangential);
///  - entities must not overlap (1 cm clearance; between two robots the robot_clearance
///    specification's kSafetyClearanceM, 5 cm); the whole draw is retried up to 64 times,
///    after which the reference layout (all offsets zero, guaranteed free of overlap by
///    model::Validate) is used and *fallback is set to true;
///  - headings are uniform in [-pi, pi) (layout.random_heading) or radially outward;
///  - weight classes are the model's base classes, permuted uniformly if
///    layout.shuffle_classes.
Configuration SampleLayout(const model::Model& model, Pcg32& rng, bool* fallback);

/// The scenario's explicit initial configuration (model::ScenarioSpec::initial, validated by
/// model::Compile). Every episode of such a scenario starts from it, whatever its seed.
/// @throws std::logic_error if the scenario has none.
Configuration InitialConfiguration(const model::Model& model);

/// The configuration as the scenario section that reproduces it (values as given: the
/// simulator rounds them to float when an episode starts).
/// @throws std::invalid_argument if its sizes differ from the model's.
model::InitialSpec ToInitialSpec(const model::Model& model, const Configuration& config);

}  // namespace sim
