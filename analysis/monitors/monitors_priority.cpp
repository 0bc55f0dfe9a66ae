// Monitors of TIHDP's dynamic task priority layer (paper, Section IV-B), I1..I5.
//
// They read RobotInternals: phi_i (priority, size M or empty), l*_i (target), alpha, beta, c.
// Record t holds the internals after the policy observed state t, and the delivered flags of
// state t: the priority layer's update used exactly those flags, so they are compared as is.

#include <cmath>
#include <string>
#include <vector>

#include "analysis/monitors/monitors.h"

namespace analysis {
namespace {

using Values = std::vector<std::pair<std::string, double>>;

std::string Idx(const char* name, int i) {
  return std::string(name) + "[" + std::to_string(i) + "]";
}

int CountUndelivered(const analysis::trace::StepRecord& s) {
  int n = 0;
  for (const analysis::trace::ObjectFrame& o : s.objects) n += !o.delivered;
  return n;
}

std::string TeamClause(const RolloutContext& r) {
  return r.header && !r.header->team.name.empty() ? " (team '" + r.header->team.name + "')" : "";
}

/// Shared by the three monitors that need phi_i: counts the steps that had none.
class PriorityMonitorBase : public Monitor {
 public:
  std::vector<std::string> tags() const override { return {"priority"}; }
  std::string Begin(const RolloutContext& rollout) override {
    team_clause_ = TeamClause(rollout);
    return {};
  }
  std::string NotApplicableReason() const override {
    return "no robot recorded priorities phi_i" + team_clause_;
  }

 protected:
  std::string team_clause_;
};

// --- I1: phi_i on the simplex. ---
class SimplexMonitor final : public PriorityMonitorBase {
 public:
  explicit SimplexMonitor(const MonitorConfig& c) : c_(c) {}
  std::string_view id() const override { return "I1"; }
  std::string_view name() const override { return "simplex"; }
  std::string_view description() const override {
    return "While an object is undelivered, every robot's priorities satisfy phi >= 0 and "
           "sum phi = 1; once every object is delivered, phi = 0 and the target is -1.";
  }
  std::string tolerance() const override {
    return "phi >= -" + FormatValue(c_.negative_tol) +
           ", |sum phi - 1| <= " + FormatValue(c_.simplex_tol) +
           " (priorities are computed in double)";
  }

  Coverage Observe(const StepContext& ctx, std::vector<Violation>& out) override {
    const analysis::trace::StepRecord& s = *ctx.step;
    const int M = static_cast<int>(s.objects.size());
    const bool all_delivered = CountUndelivered(s) == 0;
    Coverage cov = Coverage::kNone;
    for (int i = 0; i < static_cast<int>(s.internals.size()); ++i) {
      const policy::RobotInternals& in = s.internals[i];
      if (in.priority.empty() || M == 0) continue;
      cov = Coverage::kFull;
      std::string msg;
      Values values;
      int object = -1;
      if (all_delivered) {
        for (int l = 0; l < M; ++l) {
          if (in.priority[l] == 0.0) continue;
          if (object < 0) object = l;
          msg += (msg.empty() ? "" : ", ") + Idx("phi", l) + " = " + FormatValue(in.priority[l]);
          values.emplace_back(Idx("phi", l), in.priority[l]);
        }
        if (!msg.empty()) msg = "every object is delivered but " + msg + " (must all be 0)";
        if (in.target != -1) {
          msg += std::string(msg.empty() ? "every object is delivered but" : ";") +
                 " target = " + std::to_string(in.target) + " (must be -1)";
          values.emplace_back("target", in.target);
        }
      } else {
        double sum = 0;
        int shown = 0;
        for (int l = 0; l < M; ++l) {
          const double p = in.priority[l];
          sum += p;
          if (p >= -c_.negative_tol) continue;  // false for NaN: NaN is reported
          if (object < 0) object = l;
          if (shown++ < 4) {
            msg += (msg.empty() ? "" : ", ") + Idx("phi", l) + " = " + FormatValue(p) +
                   (std::isnan(p) ? " is not a number" : " < 0");
            values.emplace_back(Idx("phi", l), p);
          }
        }
        if (!(std::abs(sum - 1.0) <= c_.simplex_tol)) {
          msg += std::string(msg.empty() ? "" : "; ") + "sum phi = " + FormatValue(sum) +
                 ", off by " + FormatValue(std::abs(sum - 1.0)) + " (tolerance " +
                 FormatValue(c_.simplex_tol) + ")";
          values.emplace_back("sum", sum);
        }
      }
      if (!msg.empty()) out.push_back(ctx.At("I1", i, object, msg, std::move(values)));
    }
    return cov;
  }

