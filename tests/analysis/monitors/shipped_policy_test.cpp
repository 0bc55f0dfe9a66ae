// The policy that ships under policies/ (trained by `tihdp train`): a fresh clone loads it, it
// runs on scenarios with other N and M than it was trained on, and every runtime monitor
// (priority invariants I1-I5 included: learned TIHDP runs the projected priority layer) holds.

#include <gtest/gtest.h>

#include <string>

#include "analysis/monitors/monitors.h"
#include "analysis/run/drive.h"
#include "model/builtin_scenarios.h"
#include "policy/learned/policy_file.h"

namespace analysis {
namespace {

const std::string kShipped = std::string(TIHDP_SOURCE_DIR) + "/policies/tihdp/policy.pt";

TEST(ShippedPolicyTest, IsATihdpPolicyTrainedOnTheTrainingScenario) {
  const policy::PolicyInfo info = policy::ReadPolicyInfo(kShipped);
  EXPECT_EQ(info.config.method, policy::Method::kTihdp);
  EXPECT_EQ(info.scenario, "train");
  EXPECT_EQ(info.num_robots, 3);
  EXPECT_EQ(info.num_objects, 4);
  EXPECT_GT(info.iteration, 0);
}

TEST(ShippedPolicyTest, EveryMonitorHoldsOnTrainingAndLargerScenarios) {
  for (const char* name : {"train", "eval_3L2M1H_4R"}) {
    model::ScenarioSpec spec = model::LoadScenario(name);
    spec.task.episode_steps = 150;
    const model::Model m = model::Compile(spec);
    policy::TeamSpec team;
    team.name = "learned";
    team.policy_file = kShipped;
    RunOptions o;
    o.episodes = 4;
    o.seed = 5;
    MonitorSuite suite;
    Drive(FreshRun{&m, team, o}, {&suite});
    const RolloutCheck& c = suite.Result();
    EXPECT_TRUE(c.error.empty()) << c.error;
    for (const MonitorResult& r : c.monitors) {
      EXPECT_EQ(r.violations, 0) << name << " " << r.id << ": "
                                 << (r.first.empty() ? "" : Describe(r.first.front()));
      if (r.id[0] == 'I' && r.id != "I5") {
        EXPECT_EQ(r.applicability, Applicability::kApplicable) << name << " " << r.id << ": "
                                                               << r.note;
      }
    }
  }
}

}  // namespace
}  // namespace analysis
