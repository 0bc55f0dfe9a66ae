#pragma once
// Runtime monitors: invariants of TIHDP's priority layer and of the simulator's physics and
// task layer, checked on every step of a rollout.
//
// A monitor reads step records one at a time (live, as a run produces them, or streamed from
// a rollout file) and records violations; it never changes the data and never stops a run. A
// MonitorSuite is a trace observer (analysis/trace/observer.h; fed by analysis::Drive from a
// fresh run or a file) that runs a selected set of monitors over one trace at a time, counts every
// violation but keeps only the first few per monitor (a long bad rollout must not exhaust
// memory), and ends each rollout with one MonitorResult per monitor. A monitor that had
// nothing to check (a team that records no priorities, a scenario that does not compile)
// reports itself "not applicable" with the reason, never a silent pass.
//
// Monitors (ids are stable; names and tags select them too, see SelectMonitors):
//   I1 simplex         phi_i >= 0, sum phi_i = 1 while an object is undelivered; else 0, -1
//   I2 delivered-zero  phi_i^l = 0 for every delivered object l
//   I3 target          l*_i is an undelivered object and argmax_l phi_i^l (lowest index)
//   I4 finite          every recorded number is finite (priorities, frames, rewards, goals)
//   I5 domains         discrete action, alpha, beta and c take values in their sets
//   P1 finite-state    robot and object poses and velocities are finite
//   P2 speed-limits    commands within the robot limits; free robots move within them
//   P3 no-slip         robots have no lateral velocity at the axle
//   P4 penetration     disc-disc and disc-wall overlap within tolerance
//   P5 kinematics      consecutive poses agree with the recorded velocities (no teleports)
//   T1 delivery        delivered flag == (||z_l - z*_l|| <= D)
//   T2 reward          reward == eq. (1) from the recorded object velocity and position
//   S1 shield          a shielded team: every robot's decision recorded, a passed command
//                      sent as chosen, the sent command applied, and the shield's safe set
//                      forward invariant (a pair inside it stays within shield_tol_m of it, a
//                      pair outside gets no worse beyond it)
// Tolerances are fields of MonitorConfig, documented there with the reasoning behind each.
//
// Non-finite inputs: a value a monitor needs that is NaN or infinite is a violation of that
// monitor too (not only of I4/P1), so a monitor run alone never passes over a NaN.

#include <cstdint>
#include <iosfwd>
#include <map>
#include <memory>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "analysis/trace/observer.h"
#include "analysis/trace/rollout.h"
#include "model/model.h"
#include "sim/tolerances.h"

