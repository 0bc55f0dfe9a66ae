// Physics and task-layer monitors, P1..P4, T1, T2: what the simulator promises about every
// recorded state, checked from the recorded numbers alone (poses, velocities, commands, flags,
// rewards) and the geometry in the header. Limits that only the scenario knows (max speed and
// yaw rate, wheel track, contact margin) come from the model compiled from the header's
// scenario_yaml; without it P2 and P3 are not applicable.
//
// The simulator runs in float and records doubles (exact conversions); every tolerance below
// is about float rounding except where contacts are involved, see MonitorConfig.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>
#include <vector>

#include "analysis/monitors/monitors.h"

namespace analysis {
namespace {

using Values = std::vector<std::pair<std::string, double>>;

// Lengths and speeds in messages: 6 significant digits. The float simulator has ~7, so more
// digits would only show float noise (a 0.16 m radius is 0.159999996); the violation's values
// keep the exact numbers.
std::string G6(double x) {
  if (!std::isfinite(x)) return FormatValue(x);
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", x);
  return buf;
}
std::string M(double x) { return G6(x) + " m"; }
std::string Mps(double x) { return G6(x) + " m/s"; }
std::string Radps(double x) { return G6(x) + " rad/s"; }
// T1 judges distances to 1e-6 m of D: it needs more digits than G6 gives.
std::string M9(double x) { return FormatValue(x) + " m"; }

// --- P1: poses and velocities finite. ---
class FiniteStateMonitor final : public Monitor {
 public:
  std::string_view id() const override { return "P1"; }
  std::string_view name() const override { return "finite-state"; }
  std::string_view description() const override {
    return "Robot and object poses and velocities are finite (the subset of I4 the physics "
           "owns).";
  }
  std::vector<std::string> tags() const override { return {"physics"}; }
  std::string tolerance() const override { return "none: NaN and +-inf are violations"; }
  std::string Begin(const RolloutContext&) override { return {}; }
  std::string NotApplicableReason() const override { return "no robots or objects"; }

  Coverage Observe(const StepContext& ctx, std::vector<Violation>& out) override {
    const analysis::trace::StepRecord& s = *ctx.step;
    auto check = [&](const char* kind, int robot, int object, int index, double x, double y,
                     double theta, double vx, double vy, double omega) {
      const double v[6] = {x, y, theta, vx, vy, omega};
      static constexpr const char* kNames[6] = {"x", "y", "theta", "vx", "vy", "omega"};
      std::string bad;
      Values values;
      for (int k = 0; k < 6; ++k) {
        if (std::isfinite(v[k])) continue;
        bad += (bad.empty() ? "" : ", ") + std::string(kNames[k]) + " = " + FormatValue(v[k]);
        values.emplace_back(kNames[k], v[k]);
      }
      if (bad.empty()) return;
      out.push_back(ctx.At("P1", robot, object,
                           std::string(kind) + " " + std::to_string(index) + ": " + bad,
                           std::move(values)));
    };
    for (int i = 0; i < static_cast<int>(s.robots.size()); ++i) {
      const analysis::trace::RobotFrame& r = s.robots[i];
      check("robot", i, -1, i, r.x, r.y, r.theta, r.vx, r.vy, r.omega);
    }
    for (int l = 0; l < static_cast<int>(s.objects.size()); ++l) {
      const analysis::trace::ObjectFrame& o = s.objects[l];
      check("object", -1, l, l, o.x, o.y, o.theta, o.vx, o.vy, o.omega);
    }
    return s.robots.empty() && s.objects.empty() ? Coverage::kNone : Coverage::kFull;
  }
};

// Smallest gap between robot i's disc and any other disc or wall of the record (negative:
// overlap). NaN if a position involved is not finite.
double RobotClearance(const analysis::trace::RolloutHeader& h, const analysis::trace::StepRecord& s, int i) {
  const double rr = h.robot_radius_m, ro = h.object_radius_m, L = h.arena_half_extent_m;
  const analysis::trace::RobotFrame& me = s.robots[i];
  double c = std::min({L - rr - me.x, L - rr + me.x, L - rr - me.y, L - rr + me.y});
  for (int j = 0; j < static_cast<int>(s.robots.size()); ++j) {
    if (j == i) continue;
    c = std::min(c, std::hypot(s.robots[j].x - me.x, s.robots[j].y - me.y) - 2 * rr);
  }
  for (const analysis::trace::ObjectFrame& o : s.objects) {
    c = std::min(c, std::hypot(o.x - me.x, o.y - me.y) - rr - ro);
  }
  // std::min drops a NaN second argument: look at the inputs instead.
  bool finite = std::isfinite(me.x) && std::isfinite(me.y);
  for (const analysis::trace::RobotFrame& r : s.robots)
    finite = finite && std::isfinite(r.x) && std::isfinite(r.y);
  for (const analysis::trace::ObjectFrame& o : s.objects)
    finite = finite && std::isfinite(o.x) && std::isfinite(o.y);
  return finite ? c : std::nan("");
}

// Which robots were free of contacts during the step that led to record t: clearance above
// the threshold at records t - 1 and t. The first record of an episode counts as free if it
// is at t = 0 (the initial state is at rest, commands zero); after a gap in t nothing is known.
class FreeRobots {
 public:
  void Compute(const StepContext& ctx, double threshold) {
    const analysis::trace::StepRecord& s = *ctx.step;
    const analysis::trace::RolloutHeader& h = *ctx.rollout->header;
    const int N = static_cast<int>(s.robots.size());
    free_.assign(N, 0);
    clearance_.assign(N, 0.0);
    const bool contiguous = ctx.previous ? ctx.previous->t == s.t - 1 : s.t == 0;
    for (int i = 0; i < N; ++i) {
      clearance_[i] = RobotClearance(h, s, i);
      if (!contiguous) continue;
      const double before = ctx.previous ? RobotClearance(h, *ctx.previous, i) : clearance_[i];
      free_[i] = clearance_[i] > threshold && before > threshold;
    }
  }
  bool free(int i) const { return free_[i] != 0; }
  double clearance(int i) const { return clearance_[i]; }

