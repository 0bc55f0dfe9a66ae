// Team sizes from contact mechanics: the arrangement NLP against closed forms and random
// arrangements, its error handling, and the simulator's agreement (the object moves with k_l
// robots placed as the NLP says, not with k_l - 1), for every class of the shipped scenarios
// and for masses near each threshold.

#include "analysis/optimality/team_sizes.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <numbers>
#include <random>
#include <set>
#include <tuple>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "model/builtin_scenarios.h"
#include "sim/step.h"

namespace analysis::optimality {
namespace {

using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

constexpr double kPi = std::numbers::pi;
constexpr double kMuG = 0.4 * 9.81;  // shipped ground friction times gravity

/// Closed form of the file comment of team_sizes.h: F max_{m <= k} S(m).
double ReferenceGoalForce(const ArrangementParams& p, int k) {
  const double R = p.object_radius_m + p.robot_radius_m;
  const double s = 2 * std::asin((p.robot_radius_m + p.robot_clearance_m / 2) / R);
  double best = 0;
  for (int m = 1; m <= k; ++m) {
    double sum = 0;
    for (int j = 0; j < m; ++j) sum += std::max(0.0, std::cos((j - (m - 1) / 2.0) * s));
    best = std::max(best, sum);
  }
  return p.max_force_n * best;
}

/// Every pair of robot centres at least 2 r_r + clearance apart, forces in [0, F], the sums
/// consistent with the angles and forces.
void ExpectValid(const ArrangementParams& p, const ContactArrangement& a) {
  ASSERT_TRUE(a.feasible) << a.ipopt_message;
  ASSERT_EQ(a.contact_angle_rad.size(), static_cast<std::size_t>(a.k));
  ASSERT_EQ(a.force_n.size(), static_cast<std::size_t>(a.k));
  const double R = p.object_radius_m + p.robot_radius_m;
  double g = 0, l = 0;
  for (int i = 0; i < a.k; ++i) {
    EXPECT_GE(a.force_n[i], 0.0);
    EXPECT_LE(a.force_n[i], p.max_force_n);
    EXPECT_GT(a.contact_angle_rad[i], -kPi);
    EXPECT_LE(a.contact_angle_rad[i], kPi);
    g += -a.force_n[i] * std::cos(a.contact_angle_rad[i]);
    l += -a.force_n[i] * std::sin(a.contact_angle_rad[i]);
    for (int j = i + 1; j < a.k; ++j) {
      const double d = R * std::hypot(std::cos(a.contact_angle_rad[i]) - std::cos(a.contact_angle_rad[j]),
                                      std::sin(a.contact_angle_rad[i]) - std::sin(a.contact_angle_rad[j]));
      EXPECT_GE(d, 2 * p.robot_radius_m + p.robot_clearance_m - 1e-6) << "robots " << i << ", " << j;
    }
  }
  EXPECT_NEAR(a.goal_force_n, g, 1e-12);
  EXPECT_NEAR(a.lateral_force_n, l, 1e-12);
}

ArrangementParams Vmas() {  // vmas_transport_like: a 0.5 m package
  ArrangementParams p;
  p.object_radius_m = 0.5;
  return p;
}

TEST(TeamSizesTest, RobotsThatFitAround) {
  EXPECT_EQ(MaxRobotsAround({}), 5);  // 2 pi / 1.0848 rad = 5.79
  EXPECT_EQ(MaxRobotsAround(Vmas()), 12);
  ArrangementParams equal;
  equal.object_radius_m = equal.robot_radius_m = 0.2;  // the hexagonal ring: exactly 6
  EXPECT_EQ(MaxRobotsAround(equal), 6);
  ArrangementParams wide;
  wide.robot_clearance_m = 0.4;  // (0.16 + 0.2) / 0.31 > 1: only one robot can touch
  EXPECT_EQ(MaxRobotsAround(wide), 1);
}

TEST(TeamSizesTest, OneRobotPushesStraightWithItsFullForce) {
  const ContactArrangement a = BestArrangement({}, 1);
  ASSERT_NO_FATAL_FAILURE(ExpectValid({}, a));
  EXPECT_EQ(a.ipopt_status, 0) << a.ipopt_message;
  EXPECT_NEAR(a.goal_force_n, 10.0, 1e-7);
  EXPECT_NEAR(std::abs(a.contact_angle_rad[0]), kPi, 1e-6);
  EXPECT_NEAR(a.lateral_force_n, 0.0, 1e-7);
}

TEST(TeamSizesTest, TwoRobotsSitSideBySideBehind) {
  // Touching each other and the object: centres at pi +- asin(r_r / R), each pushing at
  // asin(r_r / R) off the goal: G = 2 F cos(asin(r_r / R)) = 2 F sqrt(1 - (r_r / R)^2).
  const ArrangementParams p;
  const ContactArrangement a = BestArrangement(p, 2);
  ASSERT_NO_FATAL_FAILURE(ExpectValid(p, a));
  const double half = std::asin(0.16 / 0.31);
  EXPECT_NEAR(a.goal_force_n, 2 * 10 * std::sqrt(1 - (0.16 / 0.31) * (0.16 / 0.31)), 1e-6);
  EXPECT_NEAR(a.goal_force_n, 17.1302, 1e-4);
  EXPECT_NEAR(a.contact_angle_rad[0], -(kPi - half), 1e-6);
  EXPECT_NEAR(a.contact_angle_rad[1], kPi - half, 1e-6);
  EXPECT_NEAR(a.force_n[0], 10.0, 1e-6);
  EXPECT_NEAR(a.force_n[1], 10.0, 1e-6);
}

TEST(TeamSizesTest, MatchesTheClosedFormForEveryTeamThatFits) {
  ArrangementParams equal;
  equal.object_radius_m = equal.robot_radius_m = 0.2;
  ArrangementParams clearance;
  clearance.robot_clearance_m = 0.005;
  ArrangementParams strong;
  strong.max_force_n = 37.5;
  for (const ArrangementParams& p : {ArrangementParams{}, Vmas(), equal, clearance, strong}) {
    const int k_max = MaxRobotsAround(p);
    double previous = 0;
    for (int k = 1; k <= std::min(k_max, 8); ++k) {
      SCOPED_TRACE("r_o " + std::to_string(p.object_radius_m) + ", k " + std::to_string(k));
      const ContactArrangement a = BestArrangement(p, k);
      ASSERT_NO_FATAL_FAILURE(ExpectValid(p, a));
      EXPECT_EQ(a.k_max, k_max);
      EXPECT_NEAR(a.goal_force_n, ReferenceGoalForce(p, k), 1e-6 * p.max_force_n);
      EXPECT_NEAR(a.lateral_force_n, 0.0, 1e-6 * p.max_force_n);
      EXPECT_GE(a.goal_force_n, previous - 1e-7);  // monotonic: an extra robot may idle
      previous = a.goal_force_n;
    }
  }
}

TEST(TeamSizesTest, ShippedGeometryGainsNothingBeyondThreeRobots) {
  const ArrangementParams p;
  const double g3 = 10 * (1 + 2 * std::cos(2 * std::asin(0.16 / 0.31)));
  EXPECT_NEAR(g3, 19.3444, 1e-4);
  for (int k = 3; k <= 5; ++k) EXPECT_NEAR(BestArrangement(p, k).goal_force_n, g3, 1e-6) << k;
}

TEST(TeamSizesTest, PushersAreSymmetricAboutTheRear) {
  for (const ArrangementParams& p : {ArrangementParams{}, Vmas()}) {
    for (int k = 2; k <= 5; ++k) {
      const ContactArrangement a = BestArrangement(p, k);
      ASSERT_TRUE(a.feasible) << a.ipopt_message;
      std::vector<double> offsets;  // pushers' angles from straight behind
      for (int j = 0; j < k; ++j) {
        if (a.force_n[j] > 1e-6) offsets.push_back(std::remainder(a.contact_angle_rad[j] - kPi, 2 * kPi));
      }
      std::vector<double> mirrored = offsets;
      for (double& o : mirrored) o = -o;
      std::sort(offsets.begin(), offsets.end());
      std::sort(mirrored.begin(), mirrored.end());
      ASSERT_EQ(offsets.size(), mirrored.size());
      for (std::size_t j = 0; j < offsets.size(); ++j) EXPECT_NEAR(offsets[j], mirrored[j], 1e-5) << k;
    }
  }
}

TEST(TeamSizesTest, LateralBalanceCostsNothingHere) {
  for (const ArrangementParams& base : {ArrangementParams{}, Vmas()}) {
    ArrangementParams free = base;
    free.balance_lateral = false;
    for (int k = 1; k <= 5; ++k) {
      const ContactArrangement a = BestArrangement(free, k);
      ASSERT_NO_FATAL_FAILURE(ExpectValid(free, a));
      EXPECT_NEAR(a.goal_force_n, BestArrangement(base, k).goal_force_n, 1e-6) << k;
    }
  }
}

TEST(TeamSizesTest, NoRandomArrangementBeatsTheNlp) {
  // Random angle sets that do not overlap, each robot pushing with F if that helps (the best
  // forces for fixed angles without balance): never more than the NLP's optimum.
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> angle(-kPi, kPi);
  ArrangementParams p;
  p.balance_lateral = false;
  const double R = p.object_radius_m + p.robot_radius_m;
  for (int k = 2; k <= 4; ++k) {
    const double best = BestArrangement(p, k).goal_force_n;
    int tried = 0;
    double seen = 0;
    for (int draw = 0; draw < 200000 && tried < 3000; ++draw) {
      std::vector<double> t(k);
      for (double& x : t) x = angle(rng);
      bool ok = true;
      for (int i = 0; i < k && ok; ++i) {
        for (int j = i + 1; j < k && ok; ++j) {
          ok = R * std::hypot(std::cos(t[i]) - std::cos(t[j]), std::sin(t[i]) - std::sin(t[j])) >=
               2 * p.robot_radius_m;
        }
      }
      if (!ok) continue;
      ++tried;
      double g = 0;
      for (double x : t) g += p.max_force_n * std::max(0.0, -std::cos(x));
      seen = std::max(seen, g);
      EXPECT_LE(g, best + 1e-9) << k;
    }
    EXPECT_GT(tried, 1000) << k;
    EXPECT_GT(seen, 0.95 * best) << k;  // the sampling gets close, so the bound is tight
  }
}

TEST(TeamSizesTest, TooManyRobotsAreInfeasibleWithoutASolve) {
  const ContactArrangement a = BestArrangement({}, 6);
  EXPECT_FALSE(a.feasible);
  EXPECT_EQ(a.k, 6);
  EXPECT_EQ(a.k_max, 5);
  EXPECT_EQ(a.starts, 0);
  EXPECT_EQ(a.ipopt_status, -1000);
  EXPECT_TRUE(a.force_n.empty());
  EXPECT_EQ(a.goal_force_n, 0.0);
  EXPECT_THAT(a.ipopt_message, HasSubstr("k = 6 robots do not fit around the object (k_max = 5)"));
}

TEST(TeamSizesTest, AFailedSolveIsReportedNotThrown) {
  ArrangementParams p;
  p.max_ipopt_iterations = 1;
  const ContactArrangement a = BestArrangement(p, 3);
  EXPECT_FALSE(a.feasible);
  EXPECT_EQ(a.ipopt_status, -1);  // Maximum_Iterations_Exceeded
  EXPECT_GT(a.starts, 0);
  EXPECT_EQ(a.starts_accepted, 0);
  EXPECT_THAT(a.ipopt_message, HasSubstr("Maximum_Iterations_Exceeded; 0 of"));
  EXPECT_TRUE(a.contact_angle_rad.empty());
  const TeamSize t = DeriveTeamSize(p, 1.0);  // nothing solved: nothing moves it
  EXPECT_EQ(t.robots_needed, 0);
}

TEST(TeamSizesTest, BadInputNamesTheFieldAndTheValue) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  auto with = [](auto edit) {
    ArrangementParams p;
    edit(p);
    return p;
  };
  EXPECT_THAT([&] { BestArrangement(with([](auto& p) { p.object_radius_m = -0.1; }), 1); },
              ThrowsMessage<std::invalid_argument>(
                  HasSubstr("ArrangementParams.object_radius_m must be positive and finite, got -0.1")));
  EXPECT_THAT([&] { BestArrangement(with([](auto& p) { p.robot_radius_m = 0; }), 1); },
              ThrowsMessage<std::invalid_argument>(
                  HasSubstr("ArrangementParams.robot_radius_m must be positive and finite, got 0")));
  EXPECT_THAT([&] { BestArrangement(with([nan](auto& p) { p.max_force_n = nan; }), 1); },
              ThrowsMessage<std::invalid_argument>(
                  HasSubstr("ArrangementParams.max_force_n must be positive and finite, got nan")));
  EXPECT_THAT([&] { MaxRobotsAround(with([](auto& p) { p.robot_radius_m = 1.0 / 0.0; })); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("robot_radius_m must be positive and finite, got inf")));
  EXPECT_THAT([&] { BestArrangement(with([](auto& p) { p.robot_clearance_m = -0.001; }), 1); },
              ThrowsMessage<std::invalid_argument>(
                  HasSubstr("ArrangementParams.robot_clearance_m must be >= 0 and finite, got -0.001")));
  EXPECT_THAT([&] { BestArrangement(with([](auto& p) { p.max_ipopt_iterations = 0; }), 1); },
              ThrowsMessage<std::invalid_argument>(
                  HasSubstr("ArrangementParams.max_ipopt_iterations must be >= 1, got 0")));
  EXPECT_THAT([&] { BestArrangement({}, 0); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("BestArrangement: k must be >= 1, got 0")));
  EXPECT_THAT([&] { DeriveTeamSize({}, nan); },
              ThrowsMessage<std::invalid_argument>(
                  HasSubstr("DeriveTeamSize: friction_force_n must be >= 0 and finite, got nan")));
  EXPECT_THAT([&] { DeriveTeamSize({}, -2.5); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("friction_force_n must be >= 0 and finite, got -2.5")));
  EXPECT_THAT([&] { DeriveTeamSize({}, 1.0, 0); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("DeriveTeamSize: max_team must be >= 1, got 0")));
  EXPECT_THAT([&] { detail::MaxDerivativeError({}, 2, {1, 2, 3}, 1, {0, 0, 0}); },
              ThrowsMessage<std::invalid_argument>(
                  HasSubstr("x must have 4 entries and lambda 3, got 3 and 3")));
}

TEST(TeamSizesTest, DerivativesAreExact) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(0, 1);
  for (bool balance : {true, false}) {
    ArrangementParams p;
    p.balance_lateral = balance;
    for (int k = 1; k <= 4; ++k) {
      std::vector<double> x(2 * k);
      for (int j = 0; j < k; ++j) {
        x[j] = 2 * kPi * u(rng);
        x[k + j] = u(rng);
      }
      std::vector<double> lambda(detail::NumConstraints(p, k));
      for (double& l : lambda) l = 4 * u(rng) - 2;
      EXPECT_LT(detail::MaxDerivativeError(p, k, x, 0.7, lambda), 1e-6) << k << " " << balance;
    }
  }
}