namespace analysis {

/// Tolerances of the monitors and the storage cap of the suite. Defaults suit the shipped
/// simulator (float physics, double priority layer); each is explained where it is used.
struct MonitorConfig {
  /// I1: |sum_l phi_i^l - 1| allowed. The priority layer normalizes in double: the rounding
  /// error of a sum of M normalized terms is below M * 2^-53 (1e-13 for M = 1000), so 1e-9
  /// leaves four orders of magnitude for a different summation order, and still flags any real
  /// mass leak (a sum of 0.9, a dropped object). A float implementation would need ~1e-5.
  double simplex_tol = 1e-9;
  /// I1: phi_i^l >= -negative_tol. Zero: the projected variant clamps before it normalizes,
  /// so even -1e-300 means the clamp is missing (-0.0 passes, it is not below 0).
  double negative_tol = 0.0;
  /// P2: relative slack on the commanded limits |v| <= v_max, |omega| <= omega_max and
  /// |v| + half_track |omega| <= v_max. The limits are applied in float; rescaling to the
  /// wheel limit may overshoot by a few ulps (measured 2.7e-8 m/s); 1e-6 is ~40 ulps.
  double command_rel_tol = 1e-6;
  /// P2: slack on the measured speed ||(vx, vy)|| <= v_max and |omega| <= omega_max of free
  /// robots (see free_clearance_m). The wheel constraints hold the robot's own drive within the
  /// limits up to float error (measured 2e-8 m/s).
  double speed_tol_mps = 1e-4;
  double yaw_rate_tol_radps = 1e-4;
  /// P3: |-sin(theta) vx + cos(theta) vy| allowed for every robot. The solver applies the
  /// no-slip constraint last in each iteration, so it holds to float error (measured 3.5e-8
  /// m/s), in contact too.
  double lateral_tol_mps = 1e-5;
  /// S1: how far past the shield's safe set a pair may go in one step (m). The shield's
  /// clearances exceed the specifications' by 1 cm (6 cm between robots against 5, 2 cm to
  /// non-target objects against the 1 cm contact band), and that margin absorbs what its
  /// kinematic model does not see (contact shoves, a released object's slide): 1 cm keeps a
  /// pair that was in the safe set within its specification.
  double shield_tol_m = 0.01;
  /// P2: a robot is "free" during step t when its clearance to every other disc and to the
  /// walls exceeds the scenario's speculative contact margin plus this, at record t and at
  /// record t - 1. Negative (default): max_speed_mps * control_period_s, the farthest a robot
  /// moves in one step, so no contact can have acted on it during step t. Robots in contact
  /// are exempt: contacts legitimately shove a robot faster than its motors (measured 0.14 m/s
  /// over the limit).
  double free_clearance_m = -1.0;
  /// P4: deepest overlap allowed between two discs or a disc and a wall, from the recorded
  /// poses: sim::kMaxPenetrationM (the collision audit's penetration events use the same).
  double penetration_tolerance_m = sim::kMaxPenetrationM;
  /// P5: every speed during a control step is at most max(kinematic_speed_factor * max_speed,
  /// the recorded speeds at both ends); see monitors_kinematics.cpp for the bound it gives.
  /// Contact shoves were measured at 0.14 m/s over the 0.26 m/s limit: 2 leaves room.
  double kinematic_speed_factor = 2.0;
  /// P5: float slack on top of the bound. Positions are float (7 digits): 1e-5 m covers 4 m
  /// arenas; headings are integrated as a unit vector and recorded as atan2, 1e-5 rad.
  double kinematic_abs_tol_m = 1e-5;
  double kinematic_abs_tol_rad = 1e-5;
  /// T1: flags are not judged when | ||z - z*|| - D | <= this. The simulator computes the
  /// distance in float from the same float coordinates: its error is ~2e-7 relative (2e-8 m
  /// at D = 0.1 m); 1e-6 m is a 50x margin.
  double delivery_band_m = 1e-6;
  /// T2: |r_recorded - r| <= reward_rel_tol * ||v_l|| + reward_abs_tol. The float evaluation
  /// of eq. (1) errs by < 2e-7 ||v_l|| (measured 1.7e-7); the direction is computed from the
  /// same floats, so the error does not grow near the goal.
  double reward_rel_tol = 1e-5;
  double reward_abs_tol = 1e-9;
  /// MonitorSuite: violations kept per monitor and rollout (all are counted).
  int max_kept_violations = 20;
};

/// One violation of one monitor. Indices are -1 where they do not apply.
struct Violation {
  std::string monitor;    ///< Monitor id, e.g. "I1".
  std::string source;     ///< Rollout file, or the name of a fresh run.
  std::int64_t line = 0;  ///< Line of the step record in the source file; 0 if unknown.
  int env = -1;
  int episode = -1;
  int t = -1;  ///< Step; -1 for a problem in the episode's static facts.
  int robot = -1;
  int object = -1;
  /// The numbers involved, named ("phi[2]", "sum", "speed_mps", "limit_mps", ...).
  std::vector<std::pair<std::string, double>> values;
  std::string message;  ///< Human-readable, with the numbers.
};

/// "<source>:<line>: t=T env=E episode=K robot=I object=L: <message>" (parts that do not
/// apply are left out).
std::string Describe(const Violation& v);

/// A number for messages: 9 significant digits (enough to show a sum of 0.999999999 apart
/// from 1), "nan", "inf", "-inf".
std::string FormatValue(double x);

/// What a monitor knows about the rollout it runs on.
struct RolloutContext {
  const analysis::trace::RolloutHeader* header = nullptr;
  /// The scenario the trace ran on (the driver compiled it once, or the run's own model);
  /// never null from Begin to the trace's end (TraceObserver::BeginTrace takes it by reference).
  const model::Model* model = nullptr;
  std::string source;
};

/// One step, with what a monitor may need around it.
struct StepContext {
  const RolloutContext* rollout = nullptr;
  const analysis::trace::EpisodeInfo* episode = nullptr;
  const analysis::trace::StepRecord* step = nullptr;
  /// The episode's previous record, or nullptr at its first record.
  const analysis::trace::StepRecord* previous = nullptr;
  std::int64_t line = 0;

