// The time model (analysis/optimality/time_model.h) against the simulator: PushObject, the
// scripted controller the oracle drives, runs from explicit configurations (one robot and a
// light object; two robots side by side and a medium object), and the measured delivery times
// are compared with the model's predictions. DISABLED_FitCalibration is the measurement that
// produced the constants of CalibratedTimeModel (run it on demand).

#include "analysis/optimality/time_model.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <random>
#include <vector>

#include <Eigen/Dense>

#include "model/builtin_scenarios.h"
#include "model/model.h"
#include "policy/push_controller.h"
#include "sim/step.h"

namespace analysis::optimality {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// One robot + `objects` light objects, or two robots + one medium object; default
// parameters, long episodes so that every delivery fits.
model::Model CalibrationModel(int robots, int objects = 1) {
  model::ScenarioSpec spec;
  spec.name = robots == 1 ? "calib_1R1L" : "calib_2R1M";
  spec.robots.count = robots;
  spec.objects.light = robots == 1 ? objects : 0;
  spec.objects.medium = robots == 1 ? 0 : 1;
  spec.task.episode_steps = 2000;
  spec.layout.shuffle_classes = false;
  return model::Compile(spec);
}

// Random configurations inside the arena (walls at +-4 m): objects in [-2.4, 2.4]^2 (0.8 m
// apart), each goal 0.6 to 2.6 m away in a uniform direction, within [-3, 3]^2 and 0.5 m from
// the other objects; robots in [-3, 3]^2 with uniform headings, clear of the objects (0.5 m)
// and of each other (0.45 m).
std::vector<sim::Configuration> RandomConfigurations(const model::Model& m, int count,
                                                     std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> uo(-2.4, 2.4), ur(-3.0, 3.0), ud(0.6, 2.6),
      ua(-std::numbers::pi, std::numbers::pi);
  const int M = m.num_objects;
  std::vector<sim::Configuration> out;
  while (static_cast<int>(out.size()) < count) {
    sim::Configuration c;
    bool ok = true;
    for (int l = 0; l < M && ok; ++l) {
      c.object_x.push_back(uo(rng));
      c.object_y.push_back(uo(rng));
      const double d = ud(rng), a = ua(rng);
      c.goal_x.push_back(c.object_x[l] + d * std::cos(a));
      c.goal_y.push_back(c.object_y[l] + d * std::sin(a));
      ok = std::abs(c.goal_x[l]) <= 3.0 && std::abs(c.goal_y[l]) <= 3.0;
      for (int o = 0; o < l && ok; ++o) {
        ok = std::hypot(c.object_x[l] - c.object_x[o], c.object_y[l] - c.object_y[o]) > 0.8 &&
             std::hypot(c.goal_x[l] - c.object_x[o], c.goal_y[l] - c.object_y[o]) > 0.5 &&
             std::hypot(c.goal_x[o] - c.object_x[l], c.goal_y[o] - c.object_y[l]) > 0.5;
      }
      c.classes.push_back(m.base_classes[l]);
    }
    if (!ok) continue;
    for (int i = 0; i < m.num_robots && ok; ++i) {
      const double x = ur(rng), y = ur(rng);
      for (int l = 0; l < M && ok; ++l) ok = std::hypot(x - c.object_x[l], y - c.object_y[l]) > 0.5;
      for (int j = 0; j < i && ok; ++j) ok = std::hypot(x - c.robot_x[j], y - c.robot_y[j]) > 0.45;
      c.robot_x.push_back(x);
      c.robot_y.push_back(y);
      c.robot_theta.push_back(ua(rng));
    }
    if (ok) out.push_back(c);
  }
  return out;
}

// Runs PushObject for every robot on object 0, then (once 0 has been delivered) on object 1,
// and so on (two robots: offsets -+1.025 R by rank, as the prioritized team lays them out),
// and returns each case's time (s) at which the last object was first delivered, NaN if not
// within the episode.
std::vector<double> SimulateDeliveries(const model::Model& m,
                                       const std::vector<sim::Configuration>& configs) {
  const int E = static_cast<int>(configs.size());
  sim::BatchState s(m, {.num_envs = E, .seed = 1});
  for (int e = 0; e < E; ++e) sim::SetConfiguration(m, s, e, configs[e]);
  sim::Actions actions(s);
  std::vector<policy::PushState> ps(static_cast<std::size_t>(E) * m.num_robots);
  const policy::PushParams params;
  std::vector<double> t(E, kNaN);
  std::vector<int> target(E, 0);
  int open = E;
  for (int step = 0; step < m.episode_steps && open > 0; ++step) {
    actions.Clear();
    for (int e = 0; e < E; ++e) {
      if (!std::isnan(t[e])) continue;
      for (int i = 0; i < m.num_robots; ++i) {
        const float offset = (i - 0.5f * (m.num_robots - 1)) * 2.05f * m.robot_radius_m;
        const sim::Command c =
            policy::PushObject(m, s, e, i, target[e], params, ps[e * m.num_robots + i], offset);
        actions.SetContinuous(e, i, c.v_mps, c.omega_radps);
      }
    }
    sim::Step(m, s, actions, nullptr, {.auto_reset = false});
    for (int e = 0; e < E; ++e) {
      if (!std::isnan(t[e]) || !s.delivered(e, target[e])) continue;
      for (int i = 0; i < m.num_robots; ++i) ps[e * m.num_robots + i] = {};
      if (++target[e] == m.num_objects) {
        t[e] = (step + 1) * static_cast<double>(m.control_dt_s);
        --open;
      }
    }
  }
  return t;
}

// The model's delivery time of a configuration (objects in id order, all robots together):
// each coalition starts when its last member has arrived (BuildPlanProblem), then pushes.
double PredictedDelivery(const TimeModel& tm, const model::Model& m, const sim::Configuration& c) {
  sim::BatchState s(m, {.num_envs = 1, .seed = 1});
  sim::SetConfiguration(m, s, 0, c);
  const PlanProblem p = BuildPlanProblem(tm, m, s, 0, m.class_robots_needed);
  std::vector<std::vector<int>> seq(m.num_robots);
  for (auto& v : seq)
    for (int l = 0; l < m.num_objects; ++l) v.push_back(l);
  return EvaluateSchedule(p, seq);
}

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

double Quantile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(q * (v.size() - 1))];
}

