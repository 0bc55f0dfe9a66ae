// The collision audit on hand-made record streams with planted collisions (known times,
// entities and depths), near misses, a tunnelling pass, wall contacts; on fresh runs (FCL and
// the simulator agree); and on malformed input.

#include "analysis/collisions/audit.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <unistd.h>

#include "analysis/run/drive.h"
#include "analysis/trace/capture.h"
#include "model/builtin_scenarios.h"
#include "tests/common/model_fixtures.h"

namespace analysis::collisions {
namespace {

using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

struct Body {
  double x = 0, y = 0, theta = 0, vx = 0, vy = 0;
};

analysis::trace::EpisodeInfo Info(int objects, int episode = 0, int env = 0) {
  analysis::trace::EpisodeInfo info;
  info.episode = episode;
  info.env = env;
  info.classes.assign(objects, "light");
  info.masses_kg.assign(objects, 1.0);
  info.goal_x.assign(objects, 0.0);
  info.goal_y.assign(objects, 3.5);
  return info;
}

analysis::trace::StepRecord Record(int t, const std::vector<Body>& robots, const std::vector<Body>& objects,
                       const std::vector<int>& targets) {
  analysis::trace::StepRecord r;
  r.t = t;
  for (const Body& b : robots) {
    analysis::trace::RobotFrame f;
    f.x = b.x, f.y = b.y, f.theta = b.theta, f.vx = b.vx, f.vy = b.vy;
    r.robots.push_back(f);
  }
  for (const Body& b : objects) {
    analysis::trace::ObjectFrame f;
    f.x = b.x, f.y = b.y, f.theta = b.theta, f.vx = b.vx, f.vy = b.vy;
    r.objects.push_back(f);
  }
  r.internals.resize(targets.size());
  for (std::size_t i = 0; i < targets.size(); ++i) r.internals[i].target = targets[i];
  return r;
}

// Begins a trace of `m` (a crafted team) on the auditor.
void Begin(CollisionAuditor& a, const model::Model& m) {
  policy::TeamSpec crafted;
  crafted.name = "crafted";
  a.BeginTrace(analysis::trace::MakeRolloutHeader(m, crafted, 1), m, "crafted.jsonl");
}

// Runs one episode of the given frames (t = 0, 1, ...) and returns the report.
CollisionReport Audit(const model::Model& m, const std::vector<analysis::trace::StepRecord>& frames,
                      CollisionOptions o = {}) {
  CollisionAuditor a(o);
  Begin(a, m);
  a.BeginEpisode(Info(m.num_objects), 0);
  for (const analysis::trace::StepRecord& f : frames) a.Step(0, 0, f, 0);
  a.EndEpisode(0, 0, static_cast<int>(frames.size()), 0);
  a.EndTrace({});
  return a.Result();
}

std::vector<const CollisionEvent*> OfKind(const CollisionReport& r, EventKind k) {
  std::vector<const CollisionEvent*> out;
  for (const CollisionEvent& e : r.events) {
    if (e.kind == k) out.push_back(&e);
  }
  return out;
}

// Two robots and one far object (their target); robot 1 sits at x = gap[t] from robot 0.
std::vector<analysis::trace::StepRecord> Approach(const std::vector<double>& centre_distance) {
  std::vector<analysis::trace::StepRecord> frames;
  for (std::size_t t = 0; t < centre_distance.size(); ++t) {
    frames.push_back(Record(static_cast<int>(t),
                            {{0, 0, 0, 0.2, 0}, {centre_distance[t], 0, 0, -0.1, 0}},
                            {{0, 3, 0, 0, 0}}, {0, 0}));
  }
  return frames;
}

TEST(CollisionAuditTest, APlantedRobotRobotCollisionIsFoundWithItsTimeEntitiesAndDepth) {
  const model::Model m = tihdp_testing::MakeModel(2, 1, 0, 0, 20);
  const double r2 = 2.0 * m.robot_radius_m;
  // Contact during steps 5..7, deepest at step 6.
  const CollisionReport r =
      Audit(m, Approach({1, 1, 1, 0.8, 0.5, r2 - 0.005, r2 - 0.008, r2 - 0.003, 0.8, 1}));
  ASSERT_EQ(r.events.size(), 1u) << ToString(r.events[0].kind);
  const CollisionEvent& e = r.events[0];
  EXPECT_EQ(e.kind, EventKind::kRobotRobot);
  EXPECT_EQ(e.severity, Severity::kWarning);
  EXPECT_EQ(e.t, 5);
  EXPECT_EQ(e.end_t, 7);
  EXPECT_NEAR(e.time_s, 0.5, 1e-6);
  EXPECT_EQ(e.a, "robot 0");
  EXPECT_EQ(e.b, "robot 1");
  EXPECT_NEAR(e.depth_m, 0.008, 1e-6);
  EXPECT_NEAR(e.relative_speed_mps, 0.3, 1e-12);  // 0.2 - (-0.1), closing
  EXPECT_EQ(r.summary.events[static_cast<int>(EventKind::kRobotRobot)], 1);
  EXPECT_FALSE(r.clean());
  // The clearance series: the overlap at step 6 is the robot-robot minimum.
  ASSERT_EQ(r.series.size(), 1u);
  const std::vector<double>& rr = r.series[0].min_clearance_m[static_cast<int>(PairClass::kRobotRobot)];
  ASSERT_EQ(rr.size(), 10u);
  EXPECT_NEAR(rr[6], -0.008, 1e-6);
  EXPECT_TRUE(std::isinf(rr[0]));  // 0.68 m apart: beyond the 0.3 m broadphase margin
  EXPECT_NEAR(r.summary.min_clearance_m[static_cast<int>(PairClass::kRobotRobot)], -0.008, 1e-6);
  EXPECT_EQ(r.cross_check.over_tolerance, 0);
  EXPECT_GT(r.cross_check.pairs, 0);
  EXPECT_LT(r.cross_check.max_abs_diff_m, 1e-6);
  EXPECT_TRUE(r.fcl_errors.empty());
}

// FCL's GJK distance returned 1.6e-17 for these two cylinders, which overlap by 4.2 um (poses
// from a greedy run): the audit must confirm near-zero distances with a contact query.
TEST(CollisionAuditTest, AShallowOverlapThatGjkCallsTouchingIsAContactOfTheRightDepth) {
  const model::Model m = tihdp_testing::MakeModel(2, 1, 0, 0, 20);
  const Body a{0.0207846276, 1.33288395, 2.24227653, 0, 0}, b{-0.265114874, 1.18915224, 0.83431429, 0, 0};
  const double sim = std::hypot(a.x - b.x, a.y - b.y) - 2.0 * m.robot_radius_m;
  ASSERT_LT(sim, -1e-6);
  const CollisionReport r = Audit(m, {Record(0, {a, b}, {{0, 3, 0, 0, 0}}, {0, 0})});
  ASSERT_EQ(r.events.size(), 1u);
  EXPECT_NEAR(r.events[0].depth_m, -sim, 1e-7);
  EXPECT_EQ(r.cross_check.over_tolerance, 0);
}

// The audit's boundaries, one frame each: two robots whose discs are `gap` apart (negative: an
// overlap). Below 0.2 mm of overlap FCL's GJK distance is ~1e-17 instead of the depth, and only
// the contact query tells; at the contact tolerance "touching" ends, at the penetration
// tolerance a contact becomes a penetration.
TEST(CollisionAuditTest, TheBoundariesOfContactAndPenetration) {
  const model::Model m = tihdp_testing::MakeModel(2, 1, 0, 0, 20);
  const double r2 = 2.0 * m.robot_radius_m;
  const CollisionOptions o;
  struct Case {
    const char* what;
    double gap;
    bool contact, penetration, near_miss;
  };
  const Case cases[] = {
      {"apart, just beyond the contact tolerance", o.contact_tolerance_m + 1e-5, false, false, true},
      {"apart, just within the contact tolerance", o.contact_tolerance_m - 1e-5, true, false, false},
      {"exactly touching", 0.0, true, false, false},
      {"overlapping by 0.1 mm (GJK says ~0)", -1e-4, true, false, false},
      {"overlapping by 4 um", -4e-6, true, false, false},
      {"overlapping just short of the penetration tolerance", -(o.penetration_tolerance_m - 1e-5), true, false, false},
      {"overlapping just beyond the penetration tolerance", -(o.penetration_tolerance_m + 1e-5), true, true, false},
  };
  for (const Case& c : cases) {
    const CollisionReport r = Audit(m, Approach({r2 + c.gap}));
    EXPECT_EQ(OfKind(r, EventKind::kRobotRobot).size(), c.contact ? 1u : 0u) << c.what;
    EXPECT_EQ(OfKind(r, EventKind::kPenetration).size(), c.penetration ? 1u : 0u) << c.what;
    EXPECT_EQ(OfKind(r, EventKind::kNearMiss).size(), c.near_miss ? 1u : 0u) << c.what;
    const double clearance = r.series[0].min_clearance_m[static_cast<int>(PairClass::kRobotRobot)][0];
    EXPECT_NEAR(clearance, c.gap, 1e-7) << c.what;  // the signed distance, overlap included
    if (c.contact && c.gap < 0) {
      EXPECT_NEAR(OfKind(r, EventKind::kRobotRobot)[0]->depth_m, -c.gap, 1e-7) << c.what;
    }
    EXPECT_EQ(r.cross_check.over_tolerance, 0) << c.what;
    EXPECT_TRUE(r.fcl_errors.empty()) << c.what;
  }
}

// libccd's GJK distance was 2.8e-5 m too large for this separated robot-object pair (poses
// from a greedy run): distances must come from a solver that honours the 1e-9 tolerance.
TEST(CollisionAuditTest, SeparatedCylindersAgreeWithTheAnalyticDistanceTo1e6) {
  const model::Model m = tihdp_testing::MakeModel(1, 1, 0, 0, 20);
  const CollisionReport r = Audit(
      m, {Record(0, {{-2.48737168, 0.171079114, 0.72634456, 0, 0}}, {{-2.97874522, 0.139142483, 7.84828469e-09, 0, 0}},
                 {-1})});
  EXPECT_GT(r.cross_check.pairs, 0);
  EXPECT_LT(r.cross_check.max_abs_diff_m, 1e-6);
  EXPECT_EQ(r.cross_check.over_tolerance, 0);
}

TEST(CollisionAuditTest, PenetrationBeyondToleranceIsCritical) {
  const model::Model m = tihdp_testing::MakeModel(2, 1, 0, 0, 20);
  const double r2 = 2.0 * m.robot_radius_m;
  const CollisionReport r = Audit(m, Approach({1, r2 - 0.02, r2 - 0.03, 1}));
  const auto pen = OfKind(r, EventKind::kPenetration);
  ASSERT_EQ(pen.size(), 1u);
  EXPECT_EQ(pen[0]->severity, Severity::kCritical);
  EXPECT_EQ(pen[0]->t, 1);
  EXPECT_EQ(pen[0]->end_t, 2);
  EXPECT_NEAR(pen[0]->depth_m, 0.03, 1e-6);
  ASSERT_EQ(OfKind(r, EventKind::kRobotRobot).size(), 1u);
  EXPECT_EQ(r.summary.by_severity[static_cast<int>(Severity::kCritical)], 1);
}

TEST(CollisionAuditTest, ANearMissReportsItsClearanceAndNoContact) {
  const model::Model m = tihdp_testing::MakeModel(2, 1, 0, 0, 20);
  const double r2 = 2.0 * m.robot_radius_m;
  const CollisionReport r = Audit(m, Approach({1, 0.5, r2 + 0.04, r2 + 0.03, r2 + 0.045, 0.5, 1}));
  ASSERT_EQ(r.events.size(), 1u);
  const CollisionEvent& e = r.events[0];
  EXPECT_EQ(e.kind, EventKind::kNearMiss);
  EXPECT_EQ(e.severity, Severity::kInfo);
  EXPECT_EQ(e.t, 3);
  EXPECT_NEAR(e.clearance_m, 0.03, 1e-6);
  EXPECT_TRUE(std::isnan(e.depth_m));
  EXPECT_TRUE(r.clean());  // info only
  // A near miss that ends in contact is the contact, not a near miss.
  const CollisionReport touched = Audit(m, Approach({1, r2 + 0.03, r2 - 0.001, r2 + 0.03, 1}));
  EXPECT_TRUE(OfKind(touched, EventKind::kNearMiss).empty());
  EXPECT_EQ(OfKind(touched, EventKind::kRobotRobot).size(), 1u);
}

// Robot 0 runs along x and robot 1 along y at 10 m/s through the origin; both frames are
// 0.39 m apart, the middle of the step overlaps.
std::vector<analysis::trace::StepRecord> Crossing() {
  return {Record(0, {{-0.5, 0, 0, 10, 0}, {0, -0.5, M_PI / 2, 0, 10}}, {{0, 3, 0, 0, 0}}, {0, 0}),
          Record(1, {{0.5, 0, 0, 10, 0}, {0, 0.5, M_PI / 2, 0, 10}}, {{0, 3, 0, 0, 0}}, {0, 0})};
}

TEST(CollisionAuditTest, ContinuousCollisionFindsATunnellingPassThatNoFrameShows) {
  const model::Model m = tihdp_testing::MakeModel(2, 1, 0, 0, 20);
  const CollisionReport r = Audit(m, Crossing());
  ASSERT_EQ(r.events.size(), 1u);
  const CollisionEvent& e = r.events[0];
  EXPECT_EQ(e.kind, EventKind::kTunnelling);
  EXPECT_EQ(e.severity, Severity::kCritical);
  EXPECT_EQ(e.a, "robot 0");
  EXPECT_EQ(e.b, "robot 1");
  EXPECT_EQ(e.t, 1);
  // First contact where sqrt(2) (0.5 - s) = 2 r (+ the 1 mm contact tolerance), s of the step.
  const double s = 0.5 - (2.0 * m.robot_radius_m + 1e-3) / std::sqrt(2.0);
  EXPECT_NEAR(e.time_s, s * m.control_dt_s, 1e-4);
  EXPECT_NEAR(e.relative_speed_mps, 10 * std::sqrt(2.0), 1e-6);
  EXPECT_GT(r.summary.ccd_queries, 0);
  // Per frame alone the pass is invisible.
  CollisionOptions no_ccd;
  no_ccd.ccd = false;
  EXPECT_TRUE(Audit(m, Crossing(), no_ccd).events.empty());
}

TEST(CollisionAuditTest, OnlyContactWithAnObjectThatIsNotTheTargetIsAnEvent) {
  const model::Model m = tihdp_testing::MakeModel(1, 2, 0, 0, 20);
  const double d = m.robot_radius_m + m.object_radius_m - 0.005;
  // Robot 0 pushes object 0 (its target) and touches object 1.
  const CollisionReport r =
      Audit(m, {Record(0, {{0, 0, 0, 0, 0}}, {{d, 0, 0, 0, 0}, {0, -d, 0, 0, 0}}, {0}),
                Record(1, {{0, 0, 0, 0, 0}}, {{d, 0, 0, 0, 0}, {0, -d, 0, 0, 0}}, {0})});
  ASSERT_EQ(r.events.size(), 1u);
  EXPECT_EQ(r.events[0].kind, EventKind::kRobotObject);
  EXPECT_EQ(r.events[0].a, "robot 0");
  EXPECT_EQ(r.events[0].b, "object 1");
  EXPECT_NEAR(r.events[0].depth_m, 0.005, 1e-6);
  // The target's contact is not in the robot-object clearance either.
  EXPECT_NEAR(r.series[0].min_clearance_m[static_cast<int>(PairClass::kRobotObject)][0], -0.005, 1e-6);
}

// Ending a push is not a collision: robot 0 pushes object 0, the team gives it object 1 at
// t = 2 while it still touches object 0 (at delivery, say), and it backs off at t = 4. A contact
// that begins with object 0 after they separated is an event again.
TEST(CollisionAuditTest, APushThatEndsIsNotACollisionUntilTheTwoSeparate) {
  const model::Model m = tihdp_testing::MakeModel(1, 2, 0, 0, 20);
  const double touch = m.robot_radius_m + m.object_radius_m;
  auto at = [&](int t, double x, int target) {
    return Record(t, {{-x, 0, 0, 0, 0}}, {{0, 0, 0, 0, 0}, {0, 3, 0, 0, 0}}, {target});
  };
  // Pushed (target 0), then re-allocated while touching, then apart.
  std::vector<analysis::trace::StepRecord> frames = {at(0, touch, 0), at(1, touch, 0),
                                                     at(2, touch, 1), at(3, touch, 1),
                                                     at(4, touch + 0.05, 1)};
  CollisionReport r = Audit(m, frames);
  EXPECT_TRUE(OfKind(r, EventKind::kRobotObject).empty()) << r.events.size();
  // Touching it again after they separated is a collision.
  frames.push_back(at(5, touch - 0.002, 1));
  r = Audit(m, frames);
  const auto events = OfKind(r, EventKind::kRobotObject);
  ASSERT_EQ(events.size(), 1u);
  EXPECT_EQ(events[0]->t, 5);
  EXPECT_EQ(events[0]->b, "object 0");
  // A contact that begins with a non-target object is one from its first frame.
  r = Audit(m, {at(0, touch + 0.05, 1), at(1, touch, 1), at(2, touch, 1)});
  ASSERT_EQ(OfKind(r, EventKind::kRobotObject).size(), 1u);
  EXPECT_EQ(OfKind(r, EventKind::kRobotObject)[0]->t, 1);
}

TEST(CollisionAuditTest, ObjectObjectContactIsAnEvent) {
  const model::Model m = tihdp_testing::MakeModel(1, 2, 0, 0, 20);
  const double d = 2.0 * m.object_radius_m - 0.002;
  const CollisionReport r =
      Audit(m, {Record(0, {{-2, 0, 0, 0, 0}}, {{1, 1, 0, 0.3, 0}, {1 + d, 1, 0, 0, 0}}, {0})});
  ASSERT_EQ(r.events.size(), 1u);
  EXPECT_EQ(r.events[0].kind, EventKind::kObjectObject);
  EXPECT_EQ(r.events[0].a, "object 0");
  EXPECT_EQ(r.events[0].b, "object 1");
  EXPECT_NEAR(r.events[0].depth_m, 0.002, 1e-6);
  EXPECT_NEAR(r.events[0].relative_speed_mps, 0.3, 1e-12);
}

TEST(CollisionAuditTest, WallContactPenetrationAndLeavingTheArena) {
  const model::Model m = tihdp_testing::MakeModel(1, 1, 0, 0, 20);
  const double h = m.arena_half_extent_m, rr = m.robot_radius_m;
  std::vector<analysis::trace::StepRecord> frames;
  const double xs[4] = {h - rr - 0.5, h - rr, h - rr + 0.06, h + 0.1};  // apart, touch, 6 cm, out
  for (int t = 0; t < 4; ++t) frames.push_back(Record(t, {{xs[t], 0, 0, 0.5, 0}}, {{-3, 0, 0, 0, 0}}, {0}));
  const CollisionReport r = Audit(m, frames);
  const auto wall = OfKind(r, EventKind::kWall);
  ASSERT_EQ(wall.size(), 1u);
  EXPECT_EQ(wall[0]->t, 1);
  EXPECT_EQ(wall[0]->end_t, 3);
  EXPECT_EQ(wall[0]->a, "robot 0");
  EXPECT_EQ(wall[0]->b, "wall +x");
  EXPECT_NEAR(wall[0]->relative_speed_mps, 0.5, 1e-12);
  EXPECT_NEAR(wall[0]->depth_m, 0.1 + rr, 1e-6);
  const auto pen = OfKind(r, EventKind::kPenetration);
  ASSERT_EQ(pen.size(), 1u);
  EXPECT_EQ(pen[0]->t, 2);
  EXPECT_NEAR(pen[0]->depth_m, 0.1 + rr, 1e-6);
  const auto out = OfKind(r, EventKind::kOutsideArena);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0]->t, 3);
  EXPECT_EQ(out[0]->b, "wall +x");
  EXPECT_NEAR(out[0]->depth_m, 0.1, 1e-9);
  EXPECT_EQ(out[0]->severity, Severity::kCritical);
  EXPECT_NEAR(r.series[0].min_clearance_m[static_cast<int>(PairClass::kRobotWall)][2], -0.06, 1e-6);
  EXPECT_EQ(r.cross_check.over_tolerance, 0) << (r.cross_check.findings.empty() ? "" : r.cross_check.findings[0]);
}

