// The audits' JSON and the report's carry a collision event with the same fields (one writer,
// reports/detail/collision_json.h): the report adds its scenario and team, nothing else.

#include "reports/safety_report.h"

#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>

#include "reports/report_document.h"

namespace reports {
namespace {

using json = nlohmann::json;

TEST(CollisionJsonTest, TheAuditAndTheReportWriteAnEventWithTheSameFields) {
  analysis::collisions::CollisionReport r;
  r.scenario = "s";
  r.team = "cand";
  r.summary.episodes = 1;
  r.summary.frames = 10;
  analysis::collisions::CollisionEvent e;
  e.episode = 2;
  e.env = 1;
  e.t = 7;
  e.time_s = 0.7;
  e.end_t = 9;
  e.a = "robot 0";
  e.b = "object 3";
  e.depth_m = 0.002;  // a contact: clearance is NaN
  e.relative_speed_mps = 0.1;
  r.events.push_back(e);

  const json audit = json::parse(CollisionReportsToJson({r}, {"cmd", "now"}));
  const json& a = audit["inputs"][0]["events"][0];

  ReportInputs in;
  in.scenarios = {"s"};
  in.teams = {"cand"};
  in.candidate = "cand";
  ReportCell cell;
  cell.candidate = true;
  cell.row.scenario = "s";
  cell.row.team = "cand";
  cell.collisions = r;
  in.cells.push_back(cell);
  const json report = json::parse(ReportToJson(in, ComputeVerdict(in)));
  const json& b = report["collisions"]["events"][0];

  for (const auto& [key, value] : a.items()) {
    ASSERT_TRUE(b.contains(key)) << key;
    if (key == "clearance_m") {
      EXPECT_EQ(value, "nan");      // the audit's JSON keeps non-finite numbers as text
      EXPECT_TRUE(b[key].is_null());  // the report's schema says "not available"
    } else {
      EXPECT_EQ(value, b[key]) << key;
    }
  }
  EXPECT_EQ(b.size(), a.size() + 2);  // + scenario, team
  EXPECT_EQ(b["scenario"], "s");
  EXPECT_EQ(b["a"], "robot 0");
  EXPECT_EQ(b["b"], "object 3");
  EXPECT_FALSE(b.contains("entities"));
}

}  // namespace
}  // namespace reports