TEST(TeamSizesTest, TeamSizeIsTheFirstKAboveFriction) {
  const ArrangementParams p;
  const double g1 = 10, g2 = BestArrangement(p, 2).goal_force_n, g3 = BestArrangement(p, 3).goal_force_n;
  const std::vector<std::pair<double, int>> cases = {
      {0.0, 1}, {g1 - 1e-3, 1}, {g1 + 1e-3, 2}, {g2 - 1e-3, 2}, {g2 + 1e-3, 3}, {g3 - 1e-3, 3},
      {g3 + 1e-3, 0}, {78.48, 0}};
  for (const auto& [friction, k] : cases) {
    const TeamSize t = DeriveTeamSize(p, friction);
    EXPECT_EQ(t.robots_needed, k) << friction;
    EXPECT_EQ(t.friction_n, friction);
    EXPECT_EQ(t.k_max, 5);
    EXPECT_EQ(t.k_searched, 5);
    if (k > 0) {
      EXPECT_EQ(t.arrangement.k, k);
      EXPECT_GT(t.arrangement.goal_force_n, friction);
    } else {  // the strongest arrangement searched: three robots
      EXPECT_NEAR(t.arrangement.goal_force_n, g3, 1e-6);
      EXPECT_EQ(t.arrangement.k, 3);
    }
  }
  EXPECT_EQ(DeriveTeamSize(p, g2 + 1e-3, 2).robots_needed, 0);  // 3 needed, only 2 searched
  EXPECT_EQ(DeriveTeamSize(p, g2 + 1e-3, 2).k_searched, 2);
}