 private:
  MonitorConfig c_;
};

// --- I2: delivered objects have zero priority. ---
class DeliveredZeroMonitor final : public PriorityMonitorBase {
 public:
  std::string_view id() const override { return "I2"; }
  std::string_view name() const override { return "delivered-zero"; }
  std::string_view description() const override {
    return "Every delivered object has priority phi_i^l = 0 for every robot.";
  }
  std::string tolerance() const override {
    return "exact: the update sets phi' = 0 for delivered objects, normalizing keeps 0";
  }

  Coverage Observe(const StepContext& ctx, std::vector<Violation>& out) override {
    const analysis::trace::StepRecord& s = *ctx.step;
    const int M = static_cast<int>(s.objects.size());
    Coverage cov = Coverage::kNone;
    for (int i = 0; i < static_cast<int>(s.internals.size()); ++i) {
      const policy::RobotInternals& in = s.internals[i];
      if (in.priority.empty() || M == 0) continue;
      cov = Coverage::kFull;
      for (int l = 0; l < M; ++l) {
        if (!s.objects[l].delivered || in.priority[l] == 0.0) continue;
        out.push_back(ctx.At("I2", i, l,
                             "object " + std::to_string(l) + " is delivered but " + Idx("phi", l) +
                                 " = " + FormatValue(in.priority[l]) + " (must be 0)",
                             {{Idx("phi", l), in.priority[l]}}));
      }
    }
    return cov;
  }
};

// --- I3: the target is an undelivered object and the argmax. ---
class TargetMonitor final : public PriorityMonitorBase {
 public:
  std::string_view id() const override { return "I3"; }
  std::string_view name() const override { return "target"; }
  std::string_view description() const override {
    return "While an object is undelivered, each robot's target l*_i is an undelivered object "
           "and the argmax of phi_i over the undelivered objects (lowest index on ties, NaN "
           "never wins). Without priorities only the first part is checked.";
  }
  std::string tolerance() const override {
    return "exact: the recorded phi are the values the policy took the argmax of";
  }
  std::string Begin(const RolloutContext& rollout) override {
    targets_only_ = 0;
    return PriorityMonitorBase::Begin(rollout);
  }
  std::string NotApplicableReason() const override {
    return "no robot recorded a target or priorities" + team_clause_;
  }
  std::string Note() const override {
    if (targets_only_ == 0) return {};
    return std::to_string(targets_only_) +
           " step(s) recorded targets but no priorities: only 'target is an undelivered "
           "object' was checked there, not the argmax";
  }

