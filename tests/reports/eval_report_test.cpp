#include "reports/eval_report.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>
#include <sstream>

namespace reports {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;

std::vector<EvalRow> Rows() {
  EvalRow a;
  a.scenario = "s1";
  a.light = 2;
  a.medium = 1;
  a.heavy = 1;
  a.robots = 3;
  a.team = "greedy";
  a.metrics.episodes = 128;
  a.metrics.cor = {0.815, 0.78, 0.85};
  a.metrics.tocr = {0.5, 0.41, 0.59};
  EvalRow b = a;
  b.team = "random";
  b.metrics.cor = {0.1, 0.05, 0.15};
  EvalRow c = a;
  c.scenario = "s2";
  c.robots = 4;
  return {a, b, c};
}

TEST(EvalReportTest, TextTableHasThePaperShape) {
  const std::string t = FormatTable3Text(Rows());
  EXPECT_THAT(t, HasSubstr("#L  #M  #H  #Robots  Metric  greedy"));
  EXPECT_THAT(t, HasSubstr("COR     0.815 [0.780, 0.850]        0.100 [0.050, 0.150]"));
  EXPECT_THAT(t, HasSubstr("TOCR    0.500 [0.410, 0.590]"));
  EXPECT_THAT(t, HasSubstr("4        COR     0.815 [0.780, 0.850]        -"));  // missing cell
  EXPECT_THAT(t, HasSubstr("T (s)   none complete               none complete"));
}

// A shielded row says how often and where the shield acted, in the text and in the JSON.
TEST(EvalReportTest, AShieldedRowShowsItsInterventions) {
  std::vector<EvalRow> rows = Rows();
  policy::ShieldCounts c;
  c.robot_steps = 1000;
  c.replaced = 240;
  c.fallback = 10;
  c.by_condition[static_cast<int>(policy::ShieldCondition::kImpact)] = 200;
  c.by_condition[static_cast<int>(policy::ShieldCondition::kRobot)] = 50;
  rows[1].shield = c;
  const std::string t = FormatTable3Text(rows);
  EXPECT_THAT(t, HasSubstr("random on s1: 25.00 % of robot-steps (240 replaced, 10 fallback of "
                           "1000); binding: robot 20 %, impact 80 %"));
  EXPECT_THAT(FormatTable3Text(Rows()), Not(HasSubstr("shield")));
  const nlohmann::json j = ShieldJson(c);
  EXPECT_DOUBLE_EQ(j["intervention_rate"].get<double>(), 0.25);
  EXPECT_EQ(j["by_condition"]["impact"], 200);
}

TEST(EvalReportTest, CompletionTimesShowTheirIntervalAndCount) {
  std::vector<EvalRow> rows = Rows();
  rows[0].metrics.completed = 64;
  rows[0].metrics.completion_s = {32.14, 31.3, 32.96};
  const std::string t = FormatTable3Text(rows);
  EXPECT_THAT(t, HasSubstr("T (s)   32.1 [31.3, 33.0] n=64      none complete"));
  const std::string md = FormatTable3Markdown(rows, {"tihdp eval", 1, 128, "2026-12-13T00:00:00Z", {}});
  EXPECT_THAT(md, HasSubstr("| | | | | T (s) | 32.1 [31.3, 33.0] n=64 | none complete |"));
  const std::string json = FormatTable3Json(rows, {"tihdp eval", 1, 128, "2026-12-13T00:00:00Z", {}});
  EXPECT_THAT(json, HasSubstr("\"completed\": 64"));
  EXPECT_THAT(json, HasSubstr("\"completion_s\": {\n        \"hi\": 32.96"));
  EXPECT_THAT(json, HasSubstr("\"completion_s\": null"));  // random: none complete
}

TEST(EvalReportTest, WritesHtmlMarkdownAndJson) {
  const std::string dir = ::testing::TempDir() + "/tihdp_report_test";
  std::filesystem::remove_all(dir);
  const auto paths = WriteEvalReport(dir, Rows(), {"tihdp eval", 1, 128, "2026-12-13T00:00:00Z", {}});
  ASSERT_EQ(paths.size(), 3u);
  std::ifstream html(paths[0]);
  const std::string h((std::istreambuf_iterator<char>(html)), {});
  EXPECT_THAT(h, HasSubstr("<table>"));
  EXPECT_THAT(h, HasSubstr("0.815 [0.780, 0.850]"));
  std::ifstream json(paths[2]);
  const nlohmann::json j = nlohmann::json::parse(json);
  EXPECT_EQ(j["rows"].size(), 3u);
  EXPECT_EQ(j["rows"][1]["team"], "random");
  EXPECT_DOUBLE_EQ(j["rows"][0]["cor"]["value"].get<double>(), 0.815);
  EXPECT_EQ(j["meta"]["episodes"], 128);
  for (const auto& p : paths) EXPECT_FALSE(std::filesystem::exists(p + ".tmp"));
}

// A formatter that fails (here the JSON writer, on a name that is not UTF-8) leaves no file of
// the report, and the previous report stays whole. Before, report.html and report.md were
// written first and results.json was missing.
TEST(EvalReportTest, FailingFormatterLeavesNoPartialReport) {
  const std::string dir = ::testing::TempDir() + "/tihdp_report_partial";
  std::filesystem::remove_all(dir);
  WriteEvalReport(dir, Rows(), {"first", 1, 1, "d", {}});
  std::vector<EvalRow> bad = Rows();
  bad[1].team = "bad\xFFname";
  EXPECT_ANY_THROW(WriteEvalReport(dir, bad, {"SECOND-RUN", 1, 1, "d", {}}));
  int files = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    ++files;
    std::ifstream in(e.path());
    const std::string text((std::istreambuf_iterator<char>(in)), {});
    EXPECT_THAT(text, Not(HasSubstr("SECOND-RUN"))) << e.path();  // still the first report
  }
  EXPECT_EQ(files, 3);
}

