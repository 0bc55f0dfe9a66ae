// Pieces of sim/rollout_io.h shared by the reader and the writer: the error type and the
// NaN-aware comparison used by round-trip tests and the fuzzer.

#include "analysis/trace/jsonl.h"

#include "analysis/trace/columns.h"

#include <bit>
#include <cmath>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace analysis::trace {

RolloutError::RolloutError(std::string source, std::int64_t line, std::string reason)
    : std::runtime_error(source + ":" + std::to_string(line) + ": " + reason),
      source_(std::move(source)),
      line_(line),
      reason_(std::move(reason)) {}

namespace {

// Compares field by field and remembers the path of the first difference. Doubles compare by
// bits (so 0.0 != -0.0, as the format keeps the sign of zero), except that NaNs are all equal:
// the text encoding "nan" keeps neither sign nor payload.
class Comparer {
 public:
  bool Fail(const std::string& what) {
    if (why_.empty()) why_ = what;
    return false;
  }
  const std::string& why() const { return why_; }

  bool Same(double a, double b, const std::string& what) {
    if (std::isnan(a) && std::isnan(b)) return true;
    if (std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b)) return true;
    return Fail(what + ": " + Show(a) + " != " + Show(b));
  }
  template <typename T>
  bool Same(const T& a, const T& b, const std::string& what) {
    if (a == b) return true;
    return Fail(what + " differs");
  }
  template <typename T>
  bool SameVec(const std::vector<T>& a, const std::vector<T>& b, const std::string& what) {
    if (a.size() != b.size()) {
      return Fail(what + ": size " + std::to_string(a.size()) + " != " + std::to_string(b.size()));
    }
    for (std::size_t i = 0; i < a.size(); ++i) {
      if (!Same(a[i], b[i], what + "[" + std::to_string(i) + "]")) return false;
    }
    return true;
  }

 private:
  static std::string Show(double v) {
    if (std::isnan(v)) return "nan";
    return std::to_string(v) + (std::signbit(v) ? " (neg)" : "");
  }
  std::string why_;
};

bool SamePriority(Comparer& c, const RolloutHeader& a, const RolloutHeader& b) {
  if (!(a.team_priority == b.team_priority)) {
    return c.Fail("header.team.priority: recorded fields differ");
  }
  if (!a.team_priority.layer) return true;
  const policy::PriorityConfig& x = a.team.priority;
  const policy::PriorityConfig& y = b.team.priority;
  return c.Same(x.variant, y.variant, "header.team.priority.variant") &&
         (!a.team_priority.k_phi || c.Same(x.k_phi, y.k_phi, "header.team.priority.k_phi")) &&
         (!a.team_priority.communication ||
          c.Same(x.communication, y.communication, "header.team.priority.communication"));
}

bool SameShield(Comparer& c, const policy::ShieldConfig& x, const policy::ShieldConfig& y) {
  const std::string p = "header.team.shield";
  return c.Same(x.enabled, y.enabled, p + ".enabled") &&
         (!x.enabled ||
          (c.Same(x.sensing_radius_m, y.sensing_radius_m, p + ".sensing_radius_m") &&
           c.Same(x.gamma, y.gamma, p + ".gamma") &&
           c.Same(x.clearance_robot_m, y.clearance_robot_m, p + ".clearance_robot_m") &&
           c.Same(x.clearance_object_m, y.clearance_object_m, p + ".clearance_object_m") &&
           c.Same(x.clearance_wall_m, y.clearance_wall_m, p + ".clearance_wall_m") &&
           c.Same(x.push_contact_m, y.push_contact_m, p + ".push_contact_m") &&
           c.Same(x.release_gap_m, y.release_gap_m, p + ".release_gap_m") &&
           c.Same(x.impact_band_m, y.impact_band_m, p + ".impact_band_m") &&
           c.Same(x.max_impact_speed_mps, y.max_impact_speed_mps, p + ".max_impact_speed_mps")));
}

bool SameDecision(Comparer& c, const std::optional<policy::ShieldDecision>& x,
                  const std::optional<policy::ShieldDecision>& y, const std::string& q) {
  if (x.has_value() != y.has_value()) return c.Fail(q + ": recorded in one and not the other");
  if (!x) return true;
  return c.Same(x->chosen.v_mps, y->chosen.v_mps, q + ".chosen_v") &&
         c.Same(x->chosen.omega_radps, y->chosen.omega_radps, q + ".chosen_omega") &&
         c.Same(x->chosen_discrete, y->chosen_discrete, q + ".chosen_discrete") &&
         c.Same(x->sent.v_mps, y->sent.v_mps, q + ".sent_v") &&
         c.Same(x->sent.omega_radps, y->sent.omega_radps, q + ".sent_omega") &&
         c.Same(static_cast<int>(x->action), static_cast<int>(y->action), q + ".action") &&
         c.Same(static_cast<int>(x->condition), static_cast<int>(y->condition), q + ".condition");
}

