// The report document (reports/report_document.h): gates and verdict, the JSON's content, the
// training-log reader, and the HTML assembly (reports/report_html.h).

#include "reports/report_document.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <nlohmann/json.hpp>

#include "reports/output.h"
#include "reports/report_html.h"

namespace reports {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;
using json = nlohmann::json;

/// Two cells, the candidate's clean on every gate, plus the proofs in their expected state.
ReportInputs Clean() {
  ReportInputs in;
  in.meta = {"tihdp report", "2026-12-21T00:00:00Z", "tihdp test", 2, 1};
  in.scenarios = {"s"};
  in.teams = {"greedy", "cand"};
  in.candidate = "cand";
  for (const char* team : {"greedy", "cand"}) {
    ReportCell c;
    c.candidate = std::string(team) == "cand";
    c.row.scenario = "s";
    c.row.team = team;
    c.row.metrics.episodes = 2;
    // The candidate's COR interval above the scripted baseline's: the performance gate passes.
    c.row.metrics.cor = c.candidate ? analysis::Interval{0.9, 0.8, 1.0} : analysis::Interval{0.5, 0.25, 0.75};
    c.row.metrics.tocr = {0.0, 0.0, 0.6};
    c.row.metrics.completion_s = {NAN, NAN, NAN};
    c.collisions.emplace();
    c.collisions->summary.episodes = 2;
    c.collisions->summary.frames = 802;
    c.specs.emplace();
    c.specs->specs.push_back({"clear", "always (x >= 0)", 2, 0, 0.1, 0, 0.2});
    c.specs->results.push_back({});
    c.monitors.emplace();
    c.monitors->steps = 802;
    analysis::MonitorResult m;
    m.id = "I1";
    m.steps_checked = 802;
    c.monitors->monitors.push_back(m);
    in.cells.push_back(c);
  }
  analysis::ProofReport proofs;
  analysis::ProofResult p;
  p.variant = policy::PriorityVariant::kProjected;
  p.outcome = analysis::ProofOutcome::kProved;
  for (auto prop : {analysis::ProofProperty::kI1Simplex, analysis::ProofProperty::kI2Delivered,
                    analysis::ProofProperty::kI3Target}) {
    p.property = prop;
    proofs.results.push_back(p);
  }
  in.proofs = proofs;
  return in;
}

TEST(ReportVerdict, PassesOnlyWhenEveryGateOfTheCandidatePasses) {
  ReportInputs in = Clean();
  Verdict v = ComputeVerdict(in);
  ASSERT_EQ(v.gates.size(), 4u);
  EXPECT_EQ(v.gates[0].name, "invariants");
  EXPECT_EQ(v.gates[1].name, "collisions");
  EXPECT_EQ(v.gates[2].name, "specifications");
  EXPECT_EQ(v.gates[3].name, "performance");
  for (const Gate& g : v.gates) EXPECT_TRUE(g.pass) << g.name << ": " << g.summary;
  EXPECT_TRUE(v.pass);
  EXPECT_EQ(v.exit_code(), 0);

  {  // The report's requirement reaches the gate; the baseline is the scripted greedy.
    ReportInputs r = Clean();
    r.requirement.min_tocr = 0.1;
    EXPECT_FALSE(ComputeVerdict(r).gates[3].pass);
    r = Clean();
    r.cells[1].row.metrics.cor = {0.6, 0.5, 0.7};  // overlaps greedy's [0.25, 0.75]
    EXPECT_FALSE(ComputeVerdict(r).gates[3].pass);
    EXPECT_THAT(ComputeVerdict(r).gates[3].summary, HasSubstr("not above greedy's"));
  }

  // A baseline's finding does not fail the candidate ...
  in.cells[0].collisions->summary.by_severity[2] = 3;
  in.cells[0].collisions->events.push_back({});
  in.cells[0].specs->specs[0].violations = 1;
  EXPECT_TRUE(ComputeVerdict(in).pass);

  // ... the candidate's do, each in its own gate.
  ReportInputs c = Clean();
  c.cells[1].monitors->monitors[0].violations = 2;
  v = ComputeVerdict(c);
  EXPECT_FALSE(v.gates[0].pass);
  EXPECT_THAT(v.gates[0].summary, HasSubstr("2 violations"));
  EXPECT_TRUE(v.gates[1].pass);
  EXPECT_EQ(v.exit_code(), 1);

  c = Clean();
  c.cells[1].collisions->events.push_back({});  // a warning-severity event
  c.cells[1].collisions->summary.by_severity[1] = 1;
  v = ComputeVerdict(c);
  EXPECT_FALSE(v.gates[1].pass);
  EXPECT_FALSE(v.pass);

  c = Clean();
  c.cells[1].specs->results.push_back({0, 0, 0, -0.1, true, {}, 10});
  c.cells[1].specs->specs[0].violations = 1;
  v = ComputeVerdict(c);
  EXPECT_FALSE(v.gates[2].pass);
  EXPECT_THAT(v.gates[2].summary, HasSubstr("1 (episode, specification) violation (clear)"));

  c = Clean();
  ReportFalsification f;
  f.report.spec = "clear";
  f.report.worst_robustness = -0.01;
  c.falsification.push_back(f);
  v = ComputeVerdict(c);
  EXPECT_FALSE(v.gates[2].pass);
  EXPECT_THAT(v.gates[2].summary, HasSubstr("1 of 1 searches found a violating start"));

  c = Clean();
  f.report.worst_robustness = 0.5;
  f.report.replay_robustness = 0.25;  // holds, but the written worst case does not replay
  c.falsification = {f};
  v = ComputeVerdict(c);
  EXPECT_FALSE(v.gates[2].pass);
  EXPECT_THAT(v.gates[2].summary, HasSubstr("did NOT replay exactly"));
  f.report.replay_robustness = 0.5;
  c.falsification = {f};
  EXPECT_TRUE(ComputeVerdict(c).gates[2].pass);

  c = Clean();
  c.proofs.reset();
  EXPECT_FALSE(ComputeVerdict(c).gates[0].pass);
  c = Clean();
  c.proofs->results[1].outcome = analysis::ProofOutcome::kUnknown;
  EXPECT_FALSE(ComputeVerdict(c).gates[0].pass);

  // Nothing run for the candidate: every gate fails ("not run" is not a pass).
  c = Clean();
  c.cells.pop_back();
  v = ComputeVerdict(c);
  for (const Gate& g : v.gates) EXPECT_FALSE(g.pass) << g.name;
}

TEST(ReportJson, CarriesTheTableTheGatesAndTheTrajectories) {
  ReportInputs in = Clean();
  in.cells[0].row.not_applicable = "trained on 3 robots";
  // No baseline ran on s then: the performance gate judges a floor instead.
  in.requirement.above_baselines = false;
  in.requirement.min_cor = 0.5;
  ReportTrajectory tr;
  tr.scenario = "s";
  tr.team = "cand";
  tr.episode_steps = 2;
  tr.episode.info.classes = {"light", "heavy"};
  tr.episode.info.goal_x = {3, -3};
  tr.episode.info.goal_y = {0, 0};
  for (int t = 0; t < 3; ++t) {
    analysis::trace::StepRecord s;
    s.t = t;
    s.robots.resize(2);
    s.robots[1].x = 0.5 * t;
    s.objects.resize(2);
    s.internals.resize(2);
    s.internals[1].target = 1;
    s.internals[1].priority = {0.25, 0.75};
    tr.episode.steps.push_back(s);
  }
  in.trajectories.push_back(tr);
  in.cells[1].dt_s = 0.2;
  analysis::collisions::ClearanceSeries series;
  series.t = {0, 5, 7};
  for (auto& v : series.min_clearance_m) v = {1.0, 0.5, 0.25};
  in.cells[1].collisions->profile = series;
  const json j = json::parse(ReportToJson(in, ComputeVerdict(in)));
  // Every 5th frame per pair class, on the scenario's own clock.
  ASSERT_EQ(j["collisions"]["clearance"].size(), 2u * 5u);
  EXPECT_EQ(j["collisions"]["clearance"][5 * 1]["time_s"], 1.0);
  EXPECT_EQ(j["collisions"]["clearance"][5 * 1]["min_clearance_m"], 0.5);
  EXPECT_EQ(j["format"], "tihdp-report");
  EXPECT_EQ(j["version"], 1);
  EXPECT_EQ(j["verdict"]["overall"], "pass");
  EXPECT_EQ(j["verdict"]["exit_code"], 0);
  EXPECT_EQ(j["verdict"]["gates"].size(), 4u);
  const json& cells = j["table"]["cells"];
  ASSERT_EQ(cells.size(), 2u);
  EXPECT_EQ(cells[0]["applicable"], false);
  EXPECT_TRUE(cells[0]["cor"].is_null());
  EXPECT_EQ(cells[1]["cor"]["mean"], 0.9);
  EXPECT_EQ(cells[1]["tocr"]["hi"], 0.6);
  EXPECT_TRUE(cells[1]["completion_s"].is_null());  // NaN is null, never "nan"
  EXPECT_EQ(j["table"]["candidate"], "cand");
  const json& traj = j["trajectories"][0];
  EXPECT_EQ(traj["robot_frames"].size(), 6u);  // 3 frames x 2 robots
  EXPECT_EQ(traj["object_frames"].size(), 6u);
  EXPECT_EQ(traj["objects"][1]["label"], "H");
  EXPECT_EQ(traj["robot_frames"][5]["x"], 1.0);
  EXPECT_EQ(traj["robot_frames"][5]["target"], 1);
  EXPECT_EQ(traj["robot_frames"][5]["priority"], 0.75);
  EXPECT_TRUE(traj["robot_frames"][4]["priority"].is_null());  // robot 0: no target
  EXPECT_EQ(j["invariants"]["monitors"][0]["checks"], 802);  // the candidate only
  EXPECT_EQ(j["invariants"]["proofs"].size(), 3u);
  EXPECT_EQ(j["invariants"]["proofs"][0]["status"], "proved");
  EXPECT_EQ(j["specifications"]["summary"].size(), 2u);
}

TEST(ReportMarkdown, NamesTheVerdictAndEscapesCells) {
  ReportInputs in = Clean();
  in.cells[1].collisions->summary.by_severity[1] = 1;
  in.cells[1].collisions->events.push_back({});
  in.candidate = "a|b";
  const std::string md = ReportToMarkdown(in, ComputeVerdict(in));
  EXPECT_THAT(md, HasSubstr("## Verdict: FAIL"));
  EXPECT_THAT(md, HasSubstr("| collisions | **fail** | a\\|b: 1 warning"));
}

// `text` without its single-backtick code spans.
std::string WithoutCodeSpans(const std::string& text) {
  std::string out;
  bool in_code = false;
  for (const char c : text) {
    if (c == '`') {
      in_code = !in_code;
    } else if (!in_code) {
      out += c;
    }
  }
  return out;
}

// The audited team's label carries a policy path: in report.md it is text, whatever it holds.
TEST(ReportMarkdown, EscapesUserGivenNamesEverywhere) {
  for (const std::string name : {"tihdp (<img src=x onerror=alert(1)>)", "tihdp (a|b.pt)"}) {
    SCOPED_TRACE(name);
    ReportInputs in = Clean();
    in.candidate = name;
    in.teams[1] = name;
    in.cells[1].row.label = name;
    in.cells[1].row.team = "learned";
    in.cells[0].row.scenario = in.cells[1].row.scenario = "s_<b>|x";
    in.meta.command = "tihdp report --policy '" + name + "'";
    const std::string md = ReportToMarkdown(in, ComputeVerdict(in));
    // Only the command's code spans hold the tag (a code span shows it as text).
    EXPECT_THAT(WithoutCodeSpans(md), Not(HasSubstr("<img")));
    EXPECT_THAT(md, Not(HasSubstr("<b>")));
    std::istringstream lines(md);
    for (std::string line; std::getline(lines, line);) {
      // No line outside a code span holds a raw tag; every table row has its header's cells.
      if (line.rfind("| ", 0) != 0 || line.find("---") != std::string::npos) continue;
      std::size_t pipes = 0;
      for (std::size_t i = 0; i < line.size(); ++i) pipes += line[i] == '|' && (i == 0 || line[i - 1] != '\\');
      EXPECT_TRUE(pipes == 4 || pipes == 5 || pipes == 6 + in.teams.size()) << line;
    }
    EXPECT_THAT(md, HasSubstr("Audited team: **" + MarkdownText(name) + "**"));
    EXPECT_THAT(md, HasSubstr("| s\\_&lt;b&gt;\\|x | "));
  }
}

TEST(TrainingLog, ReadsTheCurveAndNamesBadLines) {
  const std::string dir = ::testing::TempDir() + "/tihdp_report_log";
  std::filesystem::create_directories(dir);
  const std::string path = dir + "/log.csv";
  std::ofstream(path) << "iteration,env_steps,return_hi,return_lo,cor,rollout_s,update_s\n"
                         "1,100,0.5,1.5,0.1,2,3\n2,200,0.75,2,0.2,2,4\n";
  const LearningCurve c = ReadTrainingLog(path, "run", "tihdp");
  ASSERT_EQ(c.points.size(), 2u);
  EXPECT_EQ(c.points[1].env_steps, 200);
  EXPECT_EQ(c.points[1].wall_s, 11.0);
  EXPECT_EQ(c.points[1].cor, 0.2);
  std::ofstream(path) << "iteration,env_steps,return_hi,return_lo,cor,rollout_s,update_s\r\n"
                         "1,100,0.5,1.5,0.1,2,3\r\n";  // CRLF
  EXPECT_EQ(ReadTrainingLog(path, "run", "tihdp").points.at(0).wall_s, 5.0);
  std::ofstream(path) << "iteration,env_steps,return_hi,return_lo,cor,rollout_s,update_s\n1,100,x,1,0,1,1\n";
  EXPECT_THAT([&] { ReadTrainingLog(path, "r", "m"); },
              ::testing::ThrowsMessage<std::runtime_error>(
                  HasSubstr(path + ":2: column 'return_hi': not a finite number: 'x'")));
  std::ofstream(path) << "iteration,env_steps\n";
  EXPECT_THAT([&] { ReadTrainingLog(path, "r", "m"); },
              ::testing::ThrowsMessage<std::runtime_error>(HasSubstr("has no column 'cor'")));
  EXPECT_THROW(ReadTrainingLog(dir + "/none.csv", "r", "m"), std::runtime_error);
  // Imitation rows (tihdp train --imitate) name the run as such; a log without them does not.
  std::ofstream(path) << "iteration,env_steps,return_hi,return_lo,cor,rollout_s,update_s,imitation\n"
                         "1,100,0.5,1.5,0.1,2,3,1\n2,200,0.75,2,0.2,2,4,0\n";
  EXPECT_EQ(ReadTrainingLog(path, "run", "tihdp").run, "run (imitation)");
  std::ofstream(path) << "iteration,env_steps,return_hi,return_lo,cor,rollout_s,update_s,imitation\n"
                         "1,100,0.5,1.5,0.1,2,3,0\n";
  EXPECT_EQ(ReadTrainingLog(path, "run", "tihdp").run, "run");
}

TEST(ReportHtml, InlinesEverythingAndTheDataCannotCloseItsTag) {
  const std::string dir = ::testing::TempDir() + "/tihdp_report_web";
  std::filesystem::remove_all(dir);
  EXPECT_THAT(CheckWebDir(dir), HasSubstr("report_template.html: missing"));
  for (const char* sub : {"vega", "vega-lite", "vega-embed"}) {
    std::filesystem::create_directories(dir + "/node_modules/" + sub + "/build");
    std::ofstream(dir + "/node_modules/" + sub + "/build/" + sub + ".min.js") << "/*" << sub << "*/";
  }
  std::ofstream(dir + "/report.js") << "render();";
  EXPECT_THAT(CheckWebDir(dir), HasSubstr("report_template.html: missing"));
  std::ofstream(dir + "/report_template.html")
      << "<script type=\"application/json\" id=\"report-data\">@@REPORT_DATA@@</script>"
         "<script>/*@@VENDOR_JS@@*/</script><script>/*@@REPORT_JS@@*/</script>";
  EXPECT_EQ(CheckWebDir(dir), "");
  const std::string page = AssembleReportHtml("{\"s\": \"</script><!--<script>\"}", dir);
  EXPECT_THAT(page, HasSubstr("{\"s\": \"\\u003c/script>\\u003c!--\\u003cscript>\"}"));
  EXPECT_THAT(page, HasSubstr("/*vega*/\n/*vega-lite*/\n/*vega-embed*/\n"));
  EXPECT_THAT(page, HasSubstr("<script>render();</script>"));
  EXPECT_EQ(page.find("@@"), std::string::npos);
  EXPECT_EQ(json::parse(page.substr(page.find('{'), page.find('}') - page.find('{') + 1))["s"],
            "</script><!--<script>");
  std::ofstream(dir + "/report_template.html") << "no markers";
  EXPECT_THAT([&] { AssembleReportHtml("{}", dir); },
              ::testing::ThrowsMessage<std::runtime_error>(HasSubstr("has no marker")));
}

}  // namespace
}  // namespace reports