TEST(EvalReportTest, HtmlEscapesTheCommand) {
  const std::string h = FormatTable3Html(Rows(), {"tihdp eval -s <x>&", 1, 1, "", {}});
  EXPECT_THAT(h, HasSubstr("tihdp eval -s &lt;x&gt;&amp;"));
}

// A learned column beside a scripted one: its heading is its label (wider than 24: the column
// widens), and a not-applicable cell is the en dash, aligned by columns, not bytes.
std::vector<EvalRow> RowsWithPolicy() {
  std::vector<EvalRow> rows = Rows();
  EvalRow l = rows[0];
  l.team = "learned";
  l.label = "global (runs/global-1/policy.pt)";
  l.policy_file = "runs/global-1/policy.pt";
  l.method = "global";
  l.metrics.cor = {0.638, 0.6, 0.7};
  rows.insert(rows.begin() + 2, l);  // s1: greedy, random, learned
  EvalRow na = l;
  na.scenario = "s2";
  na.robots = 4;
  na.metrics = {};
  na.not_applicable = "two-layered-global policy trained on N = 3 robots and M = 4 objects";
  rows.push_back(na);  // s2: greedy, learned (n/a)
  return rows;
}

// A policy path is a user's text: in report.md a tag in it must not reach the renderer and a
// '|' must not add a column (report.html escapes it already).
TEST(EvalReportTest, MarkdownEscapesEveryUserGivenName) {
  for (const std::string file : {"<img src=x onerror=alert(1)>", "a|b.pt"}) {
    SCOPED_TRACE(file);
    std::vector<EvalRow> rows = RowsWithPolicy();
    for (EvalRow& r : rows) {
      if (r.team != "learned") continue;
      r.label = "global (" + file + ")";
      r.policy_file = file;
    }
    const EvalMeta meta{"tihdp eval --policy '" + file + "'", 1, 128, "d", {}};
    const std::string md = FormatTable3Markdown(rows, meta);
    // Only the command's code span holds the tag (a code span shows it as text).
    const std::string command = "- command: `tihdp eval --policy '" + file + "'`\n";
    ASSERT_THAT(md, HasSubstr(command));
    std::string outside = md;
    outside.erase(outside.find(command), command.size());
    EXPECT_THAT(outside, Not(HasSubstr("<img")));
    // Every table line has the header's number of unescaped pipes.
    std::istringstream lines(md);
    std::size_t header_pipes = 0;
    for (std::string line; std::getline(lines, line);) {
      if (line.empty() || line[0] != '|') continue;
      std::size_t pipes = 0;
      for (std::size_t i = 0; i < line.size(); ++i) pipes += line[i] == '|' && (i == 0 || line[i - 1] != '\\');
      if (header_pipes == 0) header_pipes = pipes;
      EXPECT_EQ(pipes, header_pipes) << line;
    }
    EXPECT_EQ(header_pipes, 5u + 3u + 1u);  // 5 fixed columns, 3 teams
    EXPECT_THAT(md, HasSubstr("| global (" + std::string(file[0] == '<' ? "&lt;img src=x onerror=alert(1)&gt;" : "a\\|b.pt") + ") |"));
  }
}

