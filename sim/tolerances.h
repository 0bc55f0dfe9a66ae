#pragma once
// The numbers the analyses judge the simulator's output against: one named source per meaning,
// each documented with where it applies. (The solver's own contact slop is a scenario parameter,
// model::PhysicsSpec::contact_slop_m: how deep the solver lets a resting contact settle, 2 mm by
// default and at most 5 mm, model/validate.cpp.)

namespace sim {

/// Deepest overlap (m) the simulator may leave between two discs or a disc and a wall. Its
/// sequential-impulse solver settles contacts within the contact slop and was measured to leave
/// at most 10.8 mm (prioritized, eval_3L2M1H_4R) before its position correction; with it, every
/// shipped scenario and team stays below this (tests/analysis/run/penetration_test.cpp).
/// Deeper is a simulator failure. Applies as the default of the runtime monitor P4
/// (analysis::MonitorConfig::penetration_tolerance_m) and of the collision audit's penetration
/// events (analysis::collisions::CollisionOptions::penetration_tolerance_m).
inline constexpr double kMaxPenetrationM = 0.01;

/// Distance (m) below which the collision audit counts two shapes as touching: FCL's distances
/// and the simulator's agree to 1e-6 m, and resting contacts sit within the contact slop of 0,
/// so 1 mm separates "in contact" from "apart" with room on both sides. Applies as the default
/// of analysis::collisions::CollisionOptions::contact_tolerance_m.
inline constexpr double kContactToleranceM = 1e-3;

/// The clearance (m) two robots must keep in the safety specifications (robot_clearance in
/// analysis/specifications/default_specs.yaml, checked equal by a test) and below which the
/// collision audit calls a pass a near miss (CollisionOptions::near_miss_m). A requirement, not
/// a tolerance: a user's specification file sets its own.
inline constexpr double kSafetyClearanceM = 0.05;

}  // namespace sim