 private:
  std::vector<unsigned char> free_;
  std::vector<double> clearance_;
};

double FreeThreshold(const model::Model& m, const MonitorConfig& c) {
  const double slack = c.free_clearance_m >= 0
                           ? c.free_clearance_m
                           : static_cast<double>(m.max_speed_mps) * m.control_dt_s;
  return static_cast<double>(m.speculative_margin_m) + slack;
}

// --- P2: speeds within limits. ---
class SpeedLimitMonitor final : public Monitor {
 public:
  explicit SpeedLimitMonitor(const MonitorConfig& c) : c_(c) {}
  std::string_view id() const override { return "P2"; }
  std::string_view name() const override { return "speed-limits"; }
  std::string_view description() const override {
    return "Applied commands respect |v| <= v_max, |omega| <= omega_max and the wheel limit "
           "|v| + half_track |omega| <= v_max; robots free of contacts move within v_max and "
           "omega_max (robots in contact may be shoved faster and are exempt).";
  }
  std::vector<std::string> tags() const override { return {"physics"}; }
  std::string tolerance() const override {
    return "commands: relative " + FormatValue(c_.command_rel_tol) + "; measured (free robots): +" +
           FormatValue(c_.speed_tol_mps) + " m/s, +" + FormatValue(c_.yaw_rate_tol_radps) +
           " rad/s; free = clearance > contact margin + " +
           (c_.free_clearance_m >= 0 ? M(c_.free_clearance_m) : std::string("v_max * dt")) +
           " at t - 1 and t";
  }
  std::string Begin(const RolloutContext& r) override {
    model_ = r.model;
    exempt_ = measured_ = 0;
    fastest_exempt_ = fastest_spin_exempt_ = 0;
    return {};
  }
  std::string NotApplicableReason() const override { return "no robots"; }
  std::string Note() const override {
    if (exempt_ == 0) return {};
    return "measured speed checked on " + std::to_string(measured_) + " robot-step(s); " +
           std::to_string(exempt_) + " exempt (in or near contact, or after a gap in t); " +
           "fastest exempt robot " + Mps(fastest_exempt_) + ", " + Radps(fastest_spin_exempt_) +
           " (limits " + Mps(model_->max_speed_mps) + ", " + Radps(model_->max_yaw_rate_radps) +
           ")";
  }