TEST(EvalReportTest, TextTableShowsLearnedColumnsAndNotApplicableCells) {
  const std::string t = FormatTable3Text(RowsWithPolicy());
  const std::string label = "global (runs/global-1/policy.pt)";  // 32 columns: width 34
  EXPECT_THAT(t, HasSubstr("Metric  greedy                      random                      " +
                           label + "  \n"));
  EXPECT_THAT(t, HasSubstr("\n" + std::string(29 + 28 + 28 + 34, '-') + "\n"));
  EXPECT_THAT(t, HasSubstr("0.100 [0.050, 0.150]        0.638 [0.600, 0.700]"));
  // s2: random was not run there ("-"), the policy cannot run there (the dash, padded as one
  // column: 33 spaces follow it).
  EXPECT_THAT(t, HasSubstr("4        COR     0.815 [0.780, 0.850]        -                           "
                           "\u2013" + std::string(33, ' ') + "\n"));
  EXPECT_THAT(t, HasSubstr("TOCR    0.500 [0.410, 0.590]        -                           \u2013"));
  EXPECT_THAT(t, HasSubstr("\n\u2013 not applicable:\n  " + label +
                           " on s2: two-layered-global policy trained on N = 3 robots and M = 4 "
                           "objects\n"));
  // Without such a cell there is no note.
  EXPECT_THAT(FormatTable3Text(Rows()), Not(HasSubstr("not applicable")));
}

TEST(EvalReportTest, MarkdownHtmlAndJsonRecordNotApplicableWithTheReason) {
  const std::vector<EvalRow> rows = RowsWithPolicy();
  const EvalMeta meta{"tihdp eval --policy runs/global-1/policy.pt", 1, 128, "d", {}};
  const std::string md = FormatTable3Markdown(rows, meta);
  EXPECT_THAT(md, HasSubstr("| greedy | random | global (runs/global-1/policy.pt) |"));
  EXPECT_THAT(md, HasSubstr("| 0.815 [0.780, 0.850] | - | \u2013 |"));
  EXPECT_THAT(md, HasSubstr("\u2013 not applicable:\n\n- global (runs/global-1/policy.pt) on s2: "
                            "two-layered-global policy"));
  const std::string html = FormatTable3Html(rows, meta);
  EXPECT_THAT(html, HasSubstr("<td title=\"not applicable: two-layered-global policy trained on "
                              "N = 3 robots and M = 4 objects\">\u2013</td>"));
  EXPECT_THAT(html, HasSubstr("<li>global (runs/global-1/policy.pt) on s2: two-layered"));

  const nlohmann::json j = nlohmann::json::parse(FormatTable3Json(rows, meta));
  ASSERT_EQ(j["rows"].size(), 5u);
  const nlohmann::json& ran = j["rows"][2];
  EXPECT_EQ(ran["team"], "learned");
  EXPECT_EQ(ran["label"], "global (runs/global-1/policy.pt)");
  EXPECT_EQ(ran["policy_file"], "runs/global-1/policy.pt");
  EXPECT_EQ(ran["method"], "global");
  EXPECT_DOUBLE_EQ(ran["cor"]["value"].get<double>(), 0.638);
  EXPECT_FALSE(ran.contains("applicable"));
  const nlohmann::json& na = j["rows"][4];
  EXPECT_EQ(na["applicable"], false);
  EXPECT_EQ(na["not_applicable"],
            "two-layered-global policy trained on N = 3 robots and M = 4 objects");
  EXPECT_TRUE(na["cor"].is_null());
  EXPECT_TRUE(na["tocr"].is_null());
  EXPECT_EQ(na["episodes"], 0);
  // Scripted rows carry none of the learned keys: their JSON reads as before.
  for (const char* key : {"label", "policy_file", "method", "applicable", "not_applicable"}) {
    EXPECT_FALSE(j["rows"][0].contains(key)) << key;
  }
}

}  // namespace
}  // namespace reports
