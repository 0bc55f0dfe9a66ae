#include "reports/report_document.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <set>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>

#include "reports/detail/collision_json.h"
#include "reports/detail/json.h"
#include "reports/output.h"

namespace reports {
namespace {

using json = nlohmann::json;
namespace col = analysis::collisions;

/// A finite number, or null (the schema's "not available").
json Num(double x) { return std::isfinite(x) ? json(x) : json(nullptr); }

json Metric(const analysis::Interval& i) {
  if (!std::isfinite(i.value)) return nullptr;
  return {{"mean", i.value}, {"lo", Num(i.lo)}, {"hi", Num(i.hi)}};
}

/// Text for report.md (reports/output.h: markup, Markdown and table pipes escaped).
std::string MarkdownEscape(const std::string& s) { return MarkdownText(s); }

const char* ClassLabel(const std::string& c) {
  return c == "light" ? "L" : c == "medium" ? "M" : c == "heavy" ? "H" : "?";
}

json TableJson(const ReportInputs& in) {
  json cells = json::array();
  for (const ReportCell& c : in.cells) {
    const EvalRow& r = c.row;
    const bool applicable = r.not_applicable.empty();
    json cell = {{"scenario", r.scenario},
                 {"team", r.Column()},
                 {"applicable", applicable},
                 {"episodes", applicable ? r.metrics.episodes : 0},
                 {"cor", applicable ? Metric(r.metrics.cor) : json(nullptr)},
                 {"tocr", applicable ? Metric(r.metrics.tocr) : json(nullptr)},
                 {"completion_s", nullptr}};
    if (applicable && r.metrics.completed > 0) {
      json t = Metric(r.metrics.completion_s);
      if (!t.is_null()) t["n"] = r.metrics.completed;
      cell["completion_s"] = t;
    }
    if (!applicable) cell["not_applicable"] = r.not_applicable;
    if (r.shield) cell["shield"] = ShieldJson(*r.shield);
    cells.push_back(cell);
  }
  return {{"scenarios", in.scenarios},
          {"teams", in.teams},
          {"ceiling_team", in.ceiling_team.empty() ? json(nullptr) : json(in.ceiling_team)},
          {"candidate", in.candidate},
          {"cells", cells}};
}

json CurvesJson(const ReportInputs& in) {
  json out = json::array();
  for (const LearningCurve& c : in.curves) {
    json pts = json::array();
    for (const LearningCurve::Point& p : c.points) {
      pts.push_back({{"iteration", p.iteration},
                     {"env_steps", p.env_steps},
                     {"wall_s", Num(p.wall_s)},
                     {"cor", Num(p.cor)},
                     {"return_hi", Num(p.return_hi)},
                     {"return_lo", Num(p.return_lo)}});
    }
    out.push_back({{"run", c.run}, {"method", c.method}, {"points", pts}});
  }
  return out;
}

json TrajectoriesJson(const ReportInputs& in) {
  json out = json::array();
  for (const ReportTrajectory& tr : in.trajectories) {
    const analysis::trace::Episode& e = tr.episode;
    const int N = e.steps.empty() ? 0 : static_cast<int>(e.steps[0].robots.size());
    const int M = static_cast<int>(e.info.classes.size());
    json objects = json::array();
    for (int l = 0; l < M; ++l) {
      objects.push_back({{"object", l},
                         {"class", e.info.classes[l]},
                         {"label", ClassLabel(e.info.classes[l])},
                         {"goal_x", e.info.goal_x.at(l)},
                         {"goal_y", e.info.goal_y.at(l)}});
    }
    json robots_f = json::array(), objects_f = json::array();
    for (const analysis::trace::StepRecord& s : e.steps) {
      const double time = s.t * tr.dt_s;
      for (int i = 0; i < N; ++i) {
        const analysis::trace::RobotFrame& r = s.robots[i];
        int target = -1;
        json priority = nullptr;
        if (!s.internals.empty()) {
          const policy::RobotInternals& q = s.internals[i];
          target = q.target;
          if (target >= 0 && static_cast<std::size_t>(target) < q.priority.size()) {
            priority = Num(q.priority[target]);
          }
        }
        robots_f.push_back({{"t", s.t}, {"time_s", time}, {"robot", i}, {"x", r.x}, {"y", r.y},
                            {"theta", r.theta}, {"target", target}, {"priority", priority}});
      }
      for (int l = 0; l < M; ++l) {
        const analysis::trace::ObjectFrame& o = s.objects[l];
        objects_f.push_back({{"t", s.t}, {"time_s", time}, {"object", l}, {"x", o.x}, {"y", o.y},
                             {"delivered", o.delivered}});
      }
    }
    out.push_back({{"scenario", tr.scenario},
                   {"team", tr.team},
                   {"episode", e.info.episode},
                   {"dt_s", tr.dt_s},
                   {"steps", tr.episode_steps},
                   {"arena_half_extent_m", tr.arena_half_extent_m},
                   {"robot_radius_m", tr.robot_radius_m},
                   {"object_radius_m", tr.object_radius_m},
                   {"goal_radius_m", tr.goal_radius_m},
                   {"num_robots", N},
                   {"num_objects", M},
                   {"objects", objects},
                   {"robot_frames", robots_f},
                   {"object_frames", objects_f}});
  }
  return out;
}

json OptimalityJson(const ReportInputs& in) {
  json out = json::array();
  for (const ReportCell& c : in.cells) {
    if (!c.gap) continue;
    const analysis::optimality::GapReport& g = *c.gap;
    json eps = json::array();
    double heavy = 0, under = 0, idle = 0;
    for (const analysis::optimality::EpisodeGap& e : g.episodes) {
      eps.push_back({{"episode", e.episode},
                     {"heavy_robot_s", e.heavy_robot_s},
                     {"undermanned_robot_s", e.undermanned_robot_s},
                     {"idle_robot_s", e.idle_robot_s},
                     {"delivered", e.delivered},
                     {"completion_s", Num(e.completion_s)},
                     {"oracle_makespan_s", Num(e.oracle_makespan_s)}});
      heavy += e.heavy_robot_s;
      under += e.undermanned_robot_s;
      idle += e.idle_robot_s;
    }
    out.push_back({{"scenario", g.scenario},
                   {"team", c.row.Column()},
                   {"decisions", g.summary.decisions},
                   {"optimal_share", Num(g.summary.optimal_rate)},
                   {"agree_share", Num(g.summary.agreement_rate)},
                   {"episodes", eps},
                   // Robot-seconds summed over the episodes, per kind of coalition error.
                   {"coalition_errors",
                    json::array({{{"kind", "on immovable objects (robot-s)"}, {"count", heavy}},
                                 {{"kind", "undermanned (robot-s)"}, {"count", under}},
                                 {{"kind", "idle while work remains (robot-s)"}, {"count", idle}}})}});
  }
  return out;
}

json CollisionsJson(const ReportInputs& in) {
  json events = json::array(), clearance = json::array();
  long long episodes = 0;
  bool any = false;
  for (const ReportCell& c : in.cells) {
    if (!c.collisions) continue;
    any = true;
    const col::CollisionReport& r = *c.collisions;
    episodes += r.summary.episodes;
    for (const col::CollisionEvent& e : r.events) {
      json event = {{"scenario", r.scenario}, {"team", c.row.Column()}};
      event.update(detail::CollisionEventFields(e, /*null_for_non_finite=*/true));
      events.push_back(std::move(event));
    }
    // Minimum over episodes per frame and pair class (the audit's profile covers every
    // episode), every 5th frame (enough for a curve).
    std::map<int, std::array<double, col::kNumPairClasses>> by_t;
    for (const col::ClearanceSeries& s : {r.profile}) {
      for (std::size_t k = 0; k < s.t.size(); ++k) {
        if (s.t[k] % 5 != 0) continue;
        auto [it, fresh] = by_t.try_emplace(s.t[k]);
        if (fresh) it->second.fill(INFINITY);
        for (int p = 0; p < col::kNumPairClasses; ++p) {
          it->second[p] = std::min(it->second[p], s.min_clearance_m[p][k]);
        }
      }
    }
    const double dt = c.dt_s;
    for (const auto& [t, mins] : by_t) {
      for (int p = 0; p < col::kNumPairClasses; ++p) {
        if (!std::isfinite(mins[p])) continue;
        clearance.push_back({{"scenario", r.scenario},
                             {"team", c.row.Column()},
                             {"pair_class", col::ToString(static_cast<col::PairClass>(p))},
                             {"time_s", t * dt},
                             {"min_clearance_m", mins[p]}});
      }
    }
  }
  if (!any) return nullptr;
  return {{"episodes", episodes}, {"events", events}, {"clearance", clearance}};
}

json SpecificationsJson(const ReportInputs& in) {
  json specs = json::array(), summary = json::array(), robustness = json::array();
  bool any = false;
  for (const ReportCell& c : in.cells) {
    if (!c.specs) continue;
    const analysis::specifications::SpecReport& r = *c.specs;
    if (!any) {
      for (const auto& s : r.specs) specs.push_back({{"name", s.name}, {"formula", s.formula}});
    }
    any = true;
    for (const auto& s : r.specs) {
      summary.push_back({{"scenario", r.scenario},
                         {"team", c.row.Column()},
                         {"spec", s.name},
                         {"episodes", s.episodes},
                         {"violations", s.violations},
                         {"min_robustness", Num(s.min_robustness)},
                         {"mean_robustness", Num(s.mean_robustness)}});
    }
    for (const auto& res : r.results) {
      if (!std::isfinite(res.robustness)) continue;
      robustness.push_back({{"scenario", r.scenario},
                            {"team", c.row.Column()},
                            {"spec", r.specs.at(static_cast<std::size_t>(res.spec)).name},
                            {"episode", res.episode},
                            {"robustness", res.robustness}});
    }
  }
  if (!any) return nullptr;
  return {{"specs", specs}, {"summary", summary}, {"robustness", robustness}};
}

json FalsificationJson(const ReportInputs& in) {
  json out = json::array();
  for (const ReportFalsification& f : in.falsification) {
    const analysis::falsification::FalsificationReport& r = f.report;
    json searches = json::array();
    for (const auto* s : {r.optimizer ? &*r.optimizer : nullptr, r.random ? &*r.random : nullptr}) {
      if (s == nullptr) continue;
      json curve = json::array();
      for (std::size_t k = 0; k < s->values.size(); ++k) {
        if (!std::isfinite(s->values[k]) || !std::isfinite(s->best_so_far[k])) continue;
        curve.push_back({{"rollout", k + 1}, {"robustness", s->values[k]}, {"best", s->best_so_far[k]}});
      }
      searches.push_back({{"method", s->method},
                          {"first_violation", s->first_violation ? json(*s->first_violation) : json(nullptr)},
                          {"min_robustness", Num(s->best_value)},
                          {"curve", curve}});
    }
    json robots = json::array(), objects = json::array();
    if (r.worst_case.initial) {
      for (const model::InitialRobot& x : r.worst_case.initial->robots) {
        robots.push_back({{"x", x.x_m}, {"y", x.y_m}, {"theta", x.theta_rad}});
      }
      for (const model::InitialObject& o : r.worst_case.initial->objects) {
        objects.push_back({{"x", o.x_m}, {"y", o.y_m}, {"goal_x", o.goal_x_m},
                           {"goal_y", o.goal_y_m}, {"class", o.weight_class}});
      }
    }
    out.push_back({{"scenario", r.scenario},
                   {"team", in.candidate},
                   {"spec", r.spec},
                   {"formula", r.formula},
                   {"budget", r.budget},
                   {"searches", searches},
                   {"worst_robustness", Num(r.worst_robustness)},
                   {"replay_robustness", Num(r.replay_robustness)},
                   {"worst_case_file", f.worst_case_file},
                   {"worst_case", {{"robots", robots}, {"objects", objects}}}});
  }
  return out;
}

json InvariantsJson(const ReportInputs& in) {
  std::map<std::string, json> monitors;  // by id, summed over the candidate's inputs
  std::vector<std::string> order;
  for (const ReportCell& c : in.cells) {
    if (!c.candidate || !c.monitors) continue;
    for (const analysis::MonitorResult& m : c.monitors->monitors) {
      auto [it, fresh] = monitors.try_emplace(m.id);
      if (fresh) {
        order.push_back(m.id);
        it->second = {{"id", m.id}, {"description", m.name + ": " + m.description},
                      {"checks", 0}, {"violations", 0}};
      }
      it->second["checks"] = it->second["checks"].get<long long>() + m.steps_checked;
      it->second["violations"] = it->second["violations"].get<long long>() + m.violations;
    }
  }
  json mons = json::array();
  for (const std::string& id : order) mons.push_back(monitors[id]);
  json proofs = json::array();
  if (in.proofs) {
    // One row per (property, variant) over every size.
    std::map<std::pair<int, int>, json> rows;
    for (const analysis::ProofResult& r : in.proofs->results) {
      const auto key = std::pair{static_cast<int>(r.property), static_cast<int>(r.variant)};
      auto [it, fresh] = rows.try_emplace(key);
      json& row = it->second;
      if (fresh) {
        row = {{"id", std::string(analysis::ToString(r.property)) + " (" +
                          std::string(policy::ToString(r.variant)) + ")"},
               {"description", std::string(analysis::Describe(r.property))},
               {"status", "proved"},
               {"seconds", 0.0},
               {"sizes", 0}};
      }
      row["seconds"] = row["seconds"].get<double>() + r.solver_ms / 1000.0;
      row["sizes"] = row["sizes"].get<int>() + 1;
      const std::string status = row["status"];
      if (r.outcome == analysis::ProofOutcome::kCounterexample) {
        row["status"] = "refuted";
      } else if (r.outcome == analysis::ProofOutcome::kUnknown && status == "proved") {
        row["status"] = "unknown";
      }
    }
    for (auto& [k, row] : rows) {
      // Expected (analysis::IsExpectedState): the projected variant proved; the paper's
      // variant refuted, or proved at a size where the property happens to hold.
      row["expected"] = static_cast<policy::PriorityVariant>(k.second) ==
                                policy::PriorityVariant::kProjected
                            ? row["status"] == "proved"
                            : row["status"] != "unknown";
      proofs.push_back(row);
    }
  }
  if (mons.empty() && proofs.empty()) return nullptr;
  return {{"monitors", mons}, {"proofs", proofs}};
}

}  // namespace

LearningCurve ReadTrainingLog(const std::string& path, const std::string& run,
                              const std::string& method) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot open the training log");
  LearningCurve c{run, method, {}};
  std::string line;
  if (!std::getline(in, line)) throw std::runtime_error(path + ":1: the training log is empty");
  if (!line.empty() && line.back() == '\r') line.pop_back();
  std::vector<std::string> header;
  for (std::stringstream ss(line); std::getline(ss, header.emplace_back(), ',');) {}
  header.pop_back();
  auto column = [&](const std::string& name) {
    for (std::size_t k = 0; k < header.size(); ++k) {
      if (header[k] == name) return static_cast<int>(k);
    }
    throw std::runtime_error(path + ":1: the training log has no column '" + name + "'");
  };
  const int it = column("iteration"), steps = column("env_steps"), cor = column("cor"),
            rh = column("return_hi"), rl = column("return_lo"), rs = column("rollout_s"),
            us = column("update_s");
  const auto imitation_col = std::find(header.begin(), header.end(), "imitation");
  const int im = imitation_col == header.end() ? -1 : int(imitation_col - header.begin());
  bool imitated = false;
  double wall = 0;
  for (int n = 2; std::getline(in, line); ++n) {
    if (!line.empty() && line.back() == '\r') line.pop_back();  // CRLF files
    if (line.empty()) continue;
    std::vector<std::string> f;
    for (std::stringstream ss(line); std::getline(ss, f.emplace_back(), ',');) {}
    if (f.back().empty()) f.pop_back();
    auto value = [&](int k) {
      if (k >= static_cast<int>(f.size())) {
        throw std::runtime_error(path + ":" + std::to_string(n) + ": column '" + header[k] +
                                 "' is missing");
      }
      try {
        std::size_t used = 0;
        const double v = std::stod(f[k], &used);
        if (used != f[k].size() || !std::isfinite(v) || std::abs(v) > 1e15) {
          throw std::invalid_argument("");
        }
        return v;
      } catch (const std::exception&) {
        throw std::runtime_error(path + ":" + std::to_string(n) + ": column '" + header[k] +
                                 "': not a finite number: '" + f[k] + "'");
      }
    };
    wall += value(rs) + value(us);
    imitated = imitated || (im >= 0 && value(im) == 1.0);
    c.points.push_back({static_cast<int>(value(it)), static_cast<long long>(value(steps)), wall,
                        value(cor), value(rh), value(rl)});
  }
  if (imitated) c.run += " (imitation)";
  return c;
}