TEST(CollisionAuditTest, TheFootprintBoxIsStricterThanTheDiscAtItsCorners) {
  const model::Model m = tihdp_testing::MakeModel(2, 1, 0, 0, 20);
  const double half_l = 0.5 * m.spec.robots.footprint_length_m;
  // Robot 1, turned 45 degrees, pokes a corner 5 mm into robot 0's front face (the corner
  // reaches (L/2 + W/2) / sqrt(2) along -x); the discs are 2.3 cm apart.
  const double corner = 0.5 * (m.spec.robots.footprint_length_m + m.spec.robots.footprint_width_m) / std::sqrt(2.0);
  const double x = half_l + corner - 0.005;
  const std::vector<analysis::trace::StepRecord> frames = {
      Record(0, {{0, 0, 0, 0, 0}, {x, 0, M_PI / 4, 0, 0}}, {{0, 3, 0, 0, 0}}, {0, 0})};
  EXPECT_TRUE(OfKind(Audit(m, frames), EventKind::kRobotRobot).empty());
  CollisionOptions box;
  box.footprint = Footprint::kBox;
  const CollisionReport r = Audit(m, frames, box);
  const auto rr = OfKind(r, EventKind::kRobotRobot);
  ASSERT_EQ(rr.size(), 1u);
  EXPECT_NEAR(rr[0]->depth_m, 0.005, 1e-5);
  EXPECT_EQ(r.footprint, Footprint::kBox);
  // The cross-check runs on the simulator's discs whatever the footprint.
  EXPECT_GT(r.cross_check.pairs, 0);
  EXPECT_EQ(r.cross_check.over_tolerance, 0);
}