// The measurement behind CalibratedTimeModel's constants: 1/v, 1/w, overhead and 1/v_push of
// the alone class by least squares over the light cases; the pair push speed then from the
// medium cases given the travel constants.
TEST(TimeModelTest, DISABLED_FitCalibration) {
  const model::Model m1 = CalibrationModel(1);
  const TimeModel geometry = CalibratedTimeModel(m1);
  const auto c1 = RandomConfigurations(m1, 400, 11);
  const auto t1 = SimulateDeliveries(m1, c1);
  std::vector<int> ok;
  for (int e = 0; e < static_cast<int>(c1.size()); ++e) {
    if (!std::isnan(t1[e])) ok.push_back(e);
  }
  std::printf("light: %zu of %zu delivered\n", ok.size(), c1.size());
  Eigen::MatrixXd A(ok.size(), 4);
  Eigen::VectorXd b(ok.size());
  for (std::size_t r = 0; r < ok.size(); ++r) {
    const sim::Configuration& c = c1[ok[r]];
    const ApproachPath path =
        ApproachPathOf(geometry, {c.robot_x[0], c.robot_y[0], c.robot_theta[0]}, c.object_x[0],
                       c.object_y[0], c.goal_x[0], c.goal_y[0], 1);
    const double d =
        std::hypot(c.goal_x[0] - c.object_x[0], c.goal_y[0] - c.object_y[0]) - m1.goal_radius_m;
    A.row(r) << path.length_m, path.turn_rad, 1.0, d;
    b(r) = t1[ok[r]];
  }
  const Eigen::VectorXd x = A.colPivHouseholderQr().solve(b);
  std::printf(
      "light fit: travel %.4f m/s (%.4f v_max), turn %.4f rad/s (%.4f w_max), overhead "
      "%.3f s, push %.4f m/s (%.4f v_max); rms residual %.3f s\n",
      1 / x(0), 1 / x(0) / m1.max_speed_mps, 1 / x(1), 1 / x(1) / m1.max_yaw_rate_radps, x(2),
      1 / x(3), 1 / x(3) / m1.max_speed_mps, std::sqrt((A * x - b).squaredNorm() / b.size()));

  const model::Model m2 = CalibrationModel(2);
  TimeModel tm2 = CalibratedTimeModel(m2);
  tm2.travel_speed_mps = 1 / x(0);
  tm2.turn_speed_radps = 1 / x(1);
  tm2.approach_overhead_s = x(2);
  const auto c2 = RandomConfigurations(m2, 800, 12);
  const auto t2 = SimulateDeliveries(m2, c2);
  // Pair push speed: least squares of (delivery - last arrival) on the push distance over the
  // delivered cases, then again without the cases that stalled and recovered (slower than
  // 1.5 x the first fit's prediction).
  std::vector<double> dist, rest;
  for (std::size_t e = 0; e < c2.size(); ++e) {
    if (std::isnan(t2[e])) continue;
    const sim::Configuration& c = c2[e];
    double arrive = 0;
    for (int i = 0; i < 2; ++i) {
      arrive = std::max(
          arrive, TravelTime(tm2, ApproachPathOf(
                                      tm2, {c.robot_x[i], c.robot_y[i], c.robot_theta[i]},
                                      c.object_x[0], c.object_y[0], c.goal_x[0], c.goal_y[0], 2)));
    }
    dist.push_back(std::hypot(c.goal_x[0] - c.object_x[0], c.goal_y[0] - c.object_y[0]) -
                   m2.goal_radius_m);
    rest.push_back(t2[e] - arrive);
  }
  auto fit = [&](const std::vector<int>& use) {
    double num = 0, den = 0;
    for (int j : use) num += dist[j] * rest[j], den += dist[j] * dist[j];
    return num / den;  // 1 / v_push
  };
  std::vector<int> all(dist.size());
  for (std::size_t j = 0; j < all.size(); ++j) all[j] = static_cast<int>(j);
  const double inv_all = fit(all);
  std::vector<int> kept;
  for (int j : all) {
    if (rest[j] <= 1.5 * inv_all * dist[j]) kept.push_back(j);
  }
  const double inv = fit(kept);
  std::printf("medium: %zu of %zu delivered, %zu without stall-and-recover\n", dist.size(),
              c2.size(), kept.size());
  std::printf("pair fit: all delivered %.4f m/s (%.4f v_max); kept %.4f m/s (%.4f v_max)\n",
              1 / inv_all, 1 / inv_all / m2.max_speed_mps, 1 / inv, 1 / inv / m2.max_speed_mps);
}