  Coverage Observe(const StepContext& ctx, std::vector<Violation>& out) override {
    const model::Model& m = *model_;
    const analysis::trace::StepRecord& s = *ctx.step;
    const double vmax = m.max_speed_mps, wmax = m.max_yaw_rate_radps, ht = m.half_track_m;
    const double slack = 1.0 + c_.command_rel_tol;
    free_.Compute(ctx, FreeThreshold(m, c_));
    for (int i = 0; i < static_cast<int>(s.robots.size()); ++i) {
      const analysis::trace::RobotFrame& r = s.robots[i];
      std::string msg;
      Values values;
      auto fail = [&](const std::string& text, const char* name, double value, double limit) {
        msg += (msg.empty() ? "" : "; ") + text;
        values.emplace_back(name, value);
        values.emplace_back(std::string(name) + "_limit", limit);
      };
      if (!(std::abs(r.cmd_v) <= vmax * slack)) {
        fail("commanded v = " + Mps(r.cmd_v) + " exceeds max_speed " + Mps(vmax), "cmd_v", r.cmd_v,
             vmax);
      }
      if (!(std::abs(r.cmd_omega) <= wmax * slack)) {
        fail("commanded omega = " + Radps(r.cmd_omega) + " exceeds max_yaw_rate " + Radps(wmax),
             "cmd_omega", r.cmd_omega, wmax);
      }
      const double wheel = std::abs(r.cmd_v) + ht * std::abs(r.cmd_omega);
      if (!(wheel <= vmax * slack) && msg.empty()) {
        fail("commanded wheel speed |v| + half_track |omega| = " + Mps(wheel) +
                 " exceeds max_speed " + Mps(vmax),
             "wheel_mps", wheel, vmax);
      }
      const double speed = std::hypot(r.vx, r.vy);
      if (free_.free(i)) {
        ++measured_;
        if (!(speed <= vmax + c_.speed_tol_mps)) {
          fail("speed " + Mps(speed) + " exceeds max_speed " + Mps(vmax) +
                   " while free of contacts (clearance " + M(free_.clearance(i)) + ")",
               "speed_mps", speed, vmax);
        }
        if (!(std::abs(r.omega) <= wmax + c_.yaw_rate_tol_radps)) {
          fail("yaw rate " + Radps(r.omega) + " exceeds max_yaw_rate " + Radps(wmax) +
                   " while free of contacts",
               "omega", r.omega, wmax);
        }
      } else {
        ++exempt_;
        if (std::isfinite(speed)) fastest_exempt_ = std::max(fastest_exempt_, speed);
        if (std::isfinite(r.omega))
          fastest_spin_exempt_ = std::max(fastest_spin_exempt_, std::abs(r.omega));
      }
      if (!msg.empty()) out.push_back(ctx.At("P2", i, -1, msg, std::move(values)));
    }
    return s.robots.empty() ? Coverage::kNone : Coverage::kFull;
  }

 private:
  MonitorConfig c_;
  const model::Model* model_ = nullptr;
  FreeRobots free_;
  long long exempt_ = 0, measured_ = 0;
  double fastest_exempt_ = 0, fastest_spin_exempt_ = 0;
};

// --- P3: no lateral slip at the axle. ---
class NoSlipMonitor final : public Monitor {
 public:
  explicit NoSlipMonitor(const MonitorConfig& c) : c_(c) {}
  std::string_view id() const override { return "P3"; }
  std::string_view name() const override { return "no-slip"; }
  std::string_view description() const override {
    return "Robots have no lateral velocity at the axle: -sin(theta) vx + cos(theta) vy = 0, "
           "in contact too (the solver applies the no-slip constraint last).";
  }
  std::vector<std::string> tags() const override { return {"physics"}; }
  std::string tolerance() const override {
    return "|v_lateral| <= " + Mps(c_.lateral_tol_mps) + " on every robot";
  }
  std::string Begin(const RolloutContext& r) override {
    model_ = r.model;
    checked_ = 0;
    worst_ = 0;
    return {};
  }
  std::string NotApplicableReason() const override { return "no robot was recorded"; }
  std::string Note() const override {
    return "checked " + std::to_string(checked_) + " robot-step(s); largest lateral speed " +
           Mps(worst_);
  }

