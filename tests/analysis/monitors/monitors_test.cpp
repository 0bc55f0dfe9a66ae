// Runtime monitors on crafted rollouts: each planted violation is found by the right monitor
// at the right step, environment, episode, robot and object, and the clean base rollout is
// clean. Fresh and file-based rollouts of the real simulator: monitors_live_test.cpp.

#include "analysis/monitors/monitors.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <functional>
#include <numbers>

#include <cmath>
#include <limits>

#include "model/builtin_scenarios.h"
#include "policy/priority_layer.h"
#include "analysis/trace/capture.h"

namespace analysis {
namespace {

using ::testing::HasSubstr;

constexpr int kEnv = 2, kEpisode = 5;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// The train scenario (3 robots, 4 objects; robot radius 0.16 m, object radius 0.15 m, arena
// walls at +-4 m, goal radius 0.1 m, max speed 0.26 m/s).
class MonitorsTest : public ::testing::Test {
 protected:
  MonitorsTest() : model_(model::Compile(model::LoadScenario("train"))) {
    policy::TeamSpec crafted;
    crafted.name = "crafted";
    header_ = analysis::trace::MakeRolloutHeader(model_, crafted, 1);
    info_.env = kEnv;
    info_.episode = kEpisode;
    for (int l = 0; l < 4; ++l) {
      info_.classes.push_back("light");
      info_.masses_kg.push_back(1.0);
      info_.goal_x.push_back(3.0);
      info_.goal_y.push_back(-1.5 + l);
    }
  }

  // A state at rest, far from every contact and goal, with uniform priorities and targets
  // consistent with the delivered flags.
  analysis::trace::StepRecord Clean(int t) const {
    analysis::trace::StepRecord s;
    s.t = t;
    s.robots.resize(3);
    for (int i = 0; i < 3; ++i) {
      s.robots[i].x = -2.0;
      s.robots[i].y = -1.0 + i;
    }
    s.objects.resize(4);
    for (int l = 0; l < 4; ++l) {
      s.objects[l].x = 1.0;
      s.objects[l].y = -1.5 + l;
    }
    s.internals.resize(3);
    ConsistentPriorities(s);
    return s;
  }

  // phi uniform over the undelivered objects (0 elsewhere), target = their lowest index.
  static void ConsistentPriorities(analysis::trace::StepRecord& s) {
    std::vector<unsigned char> delivered;
    for (const auto& o : s.objects) delivered.push_back(o.delivered);
    const policy::PriorityOutput init = policy::InitialPriorities(3, delivered);
    for (int i = 0; i < 3; ++i) {
      s.internals[i].priority.assign(init.phi.begin() + 4 * i, init.phi.begin() + 4 * i + 4);
      s.internals[i].target = init.target[i];
      s.internals[i].alpha = s.internals[i].beta = 0;
      s.internals[i].c = {1, -1, -1};
    }
  }

  // P5 on a trajectory: robot 0 drives along +x at 0.2 m/s (0.02 m per 0.1 s step); robot 1
  // turns in place at 0.5 rad/s through heading +-pi (theta wraps from ~3.1 to ~-3.1);
  // everything else at rest. `edit` doctors record 2; `gap` spaces the records' t.
  RolloutCheck MovingRobot(const std::function<void(analysis::trace::StepRecord&)>& edit, int gap = 1) {
    std::vector<analysis::trace::StepRecord> steps;
    for (int k = 0; k < 4; ++k) {
      analysis::trace::StepRecord s = Clean(k * gap);
      s.robots[0].x = -2.0 + 0.02 * k * gap;
      s.robots[0].vx = s.robots[0].cmd_v = k > 0 ? 0.2 : 0.0;
      s.robots[1].theta = std::remainder(3.1 + 0.05 * k * gap, 2 * std::numbers::pi);
      s.robots[1].omega = s.robots[1].cmd_omega = k > 0 ? 0.5 : 0.0;
      if (k == 2) edit(s);
      steps.push_back(s);
    }
    return CheckSteps(steps);
  }

  // Puts object l on its goal and marks it delivered.
  void Deliver(analysis::trace::StepRecord& s, int l) const {
    s.objects[l].x = info_.goal_x[l];
    s.objects[l].y = info_.goal_y[l];
    s.objects[l].delivered = true;
  }