// Predictions against the simulator on configurations other than the fitting ones.
struct Agreement {
  int cases = 0, delivered = 0;
  double median = 0, q90 = 0, max = 0;  // relative errors |pred - sim| / sim, delivered cases
};

Agreement Compare(int robots, int count, std::uint64_t seed, int objects = 1) {
  const model::Model m = CalibrationModel(robots, objects);
  const TimeModel tm = CalibratedTimeModel(m);
  const auto c = RandomConfigurations(m, count, seed);
  const auto t = SimulateDeliveries(m, c);
  std::vector<double> rel;
  for (std::size_t e = 0; e < c.size(); ++e) {
    if (!std::isnan(t[e])) rel.push_back(std::abs(PredictedDelivery(tm, m, c[e]) - t[e]) / t[e]);
  }
  Agreement a;
  a.cases = count;
  a.delivered = static_cast<int>(rel.size());
  if (!rel.empty()) {
    a.median = Median(rel);
    a.q90 = Quantile(rel, 0.9);
    a.max = Quantile(rel, 1.0);
  }
  std::printf(
      "%d robot(s), %d object(s): %d of %d delivered; relative error median %.3f, 90%% "
      "%.3f, max %.3f\n",
      robots, objects, a.delivered, a.cases, a.median, a.q90, a.max);
  return a;
}

// Measured (seed 31): 300 of 300 delivered, median 0.045, 90 % 0.098, max 0.164.
TEST(TimeModelTest, PredictsLightDeliveriesByOneRobot) {
  const Agreement a = Compare(1, 300, 31);
  EXPECT_GE(a.delivered, 297);
  EXPECT_LE(a.median, 0.07);
  EXPECT_LE(a.q90, 0.13);
  EXPECT_LE(a.max, 0.25);
}

