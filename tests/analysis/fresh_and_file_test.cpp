// The guarantee the trace layer keeps (analysis/trace/observer.h, analysis/run/drive.h): a fresh
// run and the file it writes give identical results in every analyzer — the runtime monitors,
// the collision audit, the specification checker and the optimality gap — because both reach
// them as the same records through the same interface. One run feeds all of them and the file
// writer at once; the file then feeds a second set.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "analysis/collisions/audit.h"
#include "analysis/monitors/monitors.h"
#include "analysis/optimality/gap.h"
#include "analysis/optimality/teams.h"
#include "analysis/run/drive.h"
#include "analysis/specifications/checker.h"
#include "analysis/trace/observers.h"
#include "model/builtin_scenarios.h"

namespace analysis {
namespace {

// Doubles compared bit for bit, NaN equal to NaN (absent values).
bool Same(double a, double b) { return (std::isnan(a) && std::isnan(b)) || a == b; }

struct Analyzers {
  MonitorSuite monitors;
  collisions::CollisionAuditor collisions{{}};
  specifications::SpecificationChecker specs{specifications::LoadSpecifications("default")};
  optimality::GapAnalyzer gap{{}};
  std::vector<trace::TraceObserver*> all() { return {&monitors, &collisions, &specs, &gap}; }
};

TEST(FreshAndFileTest, EveryAnalyzerGivesTheSameResultOnARunAndOnItsFile) {
  model::ScenarioSpec spec = model::LoadScenario("eval_3L2M1H_4R");
  spec.task.episode_steps = 120;
  const model::Model m = model::Compile(spec);
  policy::TeamSpec team;
  team.name = "prioritized";
  team.priority.variant = policy::PriorityVariant::kPaper;  // monitor violations to compare
  RunOptions o;
  o.episodes = 5;
  o.max_batch = 2;  // records of a batch interleave across environments
  o.seed = 9;
  o.make_team = optimality::MakeAnyTeam;

  const std::string path =
      (std::filesystem::temp_directory_path() / "fresh_and_file_test.jsonl").string();
  Analyzers fresh, file;
  {
    std::ofstream out(path, std::ios::binary);
    trace::TraceWriter writer(out);
    std::vector<trace::TraceObserver*> observers = fresh.all();
    observers.push_back(&writer);
    const DriveResult r = Drive(FreshRun{&m, team, o}, observers);
    ASSERT_EQ(r.end.error, "");
  }
  const DriveResult r = Drive(RecordedTrace{path, {}}, file.all());
  ASSERT_EQ(r.end.error, "");
  std::remove(path.c_str());

  // Monitors: every count, note and kept violation.
  const RolloutCheck &ma = fresh.monitors.Result(), &mb = file.monitors.Result();
  EXPECT_EQ(ma.steps, 5 * 121);
  EXPECT_EQ(ma.steps, mb.steps);
  EXPECT_EQ(ma.episodes, mb.episodes);
  EXPECT_GT(ma.TotalViolations(), 0) << "the paper variant breaks I1: something to compare";
  ASSERT_EQ(ma.monitors.size(), mb.monitors.size());
  for (std::size_t k = 0; k < ma.monitors.size(); ++k) {
    const MonitorResult &a = ma.monitors[k], &b = mb.monitors[k];
    EXPECT_EQ(a.violations, b.violations) << a.id;
    EXPECT_EQ(a.steps_checked, b.steps_checked) << a.id;
    EXPECT_EQ(a.applicability, b.applicability) << a.id;
    EXPECT_EQ(a.note, b.note) << a.id;
    ASSERT_EQ(a.first.size(), b.first.size()) << a.id;
    for (std::size_t j = 0; j < a.first.size(); ++j) {
      EXPECT_EQ(a.first[j].message, b.first[j].message) << a.id;
      EXPECT_EQ(a.first[j].episode, b.first[j].episode) << a.id;
      EXPECT_EQ(a.first[j].t, b.first[j].t) << a.id;
    }
  }

  // Collisions: events, clearances, cross-check.
  const collisions::CollisionReport &ca = fresh.collisions.Result(), &cb = file.collisions.Result();
  EXPECT_EQ(ca.summary.frames, cb.summary.frames);
  EXPECT_EQ(ca.summary.events, cb.summary.events);
  EXPECT_EQ(ca.summary.by_severity, cb.summary.by_severity);
  for (int c = 0; c < collisions::kNumPairClasses; ++c) {
    EXPECT_TRUE(Same(ca.summary.min_clearance_m[c], cb.summary.min_clearance_m[c])) << c;
  }
  ASSERT_EQ(ca.events.size(), cb.events.size());
  for (std::size_t k = 0; k < ca.events.size(); ++k) {
    EXPECT_EQ(ca.events[k].kind, cb.events[k].kind) << k;
    EXPECT_EQ(ca.events[k].t, cb.events[k].t) << k;
    EXPECT_EQ(ca.events[k].a, cb.events[k].a) << k;
    EXPECT_EQ(ca.events[k].b, cb.events[k].b) << k;
    EXPECT_TRUE(Same(ca.events[k].depth_m, cb.events[k].depth_m)) << k;
  }
  EXPECT_EQ(ca.profile.min_clearance_m, cb.profile.min_clearance_m);
  EXPECT_EQ(ca.cross_check.pairs, cb.cross_check.pairs);
  EXPECT_TRUE(Same(ca.cross_check.max_abs_diff_m, cb.cross_check.max_abs_diff_m));
  EXPECT_EQ(ca.team, cb.team);

  // Specifications: robustness of every (episode, specification).
  const specifications::SpecReport &sa = fresh.specs.Result(), &sb = file.specs.Result();
  ASSERT_EQ(sa.results.size(), 5u * sa.specs.size());
  ASSERT_EQ(sa.results.size(), sb.results.size());
  for (std::size_t k = 0; k < sa.results.size(); ++k) {
    EXPECT_TRUE(Same(sa.results[k].robustness, sb.results[k].robustness)) << k;
    EXPECT_EQ(sa.results[k].violated, sb.results[k].violated) << k;
  }
  EXPECT_EQ(sa.total_violations(), sb.total_violations());

  // Optimality gap: every decision and episode, and the summary.
  const optimality::GapReport &ga = fresh.gap.Result(), &gb = file.gap.Result();
  ASSERT_EQ(ga.decisions.size(), 5u * 12);
  ASSERT_EQ(ga.decisions.size(), gb.decisions.size());
  for (std::size_t k = 0; k < ga.decisions.size(); ++k) {
    EXPECT_EQ(ga.decisions[k].team_served, gb.decisions[k].team_served) << k;
    EXPECT_EQ(ga.decisions[k].optimal_served, gb.decisions[k].optimal_served) << k;
    EXPECT_EQ(ga.decisions[k].team_distance_m, gb.decisions[k].team_distance_m) << k;
    EXPECT_EQ(ga.decisions[k].robots_agreeing, gb.decisions[k].robots_agreeing) << k;
  }
  ASSERT_EQ(ga.episodes.size(), gb.episodes.size());
  for (std::size_t k = 0; k < ga.episodes.size(); ++k) {
    EXPECT_EQ(ga.episodes[k].heavy_robot_s, gb.episodes[k].heavy_robot_s) << k;
    EXPECT_EQ(ga.episodes[k].idle_robot_s, gb.episodes[k].idle_robot_s) << k;
    EXPECT_EQ(ga.episodes[k].delivered, gb.episodes[k].delivered) << k;
  }
  EXPECT_EQ(ga.summary.optimal_rate, gb.summary.optimal_rate);
  EXPECT_TRUE(Same(ga.summary.served_gap.value, gb.summary.served_gap.value));
}

}  // namespace
}  // namespace analysis