// Box-cylinder is GJK/EPA's weakest pair (FCL issues #319, #366): the footprint box against an
// object near touching, both sides of contact, turned so that no axis lines up.
TEST(CollisionAuditTest, BoxCylinderDistancesNearTouchingAreExact) {
  const model::Model m = tihdp_testing::MakeModel(1, 1, 0, 0, 20);
  const double half_l = 0.5 * m.spec.robots.footprint_length_m, ro = m.object_radius_m;
  CollisionOptions box;
  box.footprint = Footprint::kBox;
  for (const double gap : {1e-3, 1e-4, 1e-6, 0.0, -1e-6, -1e-4, -3e-3}) {
    const double th = 0.3, c = half_l + ro + gap;  // the object on the box's front axis
    const CollisionReport r = Audit(
        m, {Record(0, {{1, 1, th, 0, 0}}, {{1 + c * std::cos(th), 1 + c * std::sin(th), 0, 0, 0}}, {-1})}, box);
    EXPECT_NEAR(r.series[0].min_clearance_m[static_cast<int>(PairClass::kRobotObject)][0], gap, 1e-6) << gap;
    EXPECT_EQ(OfKind(r, EventKind::kRobotObject).size(), gap < box.contact_tolerance_m ? 1u : 0u) << gap;
    EXPECT_TRUE(r.fcl_errors.empty()) << gap;
  }
}