TEST(TeamSizesTest, ShippedScenariosAgainstTheCountingRule) {
  const model::Model train = model::Compile(model::LoadScenario("train"));
  EXPECT_EQ(DeriveTeamSizes(train), (std::array<int, 3>{1, 2, 0}));
  EXPECT_EQ(train.class_robots_needed, (std::array<int, 3>{1, 2, 8}));  // heavy: no 8 fit
  const auto detailed = DeriveTeamSizesDetailed(train);
  EXPECT_NEAR(detailed[2].friction_n, 78.48, 1e-4);
  EXPECT_NEAR(detailed[2].arrangement.goal_force_n, 19.3444, 1e-4);
  const model::Model vmas = model::Compile(model::LoadScenario("vmas_transport_like"));
  EXPECT_EQ(DeriveTeamSizes(vmas)[2], 4);  // 31.39 N: 3 robots give 27.65 N, 4 give 34.24 N
  EXPECT_EQ(vmas.class_robots_needed[2], 4);
}

// --- The simulator's agreement. ---

enum class Drive {
  kAlongNormal,  ///< Heading at the object's centre (the NLP's model); idle robots stopped.
  kAlongGoal,    ///< Robots behind the object (cos t < 0) heading +x, the others stopped.
};

struct Push {
  double dx = 0, dy = 0;
};