  Coverage Observe(const StepContext& ctx, std::vector<Violation>& out) override {
    const analysis::trace::StepRecord& s = *ctx.step;
    bool any = false;
    for (int i = 0; i < static_cast<int>(s.robots.size()); ++i) {
      const analysis::trace::RobotFrame& r = s.robots[i];
      const double lateral = -std::sin(r.theta) * r.vx + std::cos(r.theta) * r.vy;
      any = true;
      ++checked_;
      if (std::isfinite(lateral)) worst_ = std::max(worst_, std::abs(lateral));
      if (std::abs(lateral) <= c_.lateral_tol_mps) continue;
      out.push_back(
          ctx.At("P3", i, -1,
                 "lateral velocity " + Mps(lateral) + " at heading " + G6(r.theta) +
                     " rad (velocity (" + G6(r.vx) + ", " + G6(r.vy) + ") m/s, tolerance " +
                     Mps(c_.lateral_tol_mps) + ")",
                 {{"v_lateral_mps", lateral}, {"theta", r.theta}, {"vx", r.vx}, {"vy", r.vy}}));
    }
    return any ? Coverage::kFull : Coverage::kNone;
  }

 private:
  MonitorConfig c_;
  const model::Model* model_ = nullptr;
  long long checked_ = 0;
  double worst_ = 0;
};

// --- P4: contact penetration within tolerance. ---
class PenetrationMonitor final : public Monitor {
 public:
  explicit PenetrationMonitor(const MonitorConfig& c) : c_(c) {}
  std::string_view id() const override { return "P4"; }
  std::string_view name() const override { return "penetration"; }
  std::string_view description() const override {
    return "No two discs (robot-robot, robot-object, object-object) overlap and no disc "
           "crosses an arena wall by more than the tolerance, from the recorded poses and the "
           "header's radii.";
  }
  std::vector<std::string> tags() const override { return {"physics"}; }
  std::string tolerance() const override { return "overlap <= " + M(c_.penetration_tolerance_m); }
  std::string Begin(const RolloutContext&) override {
    deepest_ = 0;
    deepest_where_.clear();
    return {};
  }
  std::string NotApplicableReason() const override { return "no robots or objects"; }
  std::string Note() const override {
    return deepest_ > 0 ? "deepest overlap " + M(deepest_) + " (" + deepest_where_ + ")"
                        : "no overlap";
  }