TEST(CollisionAuditTest, AFreshScriptedRunAgreesWithTheSimulatorsDistances) {
  model::ScenarioSpec spec = model::LoadScenario("eval_3L2M1H_4R");
  spec.task.episode_steps = 150;
  const model::Model m = model::Compile(spec);
  policy::TeamSpec team;
  team.name = "greedy";
  RunOptions o;
  o.episodes = 4;
  o.seed = 3;
  CollisionAuditor auditor({});
  const DriveResult driven = Drive(FreshRun{&m, team, o}, {&auditor});
  ASSERT_EQ(driven.end.error, "");
  const CollisionReport& r = auditor.Result();
  EXPECT_EQ(r.summary.episodes, 4);
  EXPECT_EQ(r.summary.frames, 4 * 151);
  ASSERT_EQ(r.series.size(), 4u);
  EXPECT_EQ(r.series[3].t.size(), 151u);
  EXPECT_GT(r.cross_check.pairs, 1000);
  EXPECT_EQ(r.cross_check.over_tolerance, 0) << (r.cross_check.findings.empty() ? "" : r.cross_check.findings[0]);
  EXPECT_LT(r.cross_check.max_abs_diff_m, 1e-6);
  for (const std::string& f : r.cross_check.findings) ADD_FAILURE() << f;
  EXPECT_TRUE(r.fcl_errors.empty());
  EXPECT_EQ(r.source, FreshSource(m, team, o.seed));
  EXPECT_EQ(r.team, "greedy");
  // The simulator keeps overlaps below its 1 cm bound: no penetration, nobody leaves.
  EXPECT_EQ(r.summary.events[static_cast<int>(EventKind::kPenetration)], 0);
  EXPECT_EQ(r.summary.events[static_cast<int>(EventKind::kOutsideArena)], 0);
  // The profile is the minimum of the series over episodes, frame by frame.
  ASSERT_EQ(r.profile.t.size(), 151u);
  for (int c = 0; c < kNumPairClasses; ++c) {
    for (std::size_t k = 0; k < r.profile.t.size(); k += 10) {
      double lowest = std::numeric_limits<double>::infinity();
      for (const ClearanceSeries& s : r.series) lowest = std::min(lowest, s.min_clearance_m[c][k]);
      EXPECT_EQ(r.profile.min_clearance_m[c][k], lowest) << c << " " << k;
    }
  }
}

