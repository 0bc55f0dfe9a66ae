#pragma once
// The trace of a run: every control step of every episode, as plain data; the bottom of the
// analysis rooms (analysis/trace/), above policy/ so that a trace names the real team spec.
//
// In memory a rollout is a header plus episodes; each episode holds its static facts (goals,
// true weight classes and masses, which analysis may read and policies never see) and one
// StepRecord per control step. On disk it is the versioned JSON Lines format of
// analysis/trace/jsonl.h. Values are doubles here (the simulator runs in float; conversion is
// exact). Analyses read traces through one observer interface (analysis/trace/observer.h).

#include <cstdint>
#include <string>
#include <vector>

#include "policy/internals.h"
#include "policy/team_spec.h"
#include "sim/provenance.h"

namespace analysis::trace {

/// The version the writer writes. Version 2 added the whole team spec (seed, k_phi,
/// communication, policy file) and the producer; the reader still reads version 1.
inline constexpr int kRolloutFormatVersion = 2;
inline constexpr int kOldestReadableRolloutVersion = 1;

struct RobotFrame {
  double x = 0, y = 0, theta = 0;     ///< Pose in the world frame (m, m, rad in (-pi, pi]).
  double vx = 0, vy = 0, omega = 0;   ///< World-frame velocity (m/s, rad/s).
  double cmd_v = 0, cmd_omega = 0;    ///< Command applied during this step (after limits).
  int cmd_discrete = -1;              ///< Discrete action index 0..8, or -1 if continuous.
};

struct ObjectFrame {
  double x = 0, y = 0, theta = 0;
  double vx = 0, vy = 0, omega = 0;
  bool delivered = false;             ///< ||z - z*|| <= D at the end of this step.
  double reward = 0;                  ///< r_l of eq. (1) at the end of this step.
};

/// State t of an episode (t = 0 initial .. episode_steps final), the commands applied during
/// control step t that led to it (zero for t = 0), and the policy internals after the policy
/// observed state t (the decision for step t + 1).
struct StepRecord {
  int t = 0;  ///< Strictly increases within an episode.
  std::vector<RobotFrame> robots;       ///< Size N.
  std::vector<ObjectFrame> objects;     ///< Size M.
  std::vector<policy::RobotInternals> internals;  ///< Size N, or empty if the policy has none.
};

struct EpisodeInfo {
  int env = 0;                           ///< Environment index in the batch.
  int episode = 0;                       ///< Episode index (global over the run).
  std::uint64_t seed = 0;                ///< Seed that laid out this episode.
  std::vector<std::string> classes;      ///< True weight class per object id.
  std::vector<double> masses_kg;         ///< True mass per object id.
  std::vector<double> goal_x, goal_y;    ///< Goal z*_l per object id.
};

struct Episode {
  EpisodeInfo info;
  std::vector<StepRecord> steps;
  bool complete = false;                 ///< The file held its end-of-episode record.
};

/// Which of the team's priority-layer settings a header recorded. This toolkit records all of
/// them for a team with a priority layer and none for one without; a version 1 file recorded
/// only the variant, a converter from another tool may record less. Settings not recorded hold
/// policy::PriorityConfig's defaults in RolloutHeader::team and are written back as null.
struct RecordedPriority {
  bool layer = false;          ///< The header has a priority section (variant included).
  bool k_phi = false;          ///< ... and it gives k_phi.
  bool communication = false;  ///< ... and it gives the communication setting.
  bool operator==(const RecordedPriority&) const = default;
};

/// What a header records of a team this toolkit ran: everything, the priority section only
/// for a team with a priority layer (policy::TeamKind::priority_layer).
RecordedPriority RecordedPriorityOf(const policy::TeamSpec& team);

struct RolloutHeader {
  int version = kRolloutFormatVersion;  ///< The version the file had (1 or 2) when read.
  std::string scenario_name;
  std::string scenario_yaml;            ///< The fully resolved spec, so a rollout replays.
  /// The team that acted, as it was specified (name, seed, priority settings, policy file).
  /// Not validated on reading: a trace from another tool may name a team this build lacks.
  policy::TeamSpec team;
  RecordedPriority team_priority;       ///< Which of team.priority the file recorded.
  sim::Provenance producer;             ///< What wrote the file (empty in version 1).
  std::uint64_t seed = 0;               ///< Run seed: episode k is laid out from (seed, k).
  int num_robots = 0;
  int num_objects = 0;
  double control_period_s = 0;
  double goal_radius_m = 0;
  double robot_radius_m = 0;
  double object_radius_m = 0;
  double arena_half_extent_m = 0;
};

struct Rollout {
  RolloutHeader header;
  std::vector<Episode> episodes;
  /// E.g. "<source>:<line>: truncated: last line incomplete, ignored", or
  /// "<source>:<line>: episode env=E episode=K incomplete: no episode_end record ...".
  std::vector<std::string> warnings;
};

}  // namespace analysis::trace