  /// A violation at this step, with location filled in.
  Violation At(std::string monitor, int robot, int object, std::string message,
               std::vector<std::pair<std::string, double>> values = {}) const;
};

/// How much of a monitor's check a step allowed.
enum class Coverage {
  kNone,     ///< Nothing to check (e.g. no priorities recorded).
  kPartial,  ///< Part of the check (e.g. targets recorded but no priorities).
  kFull,
};

/// A runtime monitor. Implementations keep per-rollout state only (reset in Begin) and never
/// throw on bad data: bad data is what they report.
class Monitor {
 public:
  virtual ~Monitor() = default;
  virtual std::string_view id() const = 0;            ///< "I1"
  virtual std::string_view name() const = 0;          ///< "simplex"
  virtual std::string_view description() const = 0;   ///< One sentence.
  virtual std::vector<std::string> tags() const = 0;  ///< "priority", "physics", "task"
  /// The tolerance in use, for humans ("|sum - 1| <= 1e-09").
  virtual std::string tolerance() const = 0;

  /// Starts a rollout. @return empty if the monitor can run on it, else why not.
  virtual std::string Begin(const RolloutContext& rollout) = 0;
  /// Checks the static facts of an episode (default: nothing to check).
  virtual void ObserveEpisode(const RolloutContext& rollout, const analysis::trace::EpisodeInfo& info,
                              std::vector<Violation>& out);
  /// Checks one step, appending violations to `out`.
  virtual Coverage Observe(const StepContext& ctx, std::vector<Violation>& out) = 0;
  /// Why nothing was checked, when every step returned kNone.
  virtual std::string NotApplicableReason() const = 0;
  /// What was left out (partial coverage, exempt robots), or empty.
  virtual std::string Note() const { return {}; }
};

/// The monitors and their ids, names, descriptions and tags, in id order.
std::vector<std::unique_ptr<Monitor>> MakeAllMonitors(const MonitorConfig& config = {});
/// The priority-layer monitors I1..I5.
std::vector<std::unique_ptr<Monitor>> MakePriorityMonitors(const MonitorConfig& config);
/// The physics and task monitors P1..P5, T1, T2.
std::vector<std::unique_ptr<Monitor>> MakePhysicsMonitors(const MonitorConfig& config);
/// P5 alone (monitors_kinematics.cpp).
std::unique_ptr<Monitor> MakeKinematicsMonitor(const MonitorConfig& config);
/// S1 (monitors_shield.cpp).
std::unique_ptr<Monitor> MakeShieldMonitor(const MonitorConfig& config);

/// The monitors matching any selector: an id ("I1", any case), a name ("simplex"), a tag
/// ("priority", "physics", "task") or "all". No selectors: all monitors.
/// @throws std::invalid_argument for a selector that matches nothing, listing what exists.
std::vector<std::unique_ptr<Monitor>> SelectMonitors(const std::vector<std::string>& selectors,
                                                     const MonitorConfig& config = {});

enum class Applicability { kApplicable, kPartial, kNotApplicable };
std::string_view ToString(Applicability a);  ///< "yes", "partial", "n/a"

/// One monitor's outcome on one rollout.
struct MonitorResult {
  std::string id, name, description, tolerance;
  std::vector<std::string> tags;
  Applicability applicability = Applicability::kNotApplicable;
  std::string note;              ///< Why n/a or partial; what was exempt.
  long long steps_checked = 0;   ///< Step records the monitor checked (fully or partly).
  long long violations = 0;      ///< All of them.
  std::vector<Violation> first;  ///< The first MonitorConfig::max_kept_violations.
};

/// The outcome of checking one input (a rollout file or a fresh run).
struct RolloutCheck {
  std::string source;
  std::string scenario, team, priority_variant;
  policy::TeamSpec header_team;  ///< The whole team spec the input's header records.
  long long episodes = 0;
  long long steps = 0;
  std::vector<MonitorResult> monitors;
  /// Reader warnings (truncated last line, incomplete episodes) and suite warnings.
  std::vector<std::string> warnings;
  /// Non-empty if the input could not be read to its end ("<source>:<line>: <reason>"); the
  /// results then cover the records before the problem.
  std::string error;

