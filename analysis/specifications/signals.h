#pragma once
// The signals a safety specification speaks about, computed per control step from a rollout
// record, analytically (robots and objects are discs), independently of the other analysis
// rooms: a specification checker must not inherit a bug of the collision audit it cross-checks.
//
// Every signal is a real number per record. Clearances are signed distances between disc
// boundaries (negative: overlap), so robustness of `clearance >= c` varies continuously with
// the positions. impact_speed_mps is the one signal with a jump (a pair enters the contact band);
// a falsifier should prefer the clearances.

#include <array>
#include <string>
#include <string_view>
#include <vector>

#include "model/model.h"
#include "analysis/trace/rollout.h"

namespace analysis::specifications {

enum class Signal : int {
  kRobotRobotClearance = 0,  ///< min over robot pairs of centre distance - 2 r_robot (m).
  kRobotObjectClearance,     ///< min over robots i, objects l != target_i of distance - r_r - r_o (m).
  kObjectObjectClearance,    ///< min over object pairs of distance - 2 r_object (m).
  kWallClearance,            ///< min over bodies of H - max(|x|, |y|) - r (m); H: arena half extent.
  kImpactSpeed,              ///< max |v_i - v_j| over pairs in contact (gap <= margin), 0 if none (m/s).
  kMaxRobotSpeed,            ///< max over robots of |v| (m/s).
  kDeliveredFraction,        ///< Transportable objects delivered / transportable (1 if none).
  kTime,                     ///< t * control period (s).
};
inline constexpr int kNumSignals = 8;

/// The signal values of one record, indexed by Signal.
using Sample = std::array<double, kNumSignals>;

/// The name a formula uses ("robot_robot_clearance_m", ...).
std::string_view SignalName(Signal s);
/// The signal called `name`, or false if there is none.
bool SignalByName(std::string_view name, Signal* out);
/// "robot_robot_clearance_m, robot_object_clearance_m, ..." (for error messages).
std::string KnownSignals();

/// Settings of the signals (documented defaults).
struct SignalOptions {
  /// A pair counts as in contact for impact_speed_mps when its boundary gap is at most this (m):
  /// the simulator resolves contacts with a slop of a few millimetres and records after the step,
  /// so an impact shows as a small gap or a small overlap.
  double contact_margin_m = 0.01;
};

/// A discrete trace: one sample per record of an episode, times strictly increasing.
struct Trace {
  std::vector<double> time_s;
  std::vector<Sample> samples;
  int size() const { return static_cast<int>(time_s.size()); }
  /// Appends a sample. @throws std::invalid_argument if time_s does not increase.
  void Append(double t, const Sample& s);
};

/// What the signals carry from one record of an episode to the next: which robot-object pairs
/// are in contact since the object was the robot's target (a push). Such a pair stays out of
/// robot_object_clearance_m until the two separate (gap above contact_margin_m), even after the
/// team gives the robot another target: ending a push is not a collision. One per episode,
/// fresh at its first record.
struct EpisodeMemory {
  std::vector<unsigned char> held;  ///< [robot * M + object]; sized at the first record.
  /// Each robot's target at the previous record: the decision its step led to this record
  /// with (a record's internals are the decision for the next step), so that state t is
  /// judged with the target robot i drove to during step t as well. Empty at the first record.
  std::vector<int> previous_targets;
};

/// The signals of record `step` of the episode `info`. Objects whose class is not transportable
/// (model.class_transportable) do not count in delivered_fraction; robot i's target
/// (step.internals[i].target, if recorded) is excluded from its robot-object clearance (pushing
/// is contact by design), and with `memory` (the episode's, records in order) so are its
/// target at the previous record and a push that continues after the target changed
/// (EpisodeMemory), as in the collision audit. A pair list that is empty (one robot, no objects) gives +infinity for
/// its clearance.
/// @throws std::invalid_argument if the record's sizes differ from the model, a position or
///   velocity is not finite, a class name is
///   unknown or a target is out of range, naming the episode and step.
Sample ComputeSignals(const model::Model& model, const analysis::trace::EpisodeInfo& info,
                      const analysis::trace::StepRecord& step, const SignalOptions& options = {},
                      EpisodeMemory* memory = nullptr);

}  // namespace analysis::specifications