/// One object of class `cls` and `mass_kg` at the origin (goal at +x), the arrangement's
/// pushing robots touching it, `steps` control steps at full forward speed. Idle robots (the
/// NLP's f = 0; for kAlongGoal those not behind the object) are left out: stopped robots
/// touching the object would only brake it.
Push SimulatePush(model::ScenarioSpec spec, model::WeightClass cls, double mass_kg,
                  const ContactArrangement& a, Drive drive, int steps) {
  std::vector<double> angles;
  EXPECT_TRUE(a.feasible) << a.ipopt_message;
  for (std::size_t j = 0; j < a.contact_angle_rad.size(); ++j) {
    const double t = a.contact_angle_rad[j];
    if (drive == Drive::kAlongNormal ? a.force_n[j] > 1e-6 : std::cos(t) < 0) angles.push_back(t);
  }
  const int k = static_cast<int>(angles.size());
  spec.robots.count = k;
  spec.objects.light = cls == model::WeightClass::kLight ? 1 : 0;
  spec.objects.medium = cls == model::WeightClass::kMedium ? 1 : 0;
  spec.objects.heavy = cls == model::WeightClass::kHeavy ? 1 : 0;
  (cls == model::WeightClass::kLight    ? spec.objects.light_mass_kg
   : cls == model::WeightClass::kMedium ? spec.objects.medium_mass_kg
                                        : spec.objects.heavy_mass_kg) = mass_kg;
  const model::Model m = model::Compile(spec);
  sim::BatchState state(m, {.num_envs = 1, .seed = 1});
  sim::ResetAll(m, state);
  sim::Configuration c;
  const double R = m.object_radius_m + m.robot_radius_m;
  for (double t : angles) {
    c.robot_x.push_back(R * std::cos(t));
    c.robot_y.push_back(R * std::sin(t));
    c.robot_theta.push_back(drive == Drive::kAlongNormal ? t + kPi : 0.0);
  }
  c.object_x = c.object_y = c.goal_y = {0.0};
  c.goal_x = {3.0};
  c.classes = {cls};
  sim::SetConfiguration(m, state, 0, c);
  sim::Actions actions(state);
  for (int j = 0; j < k; ++j) actions.SetContinuous(0, j, m.max_speed_mps, 0.0f);
  for (int s = 0; s < steps; ++s) sim::Step(m, state, actions, nullptr, {.auto_reset = false});
  return {state.object_x(0, 0), state.object_y(0, 0)};
}