analysis::gates::Evidence CandidateEvidence(const ReportInputs& in) {
  analysis::gates::Evidence e;
  e.candidate = in.candidate;
  for (const ReportCell& c : in.cells) {
    if (!c.candidate) continue;
    if (c.monitors) e.monitors.push_back(&*c.monitors);
    if (c.collisions) e.collisions.push_back(&*c.collisions);
    if (c.specs) e.specs.push_back(&*c.specs);
  }
  if (in.proofs) e.proofs = &*in.proofs;
  for (const ReportFalsification& f : in.falsification) e.falsification.push_back(&f.report);
  e.requirement = in.requirement;
  for (const ReportCell& c : in.cells) {
    if (!c.row.not_applicable.empty()) continue;
    const analysis::gates::PerformanceCell cell{c.row.scenario, c.row.Column(), c.row.metrics.cor,
                                                c.row.metrics.tocr};
    const policy::TeamKind* kind = policy::FindTeamKind(c.row.team);
    if (c.candidate) {
      e.performance.push_back(cell);
    } else if (kind != nullptr && !kind->knows_weights && !kind->needs_policy_file) {
      e.baselines.push_back(cell);  // a scripted team
    }
  }
  return e;
}

Verdict ComputeVerdict(const ReportInputs& in) { return analysis::gates::Judge(CandidateEvidence(in)); }