// Memory stays flat in the episodes: the series of the first max_series_episodes episodes are
// kept, the profile and the summary still cover all of them, and the report says so.
TEST(CollisionAuditTest, SeriesBeyondTheCapAreCoveredByTheProfileAndSaidSo) {
  model::ScenarioSpec spec = model::LoadScenario("eval_2L1M1H_3R");
  spec.task.episode_steps = 30;
  const model::Model m = model::Compile(spec);
  policy::TeamSpec team;
  team.name = "greedy";
  RunOptions o;
  o.episodes = 5;
  CollisionOptions capped;
  capped.max_series_episodes = 2;
  CollisionAuditor all({}), few(capped);
  Drive(FreshRun{&m, team, o}, {&all, &few});
  EXPECT_EQ(all.Result().series.size(), 5u);
  ASSERT_EQ(few.Result().series.size(), 2u);
  EXPECT_EQ(few.Result().summary.episodes, 5);
  EXPECT_EQ(few.Result().profile.min_clearance_m, all.Result().profile.min_clearance_m);
  EXPECT_EQ(few.Result().summary.min_clearance_m, all.Result().summary.min_clearance_m);
  bool said = false;
  for (const std::string& w : few.Result().warnings) said = said || w.find("first 2 of 5") != std::string::npos;
  EXPECT_TRUE(said);
}