  Coverage Observe(const StepContext& ctx, std::vector<Violation>& out) override {
    const analysis::trace::StepRecord& s = *ctx.step;
    const int M = static_cast<int>(s.objects.size());
    const bool any_undelivered = CountUndelivered(s) > 0;
    bool full = false, partial = false;
    for (int i = 0; i < static_cast<int>(s.internals.size()); ++i) {
      const policy::RobotInternals& in = s.internals[i];
      const int target = in.target;
      const bool has_phi = !in.priority.empty() && M > 0;
      if (!has_phi && target == -1) continue;  // nothing recorded for this robot
      (has_phi ? full : partial) = true;
      Values values{{"target", target}};
      if (target < -1 || target >= M) {
        out.push_back(ctx.At("I3", i, -1,
                             "target = " + std::to_string(target) +
                                 " is not an object index (M = " + std::to_string(M) + ")",
                             std::move(values)));
        continue;
      }
      if (!has_phi) {
        if (target >= 0 && s.objects[target].delivered) {
          out.push_back(ctx.At("I3", i, target,
                               "target " + std::to_string(target) + " is already delivered",
                               std::move(values)));
        }
        continue;
      }
      if (!any_undelivered) continue;  // I1 checks phi = 0 and target = -1 then
      // The paper's rule, restricted to undelivered objects (written here independently of
      // policy::ArgmaxTarget, so that a bug there is caught too).
      int best = -1;
      for (int l = 0; l < M; ++l) {
        if (s.objects[l].delivered || !std::isfinite(in.priority[l])) continue;
        if (best < 0 || in.priority[l] > in.priority[best]) best = l;
      }
      const auto phi = [&](int l) { return in.priority[l]; };
      if (best >= 0) values.emplace_back(Idx("phi", best), phi(best));
      if (target >= 0) values.emplace_back(Idx("phi", target), phi(target));
      std::string msg;
      if (best < 0) {
        msg = "no undelivered object has a finite priority, so there is no argmax (target = " +
              std::to_string(target) + ")";
      } else if (target == -1) {
        msg = "no target (-1) although objects are undelivered; the argmax is object " +
              std::to_string(best) + " (" + Idx("phi", best) + " = " + FormatValue(phi(best)) + ")";
      } else if (s.objects[target].delivered) {
        msg = "target " + std::to_string(target) + " is already delivered (" + Idx("phi", target) +
              " = " + FormatValue(phi(target)) + "); the argmax over undelivered objects is " +
              std::to_string(best) + " (" + Idx("phi", best) + " = " + FormatValue(phi(best)) + ")";
      } else if (target != best) {
        msg = phi(target) == phi(best)
                  ? "target " + std::to_string(target) + " ties with object " +
                        std::to_string(best) + " at phi = " + FormatValue(phi(best)) +
                        "; ties go to the lowest index"
                  : "target " + std::to_string(target) + " (" + Idx("phi", target) + " = " +
                        FormatValue(phi(target)) + ") is not the argmax: " + Idx("phi", best) +
                        " = " + FormatValue(phi(best));
      }
      if (!msg.empty())
        out.push_back(ctx.At("I3", i, target >= 0 ? target : best, msg, std::move(values)));
    }
    if (full) return Coverage::kFull;
    if (partial) {
      ++targets_only_;
      return Coverage::kPartial;
    }
    return Coverage::kNone;
  }

 private:
  long long targets_only_ = 0;
};

// --- I4: every recorded number is finite. ---
class FiniteMonitor final : public Monitor {
 public:
  std::string_view id() const override { return "I4"; }
  std::string_view name() const override { return "finite"; }
  std::string_view description() const override {
    return "Every recorded number is finite: robot and object frames, commands, rewards, "
           "priorities, and each episode's goals and masses.";
  }
  std::vector<std::string> tags() const override { return {"priority"}; }
  std::string tolerance() const override { return "none: NaN and +-inf are violations"; }
  std::string Begin(const RolloutContext&) override { return {}; }
  std::string NotApplicableReason() const override { return "no step records"; }

  void ObserveEpisode(const RolloutContext& rollout, const analysis::trace::EpisodeInfo& info,
                      std::vector<Violation>& out) override {
    for (std::size_t l = 0; l < info.goal_x.size(); ++l) {
      Fields f;
      f.Add("goal_x", info.goal_x[l]);
      f.Add("goal_y", info.goal_y[l]);
      f.Add("mass_kg", info.masses_kg[l]);
      if (f.values.empty()) continue;
      Violation v;
      v.monitor = "I4";
      v.source = rollout.source;
      v.env = info.env;
      v.episode = info.episode;
      v.object = static_cast<int>(l);
      v.message = "object " + std::to_string(l) + ": " + f.text + " (episode facts)";
      v.values = std::move(f.values);
      out.push_back(std::move(v));
    }
  }

