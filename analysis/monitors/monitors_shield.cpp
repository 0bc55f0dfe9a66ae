// S1: the safety shield's invariant (policy/shield.h), checked from the records alone.
//
// For a team whose header says it runs under the shield, every record must hold each robot's
// shield decision; a decision that passed sends the chosen command; the command applied in
// step t (record t) is the one the shield sent at record t - 1; and the shield's safe set is
// forward invariant: for every pair it guards (robot-robot, robot and an object that is not
// its target, robot-wall, object-object, object-wall) with barrier h = gap - clearance,
//   h(t - 1) >= 0  =>  h(t) >= -shield_tol_m        (inside stays inside, up to the margin)
//   h(t - 1) <  0  =>  h(t) >= h(t - 1) - shield_tol_m  (outside gets no worse)
// A robot's target (at t or t - 1) is exempt, and so is an object it touches since it was its
// target (a push that ends), until they separate: the audit's and the signals' rule. The
// check reads positions only, not the shield's code: a shield that computes its conditions
// wrongly, is bypassed, or sends something else than it records, fails it.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "analysis/monitors/monitors.h"

namespace analysis {
namespace {

std::string Mm(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2f mm", x * 1e3);
  return buf;
}

class ShieldMonitor final : public Monitor {
 public:
  explicit ShieldMonitor(const MonitorConfig& c) : c_(c) {}
  std::string_view id() const override { return "S1"; }
  std::string_view name() const override { return "shield"; }
  std::string_view description() const override {
    return "Under the safety shield: each robot's decision is recorded, the sent command is "
           "applied, and the shield's safe set (clearances between robots, to non-target "
           "objects, between objects and to walls) is forward invariant.";
  }
  std::vector<std::string> tags() const override { return {"safety"}; }
  std::string tolerance() const override {
    return "a pair in the safe set leaves it by at most " + Mm(c_.shield_tol_m) +
           " per step; commands equal to 1e-6 m/s";
  }
  std::string Begin(const RolloutContext& r) override {
    model_ = r.model;
    held_.clear();
    checked_ = 0;
    worst_ = std::numeric_limits<double>::infinity();
    if (r.header == nullptr || !r.header->team.shield.enabled) {
      return "the team runs without the shield (--shield)";
    }
    shield_ = r.header->team.shield;
    return {};
  }
  std::string NotApplicableReason() const override {
    return "the team runs without the shield (--shield)";
  }
  std::string Note() const override {
    if (checked_ == 0) return {};
    return "checked " + std::to_string(checked_) + " pair-steps; smallest barrier " +
           Mm(worst_) + " (gap minus the shield's clearance)";
  }