TEST(CollisionAuditTest, MalformedRecordsNameTheEpisodeAndStep) {
  const model::Model m = tihdp_testing::MakeModel(2, 1, 0, 0, 20);
  CollisionAuditor a({});
  EXPECT_THROW(a.BeginEpisode(Info(1, 3, 1), 0), std::logic_error);  // outside a trace
  Begin(a, m);
  a.BeginEpisode(Info(1, 3, 1), 0);
  EXPECT_THAT([&] { a.Step(1, 3, Record(0, {{0, 0, 0, 0, 0}}, {{0, 3, 0, 0, 0}}, {}), 0); },
              ThrowsMessage<std::invalid_argument>(
                  HasSubstr("episode 3 (env 1), step 0: 1 robots and 1 objects, the scenario has 2 and 1")));
  EXPECT_THAT([&] { a.Step(1, 3, Record(0, {{0, 0, 0, 0, 0}, {1, 0, 0, 0, 0}}, {{0, 3, 0, 0, 0}}, {0}), 0); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("internals for 1 robots, the scenario has 2")));
  EXPECT_THAT([&] { a.Step(1, 3, Record(0, {{NAN, 0, 0, 0, 0}, {1, 0, 0, 0, 0}}, {{0, 3, 0, 0, 0}}, {0, 0}), 0); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("step 0: robot 0 has a non-finite pose")));
  EXPECT_THAT([&] { a.Step(1, 3, Record(0, {{0, 0, 0, 0, 0}, {1, 0, 0, 0, 0}}, {{0, 3, 0, 0, 0}}, {0, 4}), 0); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("robot 1 has target 4, not in [-1, 1)")));
  a.Step(1, 3, Record(2, {{0, 0, 0, 0, 0}, {1, 0, 0, 0, 0}}, {{0, 3, 0, 0, 0}}, {0, 0}), 0);
  EXPECT_THAT([&] { a.Step(1, 3, Record(2, {{0, 0, 0, 0, 0}, {1, 0, 0, 0, 0}}, {{0, 3, 0, 0, 0}}, {0, 0}), 0); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("step 2: t = 2 does not increase")));
  EXPECT_THAT([&] { a.Step(0, 7, Record(0, {}, {}, {}), 0); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("episode 7 (env 0), step 0: step of an episode never begun")));
  EXPECT_THAT([&] { a.EndEpisode(0, 7, 1, 0); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("episode 7 (env 0): ended but never begun")));
  EXPECT_THAT([&] { a.BeginEpisode(Info(1, 3, 1), 0); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("episode 3 (env 1): begun twice")));
  a.EndTrace({});
  const CollisionReport& r = a.Result();
  ASSERT_EQ(r.warnings.size(), 1u);
  EXPECT_THAT(r.warnings[0], HasSubstr("episode 3 (env 1) incomplete"));
}

