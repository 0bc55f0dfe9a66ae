// The one entry point (analysis/run/drive.h): fresh runs and files feed observers alike, and
// what stops a trace reaches every observer and the caller without a throw past BeginTrace.

#include "analysis/run/drive.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "analysis/trace/jsonl.h"
#include "analysis/trace/observers.h"
#include "model/builtin_scenarios.h"
#include "policy/team_policy.h"

namespace analysis {
namespace {

using ::testing::HasSubstr;

model::Model Short(int steps) {
  model::ScenarioSpec spec = model::LoadScenario("eval_2L1M1H_3R");
  spec.task.episode_steps = steps;
  return model::Compile(spec);
}

policy::TeamSpec Greedy() {
  policy::TeamSpec s;
  s.name = "greedy";
  return s;
}

// Counts and keeps what it gets; optionally rejects the step record at t = reject_t.
class Probe final : public trace::TraceObserver {
 public:
  void BeginTrace(const trace::RolloutHeader& h, const model::Model& m,
                  const std::string& source) override {
    ++traces;
    team = h.team.name;
    robots = m.num_robots;
    this->source = source;
  }
  void BeginEpisode(const trace::EpisodeInfo&, std::int64_t) override { ++episodes; }
  void Step(int, int, const trace::StepRecord& s, std::int64_t line) override {
    if (s.t == reject_t) throw std::invalid_argument("probe rejects t = " + std::to_string(s.t));
    ++steps;
    last_line = line;
  }
  void EndEpisode(int, int, int, std::int64_t) override { ++ends; }
  void EndTrace(const trace::TraceEnd& e) override {
    ++trace_ends;
    end = e;
  }
  int traces = 0, episodes = 0, steps = 0, ends = 0, trace_ends = 0, robots = 0;
  int reject_t = -1;
  std::int64_t last_line = 0;
  std::string team, source;
  trace::TraceEnd end;
};

std::string WriteRun(const model::Model& m, int episodes) {
  std::ostringstream out;
  trace::TraceWriter writer(out);
  RunOptions o;
  o.episodes = episodes;
  o.observer = &writer;
  RunEpisodes(m, Greedy(), o);
  return out.str();
}

std::string TempFile(const std::string& name, const std::string& text) {
  const std::string path = (std::filesystem::temp_directory_path() / name).string();
  std::ofstream(path, std::ios::binary) << text;
  return path;
}

TEST(DriveTest, AFreshRunAndItsFileFeedTheSameRecords) {
  const model::Model m = Short(20);
  Probe fresh, file;
  RunOptions o;
  o.episodes = 3;
  const DriveResult a = Drive(FreshRun{&m, Greedy(), o}, {&fresh});
  ASSERT_TRUE(a.run.has_value());
  EXPECT_EQ(a.run->outcomes.size(), 3u);
  EXPECT_EQ(a.header.team.name, "greedy");
  const std::string path = TempFile("drive_test_same.jsonl", WriteRun(m, 3));
  const DriveResult b = Drive(RecordedTrace{path, {}}, {&file});
  EXPECT_FALSE(b.run.has_value());
  EXPECT_EQ(b.source, path);
  for (const Probe* p : {&fresh, &file}) {
    EXPECT_EQ(p->traces, 1);
    EXPECT_EQ(p->trace_ends, 1);
    EXPECT_EQ(p->episodes, 3);
    EXPECT_EQ(p->steps, 3 * 21);
    EXPECT_EQ(p->ends, 3);
    EXPECT_EQ(p->team, "greedy");
    EXPECT_EQ(p->robots, 3);
    EXPECT_EQ(p->end.error_kind, trace::TraceError::kNone);
  }
  EXPECT_EQ(fresh.last_line, 0);   // no file, no lines
  EXPECT_GT(file.last_line, 60);   // the header, 3 episode records and the steps before it
  std::remove(path.c_str());
}

// A team that throws in Act after a few steps: the run stops half-way.
class Crashing final : public policy::TeamPolicy {
 public:
  std::string name() const override { return "crashing"; }
  void OnEpisodeStart(const model::Model&, const sim::BatchState&, std::span<const int>) override {}
  void Act(const model::Model&, const sim::BatchState& s, sim::Actions&) override {
    if (++calls_ > 5) throw std::runtime_error("non-finite command at step " + std::to_string(calls_));
    (void)s;
  }
  int Target(int, int) const override { return -1; }