  // Runs steps t = 0, 1 (clean) and then `planted` as step 2. A planted record moves bodies
  // from the clean poses at once (onto a goal, into a wall), which is a teleport to P5: P5 is
  // left out here and has its own tests on consistent trajectories (CheckSteps).
  RolloutCheck Check(const analysis::trace::StepRecord& planted, const MonitorConfig& config = {}) {
    std::vector<analysis::trace::StepRecord> steps = {Clean(0), Clean(1), planted};
    steps[2].t = 2;
    return CheckSteps(steps, config, /*kinematics=*/false);
  }

  RolloutCheck CheckSteps(const std::vector<analysis::trace::StepRecord>& steps,
                          const MonitorConfig& config = {}, bool kinematics = true) {
    std::vector<std::unique_ptr<Monitor>> monitors = MakeAllMonitors(config);
    if (!kinematics) {
      std::erase_if(monitors, [](const auto& m) { return m->id() == "P5"; });
    }
    MonitorSuite suite(std::move(monitors), config);
    suite.BeginTrace(header_, model_, "crafted.jsonl");
    suite.BeginEpisode(info_, 9);
    for (std::size_t k = 0; k < steps.size(); ++k) {
      suite.Step(kEnv, kEpisode, steps[k], static_cast<std::int64_t>(10 + k));
    }
    suite.EndEpisode(kEnv, kEpisode, static_cast<int>(steps.size()), 0);
    suite.EndTrace({});
    return suite.Result();
  }

  static const MonitorResult& Result(const RolloutCheck& c, const std::string& id) {
    for (const MonitorResult& m : c.monitors) {
      if (m.id == id) return m;
    }
    ADD_FAILURE() << "no monitor " << id;
    static const MonitorResult kNone;
    return kNone;
  }

  // Exactly one violation of `id`, at step 2 of the episode, with these robot and object.
  static const Violation& ExpectOne(const RolloutCheck& c, const std::string& id, int robot,
                                    int object) {
    const MonitorResult& m = Result(c, id);
    EXPECT_EQ(m.violations, 1) << id;
    static const Violation kNone;
    if (m.first.empty()) return kNone;
    const Violation& v = m.first.front();
    EXPECT_EQ(v.monitor, id);
    EXPECT_EQ(v.t, 2);
    EXPECT_EQ(v.env, kEnv);
    EXPECT_EQ(v.episode, kEpisode);
    EXPECT_EQ(v.robot, robot) << Describe(v);
    EXPECT_EQ(v.object, object) << Describe(v);
    EXPECT_EQ(v.line, 12);
    EXPECT_EQ(v.source, "crafted.jsonl");
    return v;
  }

  // No monitor other than those in `allowed` reports anything.
  static void ExpectOnly(const RolloutCheck& c, const std::vector<std::string>& allowed) {
    for (const MonitorResult& m : c.monitors) {
      if (std::find(allowed.begin(), allowed.end(), m.id) != allowed.end()) continue;
      EXPECT_EQ(m.violations, 0) << m.id << ": "
                                 << (m.first.empty() ? "" : Describe(m.first.front()));
    }
  }