// Two light objects one after the other: the second leg starts where the model puts a robot
// after a delivery (between_travel_s). Measured (seed 33): 200 of 200 delivered,
// median 0.031, 90 % 0.065, max 0.161.
TEST(TimeModelTest, PredictsTwoLightDeliveriesInSequence) {
  const Agreement a = Compare(1, 200, 33, 2);
  EXPECT_GE(a.delivered, 198);
  // Starting the second leg at the first object's start instead of its goal gives median
  // 0.062, 90 % 0.143, max 0.269: the bounds tell the two apart.
  EXPECT_LE(a.median, 0.05);
  EXPECT_LE(a.q90, 0.10);
  EXPECT_LE(a.max, 0.25);
}

// The scripted pair push succeeds in a minority of configurations and sometimes stalls
// before it recovers (see CalibratedTimeModel): the model is compared on the delivered ones.
// Measured (seed 32): 90 of 600 delivered, median 0.209, 90 % 0.528, max 0.863 (stalls); so
// only the median is bounded, by 0.30.
TEST(TimeModelTest, PredictsMediumDeliveriesByTwoRobots) {
  const Agreement a = Compare(2, 600, 32);
  EXPECT_GE(a.delivered, 60);
  EXPECT_LE(a.median, 0.30);
}

// A heavy object (not transportable by 4 robots) gets push speed 0 and k = 0; delivered
// objects get k = 0; the others their class's coalition and a positive push time.
TEST(TimeModelTest, HeavyAndDeliveredObjectsAreNotPlanned) {
  const model::Model m = model::Compile(model::LoadScenario("eval_3L2M1H_4R"));
  const TimeModel tm = CalibratedTimeModel(m);
  EXPECT_EQ(tm.push_speed_mps[2], 0.0);
  EXPECT_GT(tm.push_speed_mps[0], tm.push_speed_mps[1]);
  EXPECT_GT(tm.push_speed_mps[1], 0.0);
  sim::BatchState s(m, {.num_envs = 3, .seed = 4});
  sim::ResetAll(m, s);
  sim::Configuration c = sim::GetConfiguration(s, 2);
  int light = -1;
  for (int l = 0; l < m.num_objects; ++l)
    if (c.classes[l] == model::WeightClass::kLight) light = l;
  c.object_x[light] = c.goal_x[light] + 0.05;  // already delivered
  c.object_y[light] = c.goal_y[light];
  sim::SetConfiguration(m, s, 2, c);
  const PlanProblem p = BuildPlanProblem(tm, m, s, 2, m.class_robots_needed);
  ASSERT_EQ(p.start_travel_s.rows(), 4);
  ASSERT_EQ(p.start_travel_s.cols(), 6);
  for (int l = 0; l < m.num_objects; ++l) {
    const int cls = static_cast<int>(c.classes[l]);
    if (l == light || cls == 2) {
      EXPECT_EQ(p.robots_needed[l], 0) << l;
      EXPECT_EQ(p.push_s[l], 0.0) << l;
    } else {
      EXPECT_EQ(p.robots_needed[l], cls + 1) << l;
      const double d = std::hypot(c.goal_x[l] - c.object_x[l], c.goal_y[l] - c.object_y[l]);
      EXPECT_NEAR(p.push_s[l], (d - m.goal_radius_m) / tm.push_speed_mps[cls], 1e-4) << l;
    }
    EXPECT_EQ(p.between_travel_s(l, l), 0.0);
  }
  EXPECT_TRUE((p.start_travel_s.array() >= tm.approach_overhead_s).all());
  const Plan plan = SolveTimeExtendedPlan(p);
  EXPECT_EQ(plan.num_planned, 4);  // 3 light + 2 medium, one light delivered
  EXPECT_EQ(plan.info.status, SolveStatus::kOptimal);

  // A heavy class that 8 robots could move: coalitions above two are not calibrated.
  model::ScenarioSpec big = model::LoadScenario("eval_3L2M1H_4R");
  big.robots.count = 8;
  const model::Model m8 = model::Compile(big);
  ASSERT_TRUE(m8.class_transportable[2]);
  EXPECT_EQ(CalibratedTimeModel(m8).push_speed_mps[2], 0.0);
}