bool SameHeader(Comparer& c, const RolloutHeader& a, const RolloutHeader& b) {
  return c.Same(a.version, b.version, "header.version") &&
         c.Same(a.scenario_name, b.scenario_name, "header.scenario_name") &&
         c.Same(a.scenario_yaml, b.scenario_yaml, "header.scenario_yaml") &&
         c.Same(a.team.name, b.team.name, "header.team.name") &&
         c.Same(a.team.seed, b.team.seed, "header.team.seed") &&
         c.Same(a.team.policy_file, b.team.policy_file, "header.team.policy_file") &&
         SamePriority(c, a, b) && SameShield(c, a.team.shield, b.team.shield) &&
         c.Same(a.producer.tool, b.producer.tool, "header.producer.tool") &&
         c.Same(a.producer.commit, b.producer.commit, "header.producer.commit") &&
         c.Same(a.producer.build_type, b.producer.build_type, "header.producer.build_type") &&
         c.Same(a.producer.cpu, b.producer.cpu, "header.producer.cpu") &&
         c.Same(a.seed, b.seed, "header.seed") &&
         c.Same(a.num_robots, b.num_robots, "header.num_robots") &&
         c.Same(a.num_objects, b.num_objects, "header.num_objects") &&
         c.Same(a.control_period_s, b.control_period_s, "header.control_period_s") &&
         c.Same(a.goal_radius_m, b.goal_radius_m, "header.goal_radius_m") &&
         c.Same(a.robot_radius_m, b.robot_radius_m, "header.robot_radius_m") &&
         c.Same(a.object_radius_m, b.object_radius_m, "header.object_radius_m") &&
         c.Same(a.arena_half_extent_m, b.arena_half_extent_m, "header.arena_half_extent_m");
}

bool SameInfo(Comparer& c, const EpisodeInfo& a, const EpisodeInfo& b, const std::string& p) {
  return c.Same(a.env, b.env, p + ".env") && c.Same(a.episode, b.episode, p + ".episode") &&
         c.Same(a.seed, b.seed, p + ".seed") && c.SameVec(a.classes, b.classes, p + ".classes") &&
         c.SameVec(a.masses_kg, b.masses_kg, p + ".masses_kg") &&
         c.SameVec(a.goal_x, b.goal_x, p + ".goal_x") &&
         c.SameVec(a.goal_y, b.goal_y, p + ".goal_y");
}

template <typename Frame, std::size_t K>
bool SameFrame(Comparer& c, const Frame& x, const Frame& y, const FrameColumn<Frame> (&columns)[K],
               const std::string& q) {
  for (const FrameColumn<Frame>& col : columns) {
    const std::string what = q + "." + std::string(col.name);
    bool same = true;
    switch (col.kind) {
      case ColumnKind::kReal: same = c.Same(x.*col.real, y.*col.real, what); break;
      case ColumnKind::kInt: same = c.Same(x.*col.integer, y.*col.integer, what); break;
      case ColumnKind::kFlag: same = c.Same(x.*col.flag, y.*col.flag, what); break;
    }
    if (!same) return false;
  }
  return true;
}

bool SameStep(Comparer& c, const StepRecord& a, const StepRecord& b, const std::string& p) {
  if (!c.Same(a.t, b.t, p + ".t")) return false;
  if (a.robots.size() != b.robots.size()) return c.Fail(p + ".robots: size differs");
  for (std::size_t i = 0; i < a.robots.size(); ++i) {
    if (!SameFrame(c, a.robots[i], b.robots[i], kRobotColumns,
                   p + ".robots[" + std::to_string(i) + "]")) {
      return false;
    }
  }
  if (a.objects.size() != b.objects.size()) return c.Fail(p + ".objects: size differs");
  for (std::size_t i = 0; i < a.objects.size(); ++i) {
    if (!SameFrame(c, a.objects[i], b.objects[i], kObjectColumns,
                   p + ".objects[" + std::to_string(i) + "]")) {
      return false;
    }
  }
  if (a.internals.size() != b.internals.size()) return c.Fail(p + ".internals: size differs");
  for (std::size_t i = 0; i < a.internals.size(); ++i) {
    const policy::RobotInternals& x = a.internals[i];
    const policy::RobotInternals& y = b.internals[i];
    const std::string q = p + ".internals[" + std::to_string(i) + "]";
    if (!(c.SameVec(x.priority, y.priority, q + ".priority") &&
          c.Same(x.target, y.target, q + ".target") && c.Same(x.alpha, y.alpha, q + ".alpha") &&
          c.Same(x.beta, y.beta, q + ".beta") && c.SameVec(x.c, y.c, q + ".c") &&
          SameDecision(c, x.shield, y.shield, q + ".shield"))) {
      return false;
    }
  }
  return true;
}

}  // namespace

bool SameRolloutData(const Rollout& a, const Rollout& b, std::string* why) {
  Comparer c;
  bool same = SameHeader(c, a.header, b.header);
  if (same && a.episodes.size() != b.episodes.size()) {
    same = c.Fail("episode count " + std::to_string(a.episodes.size()) +
                  " != " + std::to_string(b.episodes.size()));
  }
  for (std::size_t e = 0; same && e < a.episodes.size(); ++e) {
    const Episode& x = a.episodes[e];
    const Episode& y = b.episodes[e];
    const std::string p = "episodes[" + std::to_string(e) + "]";
    same =
        SameInfo(c, x.info, y.info, p + ".info") && c.Same(x.complete, y.complete, p + ".complete");
    if (same && x.steps.size() != y.steps.size()) {
      same = c.Fail(p + ".steps: size " + std::to_string(x.steps.size()) +
                    " != " + std::to_string(y.steps.size()));
    }
    for (std::size_t s = 0; same && s < x.steps.size(); ++s) {
      same = SameStep(c, x.steps[s], y.steps[s], p + ".steps[" + std::to_string(s) + "]");
    }
  }
  if (!same && why != nullptr) *why = c.why();
  return same;
}

}  // namespace analysis::trace