  long long TotalViolations() const;
  /// No error, no violation, and evidence: at least one step record was checked (a trace with
  /// a header and no steps proves nothing, so it does not pass).
  bool Passed() const { return error.empty() && TotalViolations() == 0 && steps > 0; }
  /// Why Passed() is false, in one line ("" if it passed): the error, the violation count, or
  /// "no step records: nothing was checked".
  std::string FailureReason() const;
};

/// Runs monitors over traces, one trace at a time, as an observer: BeginTrace, then the records
/// in stream order (episodes may interleave), then EndTrace; Result() then holds the outcome,
/// and the suite can take the next trace. Records that do not fit the header (sizes, a step of
/// an episode not begun, t not increasing) are rejected with std::invalid_argument, which the
/// driver reports as bad input of the trace; records from RolloutReader always fit.
class MonitorSuite final : public trace::TraceObserver {
 public:
  /// @throws std::invalid_argument if `monitors` is empty or holds a null pointer.
  explicit MonitorSuite(std::vector<std::unique_ptr<Monitor>> monitors,
                        const MonitorConfig& config = {});
  /// SelectMonitors(selectors, config). @throws std::invalid_argument as SelectMonitors.
  explicit MonitorSuite(const std::vector<std::string>& selectors = {},
                        const MonitorConfig& config = {});
  ~MonitorSuite() override;
  MonitorSuite(MonitorSuite&&) noexcept;
  MonitorSuite& operator=(MonitorSuite&&) noexcept;

  const std::vector<std::unique_ptr<Monitor>>& monitors() const { return monitors_; }

  /// Starts a trace on `model` and calls every monitor's Begin. Discards any unfinished one.
  void BeginTrace(const trace::RolloutHeader& header, const model::Model& model,
                  const std::string& source) override;
  /// @throws std::invalid_argument if the episode is already open or its per-object vectors
  ///   do not have M entries; std::logic_error outside a trace.
  void BeginEpisode(const trace::EpisodeInfo& info, std::int64_t line) override;
  /// @throws std::invalid_argument if the episode is not open, t does not increase, or a
  ///   vector has the wrong size (robots N, objects M, internals 0 or N, priority 0 or M).
  void Step(int env, int episode, const trace::StepRecord& step, std::int64_t line) override;
  /// @throws std::invalid_argument if the episode is not open.
  void EndEpisode(int env, int episode, int steps, std::int64_t line) override;
  /// Ends the trace: its warnings and error go into the result.
  void EndTrace(const trace::TraceEnd& end) override;
  /// The outcome of the last trace. @throws std::logic_error before a trace ended.
  const RolloutCheck& Result() const;

 private:
  struct Tally {
    std::string begin_reason;
    long long checked = 0, partial = 0, violations = 0;
    std::vector<Violation> first;
  };
  struct OpenEpisode {
    analysis::trace::EpisodeInfo info;
    analysis::trace::StepRecord previous;
    bool has_previous = false;
  };
  void Record(std::size_t monitor, std::vector<Violation>& found);

  std::vector<std::unique_ptr<Monitor>> monitors_;
  MonitorConfig config_;
  bool active_ = false;
  bool has_result_ = false;
  // On the heap: context_ points at it, and a moved suite keeps it valid.
  std::unique_ptr<analysis::trace::RolloutHeader> header_;
  RolloutContext context_;
  std::vector<Tally> tally_;
  std::map<std::pair<int, int>, OpenEpisode> open_;
  std::vector<Violation> scratch_;
  long long episodes_ = 0, steps_ = 0;
  RolloutCheck result_;
};


}  // namespace analysis
