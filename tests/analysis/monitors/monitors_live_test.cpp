// Runtime monitors on the real simulator: fresh rollouts checked live, the same rollouts read
// from a stream, truncated and corrupt streams. No false positive is allowed here: whatever a
// team does, the physics and task invariants must hold.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <functional>
#include <sstream>

#include "analysis/monitors/monitors.h"
#include "analysis/run/drive.h"
#include "analysis/trace/capture.h"
#include "analysis/trace/feed.h"
#include "analysis/trace/observers.h"
#include "model/builtin_scenarios.h"

namespace analysis {
namespace {

using ::testing::HasSubstr;

model::Model Scenario(const std::string& name, int steps) {
  model::ScenarioSpec spec = model::LoadScenario(name);
  spec.task.episode_steps = steps;
  return model::Compile(spec);
}

const MonitorResult& Result(const RolloutCheck& c, const std::string& id) {
  for (const MonitorResult& m : c.monitors) {
    if (m.id == id) return m;
  }
  ADD_FAILURE() << "no monitor " << id;
  static const MonitorResult kNone;
  return kNone;
}

bool IsPhysicsOrTask(const MonitorResult& m) { return m.id[0] == 'P' || m.id[0] == 'T'; }

void ExpectNoViolations(const RolloutCheck& c, bool physics_and_task_only) {
  EXPECT_TRUE(c.error.empty()) << c.error;
  for (const MonitorResult& m : c.monitors) {
    if (physics_and_task_only && !IsPhysicsOrTask(m) && m.id != "I4" && m.id != "I5") continue;
    EXPECT_EQ(m.violations, 0) << c.source << " " << m.id << ": "
                               << (m.first.empty() ? "" : Describe(m.first.front()));
  }
}

policy::TeamSpec Spec(const std::string& name,
                      policy::PriorityVariant variant = policy::PriorityVariant::kProjected) {
  policy::TeamSpec spec;
  spec.name = name;
  spec.priority.variant = variant;
  return spec;
}

bool HasTeam(const std::string& name) {
  const auto names = policy::TeamNames();
  return std::find(names.begin(), names.end(), name) != names.end();
}

// A recorded rollout of `team` as a JSON Lines string.
std::string Record(const model::Model& m, const policy::TeamSpec& team, RunOptions o) {
  std::stringstream file;
  trace::TraceWriter writer(file);
  o.observer = &writer;
  RunEpisodes(m, team, o);
  return file.str();
}

// The monitors on fresh episodes, through the one driver.
RolloutCheck Fresh(const model::Model& m, const policy::TeamSpec& team, const RunOptions& o,
                   MonitorSuite& suite, RunResult* run = nullptr) {
  const DriveResult r = Drive(FreshRun{&m, team, o}, {&suite});
  if (run != nullptr && r.run) *run = *r.run;
  return suite.Result();
}

// The monitors on a recorded stream.
RolloutCheck FromStream(std::istream& in, const std::string& source, MonitorSuite& suite,
                        const std::function<void(double)>& progress = {}, std::uintmax_t size = 0) {
  trace::FeedOptions options;
  options.progress = progress;
  trace::FeedStream(in, source, suite, options, size);
  return suite.Result();
}

TEST(MonitorsLiveTest, FreshGreedyRolloutsHaveNoPhysicsOrTaskViolation) {
  const model::Model m = Scenario("train", 150);
  RunOptions o;
  o.episodes = 6;
  o.max_batch = 4;  // two batches: records of a batch interleave across environments
  o.seed = 3;
  double last = 0;
  o.progress = [&last](double f) { last = f; };
  MonitorSuite suite;
  RunResult run;
  const RolloutCheck c = Fresh(m, Spec("greedy"), o, suite, &run);
  EXPECT_DOUBLE_EQ(last, 1.0);
  EXPECT_EQ(run.outcomes.size(), 6u);
  EXPECT_EQ(c.episodes, 6);
  EXPECT_EQ(c.steps, 6 * 151);
  EXPECT_EQ(c.team, "greedy");
  EXPECT_EQ(c.priority_variant, "");
  EXPECT_THAT(c.source, HasSubstr("fresh:greedy@train"));
  EXPECT_TRUE(c.warnings.empty());
  ExpectNoViolations(c, /*physics_and_task_only=*/false);
  for (const MonitorResult& r : c.monitors) {
    if (IsPhysicsOrTask(r)) {
      EXPECT_EQ(r.applicability, Applicability::kApplicable) << r.id << ": " << r.note;
      EXPECT_GT(r.steps_checked, 0) << r.id;
    }
  }
  // Greedy records targets only.
  EXPECT_EQ(Result(c, "I1").applicability, Applicability::kNotApplicable);
  EXPECT_THAT(Result(c, "I1").note, HasSubstr("team 'greedy'"));
  EXPECT_EQ(Result(c, "I3").applicability, Applicability::kPartial);
}

TEST(MonitorsLiveTest, GreedyRolloutRecordedByRunEpisodesReadsBackClean) {
  const model::Model m = Scenario("eval_3L2M1H_4R", 400);  // full-length episodes
  RunOptions o;
  o.episodes = 4;
  o.seed = 21;
  std::istringstream in(Record(m, Spec("greedy"), o));
  MonitorSuite suite;
  const RolloutCheck c = FromStream(in, "greedy.jsonl", suite);
  EXPECT_EQ(c.steps, 4 * 401);
  EXPECT_TRUE(c.warnings.empty());
  ExpectNoViolations(c, /*physics_and_task_only=*/false);
  for (const char* id : {"P2", "P3", "P4", "T1", "T2"}) {
    EXPECT_EQ(Result(c, id).applicability, Applicability::kApplicable) << id;
  }
}

TEST(MonitorsLiveTest, EveryTeamOnEveryKindOfScenarioKeepsThePhysicsInvariants) {
  for (const char* scenario : {"train", "eval_3L2M1H_4R", "vmas_transport_like"}) {
    const model::Model m = Scenario(scenario, 100);
    for (const std::string& team : policy::TeamNames()) {
      // Learned teams need a policy file: the shipped one is checked in shipped_policy_test.
      if (policy::FindTeamKind(team)->needs_policy_file) continue;
      // The oracle is built by analysis/optimality: tests/analysis/optimality/oracle_test.cpp.
      if (policy::FindTeamKind(team)->knows_weights) continue;
      RunOptions o;
      o.episodes = 3;
      o.seed = 11;
      MonitorSuite suite;
      ExpectNoViolations(Fresh(m, Spec(team), o, suite), /*physics_and_task_only=*/true);
    }
  }
}

TEST(MonitorsLiveTest, LiveAndFileChecksOfTheSameRunAgree) {
  const model::Model m = Scenario("eval_3L2M1H_4R", 80);
  RunOptions o;
  o.episodes = 5;
  o.max_batch = 2;
  o.seed = 9;
  // The paper variant: violations to compare, if any.
  const policy::TeamSpec team =
      Spec(HasTeam("prioritized") ? "prioritized" : "greedy", policy::PriorityVariant::kPaper);
  MonitorSuite live_suite, file_suite;
  const RolloutCheck live = Fresh(m, team, o, live_suite);
  std::istringstream in(Record(m, team, o));
  const RolloutCheck file = FromStream(in, "run.jsonl", file_suite);
  ASSERT_EQ(live.monitors.size(), file.monitors.size());
  EXPECT_EQ(live.steps, file.steps);
  for (std::size_t k = 0; k < live.monitors.size(); ++k) {
    const MonitorResult &a = live.monitors[k], &b = file.monitors[k];
    EXPECT_EQ(a.violations, b.violations) << a.id;
    EXPECT_EQ(a.steps_checked, b.steps_checked) << a.id;
    EXPECT_EQ(a.note, b.note) << a.id;
    ASSERT_EQ(a.first.size(), b.first.size()) << a.id;
    for (std::size_t j = 0; j < a.first.size(); ++j) {
      EXPECT_EQ(a.first[j].message, b.first[j].message);
      EXPECT_EQ(a.first[j].t, b.first[j].t);
      EXPECT_EQ(b.first[j].source, "run.jsonl");
      EXPECT_GT(b.first[j].line, 1);
    }
  }
}

TEST(MonitorsLiveTest, PrioritizedTeamKeepsTheInvariantsProjectedAndBreaksThemAsPaper) {
  ASSERT_TRUE(HasTeam("prioritized")) << "the prioritized team is always built";
  const model::Model m = Scenario("train", 120);
  RunOptions o;
  o.episodes = 4;
  o.seed = 5;
  MonitorSuite suite;
  const RolloutCheck projected = Fresh(m, Spec("prioritized"), o, suite);
  EXPECT_EQ(projected.priority_variant, "projected");
  ExpectNoViolations(projected, /*physics_and_task_only=*/false);
  for (const char* id : {"I1", "I2", "I3"}) {
    EXPECT_EQ(Result(projected, id).applicability, Applicability::kApplicable) << id;
  }
  // The paper's equations as written drive priorities negative (cbar = -1): the monitors must
  // see it, at a concrete step and robot.
  const RolloutCheck paper =
      Fresh(m, Spec("prioritized", policy::PriorityVariant::kPaper), o, suite);
  EXPECT_EQ(paper.priority_variant, "paper");
  const MonitorResult& i1 = Result(paper, "I1");
  ASSERT_GT(i1.violations, 0);
  EXPECT_GE(i1.first.front().robot, 0);
  EXPECT_THAT(i1.first.front().message, HasSubstr("< 0"));
  ExpectNoViolations(paper, /*physics_and_task_only=*/true);
}

TEST(MonitorsLiveTest, TruncatedStreamIsCheckedUpToItsLastCompleteStep) {
  const model::Model m = Scenario("train", 30);
  RunOptions o;
  o.episodes = 1;
  std::string text = Record(m, Spec("greedy"), o);
  // Lines: header, episode, steps t = 0..30, episode_end. Keep the header, the episode and 10
  // steps, then half of the 11th step line.
  std::size_t cut = 0;
  for (int k = 0; k < 12; ++k) cut = text.find('\n', cut) + 1;
  const std::size_t next = text.find('\n', cut);
  text = text.substr(0, cut + (next - cut) / 2);
  std::istringstream in(text);
  double last = 0;
  MonitorSuite suite;
  const RolloutCheck c = FromStream(
      in, "cut.jsonl", suite, [&last](double f) { last = f; }, text.size());
  EXPECT_TRUE(c.error.empty());
  EXPECT_EQ(c.steps, 10);
  EXPECT_DOUBLE_EQ(last, 1.0);
  ASSERT_EQ(c.warnings.size(), 2u);
  EXPECT_EQ(c.warnings[0], "cut.jsonl:13: truncated: last line incomplete, ignored");
  EXPECT_THAT(c.warnings[1], HasSubstr("incomplete: no episode_end record (10 steps read)"));
  EXPECT_EQ(Result(c, "P4").steps_checked, 10);
  EXPECT_TRUE(c.Passed());
}

TEST(MonitorsLiveTest, CorruptStreamReportsFileAndLineAndKeepsWhatCameBefore) {
  const model::Model m = Scenario("train", 30);
  RunOptions o;
  o.episodes = 1;
  std::string text = Record(m, Spec("greedy"), o);
  // Line 6 is the step t = 3: break its first number.
  std::size_t start = 0;
  for (int k = 0; k < 5; ++k) start = text.find('\n', start) + 1;
  const std::size_t robots = text.find("\"robots\":[[", start) + 11;
  text.replace(robots, text.find(',', robots) - robots, "\"NaN\"");
  std::istringstream in(text);
  MonitorSuite suite;
  const RolloutCheck c = FromStream(in, "bad.jsonl", suite);
  EXPECT_THAT(c.error, HasSubstr("bad.jsonl:6: step: field \"robots[0]"));
  EXPECT_EQ(c.steps, 3);
  EXPECT_FALSE(c.Passed());
  EXPECT_EQ(c.TotalViolations(), 0);

  // An input without a header never begins a trace: the driver throws, naming it.
  std::istringstream empty("");
  EXPECT_THAT([&] { FromStream(empty, "empty.jsonl", suite); },
              ::testing::ThrowsMessage<trace::RolloutError>(HasSubstr("empty.jsonl:1: empty file")));
  EXPECT_THAT([&] { Drive(RecordedTrace{"/nonexistent/x.jsonl", {}}, {&suite}); },
              ::testing::ThrowsMessage<trace::RolloutError>(
                  ::testing::StrEq("/nonexistent/x.jsonl:0: cannot open for reading")));
}

TEST(MonitorsLiveTest, FreshCheckRejectsBadArguments) {
  const model::Model m = Scenario("train", 10);
  MonitorSuite suite;
  RunOptions o;
  o.episodes = 1;
  EXPECT_THROW(Fresh(m, Spec("nobody"), o, suite), std::invalid_argument);
  std::stringstream sink;
  trace::TraceWriter writer(sink);
  o.observer = &writer;
  EXPECT_THROW(Fresh(m, Spec("greedy"), o, suite), std::invalid_argument);
  o.observer = nullptr;
  o.episodes = 0;
  EXPECT_THROW(Fresh(m, Spec("greedy"), o, suite), std::invalid_argument);
  // The suite is still usable after the failures.
  o.episodes = 1;
  EXPECT_TRUE(Fresh(m, Spec("greedy"), o, suite).Passed());
}

}  // namespace
}  // namespace analysis

