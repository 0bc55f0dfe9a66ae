#include "reports/falsification_report.h"

#include <cmath>
#include <nlohmann/json.hpp>
#include <sstream>

#include "reports/detail/json.h"
#include "reports/output.h"

namespace reports {
namespace {

namespace fal = analysis::falsification;
using json = nlohmann::json;
using detail::JsonNumber;

std::string Num(double x) {
  if (std::isnan(x)) return "–";
  if (std::isinf(x)) return x > 0 ? "inf" : "-inf";
  return Fixed(x, 4);
}

void SearchLine(std::ostringstream& out, const fal::SearchResult& s, int budget) {
  out << "  " << Pad(s.method, 10) << s.rollouts << "/" << budget << " rollouts, " << s.rejected
      << " draws rejected, first violation "
      << (s.first_violation ? "at rollout " + std::to_string(*s.first_violation) : "none")
      << ", lowest robustness " << Num(s.best_value) << ", " << Fixed(s.seconds, 1) << " s\n";
  out << "  " << Pad("", 10) << s.detail << "\n";
  for (const std::string& p : s.phases) out << "  " << Pad("", 12) << p << "\n";
}

json SearchJson(const fal::SearchResult& s) {
  json values = json::array(), best = json::array();
  for (double v : s.values) values.push_back(JsonNumber(v));
  for (double v : s.best_so_far) best.push_back(JsonNumber(v));
  return {{"method", s.method},
          {"detail", s.detail},
          {"rollouts", s.rollouts},
          {"rejected", s.rejected},
          {"first_violation", s.first_violation ? json(*s.first_violation) : json(nullptr)},
          {"min_robustness", JsonNumber(s.best_value)},
          {"best_point", s.best_x},
          {"phases", s.phases},
          {"seconds", s.seconds},
          {"robustness", values},
          {"best_so_far", best}};
}

}  // namespace

std::string FormatFalsificationSummary(const fal::FalsificationReport& r,
                                       const std::string& worst_case_path,
                                       const std::string& replay_command) {
  std::ostringstream out;
  out << "falsify: " << r.team << " on " << r.scenario << ", specification " << r.spec << ": "
      << r.formula << " (" << r.spec_source << ")\n";
  out << "  search space: " << r.dimensions.size() << " dimensions, budget " << r.budget
      << " rollouts per method, seed " << r.seed << "\n";
  if (r.optimizer) SearchLine(out, *r.optimizer, r.budget);
  if (r.random) SearchLine(out, *r.random, r.budget);
  out << "  worst case: robustness " << Num(r.worst_robustness) << " (" << r.worst_method
      << " search)";
  if (!worst_case_path.empty()) out << ", written to " << worst_case_path;
  out << "\n  replay from the written scenario: robustness " << Num(r.replay_robustness)
      << (r.replay_robustness == r.worst_robustness ? " (identical)" : " (DIFFERENT: a bug)")
      << "\n";
  if (!replay_command.empty()) out << "  replay: " << replay_command << "\n";
  out << "verdict: "
      << (r.violated() ? "VIOLATED: a configuration in the spawn region violates " + r.spec
                       : "not violated within the budget (no proof that it holds)")
      << "\n";
  return out.str();
}

std::string FalsificationToJson(const fal::FalsificationReport& r,
                                const std::string& worst_case_path,
                                const std::string& replay_command, const SafetyMeta& meta) {
  json dims = json::array();
  for (const fal::Dimension& d : r.dimensions) {
    dims.push_back({{"name", d.name}, {"lo", d.lo}, {"hi", d.hi}});
  }
  json robots = json::array(), objects = json::array();
  if (r.worst_case.initial) {
    for (const model::InitialRobot& x : r.worst_case.initial->robots) {
      robots.push_back({{"x", x.x_m}, {"y", x.y_m}, {"theta", x.theta_rad}});
    }
    for (const model::InitialObject& o : r.worst_case.initial->objects) {
      objects.push_back({{"x", o.x_m},
                         {"y", o.y_m},
                         {"goal_x", o.goal_x_m},
                         {"goal_y", o.goal_y_m},
                         {"class", o.weight_class}});
    }
  }
  json searches = json::array();
  if (r.optimizer) searches.push_back(SearchJson(*r.optimizer));
  if (r.random) searches.push_back(SearchJson(*r.random));
  json doc = {
      {"format", "tihdp-falsification"},
      {"version", 1},
      {"meta", {{"command", meta.command}, {"time_utc", meta.time_utc}}},
      {"verdict", r.violated() ? "violated" : "not violated"},
      {"scenario", r.scenario},
      {"team", r.team},
      {"spec", r.spec},
      {"formula", r.formula},
      {"spec_source", r.spec_source},
      {"seed", r.seed},
      {"budget", r.budget},
      {"dimensions", dims},
      {"searches", searches},
      {"worst_case",
       {{"robustness", JsonNumber(r.worst_robustness)},
        {"method", r.worst_method},
        {"replay_robustness", JsonNumber(r.replay_robustness)},
        {"file", worst_case_path},
        {"replay_command", replay_command},
        {"masses_kg",
         {{"light", r.worst_case.objects.light_mass_kg},
          {"medium", r.worst_case.objects.medium_mass_kg},
          {"heavy", r.worst_case.objects.heavy_mass_kg}}},
        {"robots", robots},
        {"objects", objects}}}};
  return detail::DumpJson(doc);
}

}  // namespace reports