  model::Model model_;
  analysis::trace::RolloutHeader header_;
  analysis::trace::EpisodeInfo info_;
};

TEST_F(MonitorsTest, CleanCraftedRolloutHasNoViolationAndEveryMonitorApplies) {
  analysis::trace::StepRecord s = Clean(2);
  Deliver(s, 3);
  ConsistentPriorities(s);
  const RolloutCheck c = Check(s);
  ExpectOnly(c, {});
  EXPECT_EQ(c.steps, 3);
  EXPECT_EQ(c.episodes, 1);
  EXPECT_TRUE(c.Passed());
  ASSERT_EQ(c.monitors.size(), 12u);
  for (const MonitorResult& m : c.monitors) {
    if (m.id == "S1") {  // the crafted team runs without the shield: said, not passed silently
      EXPECT_EQ(m.applicability, Applicability::kNotApplicable);
      EXPECT_THAT(m.note, HasSubstr("without the shield"));
      continue;
    }
    EXPECT_EQ(m.applicability, Applicability::kApplicable) << m.id << ": " << m.note;
    EXPECT_EQ(m.steps_checked, 3) << m.id;
  }
}

TEST_F(MonitorsTest, I1FindsANegativePriority) {
  analysis::trace::StepRecord s = Clean(2);
  s.internals[1].priority = {-0.1, 0.5, 0.3, 0.3};
  s.internals[1].target = 1;
  const RolloutCheck c = Check(s);
  const Violation& v = ExpectOne(c, "I1", 1, 0);
  EXPECT_THAT(v.message, HasSubstr("phi[0] = -0.1 < 0"));
  ExpectOnly(c, {"I1"});
}

TEST_F(MonitorsTest, I1FindsASumOfPointNine) {
  analysis::trace::StepRecord s = Clean(2);
  s.internals[0].priority = {0.3, 0.2, 0.2, 0.2};
  const RolloutCheck c = Check(s);
  const Violation& v = ExpectOne(c, "I1", 0, -1);
  EXPECT_THAT(v.message, HasSubstr("sum phi = 0.9"));
  ExpectOnly(c, {"I1"});
}

TEST_F(MonitorsTest, I1ToleranceIsOneNanoAbsolute) {
  analysis::trace::StepRecord s = Clean(2);
  s.internals[0].priority = {0.25 + 5e-10, 0.25, 0.25, 0.25};  // within 1e-9
  s.internals[1].priority = {0.25 + 2e-9, 0.25, 0.25, 0.25};   // beyond
  const RolloutCheck c = Check(s);
  ExpectOne(c, "I1", 1, -1);
  ExpectOnly(c, {"I1"});
}

TEST_F(MonitorsTest, I1WantsZeroPrioritiesAndNoTargetOnceEverythingIsDelivered) {
  analysis::trace::StepRecord s = Clean(2);
  for (int l = 0; l < 4; ++l) Deliver(s, l);
  ConsistentPriorities(s);
  EXPECT_TRUE(Check(s).Passed());
  s.internals[2].target = 1;
  const RolloutCheck c = Check(s);
  const Violation& v = ExpectOne(c, "I1", 2, -1);
  EXPECT_THAT(v.message, HasSubstr("every object is delivered but target = 1 (must be -1)"));
  ExpectOnly(c, {"I1"});  // I3 judges targets only while an object is undelivered
}

TEST_F(MonitorsTest, I2FindsADeliveredObjectWithPriority) {
  analysis::trace::StepRecord s = Clean(2);
  Deliver(s, 3);
  ConsistentPriorities(s);
  s.internals[0].priority = {0.3, 0.3, 0.2, 0.2};
  const RolloutCheck c = Check(s);
  const Violation& v = ExpectOne(c, "I2", 0, 3);
  EXPECT_THAT(v.message, HasSubstr("object 3 is delivered but phi[3] = 0.2"));
  ExpectOnly(c, {"I2"});
}

TEST_F(MonitorsTest, I3FindsATargetThatIsDelivered) {
  analysis::trace::StepRecord s = Clean(2);
  Deliver(s, 0);
  ConsistentPriorities(s);
  s.internals[2].priority = {0.0, 0.5, 0.25, 0.25};
  s.internals[2].target = 0;
  const RolloutCheck c = Check(s);
  const Violation& v = ExpectOne(c, "I3", 2, 0);
  EXPECT_THAT(v.message, HasSubstr("target 0 is already delivered"));
  EXPECT_THAT(v.message, HasSubstr("argmax over undelivered objects is 1"));
  ExpectOnly(c, {"I3"});
}

TEST_F(MonitorsTest, I3FindsATargetThatIsNotTheArgmaxAndBreaksTiesLow) {
  analysis::trace::StepRecord s = Clean(2);
  s.internals[0].priority = {0.1, 0.6, 0.2, 0.1};
  s.internals[0].target = 2;
  RolloutCheck c = Check(s);
  Violation v = ExpectOne(c, "I3", 0, 2);
  EXPECT_THAT(v.message, HasSubstr("target 2 (phi[2] = 0.2) is not the argmax: phi[1] = 0.6"));
  ExpectOnly(c, {"I3"});

  s = Clean(2);
  s.internals[1].priority = {0.1, 0.4, 0.4, 0.1};
  s.internals[1].target = 2;
  c = Check(s);
  v = ExpectOne(c, "I3", 1, 2);
  EXPECT_THAT(v.message, HasSubstr("ties with object 1"));
}

TEST_F(MonitorsTest, I3AgreesWithPolicyArgmaxTargetIncludingTiesAndNaN) {
  const std::vector<std::vector<double>> rows = {{0.25, 0.25, 0.25, 0.25},
                                                 {0.1, 0.3, 0.3, 0.3},
                                                 {kNaN, 0.5, 0.5, 0.0},
                                                 {0.0, 0.0, 0.7, 0.3},
                                                 {0.4, 0.1, 0.4, 0.1}};
  for (int delivered_mask = 0; delivered_mask < 15; ++delivered_mask) {
    for (const auto& row : rows) {
      analysis::trace::StepRecord s = Clean(2);
      std::vector<unsigned char> delivered(4);
      for (int l = 0; l < 4; ++l) {
        if (delivered_mask >> l & 1) Deliver(s, l);
        delivered[l] = s.objects[l].delivered;
      }
      ConsistentPriorities(s);
      s.internals[0].priority = row;
      s.internals[0].target = policy::ArgmaxTarget(row, delivered);
      const RolloutCheck c = Check(s, {});
      const MonitorResult& i3 = Result(c, "I3");
      // Rows whose only finite mass sits on delivered objects have no argmax: I3 must say so
      // (and policy::ArgmaxTarget gives -1); otherwise the two rules agree.
      bool any_finite = false;
      for (int l = 0; l < 4; ++l)
        any_finite = any_finite || (!delivered[l] && std::isfinite(row[l]));
      EXPECT_EQ(i3.violations, any_finite ? 0 : 1)
          << "mask " << delivered_mask << " row0 " << row[0]
          << (i3.first.empty() ? "" : ": " + Describe(i3.first.front()));
    }
  }
}

TEST_F(MonitorsTest, I4FindsANaNInAFrameAndInAPriority) {
  analysis::trace::StepRecord s = Clean(2);
  s.robots[0].vx = kNaN;
  s.internals[1].priority[2] = kNaN;
  s.objects[3].reward = std::numeric_limits<double>::infinity();
  const RolloutCheck c = Check(s);
  const MonitorResult& i4 = Result(c, "I4");
  ASSERT_EQ(i4.violations, 3);
  EXPECT_EQ(i4.first[0].robot, 0);
  EXPECT_THAT(i4.first[0].message, HasSubstr("vx = nan"));
  EXPECT_EQ(i4.first[1].robot, 1);
  EXPECT_THAT(i4.first[1].message, HasSubstr("phi[2] = nan"));
  EXPECT_EQ(i4.first[2].object, 3);
  EXPECT_THAT(i4.first[2].message, HasSubstr("reward = inf"));
  for (const Violation& v : i4.first) EXPECT_EQ(v.t, 2);
  // P1 sees the velocity; the monitors that need the value report it too instead of passing.
  ExpectOne(c, "P1", 0, -1);
  EXPECT_EQ(Result(c, "P2").violations, 1);
  EXPECT_EQ(Result(c, "P3").violations, 1);
  EXPECT_EQ(Result(c, "T2").violations, 1);
  EXPECT_GE(Result(c, "I1").violations, 1);
}

TEST_F(MonitorsTest, I4ChecksTheEpisodeFacts) {
  info_.goal_y[1] = kNaN;
  const RolloutCheck c = Check(Clean(2));
  const MonitorResult& i4 = Result(c, "I4");
  ASSERT_GE(i4.violations, 1);
  EXPECT_EQ(i4.first[0].t, -1);
  EXPECT_EQ(i4.first[0].object, 1);
  EXPECT_THAT(Describe(i4.first[0]), HasSubstr("episode info env=2 episode=5 object=1"));
  EXPECT_THAT(i4.first[0].message, HasSubstr("goal_y = nan"));
}

TEST_F(MonitorsTest, I5FindsSignalsOutsideTheirSets) {
  analysis::trace::StepRecord s = Clean(2);
  s.internals[1].alpha = 2;
  s.internals[2].c = {1, 0, -1};
  s.robots[0].cmd_discrete = 9;
  const RolloutCheck c = Check(s);
  const MonitorResult& i5 = Result(c, "I5");
  ASSERT_EQ(i5.violations, 3);
  EXPECT_THAT(i5.first[0].message, HasSubstr("discrete action 9"));
  EXPECT_THAT(i5.first[1].message, HasSubstr("alpha = 2"));
  EXPECT_THAT(i5.first[2].message, HasSubstr("c[1] = 0"));
}

TEST_F(MonitorsTest, P2FindsASpeedAboveTheLimitAndABadCommand) {
  analysis::trace::StepRecord s = Clean(2);
  s.robots[2].vx = 0.4;  // theta = 0: forward, no slip
  const RolloutCheck c = Check(s);
  const Violation& v = ExpectOne(c, "P2", 2, -1);
  EXPECT_THAT(v.message, HasSubstr("speed 0.4 m/s exceeds max_speed 0.26 m/s"));
  ExpectOnly(c, {"P2"});

  analysis::trace::StepRecord cmd = Clean(2);
  cmd.robots[1].cmd_v = 0.2;
  cmd.robots[1].cmd_omega = 1.0;  // wheel 0.2 + 0.1435 > 0.26
  const RolloutCheck c2 = Check(cmd);
  EXPECT_THAT(ExpectOne(c2, "P2", 1, -1).message, HasSubstr("commanded wheel speed"));
}

TEST_F(MonitorsTest, P2ExemptsRobotsInContactButP3DoesNot) {
  // Robot 0 is in object 1's neighbourhood at t = 1 and 2: shoved faster than its motors may
  // drive it (P2 exempts it), but the solver keeps no-slip in contact too, so sliding sideways
  // is still a P3 violation.
  std::vector<analysis::trace::StepRecord> steps = {Clean(0), Clean(1), Clean(2)};
  for (int t = 1; t < 3; ++t) {
    steps[t].robots[0].x = 1.0 - 0.31;
    steps[t].robots[0].y = -0.5;
  }
  steps[2].robots[0].vx = 0.35;
  steps[2].robots[0].vy = 0.05;
  // Robot 0 appears next to the object at t = 1 (a teleport to P5, which is not the point).
  const RolloutCheck c = CheckSteps(steps, {}, /*kinematics=*/false);
  ExpectOnly(c, {"P3"});
  EXPECT_THAT(Result(c, "P2").note, HasSubstr("fastest exempt robot 0.353553 m/s"));
  EXPECT_THAT(Result(c, "P3").note, HasSubstr("largest lateral speed 0.05 m/s"));
}

TEST_F(MonitorsTest, P3FindsARobotSlidingSideways) {
  analysis::trace::StepRecord s = Clean(2);
  s.robots[1].theta = M_PI / 2;  // facing +y ...
  s.robots[1].vx = 0.1;          // ... moving +x: all of it lateral
  const RolloutCheck c = Check(s);
  const Violation& v = ExpectOne(c, "P3", 1, -1);
  EXPECT_THAT(v.message, HasSubstr("lateral velocity -0.1 m/s"));
  ExpectOnly(c, {"P3"});
}

TEST_F(MonitorsTest, P4FindsTwoRobotsOverlappingByFiveCentimetres) {
  analysis::trace::StepRecord s = Clean(2);
  s.robots[1].x = -2.0;
  s.robots[1].y = -1.0 + 0.32 - 0.05;
  const RolloutCheck c = Check(s);
  const Violation& v = ExpectOne(c, "P4", 0, -1);
  EXPECT_THAT(v.message, HasSubstr("robot 0 and robot 1 overlap by 0.05"));
  EXPECT_NEAR(v.values[0].second, 0.27, 1e-12);  // distance
  EXPECT_EQ(v.values[1], (std::pair<std::string, double>("other_robot", 1)));
  ExpectOnly(c, {"P4"});
}

TEST_F(MonitorsTest, P4FindsARobotThroughAWallAndOverlappingObjects) {
  analysis::trace::StepRecord s = Clean(2);
  s.robots[2].x = 4.0 - 0.16 + 0.05;
  RolloutCheck c = Check(s);
  EXPECT_THAT(ExpectOne(c, "P4", 2, -1).message, HasSubstr("0.05 m through the +x wall"));
  ExpectOnly(c, {"P4"});

  s = Clean(2);
  s.objects[2].y = s.objects[1].y + 0.2;  // 0.1 m overlap between objects 1 and 2
  c = Check(s);
  EXPECT_THAT(ExpectOne(c, "P4", -1, 1).message, HasSubstr("object 1 and object 2 overlap by 0.1"));

  s = Clean(2);
  s.robots[0].x = 1.0 - 0.305;  // 5 mm into object 0: within the 1 cm tolerance
  s.robots[0].y = -1.5;
  c = Check(s);
  EXPECT_EQ(Result(c, "P4").violations, 0);
  EXPECT_THAT(Result(c, "P4").note, HasSubstr("deepest overlap 0.005"));
}

TEST_F(MonitorsTest, P5AcceptsMotionConsistentWithTheRecordedVelocities) {
  const RolloutCheck c = MovingRobot([](analysis::trace::StepRecord&) {});
  EXPECT_EQ(Result(c, "P5").violations, 0);
  EXPECT_EQ(Result(c, "P5").applicability, Applicability::kApplicable);
  EXPECT_EQ(Result(c, "P5").steps_checked, 3);  // the first record has nothing before it
  EXPECT_EQ(c.TotalViolations(), 0) << Describe(Result(c, "P5").first.empty()
                                                    ? Violation{}
                                                    : Result(c, "P5").first.front());
}

TEST_F(MonitorsTest, P5FindsARobotThatMovedThreeMetresInOneStep) {
  const RolloutCheck c = MovingRobot([](analysis::trace::StepRecord& s) { s.robots[0].y += 3.0; });
  // P2 reads the recorded velocity (0.2 m/s) and passes; only P5 sees the jump.
  EXPECT_EQ(Result(c, "P2").violations, 0);
  EXPECT_EQ(Result(c, "P4").violations, 0);
  // Record 2 jumps there and record 3 jumps back: two violations, the first at t = 2.
  const MonitorResult& m = Result(c, "P5");
  ASSERT_EQ(m.violations, 2);
  EXPECT_EQ(m.first[0].t, 2);
  EXPECT_EQ(m.first[0].robot, 0);
  EXPECT_THAT(m.first[0].message, HasSubstr("robot 0 moved 3 m in 0.1 s"));
  EXPECT_THAT(m.first[0].message, HasSubstr("bound 0.104 m"));  // 2 h (2 v_max) + 1e-5
}

TEST_F(MonitorsTest, P5BoundIsTwiceTheStepTimesTheSpeedBound) {
  // Just inside and just outside 2 h V with V = 2 * 0.26 m/s: 0.104 m (+1e-5).
  auto shifted = [&](double dy) {
    return Result(MovingRobot([dy](analysis::trace::StepRecord& s) {
                    for (int t = 0; t < 1; ++t) s.robots[1].y += dy;
                  }),
                  "P5")
        .violations;
  };
  EXPECT_EQ(shifted(0.1039), 0);
  EXPECT_GT(shifted(0.1042), 0);
  // After a gap of 3 steps in t the bound is three times as large.
  const RolloutCheck gap = MovingRobot([](analysis::trace::StepRecord& s) { s.robots[1].y += 0.2; }, 3);
  EXPECT_EQ(Result(gap, "P5").violations, 0);
}

TEST_F(MonitorsTest, P5FindsAHeadingJumpAndANaN) {
  RolloutCheck c = MovingRobot([](analysis::trace::StepRecord& s) { s.robots[0].theta += 1.0; });
  ASSERT_GE(Result(c, "P5").violations, 1);
  EXPECT_THAT(Result(c, "P5").first[0].message, HasSubstr("robot 0 turned 1 rad in 0.1 s"));
  c = MovingRobot([](analysis::trace::StepRecord& s) { s.objects[2].x = kNaN; });
  EXPECT_GE(Result(c, "P5").violations, 1);
  EXPECT_EQ(Result(c, "P5").first[0].object, 2);
}

TEST_F(MonitorsTest, T1FindsDeliveryFlagsThatContradictGeometry) {
  analysis::trace::StepRecord s = Clean(2);
  s.objects[2].delivered = true;  // 2 m from its goal
  ConsistentPriorities(s);
  RolloutCheck c = Check(s);
  EXPECT_THAT(ExpectOne(c, "T1", -1, 2).message,
              HasSubstr("delivered = 1 but ||z - z*|| = 2 m > D"));
  ExpectOnly(c, {"T1"});

  s = Clean(2);
  s.objects[1].x = info_.goal_x[1] - 0.05;  // inside the goal, flag off
  s.objects[1].y = info_.goal_y[1];
  c = Check(s);
  EXPECT_THAT(ExpectOne(c, "T1", -1, 1).message, HasSubstr("delivered = 0 but ||z - z*|| = 0.05"));

  s = Clean(2);
  s.objects[0].x = info_.goal_x[0] - header_.goal_radius_m - 5e-7;  // 0.5 um outside the goal,
  s.objects[0].y = info_.goal_y[0];                                 // flagged delivered: within
  s.objects[0].delivered = true;                                    // the band, not judged
  ConsistentPriorities(s);
  c = Check(s);
  EXPECT_EQ(Result(c, "T1").violations, 0);
  EXPECT_THAT(Result(c, "T1").note, HasSubstr("1 object-step(s) within the band"));
}

TEST_F(MonitorsTest, T2FindsARewardThatContradictsEquationOne) {
  analysis::trace::StepRecord s = Clean(2);
  s.objects[1].vx = 0.1;  // straight at its goal (+x): r = 0.1
  s.objects[1].reward = 0.1;
  s.objects[2].vx = 0.1;
  s.objects[2].vy = 0.1;      // goal 2 m ahead along +x: r = 0.1
  s.objects[2].reward = 0.2;  // wrong
  const RolloutCheck c = Check(s);
  EXPECT_THAT(ExpectOne(c, "T2", -1, 2).message, HasSubstr("reward 0.2 but eq. (1) gives 0.1"));
  ExpectOnly(c, {"T2"});
}

TEST_F(MonitorsTest, PriorityMonitorsAreNotApplicableWithoutInternals) {
  std::vector<analysis::trace::StepRecord> steps = {Clean(0), Clean(1)};
  for (auto& s : steps) s.internals.clear();
  const RolloutCheck c = CheckSteps(steps);
  for (const char* id : {"I1", "I2", "I3"}) {
    EXPECT_EQ(Result(c, id).applicability, Applicability::kNotApplicable) << id;
    EXPECT_THAT(Result(c, id).note, HasSubstr("team 'crafted'"));
  }
  EXPECT_EQ(Result(c, "P4").applicability, Applicability::kApplicable);
  EXPECT_TRUE(c.Passed());
}

TEST_F(MonitorsTest, TargetsWithoutPrioritiesArePartiallyChecked) {
  std::vector<analysis::trace::StepRecord> steps = {Clean(0), Clean(1), Clean(2)};
  for (auto& s : steps) {
    for (auto& in : s.internals) in.priority.clear();
  }
  Deliver(steps[2], 1);
  steps[2].internals[0].target = 1;
  const RolloutCheck c = CheckSteps(steps);
  const MonitorResult& i3 = Result(c, "I3");
  EXPECT_EQ(i3.applicability, Applicability::kPartial);
  EXPECT_THAT(i3.note, HasSubstr("not the argmax"));
  ExpectOne(c, "I3", 0, 1);
  EXPECT_EQ(Result(c, "I1").applicability, Applicability::kNotApplicable);
}

TEST_F(MonitorsTest, StorageIsCappedButEveryViolationIsCounted) {
  MonitorConfig config;
  config.max_kept_violations = 5;
  std::vector<analysis::trace::StepRecord> steps;
  for (int t = 0; t < 400; ++t) {
    steps.push_back(Clean(t));
    steps.back().internals[0].priority = {0.3, 0.2, 0.2, 0.2};
  }
  const RolloutCheck c = CheckSteps(steps, config);
  EXPECT_EQ(Result(c, "I1").violations, 400);
  ASSERT_EQ(Result(c, "I1").first.size(), 5u);
  EXPECT_EQ(Result(c, "I1").first[4].t, 4);
}

TEST_F(MonitorsTest, SuiteRejectsMalformedHandMadeRecords) {
  MonitorSuite suite;
  EXPECT_THROW(suite.BeginEpisode(info_, 0), std::logic_error);
  EXPECT_THROW(suite.Result(), std::logic_error);
  suite.BeginTrace(header_, model_, "x");
  EXPECT_THROW(suite.Step(kEnv, kEpisode, Clean(0), 0), std::invalid_argument);
  suite.BeginEpisode(info_, 0);
  EXPECT_THROW(suite.BeginEpisode(info_, 0), std::invalid_argument);
  analysis::trace::StepRecord bad = Clean(0);
  bad.robots.pop_back();
  try {
    suite.Step(kEnv, kEpisode, bad, 0);
    ADD_FAILURE() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("robots has 2 entries, N = 3"));
  }
  suite.Step(kEnv, kEpisode, Clean(3), 0);
  EXPECT_THROW(suite.Step(kEnv, kEpisode, Clean(3), 0), std::invalid_argument);
  suite.EndTrace({});
  EXPECT_EQ(suite.Result().steps, 1);
}

// No evidence is not a pass: a trace with a header and no step records fails, and says why.
TEST_F(MonitorsTest, ATraceWithoutStepRecordsDoesNotPass) {
  MonitorSuite suite;
  suite.BeginTrace(header_, model_, "empty.jsonl");
  suite.EndTrace({});
  const RolloutCheck& c = suite.Result();
  EXPECT_EQ(c.TotalViolations(), 0);
  EXPECT_FALSE(c.Passed());
  EXPECT_THAT(c.FailureReason(), HasSubstr("no step records"));
  // With one clean step it passes.
  suite.BeginTrace(header_, model_, "one.jsonl");
  suite.BeginEpisode(info_, 2);
  suite.Step(kEnv, kEpisode, Clean(0), 3);
  suite.EndTrace({});
  EXPECT_TRUE(suite.Result().Passed()) << suite.Result().FailureReason();
}

TEST_F(MonitorsTest, SuiteCanMoveMidRollout) {
  MonitorSuite first;
  first.BeginTrace(header_, model_, "moved.jsonl");
  first.BeginEpisode(info_, 0);
  first.Step(kEnv, kEpisode, Clean(0), 0);
  MonitorSuite second = std::move(first);
  analysis::trace::StepRecord s = Clean(1);
  s.robots[2].x = 4.0;  // 0.16 m through the wall
  second.Step(kEnv, kEpisode, s, 0);
  second.EndTrace({});
  const RolloutCheck c = second.Result();
  EXPECT_EQ(c.steps, 2);
  EXPECT_EQ(Result(c, "P4").violations, 1);
  EXPECT_EQ(Result(c, "P2").applicability, Applicability::kApplicable);
}

TEST(MonitorSelectionTest, IdsNamesAndTagsSelectAndUnknownNamesAreListed) {
  auto ids = [](const std::vector<std::unique_ptr<Monitor>>& v) {
    std::vector<std::string> out;
    for (const auto& m : v) out.emplace_back(m->id());
    return out;
  };
  EXPECT_EQ(ids(SelectMonitors({})).size(), 13u);
  EXPECT_EQ(ids(SelectMonitors({"safety"})), (std::vector<std::string>{"S1"}));
  EXPECT_EQ(ids(SelectMonitors({"i1", "physics"})),
            (std::vector<std::string>{"I1", "P1", "P2", "P3", "P4", "P5"}));
  EXPECT_EQ(ids(SelectMonitors({"target", "task"})), (std::vector<std::string>{"I3", "T1", "T2"}));
  EXPECT_EQ(ids(SelectMonitors({"priority"})),
            (std::vector<std::string>{"I1", "I2", "I3", "I4", "I5"}));
  try {
    SelectMonitors({"I9"});
    ADD_FAILURE() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("unknown monitor or tag 'I9'"));
    EXPECT_THAT(e.what(), HasSubstr("I1 (simplex)"));
    EXPECT_THAT(e.what(), HasSubstr("tags: priority, physics, task, safety"));
  }
  for (const auto& m : MakeAllMonitors()) {
    EXPECT_FALSE(m->description().empty());
    EXPECT_FALSE(m->tolerance().empty());
  }
}

}  // namespace
}  // namespace analysis
