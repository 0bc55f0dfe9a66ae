#pragma once
// The FCL collision audit of rollouts: every frame of every episode is checked with FCL's own
// geometry (independent of the simulator's contact solver), and every pair of frames with
// continuous collision, so that contacts the simulator should not have allowed, near misses
// and fast passes between two samples are found and reported with time, entities and depth.
//
// Geometry per entity: robots as their collision disc (an FCL cylinder of the simulator's
// radius) or, stricter, the real footprint box (model.spec.robots.footprint_length_m x
// footprint_width_m, turned with the heading); objects as cylinders; the four walls as boxes
// whose inner faces are the arena's edges (x, y = +-arena_half_extent_m). All in the plane z = 0
// (equal heights: 3-D distances are the planar ones).
//
// Per frame a DynamicAABBTreeCollisionManager finds every pair whose AABBs are within
// broadphase_margin_m with our own callback (FCL's default ones stop at the first contact);
// the narrowphase gives the distance, or where shapes overlap, the penetration depth (FCL's
// signed-distance path is not used: in the Debian build it asserts on touching cylinders).
// Between frames, conservative advancement (our loop over FCL distance queries, poses
// interpolated linearly as the records sample them; FCL's default CCDC_NAIVE checks only 10
// poses) finds contacts that neither frame shows.
//
// The simulator's distances (centre distance minus the disc radii, wall distance minus the
// radius) are cross-checked against FCL's for every pair FCL computes on the disc geometry;
// disagreements beyond 1e-6 m and FCL exceptions (caught per pair) are findings of their own.
//
// The auditor is a trace observer (analysis/trace/observer.h), fed by analysis::Drive: a fresh
// run and a rollout file of the same episodes give the same report. Memory stays flat in the
// number of episodes but for what the report keeps: events (up to max_events), the per-episode
// clearance series of the first max_series_episodes episodes, and the profile (one value per
// frame and pair class, over all episodes).

#include <array>
#include <limits>
#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "analysis/trace/observer.h"
#include "analysis/trace/rollout.h"
#include "model/model.h"
#include "sim/tolerances.h"