std::string ReportToJson(const ReportInputs& in, const Verdict& verdict) {
  json gates = json::array();
  for (const Gate& g : verdict.gates) {
    gates.push_back({{"name", g.name}, {"verdict", g.pass ? "pass" : "fail"}, {"summary", g.summary}});
  }
  json doc = {{"format", "tihdp-report"},
              {"version", 1},
              {"meta",
               {{"generated_utc", in.meta.generated_utc},
                {"command", in.meta.command},
                {"tool_version", in.meta.tool_version},
                {"episodes", in.meta.episodes},
                {"seed", in.meta.seed},
                {"candidate", in.candidate}}},
              {"verdict",
               {{"overall", verdict.pass ? "pass" : "fail"},
                {"exit_code", verdict.exit_code()},
                {"gates", gates}}},
              {"table", TableJson(in)},
              {"learning_curves", CurvesJson(in)},
              {"trajectories", TrajectoriesJson(in)},
              {"optimality", OptimalityJson(in)},
              {"falsification", FalsificationJson(in)}};
  if (json c = CollisionsJson(in); !c.is_null()) doc["collisions"] = c;
  if (json s = SpecificationsJson(in); !s.is_null()) doc["specifications"] = s;
  if (json i = InvariantsJson(in); !i.is_null()) doc["invariants"] = i;
  return detail::DumpJson(doc);
}