  Coverage Observe(const StepContext& ctx, std::vector<Violation>& out) override {
    const analysis::trace::StepRecord& s = *ctx.step;
    const analysis::trace::RolloutHeader& h = *ctx.rollout->header;
    const int N = static_cast<int>(s.robots.size()), B = N + static_cast<int>(s.objects.size());
    if (B == 0) return Coverage::kNone;
    auto x = [&](int b) { return b < N ? s.robots[b].x : s.objects[b - N].x; };
    auto y = [&](int b) { return b < N ? s.robots[b].y : s.objects[b - N].y; };
    auto radius = [&](int b) { return b < N ? h.robot_radius_m : h.object_radius_m; };
    auto name = [&](int b) {
      return b < N ? "robot " + std::to_string(b) : "object " + std::to_string(b - N);
    };
    auto flag = [&](int a, int b, double overlap, std::string msg, Values values) {
      if (std::isfinite(overlap) && overlap > deepest_) {
        deepest_ = overlap;
        deepest_where_ = name(a) + (b >= 0 ? " and " + name(b) : " and a wall") +
                         " at t=" + std::to_string(s.t) +
                         " env=" + std::to_string(ctx.episode->env) +
                         " episode=" + std::to_string(ctx.episode->episode);
      }
      if (overlap <= c_.penetration_tolerance_m) return;
      // Robot and object fields: the robot if any, the object if any (a pair of objects puts
      // the lower one in `object`, the other in values).
      int robot = -1, object = -1;
      for (int q : {a, b}) {
        if (q < 0) continue;
        if (q < N && robot < 0)
          robot = q;
        else if (q >= N && object < 0)
          object = q - N;
      }
      values.emplace_back("overlap_m", overlap);
      values.emplace_back("tolerance_m", c_.penetration_tolerance_m);
      out.push_back(ctx.At("P4", robot, object, std::move(msg), std::move(values)));
    };
    std::vector<unsigned char> finite(B);
    for (int b = 0; b < B; ++b) {
      finite[b] = std::isfinite(x(b)) && std::isfinite(y(b));
      if (!finite[b]) {
        flag(b, -1, std::numeric_limits<double>::infinity(),
             name(b) + " has a non-finite position (" + FormatValue(x(b)) + ", " +
                 FormatValue(y(b)) + "): its contacts cannot be checked",
             {{"x", x(b)}, {"y", y(b)}});
      }
    }
    for (int a = 0; a < B; ++a) {
      if (!finite[a]) continue;
      for (int b = a + 1; b < B; ++b) {
        if (!finite[b]) continue;
        const double d = std::hypot(x(b) - x(a), y(b) - y(a));
        const double overlap = radius(a) + radius(b) - d;
        if (overlap <= 0) continue;
        flag(a, b, overlap,
             name(a) + " and " + name(b) + " overlap by " + M(overlap) + " (centres " + M(d) +
                 " apart, radii " + G6(radius(a)) + " + " + G6(radius(b)) + "; tolerance " +
                 M(c_.penetration_tolerance_m) + ")",
             {{"distance_m", d}, {b < N ? "other_robot" : "other_object", b < N ? b : b - N}});
      }
      const double L = h.arena_half_extent_m, r = radius(a);
      const struct {
        const char* wall;
        double through;
        double coord;
      } walls[4] = {{"+x", x(a) + r - L, x(a)},
                    {"-x", -x(a) + r - L, x(a)},
                    {"+y", y(a) + r - L, y(a)},
                    {"-y", -y(a) + r - L, y(a)}};
      for (const auto& w : walls) {
        if (w.through <= 0) continue;
        flag(a, -1, w.through,
             name(a) + " is " + M(w.through) + " through the " + w.wall + " wall (" +
                 (w.wall[1] == 'x' ? "x" : "y") + " = " + G6(w.coord) + ", radius " + G6(r) +
                 ", walls at +-" + G6(L) + "; tolerance " + M(c_.penetration_tolerance_m) + ")",
             {{w.wall[1] == 'x' ? "x" : "y", w.coord}});
      }
    }
    return Coverage::kFull;
  }

 private:
  MonitorConfig c_;
  double deepest_ = 0;
  std::string deepest_where_;
};

// --- T1: delivery flags consistent with the geometry. ---
class DeliveryMonitor final : public Monitor {
 public:
  explicit DeliveryMonitor(const MonitorConfig& c) : c_(c) {}
  std::string_view id() const override { return "T1"; }
  std::string_view name() const override { return "delivery"; }
  std::string_view description() const override {
    return "Each object's delivered flag equals ||z_l - z*_l|| <= D, from its recorded position, "
           "its episode's goal and the header's goal radius.";
  }
  std::vector<std::string> tags() const override { return {"task"}; }
  std::string tolerance() const override {
    return "not judged within " + M9(c_.delivery_band_m) + " of the boundary (float distance)";
  }
  std::string Begin(const RolloutContext&) override {
    in_band_ = 0;
    return {};
  }
  std::string NotApplicableReason() const override { return "no objects"; }
  std::string Note() const override {
    return in_band_ ? std::to_string(in_band_) + " object-step(s) within the band not judged" : "";
  }

  Coverage Observe(const StepContext& ctx, std::vector<Violation>& out) override {
    const analysis::trace::StepRecord& s = *ctx.step;
    const analysis::trace::EpisodeInfo& e = *ctx.episode;
    const double D = ctx.rollout->header->goal_radius_m;
    for (int l = 0; l < static_cast<int>(s.objects.size()); ++l) {
      const analysis::trace::ObjectFrame& o = s.objects[l];
      const double d = std::hypot(e.goal_x[l] - o.x, e.goal_y[l] - o.y);
      if (std::abs(d - D) <= c_.delivery_band_m) {
        ++in_band_;
        continue;
      }
      if (d <= D ? o.delivered : (!o.delivered && std::isfinite(d))) continue;
      const std::string cmp = std::isfinite(d) ? (d <= D ? " <= " : " > ") : " vs ";
      out.push_back(ctx.At(
          "T1", -1, l,
          "delivered = " + std::to_string(o.delivered ? 1 : 0) + " but ||z - z*|| = " + M9(d) +
              cmp + "D = " + M9(D) + " (object at (" + FormatValue(o.x) + ", " + FormatValue(o.y) +
              "), goal (" + FormatValue(e.goal_x[l]) + ", " + FormatValue(e.goal_y[l]) + "))",
          {{"delivered", o.delivered ? 1.0 : 0.0}, {"distance_m", d}, {"goal_radius_m", D}}));
    }
    return s.objects.empty() ? Coverage::kNone : Coverage::kFull;
  }

