#include "reports/safety_report.h"

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <sstream>

#include "reports/detail/collision_json.h"
#include "reports/detail/json.h"
#include "reports/output.h"

namespace reports {
namespace {

namespace col = analysis::collisions;
namespace spec = analysis::specifications;
using json = nlohmann::json;
using detail::JsonNumber;

std::string Num(double x, int decimals) {
  if (std::isnan(x)) return "–";
  if (std::isinf(x)) return x > 0 ? "none in range" : "-inf";
  return Fixed(x, decimals);
}

json NumberArray(const std::vector<double>& v) {
  json a = json::array();
  for (double x : v) a.push_back(JsonNumber(x));
  return a;
}

}  // namespace

std::string FormatCollisionSummary(const std::vector<col::CollisionReport>& reports, int max_listed) {
  std::ostringstream out;
  bool clean = true;
  for (const col::CollisionReport& r : reports) {
    const col::CollisionSummary& s = r.summary;
    clean = clean && r.clean();
    out << "collisions: " << r.team << " on " << r.scenario << " (" << r.source << "), "
        << s.episodes << " episodes, " << s.frames << " frames, footprint "
        << (r.footprint == col::Footprint::kBox ? "box" : "disc") << ", CCD "
        << (r.options.ccd ? "on" : "off") << "\n";
    for (int k = 0; k < col::kNumEventKinds; ++k) {
      out << "  " << Pad(col::ToString(static_cast<col::EventKind>(k)), 40) << s.events[k] << "\n";
    }
    out << "  by severity: info " << s.by_severity[0] << ", warning " << s.by_severity[1]
        << ", critical " << s.by_severity[2] << "\n";
    out << "  smallest clearance (m):";
    for (int c = 0; c < col::kNumPairClasses; ++c) {
      out << (c ? "," : "") << " " << col::ToString(static_cast<col::PairClass>(c)) << " "
          << Num(s.min_clearance_m[c], 4);
    }
    out << "\n  FCL vs simulator distances: " << r.cross_check.pairs << " pairs, max |diff| "
        << Num(r.cross_check.max_abs_diff_m, 9) << " m, " << r.cross_check.over_tolerance
        << " over " << r.cross_check.tolerance_m << " m\n";
    for (const std::string& f : r.cross_check.findings) out << "  cross-check finding: " << f << "\n";
    for (const col::FclFinding& f : r.fcl_errors) {
      out << "  FCL error: episode " << f.episode << " t " << f.t << " " << f.a << " / " << f.b << ": "
          << f.what << "\n";
    }
    std::vector<const col::CollisionEvent*> listed;
    for (const col::CollisionEvent& e : r.events) {
      if (e.severity != col::Severity::kInfo) listed.push_back(&e);
    }
    std::stable_sort(listed.begin(), listed.end(), [](const auto* a, const auto* b) {
      return static_cast<int>(a->severity) > static_cast<int>(b->severity);
    });
    const int n = std::min<int>(max_listed, static_cast<int>(listed.size()));
    for (int i = 0; i < n; ++i) {
      const col::CollisionEvent& e = *listed[i];
      out << "  " << col::ToString(e.severity) << ": " << col::ToString(e.kind) << " " << e.a << " / "
          << e.b << " at episode " << e.episode << " t=" << Fixed(e.time_s, 1) << " s, depth "
          << Num(e.depth_m, 4) << " m, closing " << Num(e.relative_speed_mps, 3) << " m/s\n";
    }
    if (static_cast<int>(listed.size()) > n) out << "  ... " << listed.size() - n << " more in the JSON\n";
    for (const std::string& w : r.warnings) out << "  warning: " << w << "\n";
  }
  out << (clean ? "PASS: no contact, penetration or disagreement of warning or critical severity\n"
                : "FAIL: collisions or disagreements found (exit 1)\n");
  return out.str();
}

std::string CollisionReportsToJson(const std::vector<col::CollisionReport>& reports, const SafetyMeta& meta) {
  json doc;
  doc["format"] = "tihdp-collisions";
  doc["version"] = 1;
  doc["meta"] = {{"command", meta.command}, {"time_utc", meta.time_utc}};
  bool clean = true;
  json inputs = json::array();
  for (const col::CollisionReport& r : reports) {
    clean = clean && r.clean();
    json in;
    in["scenario"] = r.scenario;
    in["team"] = r.team;
    in["source"] = r.source;
    in["footprint"] = r.footprint == col::Footprint::kBox ? "box" : "disc";
    in["ccd"] = r.options.ccd;
    in["clean"] = r.clean();
    json events_by_kind = json::object();
    for (int k = 0; k < col::kNumEventKinds; ++k) {
      events_by_kind[col::ToString(static_cast<col::EventKind>(k))] = r.summary.events[k];
    }
    json min_clearance = json::object();
    for (int c = 0; c < col::kNumPairClasses; ++c) {
      min_clearance[col::ToString(static_cast<col::PairClass>(c))] = JsonNumber(r.summary.min_clearance_m[c]);
    }
    in["summary"] = {{"episodes", r.summary.episodes},
                     {"frames", r.summary.frames},
                     {"pair_queries", r.summary.pair_queries},
                     {"ccd_queries", r.summary.ccd_queries},
                     {"events", events_by_kind},
                     {"severity", {{"info", r.summary.by_severity[0]},
                                   {"warning", r.summary.by_severity[1]},
                                   {"critical", r.summary.by_severity[2]}}},
                     {"min_clearance_m", min_clearance}};
    json events = json::array();
    for (const col::CollisionEvent& e : r.events) events.push_back(detail::CollisionEventFields(e, false));
    in["events"] = std::move(events);
    in["cross_check"] = {{"pairs", r.cross_check.pairs},
                         {"max_abs_diff_m", JsonNumber(r.cross_check.max_abs_diff_m)},
                         {"over_tolerance", r.cross_check.over_tolerance},
                         {"tolerance_m", r.cross_check.tolerance_m},
                         {"findings", r.cross_check.findings}};
    json fcl = json::array();
    for (const col::FclFinding& f : r.fcl_errors) {
      fcl.push_back({{"episode", f.episode}, {"t", f.t}, {"a", f.a}, {"b", f.b}, {"what", f.what}});
    }
    in["fcl_errors"] = std::move(fcl);
    json series = json::array();
    for (const col::ClearanceSeries& s : r.series) {
      json cls = json::object();
      for (int c = 0; c < col::kNumPairClasses; ++c) {
        cls[col::ToString(static_cast<col::PairClass>(c))] = NumberArray(s.min_clearance_m[c]);
      }
      series.push_back({{"episode", s.episode}, {"env", s.env}, {"t", s.t}, {"min_clearance_m", cls}});
    }
    in["series"] = std::move(series);
    in["warnings"] = r.warnings;
    inputs.push_back(std::move(in));
  }
  doc["verdict"] = clean ? "pass" : "fail";
  doc["inputs"] = std::move(inputs);
  return detail::DumpJson(doc);
}

std::string FormatSpecSummary(const std::vector<spec::SpecReport>& reports, int max_listed) {
  std::ostringstream out;
  int violations = 0;
  for (const spec::SpecReport& r : reports) {
    violations += r.total_violations();
    out << "specifications (" << r.spec_source << "): " << r.team << " on " << r.scenario << " ("
        << r.source << ")\n";
    out << "  " << Pad("specification", 28) << Pad("episodes", 10) << Pad("violated", 10)
        << Pad("min robustness (episode)", 28) << "mean robustness\n";
    for (const spec::SpecSummary& s : r.specs) {
      out << "  " << Pad(s.name, 28) << Pad(std::to_string(s.episodes), 10)
          << Pad(std::to_string(s.violations), 10)
          << Pad(Num(s.min_robustness, 4) + " (" + std::to_string(s.min_episode) + ")", 28)
          << Num(s.mean_robustness, 4) << "\n";
    }
    int listed = 0;
    for (const spec::SpecResult& x : r.results) {
      if (!x.violated || listed >= max_listed) continue;
      ++listed;
      out << "  violated: " << r.specs[static_cast<std::size_t>(x.spec)].name << " in episode " << x.episode
          << ", robustness " << Num(x.robustness, 4) << ", first at t=" << Num(x.when.first_s, 1)
          << " s, worst at t=" << Num(x.when.worst_s, 1) << " s\n";
    }
    for (const std::string& w : r.warnings) out << "  warning: " << w << "\n";
  }
  out << (violations == 0 ? std::string("PASS: every specification held\n")
                          : "FAIL: " + std::to_string(violations) +
                                " (episode, specification) violations (exit 1)\n");
  return out.str();
}

std::string SpecReportsToJson(const std::vector<spec::SpecReport>& reports, const SafetyMeta& meta) {
  json doc;
  doc["format"] = "tihdp-specifications";
  doc["version"] = 1;
  doc["meta"] = {{"command", meta.command}, {"time_utc", meta.time_utc}};
  int violations = 0;
  json inputs = json::array();
  for (const spec::SpecReport& r : reports) {
    violations += r.total_violations();
    json specs = json::array();
    for (const spec::SpecSummary& s : r.specs) {
      specs.push_back({{"name", s.name},
                       {"formula", s.formula},
                       {"episodes", s.episodes},
                       {"violations", s.violations},
                       {"min_robustness", JsonNumber(s.min_robustness)},
                       {"min_episode", s.min_episode},
                       {"mean_robustness", JsonNumber(s.mean_robustness)}});
    }
    json results = json::array();
    for (const spec::SpecResult& x : r.results) {
      results.push_back({{"episode", x.episode},
                         {"env", x.env},
                         {"spec", r.specs[static_cast<std::size_t>(x.spec)].name},
                         {"robustness", JsonNumber(x.robustness)},
                         {"violated", x.violated},
                         {"first_violation_s", JsonNumber(x.when.first_s)},
                         {"worst_s", JsonNumber(x.when.worst_s)},
                         {"steps", x.steps}});
    }
    inputs.push_back({{"scenario", r.scenario},
                      {"team", r.team},
                      {"source", r.source},
                      {"spec_source", r.spec_source},
                      {"violations", r.total_violations()},
                      {"specifications", std::move(specs)},
                      {"results", std::move(results)},
                      {"warnings", r.warnings}});
  }
  doc["verdict"] = violations == 0 ? "pass" : "fail";
  doc["inputs"] = std::move(inputs);
  return detail::DumpJson(doc);
}

}  // namespace reports
