#include "reports/eval_report.h"

#include <nlohmann/json.hpp>

#include "reports/detail/json.h"
#include "reports/output.h"

#include <algorithm>
#include <filesystem>
#include <cstdio>
#include <map>
#include <stdexcept>

namespace reports {

EvalRow EvalRowFor(const model::Model& m, const policy::TeamSpec& spec, const std::string& label,
                   const std::string& method) {
  EvalRow row;
  row.scenario = m.spec.name;
  row.light = m.spec.objects.light;
  row.medium = m.spec.objects.medium;
  row.heavy = m.spec.objects.heavy;
  row.robots = m.num_robots;
  row.team = spec.name;
  row.label = label;
  row.team_description = policy::Describe(spec);
  row.policy_file = spec.policy_file;
  row.method = method;
  return row;
}
namespace {

// Scenarios in first-appearance order, teams likewise, and the row of each pair.
struct Grid {
  std::vector<std::string> scenarios, teams;
  std::map<std::pair<std::string, std::string>, const EvalRow*> cell;
  std::map<std::string, const EvalRow*> first_of_scenario;
};

Grid MakeGrid(const std::vector<EvalRow>& rows) {
  Grid g;
  for (const EvalRow& r : rows) {
    if (!g.first_of_scenario.count(r.scenario)) {
      g.scenarios.push_back(r.scenario);
      g.first_of_scenario[r.scenario] = &r;
    }
    const std::string& t = r.Column();
    if (std::find(g.teams.begin(), g.teams.end(), t) == g.teams.end()) g.teams.push_back(t);
    g.cell[{r.scenario, t}] = &r;
  }
  return g;
}

std::string Fmt(const char* f, double a, double b = 0, double c = 0) {
  char buf[96];
  std::snprintf(buf, sizeof buf, f, a, b, c);
  return buf;
}

// The metric rows of each scenario: COR, TOCR, and the completion time of the episodes that
// delivered everything (the oracle's is the ceiling the others are read against).
constexpr int kMetricRows = 3;
constexpr const char* kMetricNames[kMetricRows] = {"COR", "TOCR", "T (s)"};

std::string Cell(const EvalRow* r, int metric) {
  if (!r) return "-";
  if (!r->not_applicable.empty()) return kNotApplicableCell;
  if (metric == 2) {
    const analysis::Interval& i = r->metrics.completion_s;
    if (r->metrics.completed == 0) return "none complete";
    return Fmt("%.1f [%.1f, %.1f]", i.value, i.lo, i.hi) + " n=" + std::to_string(r->metrics.completed);
  }
  const analysis::Interval& i = metric == 0 ? r->metrics.cor : r->metrics.tocr;
  return Fmt("%.3f [%.3f, %.3f]", i.value, i.lo, i.hi);
}

const EvalRow* Find(const Grid& g, const std::string& scenario, const std::string& team) {
  auto it = g.cell.find({scenario, team});
  return it == g.cell.end() ? nullptr : it->second;
}

// Terminal columns of UTF-8 text (the en dash is 3 bytes, 1 column).
std::size_t Columns(std::string_view s) {
  std::size_t n = 0;
  for (const char c : s) n += (static_cast<unsigned char>(c) & 0xC0) != 0x80;
  return n;
}

std::string PadColumns(const std::string& s, std::size_t width) {
  const std::size_t n = Columns(s);
  return n >= width ? s : s + std::string(width - n, ' ');
}

// "COLUMN on SCENARIO: reason" of every not-applicable row, in row order.
std::vector<std::string> NotApplicableNotes(const std::vector<EvalRow>& rows) {
  std::vector<std::string> notes;
  for (const EvalRow& r : rows) {
    if (!r.not_applicable.empty()) {
      notes.push_back(r.Column() + " on " + r.scenario + ": " + r.not_applicable);
    }
  }
  return notes;
}

}  // namespace

nlohmann::json ShieldJson(const policy::ShieldCounts& c) {
  nlohmann::json by = nlohmann::json::object();
  for (int k = 1; k < policy::kNumShieldConditions; ++k) {
    by[policy::ToString(static_cast<policy::ShieldCondition>(k))] = c.by_condition[k];
  }
  return {{"robot_steps", c.robot_steps}, {"replaced", c.replaced}, {"fallback", c.fallback},
          {"intervention_rate", c.rate()}, {"by_condition", by}};
}

namespace {

// "COLUMN on SCENARIO: R % of robot-steps (X replaced, Y fallback of Z)" of every shielded row.
std::vector<std::string> ShieldNotes(const std::vector<EvalRow>& rows) {
  std::vector<std::string> notes;
  for (const EvalRow& r : rows) {
    if (!r.shield) continue;
    char buf[160];
    std::snprintf(buf, sizeof buf, ": %.2f %% of robot-steps (%lld replaced, %lld fallback of %lld)",
                  100.0 * r.shield->rate(), r.shield->replaced, r.shield->fallback,
                  r.shield->robot_steps);
    std::string where;
    const long long acted = r.shield->replaced + r.shield->fallback;
    for (int k = 1; k < policy::kNumShieldConditions && acted > 0; ++k) {
      if (r.shield->by_condition[k] == 0) continue;
      char part[64];
      std::snprintf(part, sizeof part, "%s%s %.0f %%", where.empty() ? "" : ", ",
                    policy::ToString(static_cast<policy::ShieldCondition>(k)),
                    100.0 * r.shield->by_condition[k] / acted);
      where += part;
    }
    notes.push_back(r.Column() + " on " + r.scenario + buf + (where.empty() ? "" : "; binding: " + where));
  }
  return notes;
}

}  // namespace

std::string FormatTable3Text(const std::vector<EvalRow>& rows) {
  const Grid g = MakeGrid(rows);
  // A column is 28 wide, or its heading and two spaces if longer ("tihdp (runs/a/policy.pt)").
  std::vector<std::size_t> w;
  std::size_t total = 29;
  for (const std::string& t : g.teams) {
    w.push_back(std::max<std::size_t>(28, Columns(t) + 2));
    total += w.back();
  }
  std::string out = Pad("#L  #M  #H", 12) + Pad("#Robots", 9) + Pad("Metric", 8);
  for (std::size_t i = 0; i < g.teams.size(); ++i) out += PadColumns(g.teams[i], w[i]);
  out += "\n" + std::string(total, '-') + "\n";
  for (const std::string& s : g.scenarios) {
    const EvalRow* f = g.first_of_scenario.at(s);
    for (int k = 0; k < kMetricRows; ++k) {
      std::string line =
          k == 0 ? Pad(std::to_string(f->light) + "   " + std::to_string(f->medium) + "   " +
                           std::to_string(f->heavy), 12) +
                       Pad(std::to_string(f->robots), 9)
                 : std::string(21, ' ');
      line += Pad(kMetricNames[k], 8);
      for (std::size_t i = 0; i < g.teams.size(); ++i) {
        line += PadColumns(Cell(Find(g, s, g.teams[i]), k), w[i]);
      }
      out += line + "\n";
    }
  }
  const std::vector<std::string> notes = NotApplicableNotes(rows);
  if (!notes.empty()) {
    out += std::string("\n") + kNotApplicableCell + " not applicable:\n";
    for (const std::string& n : notes) out += "  " + n + "\n";
  }
  const std::vector<std::string> shield = ShieldNotes(rows);
  if (!shield.empty()) {
    out += "\nshield interventions (the command replaced, per robot-step):\n";
    for (const std::string& n : shield) out += "  " + n + "\n";
  }
  return out;
}

std::string FormatTable3Markdown(const std::vector<EvalRow>& rows, const EvalMeta& meta) {
  const Grid g = MakeGrid(rows);
  std::string out = "# Transport performance (paper Table III shape)\n\n";
  // Every name a user gave (command, scenarios, policy files in the column labels, reasons)
  // goes through MarkdownText or MarkdownCode: a '|' would add a column, a tag would render.
  out += "- command: " + MarkdownCode(meta.command) + "\n";
  out += "- episodes per cell: " + std::to_string(meta.episodes) + ", seed " +
         std::to_string(meta.seed) + ", date " + MarkdownText(meta.date_utc) + "\n";
  out += "- build: " + MarkdownText(meta.producer.tool) + ", commit " +
         MarkdownText(meta.producer.commit) + ", " + MarkdownText(meta.producer.build_type) +
         "; CPU " + MarkdownText(meta.producer.cpu) + "\n";
  long long fallbacks = 0;
  for (const EvalRow& r : rows) fallbacks += r.layout_fallbacks;
  out += "- layout fallbacks (episodes laid out from the reference layout): " +
         std::to_string(fallbacks) + "\n";
  out += "- cells: value [95 % interval]; COR: Student-t on the mean, TOCR: Wilson; T (s): "
         "completion time of the n episodes that delivered every transportable object\n\n";
  out += "| #L | #M | #H | #Robots | Metric |";
  for (const std::string& t : g.teams) out += " " + MarkdownText(t) + " |";
  out += "\n|---|---|---|---|---|";
  for (std::size_t i = 0; i < g.teams.size(); ++i) out += "---|";
  out += "\n";
  for (const std::string& s : g.scenarios) {
    const EvalRow* f = g.first_of_scenario.at(s);
    for (int k = 0; k < kMetricRows; ++k) {
      out += k == 0 ? "| " + std::to_string(f->light) + " | " + std::to_string(f->medium) +
                          " | " + std::to_string(f->heavy) + " | " + std::to_string(f->robots) +
                          " | COR |"
                    : "| | | | | " + std::string(kMetricNames[k]) + " |";
      for (const std::string& t : g.teams) out += " " + Cell(Find(g, s, t), k) + " |";
      out += "\n";
    }
  }
  const std::vector<std::string> notes = NotApplicableNotes(rows);
  if (!notes.empty()) {
    out += std::string("\n") + kNotApplicableCell + " not applicable:\n\n";
    for (const std::string& n : notes) out += "- " + MarkdownText(n) + "\n";
  }
  const std::vector<std::string> shield = ShieldNotes(rows);
  if (!shield.empty()) {
    out += "\nShield interventions (the command replaced, per robot-step):\n\n";
    for (const std::string& n : shield) out += "- " + MarkdownText(n) + "\n";
  }
  return out;
}

std::string FormatTable3Html(const std::vector<EvalRow>& rows, const EvalMeta& meta) {
  const Grid g = MakeGrid(rows);
  std::string out =
      "<!doctype html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">"
      "<title>TIHDP evaluation</title><style>body{font-family:sans-serif;margin:2em}"
      "table{border-collapse:collapse}td,th{border:1px solid #999;padding:4px 8px;"
      "text-align:center}th{background:#eee}</style></head><body>\n"
      "<h1>Transport performance</h1>\n<p>Command: <code>" + HtmlEscape(meta.command) +
      "</code><br>Episodes per cell: " + std::to_string(meta.episodes) + ", seed " +
      std::to_string(meta.seed) + ", " + HtmlEscape(meta.date_utc) + "<br>Build: " +
      HtmlEscape(meta.producer.tool) + ", commit " + HtmlEscape(meta.producer.commit) + ", " +
      HtmlEscape(meta.producer.build_type) + "; CPU " + HtmlEscape(meta.producer.cpu) +
      "<br>Cells: value [95 % interval]; COR Student-t, TOCR Wilson; T: completion time (s) "
      "of the n episodes that delivered every transportable object, Student-t.</p>\n<table>\n<tr>"
      "<th>#L</th><th>#M</th><th>#H</th><th>#Robots</th><th>Metric</th>";
  for (const std::string& t : g.teams) out += "<th>" + HtmlEscape(t) + "</th>";
  out += "</tr>\n";
  for (const std::string& s : g.scenarios) {
    const EvalRow* f = g.first_of_scenario.at(s);
    for (int k = 0; k < kMetricRows; ++k) {
      out += "<tr>";
      if (k == 0) {
        for (int v : {f->light, f->medium, f->heavy, f->robots}) {
          out += "<td rowspan=\"" + std::to_string(kMetricRows) + "\">" + std::to_string(v) + "</td>";
        }
      }
      out += "<td>" + std::string(kMetricNames[k]) + "</td>";
      for (const std::string& t : g.teams) {
        const EvalRow* r = Find(g, s, t);
        const bool na = r != nullptr && !r->not_applicable.empty();
        out += (na ? "<td title=\"not applicable: " + HtmlEscape(r->not_applicable) + "\">"
                   : std::string("<td>")) +
               Cell(r, k) + "</td>";
      }
      out += "</tr>\n";
    }
  }
  out += "</table>\n";
  const std::vector<std::string> notes = NotApplicableNotes(rows);
  if (!notes.empty()) {
    out += std::string("<p>") + kNotApplicableCell + " not applicable:</p>\n<ul>\n";
    for (const std::string& n : notes) out += "<li>" + HtmlEscape(n) + "</li>\n";
    out += "</ul>\n";
  }
  out += "</body></html>\n";
  return out;
}

std::string FormatTable3Json(const std::vector<EvalRow>& rows, const EvalMeta& meta) {
  nlohmann::json j;
  j["meta"] = {{"command", meta.command}, {"seed", meta.seed}, {"episodes", meta.episodes},
               {"date_utc", meta.date_utc},
               {"tool", meta.producer.tool}, {"commit", meta.producer.commit},
               {"build_type", meta.producer.build_type}, {"cpu", meta.producer.cpu}};
  j["rows"] = nlohmann::json::array();
  auto iv = [](const analysis::Interval& i) {
    return nlohmann::json{{"value", i.value}, {"lo", i.lo}, {"hi", i.hi}};
  };
  for (const EvalRow& r : rows) {
    nlohmann::json row = {{"scenario", r.scenario}, {"light", r.light}, {"medium", r.medium},
                          {"heavy", r.heavy}, {"robots", r.robots}, {"team", r.team},
                          {"episodes", r.metrics.episodes}, {"cor", iv(r.metrics.cor)},
                          {"tocr", iv(r.metrics.tocr)}, {"mean_return", r.metrics.mean_return},
                          {"wall_seconds", r.wall_seconds},
                          {"team_spec", r.team_description},
                          {"layout_fallbacks", r.layout_fallbacks},
                          {"completed", r.metrics.completed},
                          {"completion_s", r.metrics.completed > 0 ? iv(r.metrics.completion_s)
                                                                   : nlohmann::json(nullptr)}};
    // Keys only learned rows have, so that scripted rows read as before.
    if (r.shield) {
      row["shield"] = ShieldJson(*r.shield);
    }
    if (!r.label.empty()) row["label"] = r.label;
    if (!r.policy_file.empty()) row["policy_file"] = r.policy_file;
    if (!r.method.empty()) row["method"] = r.method;
    if (!r.not_applicable.empty()) {
      row["applicable"] = false;
      row["not_applicable"] = r.not_applicable;
      row["episodes"] = 0;
      row["cor"] = nullptr;
      row["tocr"] = nullptr;
      row["mean_return"] = nullptr;
      row["completed"] = 0;
      row["completion_s"] = nullptr;
    }
    j["rows"].push_back(std::move(row));
  }
  return j.dump(2) + "\n";
}

std::vector<std::string> WriteEvalReport(const std::string& dir, const std::vector<EvalRow>& rows,
                                         const EvalMeta& meta) {
  // Everything is formatted before anything is written: a formatter that throws leaves no
  // file, and OutputSet commits the three files together.
  const std::filesystem::path d(dir);
  OutputSet set;
  set.Add((d / "report.html").string(), FormatTable3Html(rows, meta));
  set.Add((d / "report.md").string(), FormatTable3Markdown(rows, meta));
  set.Add((d / "results.json").string(), FormatTable3Json(rows, meta));
  return set.Commit();
}

}  // namespace reports
