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

#include "model/model.h"
#include "policy/push_controller.h"
#include "sim/step.h"

namespace analysis::optimality {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// One robot + one light object, or two robots + one medium object; default parameters, long
// episodes so that every delivery fits.
model::Model CalibrationModel(int robots) {
  model::ScenarioSpec spec;
  spec.name = robots == 1 ? "calib_1R1L" : "calib_2R1M";
  spec.robots.count = robots;
  spec.objects.light = robots == 1 ? 1 : 0;
  spec.objects.medium = robots == 1 ? 0 : 1;
  spec.task.episode_steps = 2000;
  spec.layout.shuffle_classes = false;
  return model::Compile(spec);
}

// Random configurations inside the arena (walls at +-4 m): object in [-2.4, 2.4]^2, goal 0.6 to
// 2.6 m away in a uniform direction and within [-3, 3]^2, robots in [-3, 3]^2 with uniform
// headings, clear of the object (0.5 m) and of each other (0.45 m).
std::vector<sim::Configuration> RandomConfigurations(const model::Model& m, int count,
                                                     std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> uo(-2.4, 2.4), ur(-3.0, 3.0), ud(0.6, 2.6),
      ua(-std::numbers::pi, std::numbers::pi);
  std::vector<sim::Configuration> out;
  while (static_cast<int>(out.size()) < count) {
    sim::Configuration c;
    c.object_x = {uo(rng)};
    c.object_y = {uo(rng)};
    const double d = ud(rng), a = ua(rng);
    c.goal_x = {c.object_x[0] + d * std::cos(a)};
    c.goal_y = {c.object_y[0] + d * std::sin(a)};
    if (std::abs(c.goal_x[0]) > 3.0 || std::abs(c.goal_y[0]) > 3.0) continue;
    c.classes = {m.base_classes[0]};
    bool ok = true;
    for (int i = 0; i < m.num_robots && ok; ++i) {
      const double x = ur(rng), y = ur(rng);
      ok = std::hypot(x - c.object_x[0], y - c.object_y[0]) > 0.5;
      for (int j = 0; j < i && ok; ++j) ok = std::hypot(x - c.robot_x[j], y - c.robot_y[j]) > 0.45;
      c.robot_x.push_back(x);
      c.robot_y.push_back(y);
      c.robot_theta.push_back(ua(rng));
    }
    if (ok) out.push_back(c);
  }
  return out;
}

// Runs PushObject for every robot on object 0 (two robots: offsets -+1.025 R by rank, as the
// prioritized team lays them out) and returns each case's delivery time (s), NaN if it was not
// delivered within the episode.
std::vector<double> SimulateDeliveries(const model::Model& m,
                                       const std::vector<sim::Configuration>& configs) {
  const int E = static_cast<int>(configs.size());
  sim::BatchState s(m, {.num_envs = E, .seed = 1});
  for (int e = 0; e < E; ++e) sim::SetConfiguration(m, s, e, configs[e]);
  sim::Actions actions(s);
  std::vector<policy::PushState> ps(static_cast<std::size_t>(E) * m.num_robots);
  const policy::PushParams params;
  std::vector<double> t(E, kNaN);
  int open = E;
  for (int step = 0; step < m.episode_steps && open > 0; ++step) {
    actions.Clear();
    for (int e = 0; e < E; ++e) {
      if (!std::isnan(t[e])) continue;
      for (int i = 0; i < m.num_robots; ++i) {
        const float offset = (i - 0.5f * (m.num_robots - 1)) * 2.05f * m.robot_radius_m;
        const sim::Command c =
            policy::PushObject(m, s, e, i, 0, params, ps[e * m.num_robots + i], offset);
        actions.SetContinuous(e, i, c.v_mps, c.omega_radps);
      }
    }
    sim::Step(m, s, actions, nullptr, {.auto_reset = false});
    for (int e = 0; e < E; ++e) {
      if (std::isnan(t[e]) && s.delivered(e, 0)) {
        t[e] = (step + 1) * static_cast<double>(m.control_dt_s);
        --open;
      }
    }
  }
  return t;
}

// The model's delivery time of a configuration: the coalition starts when its last member
// has arrived (BuildPlanProblem from the configuration), then pushes.
double PredictedDelivery(const TimeModel& tm, const model::Model& m, const sim::Configuration& c) {
  sim::BatchState s(m, {.num_envs = 1, .seed = 1});
  sim::SetConfiguration(m, s, 0, c);
  const PlanProblem p = BuildPlanProblem(tm, m, s, 0, m.class_robots_needed);
  return p.start_travel_s.col(0).maxCoeff() + p.push_s[0];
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
    const ApproachPath path = ApproachPathOf(geometry, {c.robot_x[0], c.robot_y[0], c.robot_theta[0]},
                                             c.object_x[0], c.object_y[0], c.goal_x[0], c.goal_y[0], 1);
    const double d = std::hypot(c.goal_x[0] - c.object_x[0], c.goal_y[0] - c.object_y[0]) -
                     m1.goal_radius_m;
    A.row(r) << path.length_m, path.turn_rad, 1.0, d;
    b(r) = t1[ok[r]];
  }
  const Eigen::VectorXd x = A.colPivHouseholderQr().solve(b);
  std::printf("light fit: travel %.4f m/s (%.4f v_max), turn %.4f rad/s (%.4f w_max), overhead "
              "%.3f s, push %.4f m/s (%.4f v_max); rms residual %.3f s\n",
              1 / x(0), 1 / x(0) / m1.max_speed_mps, 1 / x(1), 1 / x(1) / m1.max_yaw_rate_radps,
              x(2), 1 / x(3), 1 / x(3) / m1.max_speed_mps,
              std::sqrt((A * x - b).squaredNorm() / b.size()));

