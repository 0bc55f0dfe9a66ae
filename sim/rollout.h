#pragma once
// Recorded rollouts: every control step of every episode, as plain data.
//
// In memory a rollout is a header plus episodes; each episode holds its static facts (goals,
// true weight classes and masses, which analysis may read and policies never see) and one
// StepRecord per control step. On disk it is the versioned JSON Lines format of
// sim/rollout_io.h. Values are doubles here (the simulator runs in float; conversion is exact).

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace sim {

/// The version the writer writes. Version 2 added the whole team spec (seed, k_phi,
/// communication, policy file) and the producer; the reader still reads version 1.
inline constexpr int kRolloutFormatVersion = 2;
inline constexpr int kOldestReadableRolloutVersion = 1;

/// Per-robot policy internals (TIHDP's priority layer and signals); all fields optional
/// in the sense that an empty vector / -1 means "the policy does not have it".
struct RobotInternals {
  std::vector<double> priority;  ///< phi_i, size M, or empty.
  int target = -1;               ///< l*_i, the object the robot works on; -1 = none.
  int alpha = -1;                ///< Request signal alpha_i in {0,1}; -1 = n/a.
  int beta = -1;                 ///< Response signal beta_i in {0,1}; -1 = n/a.
  std::vector<int> c;            ///< Priority commands c_i in {-1,1}^K, or empty.
};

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
  std::vector<RobotInternals> internals;  ///< Size N, or empty if the policy has none.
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

/// Priority-layer settings of the team that acted (policy::PriorityConfig as plain data).
struct RolloutPriority {
  std::string variant;                ///< "paper" or "projected".
  /// Empty if not recorded: a version 1 file recorded only the variant. This toolkit always
  /// records both.
  std::optional<double> k_phi;
  std::optional<bool> communication;
};

/// The team that acted: policy::TeamSpec as plain data (sim/ does not know policies).
struct RolloutTeam {
  std::string name;                   ///< Team name ("greedy", "prioritized", ...).
  std::uint64_t seed = 0;             ///< The team's own seed.
  std::optional<RolloutPriority> priority;  ///< Empty: the team has no priority layer.
  std::string policy_file;            ///< The policy file a learned team loaded; "" if scripted.
};

/// What wrote the file, so that a result can be traced to a build and a machine. All empty in
/// version 1 files; a converter from another simulator fills `tool` with its own name.
struct RolloutProducer {
  std::string tool;        ///< E.g. "tihdp 0.1.0".
  std::string commit;      ///< `git describe` of the build, or "unknown".
  std::string build_type;  ///< CMake build type ("Release", ...).
  std::string cpu;         ///< CPU model (/proc/cpuinfo), or "unknown".
};

struct RolloutHeader {
  int version = kRolloutFormatVersion;  ///< The version the file had (1 or 2) when read.
  std::string scenario_name;
  std::string scenario_yaml;            ///< The fully resolved spec, so a rollout replays.
  RolloutTeam team;
  RolloutProducer producer;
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

}  // namespace sim
