// Summary, JSON and JUnit formatting of monitor results.

#include "reports/check_report.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <limits>
#include <nlohmann/json.hpp>

namespace reports {
namespace {

using namespace analysis;  // NOLINT: the tests build monitor results by hand.

using ::testing::HasSubstr;
using ::testing::Not;

std::vector<RolloutCheck> Sample() {
  RolloutCheck bad;
  bad.source = "runs/a<&\"b>.jsonl";
  bad.scenario = "train";
  bad.team = "prioritized";
  bad.priority_variant = "paper";
  bad.episodes = 2;
  bad.steps = 802;
  bad.warnings = {"runs/a.jsonl:803: truncated: last line incomplete, ignored"};
  MonitorResult i1;
  i1.id = "I1";
  i1.name = "simplex";
  i1.description = "phi on the simplex";
  i1.tolerance = "|sum phi - 1| <= 1e-09";
  i1.tags = {"priority"};
  i1.applicability = Applicability::kApplicable;
  i1.steps_checked = 802;
  i1.violations = 7;
  Violation v;
  v.monitor = "I1";
  v.source = bad.source;
  v.line = 50;
  v.env = 0;
  v.episode = 1;
  v.t = 2;
  v.robot = 1;
  v.object = 3;
  v.values = {{"phi[3]", -0.25}, {"sum", std::numeric_limits<double>::quiet_NaN()}};
  v.message = "phi[3] = -0.25 < 0 \x01 <tag> & \xff";
  i1.first = {v};
  MonitorResult p3;
  p3.id = "P3";
  p3.name = "no-slip";
  p3.applicability = Applicability::kNotApplicable;
  p3.note = "needs the scenario's contact margin";
  bad.monitors = {i1, p3};

  RolloutCheck corrupt;
  corrupt.source = "c.jsonl";
  corrupt.error = "c.jsonl:4: step: field \"t\": expected an integer";
  return {bad, corrupt};
}

// A small well-formedness check: every tag closes in order, attributes are quoted, no raw '<'
// or '&' outside markup and entities.
bool WellFormed(const std::string& xml, std::string* why) {
  std::vector<std::string> stack;
  std::size_t i = xml.rfind("?>", 100);
  if (xml.rfind("<?xml", 0) != 0 || i == std::string::npos) return *why = "no declaration", false;
  for (i += 2; i < xml.size(); ++i) {
    if (xml[i] == '&') {
      const std::size_t semi = xml.find(';', i);
      const std::string ent = xml.substr(i, semi - i + 1);
      if (ent != "&amp;" && ent != "&lt;" && ent != "&gt;" && ent != "&quot;" && ent != "&apos;" &&
          ent.rfind("&#", 0) != 0) {
        return *why = "bad entity " + ent, false;
      }
      continue;
    }
    if (static_cast<unsigned char>(xml[i]) < 0x20 && xml[i] != '\n' && xml[i] != '\t') {
      return *why = "control character", false;
    }
    if (xml[i] != '<') continue;
    const std::size_t end = xml.find('>', i);
    if (end == std::string::npos) return *why = "unclosed tag", false;
    std::string tag = xml.substr(i + 1, end - i - 1);
    if (std::count(tag.begin(), tag.end(), '"') % 2 != 0) return *why = "quote in " + tag, false;
    if (tag.find('<') != std::string::npos) return *why = "'<' inside " + tag, false;
    if (tag[0] == '/') {
      if (stack.empty() || stack.back() != tag.substr(1)) return *why = "mismatched " + tag, false;
      stack.pop_back();
    } else if (tag.back() != '/') {
      stack.push_back(tag.substr(0, tag.find_first_of(" \n")));
    }
    i = end;
  }
  if (!stack.empty()) return *why = "unclosed " + stack.back(), false;
  return true;
}

TEST(CheckReportTest, VerdictOrdersBadInputOverViolations) {
  std::vector<RolloutCheck> s = Sample();
  EXPECT_EQ(Verdict(s), CheckVerdict::kBadInput);
  s.pop_back();
  EXPECT_EQ(Verdict(s), CheckVerdict::kViolated);
  s[0].monitors[0].violations = 0;
  EXPECT_EQ(Verdict(s), CheckVerdict::kPassed);
  EXPECT_EQ(Verdict({}), CheckVerdict::kPassed);
}

TEST(CheckReportTest, SummaryHasTheTableWarningsErrorsAndVerdict) {
  const std::string text = FormatCheckSummary(Sample());
  EXPECT_THAT(text, HasSubstr("check runs/a<&\"b>.jsonl (scenario train, team prioritized, "
                              "priority variant paper): 2 episodes, 802 steps"));
  EXPECT_THAT(text, HasSubstr("monitor             applicable     steps  violations  first"));
  EXPECT_THAT(text, HasSubstr("I1 simplex          yes              802           7  line 50: "
                              "t=2 env=0 episode=1 robot=1 object=3: phi[3] = -0.25 < 0"));
  EXPECT_THAT(text, HasSubstr("P3 no-slip          n/a                0           0  needs the"));
  EXPECT_THAT(text, HasSubstr("warning: runs/a.jsonl:803: truncated"));
  EXPECT_THAT(text, HasSubstr("error: c.jsonl:4: step"));
  EXPECT_THAT(text, HasSubstr("I1 simplex: 7 violations (first 1 kept)"));
  EXPECT_THAT(text, HasSubstr("FAIL: 7 violations (1 monitor result with violations); bad input: "
                              "1 input could not be read completely"));
}

TEST(CheckReportTest, JsonHoldsEveryInputMonitorAndViolation) {
  const nlohmann::json doc =
      nlohmann::json::parse(CheckResultsToJson(Sample(), {"tihdp check x", "T"}));
  EXPECT_EQ(doc["format"], "tihdp-check");
  EXPECT_EQ(doc["verdict"], "bad_input");
  EXPECT_EQ(doc["command"], "tihdp check x");
  EXPECT_EQ(doc["totals"]["violations"], 7);
  EXPECT_EQ(doc["totals"]["errors"], 1);
  const auto& in = doc["inputs"][0];
  EXPECT_EQ(in["source"], "runs/a<&\"b>.jsonl");
  EXPECT_TRUE(in["error"].is_null());
  EXPECT_EQ(in["passed"], false);
  const auto& i1 = in["monitors"][0];
  EXPECT_EQ(i1["applicable"], "yes");
  EXPECT_EQ(i1["violations"], 7);
  const auto& v = i1["first_violations"][0];
  EXPECT_EQ(v["t"], 2);
  EXPECT_EQ(v["robot"], 1);
  EXPECT_EQ(v["object"], 3);
  EXPECT_EQ(v["line"], 50);
  EXPECT_EQ(v["values"]["phi[3]"], -0.25);
  EXPECT_EQ(v["values"]["sum"], "nan");
  EXPECT_EQ(in["monitors"][1]["applicable"], "n/a");
  EXPECT_EQ(doc["inputs"][1]["error"], "c.jsonl:4: step: field \"t\": expected an integer");
}

TEST(CheckReportTest, JUnitIsWellFormedWithFailuresSkipsAndErrors) {
  const std::string xml = CheckResultsToJUnit(Sample(), {"tihdp check", "2024-01-01T00:00:00Z"});
  std::string why;
  EXPECT_TRUE(WellFormed(xml, &why)) << why << "\n" << xml;
  EXPECT_THAT(xml, HasSubstr("<testsuites name=\"tihdp check\" tests=\"3\" failures=\"1\" "
                             "errors=\"1\" skipped=\"1\">"));
  EXPECT_THAT(xml, HasSubstr("<testsuite name=\"runs/a&lt;&amp;&quot;b&gt;.jsonl\" tests=\"2\""));
  EXPECT_THAT(xml, HasSubstr("<testcase classname=\"runs/a&lt;&amp;&quot;b&gt;.jsonl\" "
                             "name=\"I1 simplex\""));
  EXPECT_THAT(xml, HasSubstr("<failure type=\"violation\" message=\"7 violations: line 50: t=2"));
  EXPECT_THAT(xml, HasSubstr("phi[3] = -0.25 &lt; 0 ? &lt;tag&gt; &amp; ?"));
  EXPECT_THAT(xml, HasSubstr("<skipped message=\"not applicable: needs the scenario&apos;s"));
  EXPECT_THAT(xml, HasSubstr("<error type=\"bad_input\" message=\"c.jsonl:4: step: field "
                             "&quot;t&quot;: expected an integer\">"));
  EXPECT_THAT(xml, Not(HasSubstr("\x01")));
}

}  // namespace
}  // namespace reports
