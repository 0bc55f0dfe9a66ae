// The spawn region as a search space (analysis/falsification/search_space.h).

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "analysis/falsification/search_space.h"
#include "model/builtin_scenarios.h"
#include "model/spec_yaml.h"
#include "sim/layout.h"
#include "sim/rng.h"

namespace analysis::falsification {
namespace {

using ::testing::HasSubstr;

std::vector<double> Middle(const SearchSpace& s) {
  std::vector<double> x;
  for (const Dimension& d : s.dimensions()) x.push_back((d.lo + d.hi) / 2);
  return x;
}

int Index(const SearchSpace& s, const std::string& name) {
  for (int k = 0; k < s.size(); ++k) {
    if (s.dimensions()[k].name == name) return k;
  }
  ADD_FAILURE() << "no dimension " << name;
  return 0;
}

TEST(SearchSpace, HasOneDimensionPerFreedomOfTheLayout) {
  const model::Model m = model::Compile(model::LoadScenario("eval_2L1M1H_3R"));
  const SearchSpace s(m);
  // 2 phases, 3 robots x (u, v, heading), 4 objects x (u, v, key).
  EXPECT_EQ(s.size(), 2 + 3 * 3 + 4 * 3);
  EXPECT_EQ(s.dimensions()[0].name, "phase_robots");
  EXPECT_EQ(s.dimensions()[0].hi, 2 * std::numbers::pi);
  const SearchSpace with_masses(m, {.mass_perturbation = 0.2});
  EXPECT_EQ(with_masses.size(), s.size() + 3);
  EXPECT_EQ(with_masses.dimensions().back().name, "mass.heavy");
  EXPECT_EQ(with_masses.dimensions().back().lo, 0.8);

  model::ScenarioSpec fixed = m.spec;
  fixed.layout.random_ring_phase = false;
  fixed.layout.random_heading = false;
  fixed.layout.shuffle_classes = false;
  fixed.layout.robot_offset_max_m = 0;
  const model::Model mf = model::Compile(fixed);
  EXPECT_EQ(SearchSpace(mf).size(), 4 * 2);  // only the object offsets are left
}

TEST(SearchSpace, OffsetsFillTheL1BallOfTheLayout) {
  const model::Model m = model::Compile(model::LoadScenario("eval_2L1M1H_3R"));
  const SearchSpace s(m);
  const double r_max = m.layout.robot_offset_max_m;
  std::vector<double> x = Middle(s);
  x[Index(s, "phase_robots")] = 0;
  const int u = Index(s, "robot0.u"), v = Index(s, "robot0.v");
  auto robot0 = [&](double uu, double vv) {
    x[u] = uu;
    x[v] = vv;
    const sim::Configuration c = s.Decode(x).config;
    return std::pair{c.robot_x[0], c.robot_y[0]};
  };
  const double R = m.layout.robot_ring_radius_m;
  EXPECT_NEAR(robot0(0, 0).first, R, 1e-12);             // the reference point
  EXPECT_NEAR(robot0(1, 1).first, R + r_max, 1e-12);     // front (radially out)
  EXPECT_NEAR(robot0(-1, -1).first, R - r_max, 1e-12);   // back
  EXPECT_NEAR(robot0(1, -1).second, r_max, 1e-12);       // left (tangential)
  EXPECT_NEAR(robot0(-1, 1).second, -r_max, 1e-12);      // right
  sim::Pcg32 rng(3);
  for (int k = 0; k < 1000; ++k) {
    const auto [px, py] = robot0(rng.Uniform(-1, 1), rng.Uniform(-1, 1));
    EXPECT_LE(std::abs(px - R) + std::abs(py), r_max + 1e-12);
  }
}

TEST(SearchSpace, KeysPermuteTheClassesAndDecodeChecksBounds) {
  const model::Model m = model::Compile(model::LoadScenario("eval_2L1M1H_3R"));
  const SearchSpace s(m);
  std::vector<double> x = Middle(s);
  for (int l = 0; l < 4; ++l) x[Index(s, "object" + std::to_string(l) + ".key")] = 1.0 - 0.1 * l;
  const sim::Configuration c = s.Decode(x).config;
  // Object 3 has the smallest key and gets base class 0 (light); object 0 the largest (heavy).
  EXPECT_EQ(c.classes[3], model::WeightClass::kLight);
  EXPECT_EQ(c.classes[2], model::WeightClass::kLight);
  EXPECT_EQ(c.classes[1], model::WeightClass::kMedium);
  EXPECT_EQ(c.classes[0], model::WeightClass::kHeavy);

  x[Index(s, "robot1.heading")] = 4.0;
  EXPECT_THAT([&] { s.Decode(x); }, ::testing::ThrowsMessage<std::invalid_argument>(
                                        HasSubstr("robot1.heading = 4 is outside [")));
  EXPECT_THROW(s.Decode({1.0}), std::invalid_argument);
  model::ScenarioSpec with_initial = m.spec;
  with_initial.initial = sim::ToInitialSpec(m, c);
  EXPECT_THAT([&] { SearchSpace{model::Compile(with_initial)}; },
              ::testing::ThrowsMessage<std::invalid_argument>(HasSubstr("explicit initial configuration")));
  EXPECT_THROW(SearchSpace(m, {.mass_perturbation = 0.95}), std::invalid_argument);
}

TEST(SearchSpace, OverlapIsMeasuredAgainstTheLayoutClearance) {
  const model::Model m = model::Compile(model::LoadScenario("eval_2L1M1H_3R"));
  const SearchSpace s(m);
  std::vector<double> x = Middle(s);
  x[Index(s, "phase_robots")] = 0;
  x[Index(s, "phase_objects")] = 0;
  EXPECT_TRUE(s.Decode(x).feasible());
  // Robot 0 pushed out to 1.5 m and object 0 pulled in to 1.7 m on the same ray: 0.2 m apart,
  // radii 0.16 + 0.15 + clearance 0.01.
  x[Index(s, "robot0.u")] = 1;
  x[Index(s, "robot0.v")] = 1;
  x[Index(s, "object0.u")] = -1;
  x[Index(s, "object0.v")] = -1;
  const Candidate c = s.Decode(x);
  EXPECT_FALSE(c.feasible());
  EXPECT_NEAR(c.overlap_m, 0.16 + 0.15 + 0.01 - 0.2, 1e-6);
}

TEST(SearchSpace, ScenarioReplaysTheCandidate) {
  const model::Model m = model::Compile(model::LoadScenario("eval_3L2M1H_4R"));
  const SearchSpace s(m, {.mass_perturbation = 0.3});
  sim::Pcg32 rng(11);
  std::vector<double> x;
  Candidate c;
  do {
    x.clear();
    for (const Dimension& d : s.dimensions()) x.push_back(rng.Uniform(d.lo, d.hi));
    c = s.Decode(x);
  } while (!c.feasible());
  const model::ScenarioSpec spec = s.Scenario(c, "w", "d");
  const model::Model back =
      model::Compile(model::LoadSpecFromString(model::SaveSpecToString(spec), "w.yaml"));
  const sim::Configuration got = sim::InitialConfiguration(back);
  EXPECT_EQ(got.robot_x, c.config.robot_x);
  EXPECT_EQ(got.robot_theta, c.config.robot_theta);
  EXPECT_EQ(got.object_y, c.config.object_y);
  EXPECT_EQ(got.goal_x, c.config.goal_x);
  EXPECT_EQ(got.classes, c.config.classes);
  EXPECT_EQ(back.spec.objects.medium_mass_kg, m.spec.objects.medium_mass_kg * c.mass_scale[1]);
  EXPECT_NE(c.mass_scale[1], 1.0);
}

}  // namespace
}  // namespace analysis::falsification
