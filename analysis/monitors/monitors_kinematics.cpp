// P5 kinematic consistency: consecutive records agree with the recorded velocities. A pose
// that jumps (a robot "moved 3 m in one step", a corrupted or hand-edited file, a converter
// that mixes up units or frames) passes every other monitor, since P2 reads the recorded
// velocity and P4 one record at a time.
//
// The bound. A control step of h seconds is S sub-steps of dt = h / S; in each the solver
// updates velocities, then moves every body by dt times its velocity v_k (then relaxes
// velocities without moving). So the displacement over the step is sum_k dt v_k, and the
// recorded velocity v_t is the last relaxed one:
//   | (x_t - x_{t-1}) - h v_t | = | sum_k dt (v_k - v_t) | <= h max_k |v_k - v_t| <= 2 h V,
// where V bounds every speed during the step. Contacts are impulsive (a sub-step can change a
// velocity by any amount), so no acceleration bound applies; the speeds, however, are bounded:
// V = max(speed_factor * max_speed_mps, |v_{t-1}|, |v_t|), speed_factor = 2 by default
// (robots keep within their motor limit up to contact shoves, measured 0.14 m/s over 0.26
// m/s; objects move only when pushed). The same holds for headings with the yaw rate
// (W = max(factor * max_yaw_rate, |omega|s) for robots; for objects factor * max_speed /
// object_radius, a disc rolling on a pusher) and the angle difference wrapped to (-pi, pi].
// After a gap in t the bound scales with the elapsed time.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>
#include <vector>

#include "analysis/monitors/monitors.h"

namespace analysis {
namespace {

std::string G4(double x) {
  if (!std::isfinite(x)) return FormatValue(x);
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4g", x);
  return buf;
}

double WrapAngle(double a) { return std::remainder(a, 2 * std::numbers::pi); }

class KinematicsMonitor final : public Monitor {
 public:
  explicit KinematicsMonitor(const MonitorConfig& c) : c_(c) {}
  std::string_view id() const override { return "P5"; }
  std::string_view name() const override { return "kinematics"; }
  std::string_view description() const override {
    return "Consecutive poses agree with the recorded velocities: |dx - h v| and |dtheta - h "
           "omega| within what the sub-stepping allows (no teleports).";
  }
  std::vector<std::string> tags() const override { return {"physics"}; }
  std::string tolerance() const override {
    return "|dx - h v| <= 2 h V + " + G4(c_.kinematic_abs_tol_m) + " m, V = max(" +
           G4(c_.kinematic_speed_factor) + " v_max, |v|)";
  }
  std::string Begin(const RolloutContext& r) override {
    ratio_ = 0;
    m_ = r.model;
    return {};
  }
  std::string NotApplicableReason() const override {
    return "every episode has a single record (nothing to compare)";
  }
  std::string Note() const override {
    return "largest deviation " + G4(ratio_ * 100) + " % of its bound";
  }

  Coverage Observe(const StepContext& ctx, std::vector<Violation>& out) override {
    if (ctx.previous == nullptr) return Coverage::kNone;
    const analysis::trace::StepRecord& s = *ctx.step;
    const analysis::trace::StepRecord& p = *ctx.previous;
    const double h = static_cast<double>(m_->control_dt_s) * (s.t - p.t);
    const double vmax = c_.kinematic_speed_factor * m_->max_speed_mps;
    const double wmax_robot = c_.kinematic_speed_factor * m_->max_yaw_rate_radps;
    const double wmax_object = vmax / std::max(1e-6, static_cast<double>(m_->object_radius_m));
    auto check = [&](int robot, int object, double x0, double y0, double th0, double vx0,
                     double vy0, double w0, double x1, double y1, double th1, double vx1,
                     double vy1, double w1, double wmax) {
      const char* kind = robot >= 0 ? "robot" : "object";
      const int index = robot >= 0 ? robot : object;
      const double V = std::max({vmax, std::hypot(vx0, vy0), std::hypot(vx1, vy1)});
      const double W = std::max({wmax, std::abs(w0), std::abs(w1)});
      const double dev = std::hypot(x1 - x0 - h * vx1, y1 - y0 - h * vy1);
      const double bound = 2 * h * V + c_.kinematic_abs_tol_m;
      const double turn = WrapAngle(th1 - th0);
      const double dev_th = std::abs(turn - h * w1);
      const double bound_th = 2 * h * W + c_.kinematic_abs_tol_rad;
      // Written so that NaN fails: a non-finite pose or velocity is a violation here too.
      if (!(dev <= bound)) {
        out.push_back(ctx.At(
            "P5", robot, object,
            std::string(kind) + " " + std::to_string(index) + " moved " +
                G4(std::hypot(x1 - x0, y1 - y0)) + " m in " + G4(h) +
                " s; its recorded velocity predicts " + G4(h * std::hypot(vx1, vy1)) +
                " m, deviation " + G4(dev) + " m > bound " + G4(bound) + " m",
            {{"dx_m", x1 - x0}, {"dy_m", y1 - y0}, {"vx_mps", vx1}, {"vy_mps", vy1},
             {"deviation_m", dev}, {"bound_m", bound}}));
      } else {
        ratio_ = std::max(ratio_, dev / bound);
      }
      if (!(dev_th <= bound_th)) {
        out.push_back(ctx.At(
            "P5", robot, object,
            std::string(kind) + " " + std::to_string(index) + " turned " + G4(turn) +
                " rad in " + G4(h) + " s; its recorded yaw rate predicts " + G4(h * w1) +
                " rad, deviation " + G4(dev_th) + " rad > bound " + G4(bound_th) + " rad",
            {{"dtheta_rad", turn}, {"omega_radps", w1}, {"deviation_rad", dev_th},
             {"bound_rad", bound_th}}));
      } else {
        ratio_ = std::max(ratio_, dev_th / bound_th);
      }
    };
    for (std::size_t i = 0; i < s.robots.size() && i < p.robots.size(); ++i) {
      const analysis::trace::RobotFrame& a = p.robots[i];
      const analysis::trace::RobotFrame& b = s.robots[i];
      check(static_cast<int>(i), -1, a.x, a.y, a.theta, a.vx, a.vy, a.omega, b.x, b.y, b.theta,
            b.vx, b.vy, b.omega, wmax_robot);
    }
    for (std::size_t l = 0; l < s.objects.size() && l < p.objects.size(); ++l) {
      const analysis::trace::ObjectFrame& a = p.objects[l];
      const analysis::trace::ObjectFrame& b = s.objects[l];
      check(-1, static_cast<int>(l), a.x, a.y, a.theta, a.vx, a.vy, a.omega, b.x, b.y, b.theta,
            b.vx, b.vy, b.omega, wmax_object);
    }
    return Coverage::kFull;
  }

 private:
  MonitorConfig c_;
  const model::Model* m_ = nullptr;
  double ratio_ = 0;  // Largest deviation / bound seen on a passing check.
};

}  // namespace

std::unique_ptr<Monitor> MakeKinematicsMonitor(const MonitorConfig& config) {
  return std::make_unique<KinematicsMonitor>(config);
}

}  // namespace analysis