std::string ReportToMarkdown(const ReportInputs& in, const Verdict& verdict) {
  std::ostringstream out;
  out << "# TIHDP audit report\n\n";
  out << "Audited team: **" << MarkdownEscape(in.candidate) << "**. Generated "
      << MarkdownEscape(in.meta.generated_utc) << " by " << MarkdownCode(in.meta.command) << " ("
      << MarkdownEscape(in.meta.tool_version) << "), " << in.meta.episodes
      << " episodes per scenario and team, seed " << in.meta.seed << ".\n\n";
  out << "## Verdict: " << (verdict.pass ? "PASS" : "FAIL") << "\n\n";
  out << "| gate | verdict | what was found |\n|---|---|---|\n";
  for (const Gate& g : verdict.gates) {
    out << "| " << g.name << " | " << (g.pass ? "pass" : "**fail**") << " | "
        << MarkdownEscape(g.summary) << " |\n";
  }
  std::vector<EvalRow> rows;
  for (const ReportCell& c : in.cells) rows.push_back(c.row);
  EvalMeta meta;
  meta.command = in.meta.command;
  meta.seed = in.meta.seed;
  meta.episodes = in.meta.episodes;
  meta.date_utc = in.meta.generated_utc;
  out << "\n" << FormatTable3Markdown(rows, meta) << "\n";
  out << "## Optimality gap\n\n| scenario | team | decisions optimal | robots agreeing |\n|---|---|---|---|\n";
  for (const ReportCell& c : in.cells) {
    if (!c.gap) continue;
    out << "| " << MarkdownEscape(c.gap->scenario) << " | " << MarkdownEscape(c.row.Column()) << " | "
        << Fixed(100 * c.gap->summary.optimal_rate, 1) << " % | "
        << Fixed(100 * c.gap->summary.agreement_rate, 1) << " % |\n";
  }
  out << "\n## Collisions and specifications\n\n| scenario | team | collision events (warning / critical) | specification violations |\n|---|---|---|---|\n";
  for (const ReportCell& c : in.cells) {
    if (!c.collisions && !c.specs) continue;
    out << "| " << MarkdownEscape(c.row.scenario) << " | " << MarkdownEscape(c.row.Column()) << " | "
        << (c.collisions ? std::to_string(c.collisions->summary.by_severity[1]) + " / " +
                               std::to_string(c.collisions->summary.by_severity[2])
                         : std::string("–"))
        << " | " << (c.specs ? std::to_string(c.specs->total_violations()) : std::string("–")) << " |\n";
  }
  for (const ReportFalsification& f : in.falsification) {
    const auto& r = f.report;
    out << "\n## Falsification of " << MarkdownEscape(r.spec) << " on " << MarkdownEscape(r.scenario)
        << "\n\n";
    for (const auto* s : {r.optimizer ? &*r.optimizer : nullptr, r.random ? &*r.random : nullptr}) {
      if (s == nullptr) continue;
      out << "- " << MarkdownEscape(s->method) << ": " << s->rollouts << " rollouts, first violation "
          << (s->first_violation ? "at rollout " + std::to_string(*s->first_violation) : "none")
          << ", lowest robustness " << Fixed(s->best_value, 4) << "\n";
    }
    out << "- worst case: " << MarkdownCode(f.worst_case_file) << " (robustness " << Fixed(r.worst_robustness, 4)
        << ", replayed " << Fixed(r.replay_robustness, 4) << ")\n";
  }
  return out.str();
}

}  // namespace reports