  Coverage Observe(const StepContext& ctx, std::vector<Violation>& out) override {
    const analysis::trace::StepRecord& s = *ctx.step;
    const int N = static_cast<int>(s.robots.size()), M = static_cast<int>(s.objects.size());
    if (s.internals.size() != static_cast<std::size_t>(N)) {
      out.push_back(ctx.At("S1", -1, -1, "no robot internals recorded: no shield decisions"));
      return Coverage::kFull;
    }
    for (int i = 0; i < N; ++i) {
      const auto& d = s.internals[static_cast<std::size_t>(i)].shield;
      if (!d) {
        out.push_back(ctx.At("S1", i, -1, "no shield decision recorded for this robot"));
        continue;
      }
      if (d->action == policy::ShieldAction::kPassed &&
          (d->sent.v_mps != d->chosen.v_mps || d->sent.omega_radps != d->chosen.omega_radps)) {
        out.push_back(ctx.At("S1", i, -1, "a passed command was not sent as chosen",
                             {{"chosen_v", d->chosen.v_mps}, {"sent_v", d->sent.v_mps}}));
      }
    }
    // One episode at a time per environment: its memory starts afresh with each episode.
    Held& slot = held_[ctx.episode->env];
    if (slot.episode != ctx.episode->episode) slot = {ctx.episode->episode, {}};
    std::vector<unsigned char>& held = slot.pairs;
    held.resize(static_cast<std::size_t>(N) * M, 0);
    if (ctx.previous == nullptr) return Coverage::kFull;
    const analysis::trace::StepRecord& p = *ctx.previous;
    if (p.robots.size() != s.robots.size() || p.objects.size() != s.objects.size() ||
        p.internals.size() != s.internals.size()) {
      return Coverage::kFull;  // sizes are P1's and the reader's business
    }
    // The command applied in this step is the one sent at the previous record.
    for (int i = 0; i < N; ++i) {
      const auto& d = p.internals[static_cast<std::size_t>(i)].shield;
      if (!d) continue;
      const analysis::trace::RobotFrame& r = s.robots[static_cast<std::size_t>(i)];
      if (!(std::abs(r.cmd_v - d->sent.v_mps) <= 1e-6 &&
            std::abs(r.cmd_omega - d->sent.omega_radps) <= 1e-6)) {
        out.push_back(ctx.At("S1", i, -1,
                             "applied command (" + FormatValue(r.cmd_v) + ", " +
                                 FormatValue(r.cmd_omega) + ") is not the one the shield sent (" +
                                 FormatValue(d->sent.v_mps) + ", " +
                                 FormatValue(d->sent.omega_radps) + ")",
                             {{"cmd_v", r.cmd_v}, {"sent_v", d->sent.v_mps}}));
      }
    }
    // Forward invariance of the safe set.
    const model::Model& m = *model_;
    const double rr = m.robot_radius_m, ro = m.object_radius_m, H = m.arena_half_extent_m;
    auto pos = [&](const analysis::trace::StepRecord& rec, int k) {
      return k < N ? std::pair<double, double>{rec.robots[k].x, rec.robots[k].y}
                   : std::pair<double, double>{rec.objects[k - N].x, rec.objects[k - N].y};
    };
    auto radius = [&](int k) { return k < N ? rr : ro; };
    auto check = [&](double h_prev, double h_now, int robot, int object, const std::string& what) {
      if (!std::isfinite(h_prev) || !std::isfinite(h_now)) return;  // P1 reports non-finite
      ++checked_;
      worst_ = std::min(worst_, h_now);
      const double floor = h_prev >= 0 ? -c_.shield_tol_m : h_prev - c_.shield_tol_m;
      if (h_now >= floor) return;
      out.push_back(ctx.At("S1", robot, object,
                           what + ": barrier " + Mm(h_now) + " after " + Mm(h_prev) +
                               " (gap minus the shield's clearance; floor " + Mm(floor) + ")",
                           {{"h_prev_m", h_prev}, {"h_m", h_now}}));
    };
    for (int a = 0; a < N + M; ++a) {
      const auto [ax0, ay0] = pos(p, a);
      const auto [ax1, ay1] = pos(s, a);
      // Walls.
      const double wall0 = H - std::max(std::abs(ax0), std::abs(ay0)) - radius(a);
      const double wall1 = H - std::max(std::abs(ax1), std::abs(ay1)) - radius(a);
      check(wall0 - shield_.clearance_wall_m, wall1 - shield_.clearance_wall_m, a < N ? a : -1,
            a < N ? -1 : a - N, a < N ? "robot-wall" : "object-wall");
      for (int b = a + 1; b < N + M; ++b) {
        const auto [bx0, by0] = pos(p, b);
        const auto [bx1, by1] = pos(s, b);
        const double g0 = std::hypot(ax0 - bx0, ay0 - by0) - radius(a) - radius(b);
        const double g1 = std::hypot(ax1 - bx1, ay1 - by1) - radius(a) - radius(b);
        if (b < N) {
          check(g0 - shield_.clearance_robot_m, g1 - shield_.clearance_robot_m, a, -1,
                "robot-robot (robot " + std::to_string(b) + ")");
          continue;
        }
        const int l = b - N;
        if (a < N) {
          // A robot and an object: its target, or a push that ends, is exempt.
          unsigned char& h = held[static_cast<std::size_t>(a) * M + l];
          const bool target = s.internals[a].target == l || p.internals[a].target == l;
          const bool touching = g1 <= shield_.push_contact_m;
          if (target) h = touching;
          if (target || (h && touching)) continue;
          const bool was_exempt = h != 0;
          h = 0;
          if (was_exempt) continue;  // separated in this step: the barrier starts at t
          check(g0 - shield_.clearance_object_m, g1 - shield_.clearance_object_m, a, l,
                "robot-object (not its target)");
        } else {
          check(g0 - shield_.clearance_object_m, g1 - shield_.clearance_object_m, -1, a - N,
                "object-object (object " + std::to_string(l) + ")");
        }
      }
    }
    return Coverage::kFull;
  }

 private:
  MonitorConfig c_;
  const model::Model* model_ = nullptr;
  policy::ShieldConfig shield_;
  struct Held {
    int episode = -1;
    std::vector<unsigned char> pairs;  // [robot * M + object]: touching since it was the target
  };
  std::map<int, Held> held_;  // per environment: memory stays flat in the number of episodes
  long long checked_ = 0;
  double worst_ = std::numeric_limits<double>::infinity();
};

}  // namespace

std::unique_ptr<Monitor> MakeShieldMonitor(const MonitorConfig& config) {
  return std::make_unique<ShieldMonitor>(config);
}

}  // namespace analysis