 private:
  int calls_ = 0;
};

TEST(DriveTest, ARunThatStopsEndsTheTraceForEveryObserverAndComesBackUnthrown) {
  const model::Model m = Short(20);
  Probe probe;
  RunOptions o;
  o.episodes = 2;
  o.make_team = [](const policy::TeamSpec&, const model::Model&, int) {
    return std::make_unique<Crashing>();
  };
  const DriveResult r = Drive(FreshRun{&m, Greedy(), o}, {&probe});
  EXPECT_FALSE(r.run.has_value());
  EXPECT_EQ(r.end.error_kind, trace::TraceError::kRunStopped);
  EXPECT_THAT(r.end.error, HasSubstr("the run stopped: non-finite command at step 6"));
  EXPECT_EQ(probe.trace_ends, 1);
  EXPECT_EQ(probe.end.error, r.end.error);
  EXPECT_EQ(probe.steps, 2 * 5);  // records t = 0..4 of both episodes were observed
  EXPECT_THROW(trace::ThrowIfFailed(r.end), std::runtime_error);
}

TEST(DriveTest, BadInputBeforeTheTraceThrowsAndNothingIsObserved) {
  const model::Model m = Short(20);
  Probe probe;
  policy::TeamSpec bad = Greedy();
  bad.name = "no-such-team";
  EXPECT_THROW(Drive(FreshRun{&m, bad, {}}, {&probe}), std::invalid_argument);
  EXPECT_THROW(Drive(FreshRun{nullptr, Greedy(), {}}, {&probe}), std::invalid_argument);
  EXPECT_THROW(Drive(FreshRun{&m, Greedy(), {}}, {nullptr}), std::invalid_argument);
  EXPECT_THROW(Drive(RecordedTrace{"/nonexistent/trace.jsonl", {}}, {&probe}),
               trace::RolloutError);
  EXPECT_EQ(probe.traces, 0);
  EXPECT_EQ(probe.trace_ends, 0);
}

TEST(DriveTest, ACorruptRecordEndsTheTraceAtItsLineWithWhatCameBefore) {
  const model::Model m = Short(10);
  std::string text = WriteRun(m, 1);
  // Line 1 header, line 2 the episode, lines 3.. steps: break the third step (line 5).
  std::size_t pos = 0;
  for (int k = 0; k < 4; ++k) pos = text.find('\n', pos) + 1;
  text.insert(pos, "{\"type\":\"step\",\"oops\"\n");
  const std::string path = TempFile("drive_test_corrupt.jsonl", text);
  Probe probe;
  const DriveResult r = Drive(RecordedTrace{path, {}}, {&probe});
  EXPECT_EQ(r.end.error_kind, trace::TraceError::kBadInput);
  EXPECT_THAT(r.end.error, HasSubstr(path + ":5:"));
  EXPECT_EQ(probe.steps, 2);
  EXPECT_EQ(probe.trace_ends, 1);
  EXPECT_THROW(trace::ThrowIfFailed(r.end), trace::RolloutError);
  std::remove(path.c_str());
}

TEST(DriveTest, ARecordAnObserverRejectsIsBadInputAtItsLine) {
  const model::Model m = Short(10);
  const std::string path = TempFile("drive_test_reject.jsonl", WriteRun(m, 1));
  Probe probe;
  probe.reject_t = 3;
  const DriveResult r = Drive(RecordedTrace{path, {}}, {&probe});
  EXPECT_EQ(r.end.error_kind, trace::TraceError::kBadInput);
  // Header, episode, t = 0, 1, 2, then t = 3 on line 6.
  EXPECT_EQ(r.end.error, path + ":6: probe rejects t = 3");
  std::remove(path.c_str());
}

// The header's own numbers must agree with the scenario it embeds: a file that claims 4 robots
// with a 3-robot scenario is refused before anything is observed, naming the field.
TEST(DriveTest, AHeaderThatDisagreesWithItsScenarioIsRefused) {
  const model::Model m = Short(10);
  std::string text = WriteRun(m, 1);
  const std::string from = "\"robot_radius_m\":";
  const std::size_t at = text.find(from) + from.size();
  text.replace(at, text.find(',', at) - at, "0.5");
  const std::string path = TempFile("drive_test_header.jsonl", text);
  Probe probe;
  try {
    Drive(RecordedTrace{path, {}}, {&probe});
    FAIL() << "a header with robot_radius_m 0.5 was accepted";
  } catch (const trace::RolloutError& e) {
    EXPECT_EQ(e.line(), 1);
    EXPECT_THAT(e.what(), HasSubstr("robot_radius_m 0.5 differs from its scenario's 0.16"));
  }
  EXPECT_EQ(probe.traces, 0);
  std::remove(path.c_str());
}

// A trace that does not say which scenario it ran on cannot be analysed: refused with the
// reason (the monitors used to run half of their checks on it and call the rest n/a).
TEST(DriveTest, AHeaderWithoutAScenarioOrWithOneThatDoesNotCompileIsRefused) {
  const model::Model m = Short(10);
  const std::string text = WriteRun(m, 1);
  const std::string key = "\"scenario_yaml\":\"";
  const std::size_t at = text.find(key) + key.size();
  const std::size_t end = text.find("\",\"team\"", at);
  for (const auto& [yaml, why] : std::vector<std::pair<std::string, std::string>>{
           {"", "scenario_yaml is empty"},
           {"version: 1\\nname: x\\nrobots: {count: 0}\\n", "scenario_yaml does not compile"}}) {
    std::string bad = text;
    bad.replace(at, end - at, yaml);
    const std::string path = TempFile("drive_test_noscenario.jsonl", bad);
    Probe probe;
    EXPECT_THAT([&] { Drive(RecordedTrace{path, {}}, {&probe}); },
                ::testing::ThrowsMessage<trace::RolloutError>(HasSubstr(path + ":1: header: " + why)));
    EXPECT_EQ(probe.traces, 0);
    std::remove(path.c_str());
  }
}

}  // namespace
}  // namespace analysis