namespace analysis::collisions {

enum class Footprint {
  kDisc,  ///< The simulator's collision disc (model.robot_radius_m).
  kBox,   ///< The real footprint box, stricter at the corners (circumscribed 0.208 m).
};

struct CollisionOptions {
  Footprint footprint = Footprint::kDisc;
  /// Shapes closer than this (m) are in contact (sim::kContactToleranceM says why 1 mm).
  double contact_tolerance_m = sim::kContactToleranceM;
  /// Overlap deeper than this (m) is a penetration event (critical): sim::kMaxPenetrationM,
  /// the deepest the simulator may leave.
  double penetration_tolerance_m = sim::kMaxPenetrationM;
  /// Pairs that come this close (m) without touching are near misses (robot-robot,
  /// robot-object other than its target, object-object): sim::kSafetyClearanceM.
  double near_miss_m = sim::kSafetyClearanceM;
  /// Pairs whose AABBs are farther apart than this (m) are not queried; the clearance series
  /// reports +infinity for a class with no pair within it. Must be >= near_miss_m.
  double broadphase_margin_m = 0.3;
  bool ccd = true;  ///< Continuous collision between consecutive frames.
  /// Events kept in the report (counts go on beyond it, with a warning).
  int max_events = 10000;
  /// Episodes whose whole clearance series the report keeps (the first ones begun; each is
  /// about 18 KB for 400 steps). The profile covers every episode whatever this is.
  int max_series_episodes = 64;
};

enum class EventKind {
  kRobotRobot,       ///< Two robots in contact.
  /// A robot in contact with an object that is not its target. A contact that began as a push
  /// (the object was the robot's target at the frame or the one before) is exempt until the
  /// two separate, even after the team gives the robot another target: ending a push (e.g. at
  /// delivery) is not a collision. A contact that begins with a non-target object is.
  kRobotObject,
  kObjectObject,     ///< Two objects in contact.
  kWall,             ///< A robot or object in contact with a wall.
  kOutsideArena,     ///< A robot's or object's centre beyond a wall.
  kPenetration,      ///< Any pair above overlapping by more than penetration_tolerance_m.
  kTunnelling,       ///< Contact between two frames (CCD) that neither frame shows.
  kNearMiss,         ///< Closer than near_miss_m without contact.
};
inline constexpr int kNumEventKinds = 8;
const char* ToString(EventKind kind);

enum class Severity { kInfo, kWarning, kCritical };
const char* ToString(Severity severity);

/// One event. Contacts, penetrations and near misses are intervals of consecutive frames
/// reported once: at their first frame (near misses: at their closest frame), with the
/// extreme depth or clearance over the interval.
struct CollisionEvent {
  EventKind kind = EventKind::kRobotRobot;
  Severity severity = Severity::kWarning;
  int episode = 0, env = 0;
  int t = 0;            ///< Control step of the frame (tunnelling: the frame after the contact).
  double time_s = 0;    ///< Time of the event (tunnelling: of first contact between frames).
  int end_t = -1;       ///< Last frame of the interval; -1 for one-off events.
  std::string a, b;     ///< "robot 0", "object 2", "wall +x".
  /// Deepest overlap (m) over the interval, >= 0; NaN for near misses and tunnelling.
  double depth_m = std::numeric_limits<double>::quiet_NaN();
  /// Smallest clearance (m) of a near miss; NaN otherwise.
  double clearance_m = std::numeric_limits<double>::quiet_NaN();
  /// Closing speed (m/s) at the event along the line of centres (walls: towards the wall),
  /// from the recorded velocities (tunnelling: from the interpolated motion). Negative: apart.
  double relative_speed_mps = 0;
};

enum class PairClass { kRobotRobot, kRobotObject, kObjectObject, kRobotWall, kObjectWall };
inline constexpr int kNumPairClasses = 5;
const char* ToString(PairClass c);

/// Per episode and frame, the smallest signed distance (m; negative: overlap) of any pair of a
/// class; robot-object pairs exclude the robot's target. +infinity: no pair of the class within
/// broadphase_margin_m.
struct ClearanceSeries {
  int episode = 0, env = 0;
  std::vector<int> t;  ///< Frames in record order.
  std::array<std::vector<double>, kNumPairClasses> min_clearance_m;
};

/// An FCL query that threw (GJK/EPA on cylinders and boxes is fragile).
struct FclFinding {
  int episode = 0, t = 0;
  std::string a, b, what;
};

/// FCL's distances against the simulator's analytic disc distances, on the disc geometry.
struct CrossCheck {
  long long pairs = 0;           ///< Pairs compared.
  double max_abs_diff_m = 0;     ///< max |sim - FCL|.
  long long over_tolerance = 0;  ///< Pairs with |sim - FCL| > tolerance_m.
  double tolerance_m = 1e-6;
  std::vector<std::string> findings;  ///< The first disagreements, with episode, step, pair.
};

struct CollisionSummary {
  int episodes = 0;
  long long frames = 0;
  long long pair_queries = 0;   ///< Narrowphase queries per frame (broadphase survivors).
  long long ccd_queries = 0;    ///< Distance queries of conservative advancement.
  std::array<long long, kNumEventKinds> events{};  ///< Per EventKind, kept or not.
  std::array<long long, 3> by_severity{};          ///< Per Severity.
  /// Smallest signed distance (m) per PairClass over the whole report (+inf: never in range).
  std::array<double, kNumPairClasses> min_clearance_m{};
};

struct CollisionReport {
  std::string scenario;
  std::string team;    ///< policy::Describe of the header's team spec.
  std::string source;  ///< The rollout file, or analysis::FreshSource of a fresh run.
  Footprint footprint = Footprint::kDisc;
  CollisionOptions options;
  std::vector<CollisionEvent> events;    ///< In (episode, time) order.
  /// The first CollisionOptions::max_series_episodes episodes, in episode order.
  std::vector<ClearanceSeries> series;
  /// Per frame t, the smallest clearance of each pair class over all episodes (episode, env:
  /// 0); what the report plots.
  ClearanceSeries profile;
  CollisionSummary summary;
  CrossCheck cross_check;
  std::vector<FclFinding> fcl_errors;
  std::vector<std::string> warnings;
  /// Why the trace ended early (analysis::trace::TraceEnd::error), or empty.
  std::string error;
  /// True if nothing of warning or critical severity was found, no cross-check disagreed,
  /// FCL never threw, the trace was whole and at least one frame was audited (no evidence is
  /// not a pass): what an exit code reports.
  bool clean() const;
};

/// Accumulates a CollisionReport from one trace at a time (an observer: analysis::Drive).
class CollisionAuditor final : public trace::TraceObserver {
 public:
  /// @throws std::invalid_argument for a negative tolerance, near_miss_m > broadphase_margin_m,
  ///   max_events < 0 or max_series_episodes < 0, naming the field and the value.
  explicit CollisionAuditor(CollisionOptions options);
  ~CollisionAuditor() override;
  CollisionAuditor(const CollisionAuditor&) = delete;
  CollisionAuditor& operator=(const CollisionAuditor&) = delete;
  void BeginTrace(const trace::RolloutHeader& header, const model::Model& model,
                  const std::string& source) override;
  /// @throws std::invalid_argument if the episode is already open.
  void BeginEpisode(const trace::EpisodeInfo& info, std::int64_t line) override;
  /// @throws std::invalid_argument if the episode was never begun, sizes differ from the model,
  ///   t does not increase, a pose or velocity is not finite, or a target is out of range,
  ///   naming the episode and step.
  void Step(int env, int episode, const trace::StepRecord& step, std::int64_t line) override;
  /// @throws std::invalid_argument if the episode was never begun.
  void EndEpisode(int env, int episode, int steps, std::int64_t line) override;
  /// Ends the report: episodes never ended are reported with a warning.
  void EndTrace(const trace::TraceEnd& end) override;
  /// The report of the last trace. @throws std::logic_error before a trace ended.
  const CollisionReport& Result() const;

 private:
  struct Impl;
  Impl& Active(const char* what);
  CollisionOptions options_;
  std::unique_ptr<Impl> impl_;
  CollisionReport result_;
  bool has_result_ = false;
};

}  // namespace analysis::collisions