// Measured with 5 mm clearance (team_sizes.h): radial pushers break the object loose and move
// it 5.6 to 6.6 mm (k = 2, 3) before they jam, a single robot keeps pushing (1.0 m in 5 s at
// 0.95 of its threshold); below the threshold the object moves at most 3 um. So: "moves" is more
// than 2.5 mm toward the goal (half the clearance) and mostly along it; "does not move" is
// less than 0.1 mm (a 1 cm bound would not tell the two apart here).
constexpr double kClearance = 0.005;
constexpr int kBreakawaySteps = 20;  // 2 s: the jam comes within 0.5 s
constexpr double kMovesM = 0.0025;
constexpr double kStillM = 0.0001;

ArrangementParams SimParams(const model::Model& m) {
  ArrangementParams p;
  p.object_radius_m = m.object_radius_m;
  p.robot_radius_m = m.robot_radius_m;
  p.max_force_n = m.spec.robots.max_push_force_n;
  p.robot_clearance_m = kClearance;
  return p;
}

void ExpectMoves(const Push& r, const std::string& what) {
  EXPECT_GT(r.dx, kMovesM) << what;
  EXPECT_LT(std::abs(r.dy), 0.1 * std::abs(r.dx)) << what;
}

void ExpectStill(const Push& r, const std::string& what) {
  EXPECT_LT(std::hypot(r.dx, r.dy), kStillM) << what << ": moved " << r.dx << ", " << r.dy;
}