  Coverage Observe(const StepContext& ctx, std::vector<Violation>& out) override {
    const analysis::trace::StepRecord& s = *ctx.step;
    for (int i = 0; i < static_cast<int>(s.robots.size()); ++i) {
      const analysis::trace::RobotFrame& r = s.robots[i];
      Fields f;
      f.Add("x", r.x);
      f.Add("y", r.y);
      f.Add("theta", r.theta);
      f.Add("vx", r.vx);
      f.Add("vy", r.vy);
      f.Add("omega", r.omega);
      f.Add("cmd_v", r.cmd_v);
      f.Add("cmd_omega", r.cmd_omega);
      if (i < static_cast<int>(s.internals.size())) {
        const std::vector<double>& p = s.internals[i].priority;
        for (int l = 0; l < static_cast<int>(p.size()); ++l) f.Add(Idx("phi", l).c_str(), p[l]);
      }
      if (!f.values.empty()) {
        out.push_back(
            ctx.At("I4", i, -1, "robot " + std::to_string(i) + ": " + f.text, std::move(f.values)));
      }
    }
    for (int l = 0; l < static_cast<int>(s.objects.size()); ++l) {
      const analysis::trace::ObjectFrame& o = s.objects[l];
      Fields f;
      f.Add("x", o.x);
      f.Add("y", o.y);
      f.Add("theta", o.theta);
      f.Add("vx", o.vx);
      f.Add("vy", o.vy);
      f.Add("omega", o.omega);
      f.Add("reward", o.reward);
      if (!f.values.empty()) {
        out.push_back(ctx.At("I4", -1, l, "object " + std::to_string(l) + ": " + f.text,
                             std::move(f.values)));
      }
    }
    return Coverage::kFull;
  }

 private:
  // The non-finite fields of one entity, as text and values (at most a few in the text).
  struct Fields {
    std::string text;
    Values values;
    void Add(const char* name, double x) {
      if (std::isfinite(x)) return;
      if (values.size() < 6)
        text += (text.empty() ? "" : ", ") + std::string(name) + " = " + FormatValue(x);
      values.emplace_back(name, x);
    }
  };
};

// --- I5: discrete actions and priority-layer signals take values in their sets. ---
class DomainMonitor final : public Monitor {
 public:
  std::string_view id() const override { return "I5"; }
  std::string_view name() const override { return "domains"; }
  std::string_view description() const override {
    return "Discrete action in -1..8; request alpha and response beta in {0, 1} (or -1: not "
           "recorded); priority commands c in {-1, 1}.";
  }
  std::vector<std::string> tags() const override { return {"priority"}; }
  std::string tolerance() const override { return "exact (integers)"; }
  std::string Begin(const RolloutContext&) override { return {}; }
  std::string NotApplicableReason() const override { return "no step records"; }

  Coverage Observe(const StepContext& ctx, std::vector<Violation>& out) override {
    const analysis::trace::StepRecord& s = *ctx.step;
    for (int i = 0; i < static_cast<int>(s.robots.size()); ++i) {
      std::string msg;
      Values values;
      const int d = s.robots[i].cmd_discrete;
      if (d < -1 || d > 8) {
        msg = "discrete action " + std::to_string(d) + " is not in -1..8";
        values.emplace_back("cmd_discrete", d);
      }
      if (i < static_cast<int>(s.internals.size())) {
        const policy::RobotInternals& in = s.internals[i];
        auto signal = [&](const char* name, int x) {
          if (x >= -1 && x <= 1) return;
          msg += (msg.empty() ? "" : "; ") + std::string(name) + " = " + std::to_string(x) +
                 " is not in {0, 1} (or -1)";
          values.emplace_back(name, x);
        };
        signal("alpha", in.alpha);
        signal("beta", in.beta);
        for (int k = 0; k < static_cast<int>(in.c.size()); ++k) {
          if (in.c[k] == -1 || in.c[k] == 1) continue;
          msg += (msg.empty() ? "" : "; ") + Idx("c", k) + " = " + std::to_string(in.c[k]) +
                 " is not -1 or 1";
          values.emplace_back(Idx("c", k), in.c[k]);
          break;  // one per robot is enough to see the bug
        }
      }
      if (!msg.empty()) out.push_back(ctx.At("I5", i, -1, msg, std::move(values)));
    }
    return s.robots.empty() ? Coverage::kNone : Coverage::kFull;
  }
};

}  // namespace

std::vector<std::unique_ptr<Monitor>> MakePriorityMonitors(const MonitorConfig& config) {
  std::vector<std::unique_ptr<Monitor>> v;
  v.push_back(std::make_unique<SimplexMonitor>(config));
  v.push_back(std::make_unique<DeliveredZeroMonitor>());
  v.push_back(std::make_unique<TargetMonitor>());
  v.push_back(std::make_unique<FiniteMonitor>());
  v.push_back(std::make_unique<DomainMonitor>());
  return v;
}

}  // namespace analysis
