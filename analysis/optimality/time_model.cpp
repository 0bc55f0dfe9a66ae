#include "analysis/optimality/time_model.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

#include "policy/push_controller.h"

namespace analysis::optimality {
namespace {

double Wrap(double a) {
  constexpr double kPi = std::numbers::pi;
  a = std::remainder(a, 2 * kPi);  // in [-pi, pi]
  return a;
}

// Lateral offset of each of two robots pushing side by side: (rank - 1/2) * 2.05 R
// (policy/prioritized_team.cpp).
double PairOffset(const model::Model& m) { return 0.5 * 2.05 * m.robot_radius_m; }

void RequirePositive(double v, const char* field) {
  if (!(v > 0) || !std::isfinite(v)) {
    throw std::invalid_argument(std::string("BuildPlanProblem: TimeModel::") + field +
                                " must be finite and > 0, got " + std::to_string(v));
  }
}

}  // namespace

// Calibration (tests/analysis/optimality/time_model_test.cpp, DISABLED_FitCalibration; rerun
// with --gtest_also_run_disabled_tests --gtest_filter='*FitCalibration'): PushObject drives
// every robot from explicit configurations, with the default scenario parameters (TurtleBot3:
// 0.26 m/s, 1.82 rad/s, R = 0.16 m; objects r = 0.15 m, light 1 kg, medium 3.5 kg, ground
// friction 0.4; goal radius 0.1 m; 10 Hz control); delivery time = end of the first control
// step after which the object is within the goal radius. Configurations: object uniform in
// [-2.4, 2.4]^2, goal 0.6 to 2.6 m away in a uniform direction (inside [-3, 3]^2), robots
// uniform in [-3, 3]^2 with uniform headings, >= 0.5 m from the object, >= 0.45 m apart.
//  (1) One robot + one light object, 400 configurations (seed 11), all delivered. Least
//      squares of the delivery time on (path length, turning angle, 1, push distance):
//      travel 0.2654 m/s (1.0207 v_max: the controller cuts the detour's corner), turning
//      1.633 rad/s (0.8975 w_max), overhead 3.51 s (slowing down at the standoff point, lining
//      up, closing the 8 cm standoff), push 0.2202 m/s (0.8469 v_max: steering back onto the
//      line); rms residual 1.23 s over deliveries of 8 to 40 s.
//  (2) Two robots side by side (offsets -+1.025 R by rank, as policy/prioritized_team.cpp) +
//      one medium object, 800 configurations (seed 12), travel constants from (1). Only 135
//      were delivered within 200 s: the pair often ends up pushing against each other across
//      the object and stalls (robots started lined up behind it: 61 of 200 delivered), a
//      limitation of the scripted controller, not of this model. Least squares of (delivery -
//      last member's arrival) on the push distance: 0.070 m/s over all 135, dominated by 32
//      that stalled and recovered (slower than 1.5 x that fit's prediction); without them
//      (103 cases) 0.1571 m/s = 0.6041 v_max, the constant used: the model predicts pushes
//      that succeed, and a plan's makespan assumes every planned object is delivered.
// Constants scale with the robot's top speed and yaw rate (the fit is for the defaults).
TimeModel CalibratedTimeModel(const model::Model& m) {
  return CalibratedTimeModel(m, m.class_robots_needed);
}

TimeModel CalibratedTimeModel(const model::Model& m,
                              const std::array<int, model::kNumWeightClasses>& robots_needed) {
  constexpr double kTravelSpeedFactor = 1.0207;  // x max_speed_mps
  constexpr double kTurnSpeedFactor = 0.8975;    // x max_yaw_rate_radps
  constexpr double kApproachOverheadS = 3.51;
  constexpr double kPushSpeedFactorAlone = 0.8469;  // x max_speed_mps, class needing 1 robot
  constexpr double kPushSpeedFactorPair = 0.6041;   // x max_speed_mps, class needing 2 robots
  const policy::PushParams push;
  TimeModel tm;
  const double contact = static_cast<double>(m.robot_radius_m) + m.object_radius_m;
  const double standoff = push.standoff_m;
  const double o = PairOffset(m);
  tm.travel_speed_mps = kTravelSpeedFactor * m.max_speed_mps;
  tm.turn_speed_radps = kTurnSpeedFactor * m.max_yaw_rate_radps;
  tm.approach_overhead_s = kApproachOverheadS;
  tm.contact_distance_m = contact;
  tm.pushing_distance_m = contact + standoff;
  tm.pair_pushing_distance_m = std::sqrt(std::max(contact * contact - o * o, 0.0)) + standoff;
  tm.behind_threshold_m = 0.8 * contact;
  tm.detour_lateral_m = contact + 0.15;
  tm.detour_back_m = contact;
  tm.goal_radius_m = m.goal_radius_m;
  for (int c = 0; c < model::kNumWeightClasses; ++c) {
    const int k = robots_needed[c];
    double v = 0;
    // Only coalitions of one and two were measured; a class needing more robots (a heavy
    // class in a team of >= 8) would be pushed by a row the scripted offsets do not lay out
    // (they are clamped at 0.9 of the contact distance), so it is left out rather than given
    // an unmeasured speed.
    if (m.class_transportable[c] && k == 1) v = kPushSpeedFactorAlone * m.max_speed_mps;
    if (m.class_transportable[c] && k == 2) v = kPushSpeedFactorPair * m.max_speed_mps;
    tm.push_speed_mps[c] = v;
  }
  return tm;
}

ApproachPath ApproachPathOf(const TimeModel& tm, const Pose2& X_WR, double zx, double zy, double gx,
                            double gy, int coalition) {
  double ux = gx - zx, uy = gy - zy;
  const double d = std::hypot(ux, uy);
  if (d > 1e-9) {
    ux /= d;
    uy /= d;
  } else {
    ux = 1;
    uy = 0;
  }
  const double px = -uy, py = ux;  // left of the push direction
  const double b = coalition >= 2 ? tm.pair_pushing_distance_m : tm.pushing_distance_m;
  const double rx = X_WR.x - zx, ry = X_WR.y - zy;
  const double along = rx * ux + ry * uy;
  const double lateral = rx * px + ry * py;
  std::vector<std::pair<double, double>> pts{{X_WR.x, X_WR.y}};
  ApproachPath path;
  if (along > -tm.behind_threshold_m) {
    const double side = lateral >= 0 ? 1.0 : -1.0;
    pts.emplace_back(zx + side * tm.detour_lateral_m * px - tm.detour_back_m * ux,
                     zy + side * tm.detour_lateral_m * py - tm.detour_back_m * uy);
    path.detour = true;
  }
  pts.emplace_back(zx - b * ux, zy - b * uy);
  double heading = X_WR.theta;
  for (std::size_t j = 1; j < pts.size(); ++j) {
    const double dx = pts[j].first - pts[j - 1].first, dy = pts[j].second - pts[j - 1].second;
    const double len = std::hypot(dx, dy);
    path.length_m += len;
    if (len < 0.04) continue;  // PushObject's arrival tolerance: no turn toward it
    const double dir = std::atan2(dy, dx);
    path.turn_rad += std::abs(Wrap(dir - heading));
    heading = dir;
  }
  path.turn_rad += std::abs(Wrap(std::atan2(uy, ux) - heading));
  return path;
}

double TravelTime(const TimeModel& tm, const ApproachPath& path) {
  return path.length_m / tm.travel_speed_mps + path.turn_rad / tm.turn_speed_radps +
         tm.approach_overhead_s;
}

PlanProblem BuildPlanProblem(const TimeModel& tm, const model::Model& m, const sim::BatchState& s,
                             int env,
                             const std::array<int, model::kNumWeightClasses>& robots_needed) {
  s.CheckModel(m);
  if (env < 0 || env >= s.num_envs()) {
    throw std::invalid_argument("BuildPlanProblem: env " + std::to_string(env) +
                                " out of range [0, " + std::to_string(s.num_envs()) + ")");
  }
  RequirePositive(tm.travel_speed_mps, "travel_speed_mps");
  RequirePositive(tm.turn_speed_radps, "turn_speed_radps");
  for (int c = 0; c < model::kNumWeightClasses; ++c) {
    if (!(tm.push_speed_mps[c] >= 0) || !std::isfinite(tm.push_speed_mps[c])) {
      throw std::invalid_argument("BuildPlanProblem: TimeModel::push_speed_mps[" +
                                  std::to_string(c) + "] must be finite and >= 0, got " +
                                  std::to_string(tm.push_speed_mps[c]));
    }
  }
  const int N = m.num_robots, M = m.num_objects;
  PlanProblem p;
  p.start_travel_s.resize(N, M);
  p.between_travel_s.resize(M, M);
  p.push_s.assign(M, 0.0);
  p.robots_needed.assign(M, 0);
  std::vector<double> zx(M), zy(M), gx(M), gy(M);
  for (int l = 0; l < M; ++l) {
    zx[l] = s.object_x(env, l);
    zy[l] = s.object_y(env, l);
    gx[l] = s.goal_x(env, l);
    gy[l] = s.goal_y(env, l);
    const int c = static_cast<int>(s.true_class(env, l));
    const double speed = tm.push_speed_mps[c];
    if (s.delivered(env, l) || speed <= 0) continue;
    p.robots_needed[l] = robots_needed[c];
    p.push_s[l] =
        std::max(0.0, std::hypot(gx[l] - zx[l], gy[l] - zy[l]) - tm.goal_radius_m) / speed;
  }
  const auto coalition = [&](int l) { return std::max(p.robots_needed[l], 1); };
  for (int i = 0; i < N; ++i) {
    const Pose2 X_WR{s.robot_x(env, i), s.robot_y(env, i), s.robot_theta(env, i)};
    for (int l = 0; l < M; ++l) {
      p.start_travel_s(i, l) =
          TravelTime(tm, ApproachPathOf(tm, X_WR, zx[l], zy[l], gx[l], gy[l], coalition(l)));
    }
  }
  const double standoff = tm.pushing_distance_m - tm.contact_distance_m;
  for (int a = 0; a < M; ++a) {
    double ux = gx[a] - zx[a], uy = gy[a] - zy[a];
    const double d = std::hypot(ux, uy);
    if (d > 1e-9) {
      ux /= d;
      uy /= d;
    } else {
      ux = 1;
      uy = 0;
    }
    const double reach =
        (coalition(a) >= 2 ? tm.pair_pushing_distance_m : tm.pushing_distance_m) - standoff;
    const double back = tm.goal_radius_m + reach;
    const Pose2 X_WR{gx[a] - back * ux, gy[a] - back * uy, std::atan2(uy, ux)};
    for (int b = 0; b < M; ++b) {
      p.between_travel_s(a, b) =
          a == b
              ? 0.0
              : TravelTime(tm, ApproachPathOf(tm, X_WR, zx[b], zy[b], gx[b], gy[b], coalition(b)));
    }
  }
  return p;
}

}  // namespace analysis::optimality