 private:
  MonitorConfig c_;
  long long in_band_ = 0;
};

// --- T2: rewards consistent with eq. (1). ---
class RewardMonitor final : public Monitor {
 public:
  explicit RewardMonitor(const MonitorConfig& c) : c_(c) {}
  std::string_view id() const override { return "T2"; }
  std::string_view name() const override { return "reward"; }
  std::string_view description() const override {
    return "Each object's reward equals eq. (1), r_l = w_l . (z*_l - z_l) / ||z*_l - z_l|| "
           "(0 within 1e-9 m of the goal centre), from its recorded velocity and position.";
  }
  std::vector<std::string> tags() const override { return {"task"}; }
  std::string tolerance() const override {
    return "|r - eq.(1)| <= " + FormatValue(c_.reward_rel_tol) + " ||w_l|| + " +
           FormatValue(c_.reward_abs_tol) + " m/s (float evaluation)";
  }
  std::string Begin(const RolloutContext&) override { return {}; }
  std::string NotApplicableReason() const override { return "no objects"; }

  Coverage Observe(const StepContext& ctx, std::vector<Violation>& out) override {
    const analysis::trace::StepRecord& s = *ctx.step;
    const analysis::trace::EpisodeInfo& e = *ctx.episode;
    // The simulator's cut-off (d > 1e-9f, in float): near it both 0 and the formula pass.
    constexpr double kCentre = 1e-9, kCentreBand = 1e-8;
    for (int l = 0; l < static_cast<int>(s.objects.size()); ++l) {
      const analysis::trace::ObjectFrame& o = s.objects[l];
      const double dx = e.goal_x[l] - o.x, dy = e.goal_y[l] - o.y;
      const double d = std::hypot(dx, dy);
      const double formula = (o.vx * dx + o.vy * dy) / d;
      const double expected = d > kCentre ? formula : 0.0;
      const double tol = c_.reward_rel_tol * std::hypot(o.vx, o.vy) + c_.reward_abs_tol;
      const double diff = std::abs(o.reward - expected);
      if (diff <= tol) continue;
      if (d < kCentreBand && (std::abs(o.reward) <= tol || std::abs(o.reward - formula) <= tol))
        continue;
      out.push_back(ctx.At("T2", -1, l,
                           "reward " + FormatValue(o.reward) + " but eq. (1) gives " +
                               FormatValue(expected) + " (velocity (" + FormatValue(o.vx) + ", " +
                               FormatValue(o.vy) + ") m/s, " + M(d) +
                               " from the goal; difference " + FormatValue(diff) + " > tolerance " +
                               FormatValue(tol) + ")",
                           {{"reward", o.reward},
                            {"expected", expected},
                            {"distance_m", d},
                            {"vx", o.vx},
                            {"vy", o.vy}}));
    }
    return s.objects.empty() ? Coverage::kNone : Coverage::kFull;
  }

 private:
  MonitorConfig c_;
};

}  // namespace

std::vector<std::unique_ptr<Monitor>> MakePhysicsMonitors(const MonitorConfig& config) {
  std::vector<std::unique_ptr<Monitor>> v;
  v.push_back(std::make_unique<FiniteStateMonitor>());
  v.push_back(std::make_unique<SpeedLimitMonitor>(config));
  v.push_back(std::make_unique<NoSlipMonitor>(config));
  v.push_back(std::make_unique<PenetrationMonitor>(config));
  v.push_back(MakeKinematicsMonitor(config));
  v.push_back(std::make_unique<DeliveryMonitor>(config));
  v.push_back(std::make_unique<RewardMonitor>(config));
  return v;
}

}  // namespace analysis
