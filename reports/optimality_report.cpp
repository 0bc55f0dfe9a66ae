#include "reports/optimality_report.h"

#include <cmath>
#include <nlohmann/json.hpp>
#include <sstream>

#include "reports/detail/json.h"
#include "reports/output.h"

namespace reports {
namespace {

using analysis::Interval;
using analysis::optimality::DecisionGap;
using analysis::optimality::EpisodeGap;
using analysis::optimality::GapReport;
using analysis::optimality::SolveInfo;
using json = nlohmann::json;

std::string Num(double x, int decimals) { return std::isfinite(x) ? Fixed(x, decimals) : "–"; }

std::string WithCI(const Interval& v, int decimals) {
  if (!std::isfinite(v.value)) return "–";
  return Fixed(v.value, decimals) + " [" + Fixed(v.lo, decimals) + ", " + Fixed(v.hi, decimals) + "]";
}

std::string Ms(double s) { return Fixed(1e3 * s, 2) + " ms"; }

std::string Sizes(const GapReport& r) {
  static constexpr const char* kNames[] = {"light", "medium", "heavy"};
  std::string s;
  for (int c = 0; c < model::kNumWeightClasses; ++c) {
    s += (c ? ", " : "") + std::string(kNames[c]) + " " +
         (r.robots_needed[c] > 0 ? std::to_string(r.robots_needed[c]) : std::string("immovable"));
  }
  return s;
}

json IntervalJson(const analysis::Interval& v) {
  return {{"value", detail::JsonNumber(v.value)}, {"lo", detail::JsonNumber(v.lo)},
          {"hi", detail::JsonNumber(v.hi)}};
}

json Solve(const SolveInfo& s) {
  return {{"status", std::string(ToString(s.status))}, {"objective", detail::JsonNumber(s.objective)},
          {"bound", detail::JsonNumber(s.bound)},      {"gap", detail::JsonNumber(s.gap)},
          {"seconds", detail::JsonNumber(s.seconds)},  {"nodes", s.nodes},
          {"solver", std::string(s.solver)},           {"message", s.message}};
}

}  // namespace

std::string FormatGapSummary(const std::vector<GapReport>& reports) {
  std::ostringstream out;
  for (const GapReport& r : reports) {
    const auto& s = r.summary;
    out << "optimality gap: " << r.team << " on " << r.scenario << " (" << r.source << "), "
        << s.episodes << " episodes, " << s.decisions << " decisions (every "
        << r.decision_period_steps << " steps)\n";
    out << "  robots needed (contact mechanics): " << Sizes(r) << "\n";
    const auto row = [&out](const std::string& what, const std::string& value) {
      out << "  " << Pad(what, 48) << value << "\n";
    };
    row("allocation optimal (decisions)", Num(100 * s.optimal_rate, 1) + " %");
    row("robots agreeing with the optimum", Num(100 * s.agreement_rate, 1) + " %");
    row("objects served: optimal - team, per decision", WithCI(s.served_gap, 3));
    row("approach distance: team - optimal (m)",
        WithCI(s.distance_gap_m, 3) + " over " + std::to_string(s.distance_gap_decisions) +
            " decisions with equal service");
    row("robot-s on immovable objects, per episode", WithCI(s.heavy_robot_s, 1));
    row("robot-s on undermanned objects, per episode", WithCI(s.undermanned_robot_s, 1));
    row("robot-s idle while work remains, per episode", WithCI(s.idle_robot_s, 1));
    row("transportable objects delivered (COR)", WithCI(s.delivered_fraction, 3));
    row("episodes completed / mean completion (s)",
        std::to_string(s.completed_episodes) + " / " + Num(s.mean_completion_s, 1));
    row("oracle plan makespan, mean (s)", Num(s.mean_oracle_makespan_s, 1));
    row("ILP solve per decision: median / max",
        Ms(s.ilp_median_s) + " / " + Ms(s.ilp_max_s) +
            (s.ilp_not_optimal ? " (" + std::to_string(s.ilp_not_optimal) + " not proven optimal)" : ""));
    row("plan solve per episode: median / max",
        Ms(s.plan_median_s) + " / " + Ms(s.plan_max_s) +
            (s.plans_not_optimal ? " (" + std::to_string(s.plans_not_optimal) + " not proven optimal)"
                                 : ""));
    for (const std::string& w : r.warnings) out << "  warning: " << w << "\n";
  }
  return out.str();
}

std::string GapReportsToJson(const std::vector<GapReport>& reports, const GapMeta& meta) {
  json doc;
  doc["format"] = "tihdp-optimality";
  doc["version"] = 1;
  doc["meta"] = {{"command", meta.command}, {"time_utc", meta.time_utc}};
  json inputs = json::array();
  for (const GapReport& r : reports) {
    const auto& s = r.summary;
    json in;
    in["scenario"] = r.scenario;
    in["team"] = r.team;
    in["source"] = r.source;
    in["num_robots"] = r.num_robots;
    in["num_objects"] = r.num_objects;
    in["robots_needed"] = {{"light", r.robots_needed[0]}, {"medium", r.robots_needed[1]},
                           {"heavy", r.robots_needed[2]}};
    in["decision_period_steps"] = r.decision_period_steps;
    in["control_period_s"] = r.control_period_s;
    in["summary"] = {
        {"episodes", s.episodes},
        {"decisions", s.decisions},
        {"agreement_rate", detail::JsonNumber(s.agreement_rate)},
        {"optimal_rate", detail::JsonNumber(s.optimal_rate)},
        {"served_gap", IntervalJson(s.served_gap)},
        {"distance_gap_m", IntervalJson(s.distance_gap_m)},
        {"distance_gap_decisions", s.distance_gap_decisions},
        {"heavy_robot_s", IntervalJson(s.heavy_robot_s)},
        {"undermanned_robot_s", IntervalJson(s.undermanned_robot_s)},
        {"idle_robot_s", IntervalJson(s.idle_robot_s)},
        {"delivered_fraction", IntervalJson(s.delivered_fraction)},
        {"completed_episodes", s.completed_episodes},
        {"mean_completion_s", detail::JsonNumber(s.mean_completion_s)},
        {"mean_oracle_makespan_s", detail::JsonNumber(s.mean_oracle_makespan_s)},
        {"ilp_median_s", s.ilp_median_s},
        {"ilp_max_s", s.ilp_max_s},
        {"ilp_not_optimal", s.ilp_not_optimal},
        {"plan_median_s", s.plan_median_s},
        {"plan_max_s", s.plan_max_s},
        {"plans_not_optimal", s.plans_not_optimal}};
    json episodes = json::array();
    for (const EpisodeGap& e : r.episodes) {
      episodes.push_back({{"env", e.env},
                          {"episode", e.episode},
                          {"transportable", e.transportable},
                          {"delivered", e.delivered},
                          {"completion_s", detail::JsonNumber(e.completion_s)},
                          {"oracle_makespan_s", detail::JsonNumber(e.oracle_makespan_s)},
                          {"oracle_planned", e.oracle_planned},
                          {"oracle_solve", Solve(e.oracle_solve)},
                          {"heavy_robot_s", e.heavy_robot_s},
                          {"undermanned_robot_s", e.undermanned_robot_s},
                          {"idle_robot_s", e.idle_robot_s},
                          {"decisions", e.decisions},
                          {"optimal_decisions", e.optimal_decisions},
                          {"robots_agreeing", e.robots_agreeing}});
    }
    in["episodes"] = std::move(episodes);
    json decisions = json::array();
    for (const DecisionGap& d : r.decisions) {
      decisions.push_back({{"episode", d.episode},
                           {"t", d.t},
                           {"team_served", d.team_served},
                           {"optimal_served", d.optimal_served},
                           {"team_distance_m", detail::JsonNumber(d.team_distance_m)},
                           {"optimal_distance_m", detail::JsonNumber(d.optimal_distance_m)},
                           {"robots_agreeing", d.robots_agreeing},
                           {"team_optimal", d.team_optimal},
                           {"solve", Solve(d.solve)}});
    }
    in["decisions"] = std::move(decisions);
    in["warnings"] = r.warnings;
    inputs.push_back(std::move(in));
  }
  doc["inputs"] = std::move(inputs);
  return detail::DumpJson(doc);
}

}  // namespace reports
