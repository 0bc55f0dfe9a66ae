#include "policy/learned/imitation.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <stdexcept>
#include <string>
#include <vector>

#include "sim/step.h"
#include "tests/common/model_fixtures.h"

namespace policy {
namespace {

using ::testing::HasSubstr;
using tihdp_testing::MakeModel;

struct Agreement {
  int steps = 0, mismatches = 0, requests = 0, responses = 0, switches = 0;
};

// The teacher's higher labels, applied by the learned hierarchy, give the scripted team's
// priorities and targets at every step: an identical scripted team drives the episodes (its
// actions are the teacher's, which Teacher keeps to itself).
Agreement RunAgainstDriver(Method method, bool communication) {
  const model::Model m = MakeModel(3, 2, 1, 1);
  const int E = 4, N = 3, K = ObsConfig{}.k_objects;
  sim::BatchState s(m, {.num_envs = E, .seed = 5});
  sim::ResetAll(m, s);
  const PriorityConfig priority{.variant = PriorityVariant::kProjected, .k_phi = 0.1,
                                .communication = communication};
  PrioritizedTeam driver(m, E, priority);
  Teacher teacher(m, method, 0.1, s);
  Hierarchy hier(method, ObsConfig{}, priority, E, N, m.num_objects);
  const std::vector<int> all = {0, 1, 2, 3};
  driver.OnEpisodeStart(m, s, all);
  teacher.Reset(m, s, all);
  hier.Reset(s, all);
  sim::Actions actions(s);
  std::vector<float> obs(std::size_t(E) * N * HigherObsSize(method, ObsConfig{}, N, m.num_objects));
  std::vector<float> mask(std::size_t(E) * N * (K + 2));
  std::vector<int> labels(std::size_t(E) * N * (K + 2), -7);
  std::vector<int> last(std::size_t(E) * N, -2);
  Agreement a;
  for (int t = 0; t < m.episode_steps; ++t) {
    hier.BuildHigher(m, s, obs, mask);
    teacher.Act(m, s, hier, labels);
    hier.Apply(s, labels);
    driver.Act(m, s, actions);
    for (int e = 0; e < E; ++e) {
      for (int i = 0; i < N; ++i) {
        const std::size_t r = std::size_t(e) * N + i;
        for (int k = 0; k < K + 2; ++k) {
          EXPECT_TRUE(labels[r * (K + 2) + k] == 0 || labels[r * (K + 2) + k] == 1);
        }
        a.requests += labels[r * (K + 2) + K];
        a.responses += labels[r * (K + 2) + K + 1];
        policy::RobotInternals in;
        driver.GetInternals(e, i, in);
        const std::span<const double> phi = hier.phi(e, i);
        const bool same = hier.target(e, i) == in.target && teacher.target(e, i) == in.target &&
                          std::vector<double>(phi.begin(), phi.end()) == in.priority;
        a.mismatches += same ? 0 : 1;
        a.switches += last[r] != -2 && last[r] != in.target ? 1 : 0;
        last[r] = in.target;
      }
    }
    ++a.steps;
    sim::Step(m, s, actions, nullptr, {.auto_reset = false});
  }
  return a;
}

TEST(TeacherTest, LabelsGiveTheScriptedPrioritiesAndTargetsWithCommunication) {
  const Agreement a = RunAgainstDriver(Method::kTihdp, true);
  EXPECT_EQ(a.steps, 400);
  EXPECT_EQ(a.mismatches, 0);
  // The episodes exercise what the labels carry: target switches, requests and responses.
  EXPECT_GT(a.switches, 0);
  EXPECT_GT(a.requests, 0);
  EXPECT_GT(a.responses, 0);
}

TEST(TeacherTest, LabelsGiveTheScriptedTargetsWithoutCommunication) {
  const Agreement a = RunAgainstDriver(Method::kTihdpNoCom, false);
  EXPECT_EQ(a.mismatches, 0);
  EXPECT_GT(a.switches, 0);
}

TEST(TeacherTest, OnlyTheTihdpMethods) {
  const model::Model m = MakeModel(2, 1, 0, 0);
  sim::BatchState s(m, {.num_envs = 1, .seed = 1});
  for (const Method method : {Method::kLocal, Method::kGlobal}) {
    try {
      Teacher t(m, method, 0.1, s);
      ADD_FAILURE() << "no throw for " << ToString(method);
    } catch (const std::invalid_argument& e) {
      EXPECT_THAT(e.what(), HasSubstr("method tihdp or tihdp-nocom"));
      EXPECT_THAT(e.what(), HasSubstr(std::string(ToString(method))));
    }
  }
}

TEST(TeacherTest, RejectsAShortLabelBuffer) {
  const model::Model m = MakeModel(2, 1, 0, 0);
  sim::BatchState s(m, {.num_envs = 1, .seed = 1});
  sim::ResetAll(m, s);
  Teacher teacher(m, Method::kTihdp, 0.1, s);
  Hierarchy hier(Method::kTihdp, ObsConfig{}, PriorityConfig{}, 1, 2, 1);
  const std::vector<int> all = {0};
  teacher.Reset(m, s, all);
  hier.Reset(s, all);
  std::vector<int> labels(2 * (ObsConfig{}.k_objects + 2) - 1);
  EXPECT_THROW(teacher.Act(m, s, hier, labels), std::logic_error);
}

}  // namespace
}  // namespace policy