  const model::Model m2 = CalibrationModel(2);
  TimeModel tm2 = CalibratedTimeModel(m2);
  tm2.travel_speed_mps = 1 / x(0);
  tm2.turn_speed_radps = 1 / x(1);
  tm2.approach_overhead_s = x(2);
  const auto c2 = RandomConfigurations(m2, 400, 12);
  const auto t2 = SimulateDeliveries(m2, c2);
  std::vector<int> ok2;
  for (int e = 0; e < static_cast<int>(c2.size()); ++e) {
    if (!std::isnan(t2[e])) ok2.push_back(e);
  }
  std::printf("medium: %zu of %zu delivered\n", ok2.size(), c2.size());
  Eigen::MatrixXd A2(ok2.size(), 2);
  Eigen::VectorXd b2(ok2.size());
  for (std::size_t r = 0; r < ok2.size(); ++r) {
    const sim::Configuration& c = c2[ok2[r]];
    double arrive = 0;
    for (int i = 0; i < 2; ++i) {
      arrive = std::max(arrive, TravelTime(tm2, ApproachPathOf(tm2, {c.robot_x[i], c.robot_y[i], c.robot_theta[i]},
                                                               c.object_x[0], c.object_y[0], c.goal_x[0],
                                                               c.goal_y[0], 2)));
    }
    const double d = std::hypot(c.goal_x[0] - c.object_x[0], c.goal_y[0] - c.object_y[0]) -
                     m2.goal_radius_m;
    A2.row(r) << d, 1.0;
    b2(r) = t2[ok2[r]] - arrive;
  }
  const Eigen::VectorXd x2 = A2.colPivHouseholderQr().solve(b2);
  std::printf("pair fit: push %.4f m/s (%.4f v_max), extra overhead %.3f s; rms residual %.3f s\n",
              1 / x2(0), 1 / x2(0) / m2.max_speed_mps, x2(1),
              std::sqrt((A2 * x2 - b2).squaredNorm() / b2.size()));
  // Without the intercept:
  const double only = A2.col(0).dot(b2) / A2.col(0).squaredNorm();
  std::printf("pair fit without intercept: push %.4f m/s (%.4f v_max)\n", 1 / only,
              1 / only / m2.max_speed_mps);
}

}  // namespace
}  // namespace analysis::optimality
namespace analysis::optimality {
namespace {
TEST(TimeModelTest, DISABLED_Diag) {
  const model::Model m = CalibrationModel(2);
  auto c2 = RandomConfigurations(m, 200, 12);
  for (auto& c : c2) {
    const double ux0 = c.goal_x[0] - c.object_x[0], uy0 = c.goal_y[0] - c.object_y[0];
    const double d = std::hypot(ux0, uy0), ux = ux0 / d, uy = uy0 / d;
    const double o = 1.025 * m.robot_radius_m, back = std::sqrt(0.31 * 0.31 - o * o) + 0.08;
    for (int i = 0; i < 2; ++i) {
      const double side = i == 0 ? -1 : 1;
      c.robot_x[i] = c.object_x[0] - back * ux - side * o * uy;
      c.robot_y[i] = c.object_y[0] - back * uy + side * o * ux;
      c.robot_theta[i] = std::atan2(uy, ux);
    }
  }
  const auto t = SimulateDeliveries(m, c2);
  int ok = 0;
  for (double x : t) ok += !std::isnan(x);
  std::printf("lined-up pairs: %d of %zu delivered\n", ok, t.size());
}
}  // namespace
}  // namespace analysis::optimality
