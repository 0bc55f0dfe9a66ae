// The header a run records (analysis/trace/capture.h): the real team spec, whole.

#include <gtest/gtest.h>

#include <sstream>

#include "analysis/trace/capture.h"
#include "analysis/trace/jsonl.h"
#include "model/builtin_scenarios.h"

namespace analysis::trace {
namespace {

TEST(CaptureTest, TheHeaderRecordsTheWholeTeamSpecAndItReadsBack) {
  const model::Model m = model::Compile(model::LoadScenario("eval_2L1M1H_3R"));
  policy::TeamSpec s;
  s.name = "prioritized";
  s.seed = 42;
  s.priority.variant = policy::PriorityVariant::kPaper;
  s.priority.k_phi = 0.25;
  s.priority.communication = false;
  const RolloutHeader h = MakeRolloutHeader(m, s, 7);
  EXPECT_EQ(h.seed, 7u);
  EXPECT_EQ(h.team.name, "prioritized");
  EXPECT_EQ(h.team.seed, 42u);
  EXPECT_EQ(h.team.priority.variant, policy::PriorityVariant::kPaper);
  EXPECT_EQ(h.team.priority.k_phi, 0.25);
  EXPECT_FALSE(h.team.priority.communication);
  EXPECT_EQ(h.team_priority, (RecordedPriority{.layer = true, .k_phi = true, .communication = true}));
  EXPECT_EQ(h.num_robots, m.num_robots);
  EXPECT_EQ(h.scenario_name, "eval_2L1M1H_3R");

  Rollout r;
  r.header = h;
  std::ostringstream out;
  WriteRollout(out, r);
  std::istringstream in(out.str());
  const Rollout back = ReadRollout(in, "mem");
  EXPECT_EQ(back.header.team.priority.k_phi, 0.25);
  EXPECT_FALSE(back.header.team.priority.communication);
  std::string why;
  EXPECT_TRUE(SameRolloutData(r, back, &why)) << why;
}

// A team without a priority layer records none: its settings would mean nothing.
TEST(CaptureTest, ATeamWithoutAPriorityLayerRecordsNoPrioritySection) {
  const model::Model m = model::Compile(model::LoadScenario("eval_2L1M1H_3R"));
  policy::TeamSpec s;
  s.name = "greedy";
  const RolloutHeader h = MakeRolloutHeader(m, s, 1);
  EXPECT_FALSE(h.team_priority.layer);
  Rollout r;
  r.header = h;
  std::ostringstream out;
  WriteRollout(out, r);
  EXPECT_NE(out.str().find(R"("priority":null)"), std::string::npos);
}

}  // namespace
}  // namespace analysis::trace