/// k_l robots move the object, k_l - 1 do not; for k_l = 0 the pushers of the best k_max
/// arrangement do not, and (if `also_along_goal`: only where the friction exceeds what the
/// robots behind can do that way, see RobotsHeadingToTheGoalPushHarderThanTheModel) neither
/// do they heading along the goal.
void ExpectSimulatorAgrees(const model::ScenarioSpec& spec, model::WeightClass cls, double mass_kg,
                           int k_l, const std::string& what, bool also_along_goal) {
  model::ScenarioSpec probe = spec;
  probe.robots.count = 1;
  const model::Model m = model::Compile(probe);
  const ArrangementParams p = SimParams(m);
  if (k_l == 0) {
    const ContactArrangement a = BestArrangement(p, MaxRobotsAround(p));
    ExpectStill(SimulatePush(spec, cls, mass_kg, a, Drive::kAlongNormal, kBreakawaySteps), what + ", k_max along the normal");
    if (also_along_goal) {
      ExpectStill(SimulatePush(spec, cls, mass_kg, a, Drive::kAlongGoal, kBreakawaySteps),
                  what + ", k_max along the goal");
    }
    return;
  }
  ExpectMoves(SimulatePush(spec, cls, mass_kg, BestArrangement(p, k_l), Drive::kAlongNormal, kBreakawaySteps),
              what + ", k_l = " + std::to_string(k_l));
  if (k_l >= 2) {
    ExpectStill(SimulatePush(spec, cls, mass_kg, BestArrangement(p, k_l - 1), Drive::kAlongNormal, kBreakawaySteps),
                what + ", k_l - 1 = " + std::to_string(k_l - 1));
  }
}

TEST(TeamSizesSimulatorTest, EveryClassOfTheShippedScenarios) {
  // Scenarios that share robot and object parameters share their classes: test each once.
  std::set<std::tuple<float, float, float, float>> seen;
  int tested = 0;
  for (const std::string& name : model::BuiltinScenarioNames()) {
    const model::ScenarioSpec spec = model::LoadScenario(name);
    const model::Model m = model::Compile(spec);
    const std::array<int, 3> k = DeriveTeamSizes(m);
    const int counts[3] = {spec.objects.light, spec.objects.medium, spec.objects.heavy};
    const double masses[3] = {spec.objects.light_mass_kg, spec.objects.medium_mass_kg, spec.objects.heavy_mass_kg};
    for (int c = 0; c < 3; ++c) {
      if (counts[c] == 0) continue;
      if (!seen.insert({m.object_radius_m, m.robot_radius_m, m.class_friction_force_n[c],
                        static_cast<float>(m.spec.robots.max_push_force_n)}).second) {
        continue;
      }
      ++tested;
      ExpectSimulatorAgrees(spec, static_cast<model::WeightClass>(c), masses[c], k[c],
                            name + " " + std::string(model::ToString(static_cast<model::WeightClass>(c))),
                            /*also_along_goal=*/true);
    }
  }
  EXPECT_GE(tested, 4);  // light, medium, heavy of the paper's scenarios; the vmas package
}

TEST(TeamSizesSimulatorTest, OneRobotKeepsPushingALightObject) {
  const model::ScenarioSpec spec = model::LoadScenario("train");
  const ContactArrangement a = BestArrangement(SimParams(model::Compile(spec)), 1);
  const Push r = SimulatePush(spec, model::WeightClass::kLight, 1.0, a, Drive::kAlongNormal, 50);
  EXPECT_GT(r.dx, 1.0);  // measured 1.24 m in 5 s (0.26 m/s top speed)
  EXPECT_LT(std::abs(r.dy), 1e-3);
}