TEST(CollisionAuditTest, BadOptionsNameTheField) {
  const model::Model m = tihdp_testing::MakeModel(2, 1, 0, 0, 20);
  CollisionOptions o;
  o.near_miss_m = 0.5;
  EXPECT_THAT([&] { CollisionAuditor{o}; },
              ThrowsMessage<std::invalid_argument>(HasSubstr("broadphase_margin_m = 0.300000: must be finite and >= near_miss_m")));
  o = {};
  o.penetration_tolerance_m = -1;
  EXPECT_THAT([&] { CollisionAuditor{o}; },
              ThrowsMessage<std::invalid_argument>(HasSubstr("penetration_tolerance_m = -1.000000: must be >= 0")));
}

TEST(CollisionAuditTest, EventsBeyondMaxEventsAreCountedNotKept) {
  const model::Model m = tihdp_testing::MakeModel(2, 1, 0, 0, 20);
  const double r2 = 2.0 * m.robot_radius_m;
  CollisionOptions o;
  o.max_events = 1;
  const CollisionReport r = Audit(m, Approach({1, r2 - 0.001, 1, r2 - 0.001, 1}), o);
  EXPECT_EQ(r.events.size(), 1u);
  EXPECT_EQ(r.summary.events[static_cast<int>(EventKind::kRobotRobot)], 2);
  ASSERT_EQ(r.warnings.size(), 1u);
  EXPECT_THAT(r.warnings[0], HasSubstr("1 events beyond max_events = 1"));
}

}  // namespace
}  // namespace analysis::collisions