namespace analysis {
namespace {

// S1, the shield's invariant: a shielded run passes it; a file whose robots were moved into
// each other, or whose applied command is not the one the shield sent, fails it; a team
// without the shield is not applicable.
TEST(MonitorsLiveTest, TheShieldMonitorPassesAShieldedRunAndCatchesWhatBreaksIt) {
  model::ScenarioSpec spec = model::LoadScenario("eval_3L2M1H_4R");
  spec.task.episode_steps = 200;
  const model::Model m = model::Compile(spec);
  RunOptions o;
  o.episodes = 4;
  o.seed = 5;
  policy::TeamSpec team;
  team.name = "prioritized";
  team.shield.enabled = true;
  const std::vector<std::string> s1 = {"S1"};
  {
    MonitorSuite suite(s1);
    Drive(FreshRun{&m, team, o}, {&suite});
    const RolloutCheck c = suite.Result();
    ASSERT_EQ(c.monitors.size(), 1u);
    EXPECT_EQ(c.monitors[0].applicability, Applicability::kApplicable) << c.monitors[0].note;
    EXPECT_EQ(c.monitors[0].violations, 0)
        << (c.monitors[0].first.empty() ? "" : Describe(c.monitors[0].first.front()));
    EXPECT_THAT(c.monitors[0].note, HasSubstr("pair-steps"));
  }
  trace::EpisodeRecorder recorder({0});
  {
    RunOptions w = o;
    w.episodes = 1;
    w.observer = &recorder;
    RunEpisodes(m, team, w);
  }
  trace::Rollout base;
  base.header = trace::MakeRolloutHeader(m, team, o.seed);
  trace::Episode ep = recorder.Episodes().at(0);
  ep.complete = true;
  auto check = [&](const trace::Episode& e) {
    trace::Rollout r = base;
    r.episodes = {e};
    MonitorSuite suite(s1);
    trace::FeedRollout(r, m, "crafted", suite);
    return suite.Result().monitors.at(0);
  };
  EXPECT_EQ(check(ep).violations, 0);
  // Robot 1 jumps onto robot 0 at t = 50.
  trace::Episode moved = ep;
  moved.steps[50].robots[1].x = moved.steps[50].robots[0].x + 2 * m.robot_radius_m;
  moved.steps[50].robots[1].y = moved.steps[50].robots[0].y;
  const MonitorResult a = check(moved);
  EXPECT_GT(a.violations, 0);
  ASSERT_FALSE(a.first.empty());
  EXPECT_THAT(a.first.front().message, HasSubstr("robot-robot"));
  // The applied command differs from the one the shield sent.
  trace::Episode bypassed = ep;
  bypassed.steps[80].robots[2].cmd_v = bypassed.steps[79].internals[2].shield->sent.v_mps + 0.1;
  const MonitorResult b = check(bypassed);
  EXPECT_EQ(b.violations, 1);
  EXPECT_THAT(b.first.front().message, HasSubstr("is not the one the shield sent"));
  // Without the shield: not applicable, never a silent pass.
  team.shield.enabled = false;
  MonitorSuite unshielded(s1);
  Drive(FreshRun{&m, team, o}, {&unshielded});
  EXPECT_EQ(unshielded.Result().monitors.at(0).applicability, Applicability::kNotApplicable);
}

}  // namespace
}  // namespace analysis