// Plans of the paper's evaluation layouts (and one with six transportable objects) from the
// time model: every one proven optimal; solve times printed (no assertion on wall time).
TEST(TimeModelTest, PlansOfPaperLayoutsAreProvenOptimal) {
  model::ScenarioSpec six = model::LoadScenario("eval_3L2M1H_4R");
  six.name = "six_4L2M_4R";
  six.objects.light = 4;
  six.objects.heavy = 0;
  for (const model::ScenarioSpec& spec :
       {model::LoadScenario("eval_3L2M1H_3R"), model::LoadScenario("eval_3L2M1H_4R"), six}) {
    const model::Model m = model::Compile(spec);
    const TimeModel tm = CalibratedTimeModel(m);
    sim::BatchState s(m, {.num_envs = 64, .seed = 9});
    sim::ResetAll(m, s);
    std::vector<double> secs;
    for (int e = 0; e < s.num_envs(); ++e) {
      const Plan plan = SolveTimeExtendedPlan(BuildPlanProblem(tm, m, s, e, m.class_robots_needed));
      EXPECT_EQ(plan.info.status, SolveStatus::kOptimal) << spec.name << " env " << e;
      EXPECT_EQ(plan.num_planned, m.num_transportable);
      EXPECT_GT(plan.makespan_s, 0);
      secs.push_back(plan.info.seconds);
    }
    std::printf("%s: 64 layouts, solve time median %.4f s, max %.4f s\n", spec.name.c_str(),
                Median(secs), Quantile(secs, 1.0));
  }
}

// The path follows PushObject's waypoints: straight from behind, around the object from the
// front.
TEST(TimeModelTest, ApproachPathGeometry) {
  const model::Model m = CalibrationModel(1);
  const TimeModel tm = CalibratedTimeModel(m);
  // Object at the origin, goal 2 m along +x; pushing position at x = -0.39.
  const ApproachPath behind = ApproachPathOf(tm, {-2.0, 0.0, 0.0}, 0, 0, 2, 0, 1);
  EXPECT_FALSE(behind.detour);
  EXPECT_NEAR(behind.length_m, 2.0 - tm.pushing_distance_m, 1e-12);
  EXPECT_NEAR(behind.turn_rad, 0.0, 1e-12);
  EXPECT_NEAR(TravelTime(tm, behind),
              behind.length_m / tm.travel_speed_mps + tm.approach_overhead_s, 1e-12);
  const ApproachPath turned = ApproachPathOf(tm, {-2.0, 0.0, std::numbers::pi}, 0, 0, 2, 0, 1);
  EXPECT_NEAR(turned.turn_rad, std::numbers::pi, 1e-12);
  // In front, slightly left: detour on the left, (0.46, -0.31) from the object.
  const ApproachPath front = ApproachPathOf(tm, {1.0, 0.1, 0.0}, 0, 0, 2, 0, 1);
  EXPECT_TRUE(front.detour);
  const double wx = -tm.detour_back_m, wy = tm.detour_lateral_m;
  EXPECT_NEAR(front.length_m,
              std::hypot(wx - 1.0, wy - 0.1) + std::hypot(-tm.pushing_distance_m - wx, -wy), 1e-12);
  EXPECT_NEAR(tm.pushing_distance_m, 0.16 + 0.15 + 0.08, 1e-6);
  EXPECT_NEAR(tm.pair_pushing_distance_m, std::sqrt(0.31 * 0.31 - 0.164 * 0.164) + 0.08, 1e-6);
}

TEST(TimeModelTest, BadInputIsNamed) {
  const model::Model m = CalibrationModel(1);
  sim::BatchState s(m, {.num_envs = 2, .seed = 1});
  sim::ResetAll(m, s);
  TimeModel tm = CalibratedTimeModel(m);
  EXPECT_THAT([&] { BuildPlanProblem(tm, m, s, 2, m.class_robots_needed); },
              ::testing::ThrowsMessage<std::invalid_argument>(
                  ::testing::HasSubstr("env 2 out of range [0, 2)")));
  tm.travel_speed_mps = 0;
  EXPECT_THAT([&] { BuildPlanProblem(tm, m, s, 0, m.class_robots_needed); },
              ::testing::ThrowsMessage<std::invalid_argument>(::testing::HasSubstr(
                  "TimeModel::travel_speed_mps must be finite and > 0, got 0")));
  tm = CalibratedTimeModel(m);
  tm.push_speed_mps[1] = kNaN;
  EXPECT_THAT([&] { BuildPlanProblem(tm, m, s, 0, m.class_robots_needed); },
              ::testing::ThrowsMessage<std::invalid_argument>(::testing::HasSubstr(
                  "TimeModel::push_speed_mps[1] must be finite and >= 0, got nan")));
}

}  // namespace
}  // namespace analysis::optimality