TEST(TeamSizesSimulatorTest, MassesFivePercentAroundEachThreshold) {
  // Thresholds of the ideal geometry (clearance 0): where DeriveTeamSize's k changes.
  const model::ScenarioSpec spec = model::LoadScenario("train");
  const ArrangementParams ideal;
  const double m1 = BestArrangement(ideal, 1).goal_force_n / kMuG;  // 2.548 kg
  const double m2 = BestArrangement(ideal, 2).goal_force_n / kMuG;  // 4.366 kg
  const double m3 = BestArrangement(ideal, 3).goal_force_n / kMuG;  // 4.930 kg
  EXPECT_NEAR(m1, 2.5484, 1e-4);
  EXPECT_NEAR(m2, 4.3655, 1e-4);
  EXPECT_NEAR(m3, 4.9298, 1e-4);
  const std::vector<std::tuple<double, int>> cases = {
      {0.95 * m1, 1}, {1.05 * m1, 2}, {0.95 * m2, 2}, {1.05 * m2, 3}, {0.95 * m3, 3}, {1.05 * m3, 0}};
  for (const auto& [mass, k_expected] : cases) {
    const int k_l = DeriveTeamSize(ideal, mass * kMuG).robots_needed;
    EXPECT_EQ(k_l, k_expected) << mass;
    ExpectSimulatorAgrees(spec, model::WeightClass::kMedium, mass, k_l, "mass " + std::to_string(mass),
                          /*also_along_goal=*/false);
  }
}

TEST(TeamSizesSimulatorTest, BreakawayWithinOnePercentOfTheNlp) {
  // The real margin: against the arrangement's own goal force (the 5 mm clearance the
  // simulator needs), the simulator switches between 0.99 and 1.01 of the threshold mass.
  const model::ScenarioSpec spec = model::LoadScenario("train");
  const ArrangementParams p = SimParams(model::Compile(spec));
  for (int k = 1; k <= 3; ++k) {
    const ContactArrangement a = BestArrangement(p, k);
    const double threshold = a.goal_force_n / kMuG;
    ExpectMoves(SimulatePush(spec, model::WeightClass::kMedium, 0.99 * threshold, a, Drive::kAlongNormal, kBreakawaySteps),
                "k " + std::to_string(k) + " at 0.99");
    ExpectStill(SimulatePush(spec, model::WeightClass::kMedium, 1.01 * threshold, a, Drive::kAlongNormal, kBreakawaySteps),
                "k " + std::to_string(k) + " at 1.01");
  }
}

TEST(TeamSizesSimulatorTest, RobotsHeadingToTheGoalPushHarderThanTheModel) {
  // A finding, pinned: the model's robots push along the contact normal. Differential-drive
  // robots heading along the goal instead deliver F each along it (their wheels take the
  // lateral reaction) and keep pushing: two robots at the NLP's contacts move masses that the
  // NLP says need three, up to 2 F / (mu g) = 5.097 kg.
  const model::ScenarioSpec spec = model::LoadScenario("train");
  const ContactArrangement two = BestArrangement(SimParams(model::Compile(spec)), 2);
  const double m2 = BestArrangement({}, 2).goal_force_n / kMuG;
  const double two_f = 2 * 10.0 / kMuG;
  EXPECT_EQ(DeriveTeamSize({}, 1.05 * m2 * kMuG).robots_needed, 3);
  ExpectStill(SimulatePush(spec, model::WeightClass::kMedium, 1.05 * m2, two, Drive::kAlongNormal, kBreakawaySteps),
              "along the normal");
  const Push r = SimulatePush(spec, model::WeightClass::kMedium, 1.05 * m2, two, Drive::kAlongGoal, 50);
  EXPECT_GT(r.dx, 0.3);  // measured 1.1 m in 5 s
  EXPECT_GT(SimulatePush(spec, model::WeightClass::kMedium, 0.97 * two_f, two, Drive::kAlongGoal, 50).dx, 0.1);
  ExpectStill(SimulatePush(spec, model::WeightClass::kMedium, 1.03 * two_f, two, Drive::kAlongGoal, 50),
              "along the goal at 1.03 of 2 F");
}

}  // namespace
}  // namespace analysis::optimality
