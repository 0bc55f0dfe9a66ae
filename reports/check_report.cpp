#include "reports/check_report.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <string>

#include "reports/detail/json.h"
#include "reports/output.h"

namespace reports {
namespace {

using analysis::MonitorResult;
using analysis::RolloutCheck;
using analysis::Violation;
using analysis::Applicability;
using analysis::Describe;

using json = nlohmann::json;

std::string Plural(long long n, const char* word) {
  return std::to_string(n) + " " + word + (n == 1 ? "" : "s");
}

std::string VerdictLine(const std::vector<RolloutCheck>& checks) {
  long long violations = 0, violated_monitors = 0, errors = 0, empty = 0;
  for (const RolloutCheck& c : checks) {
    errors += !c.error.empty();
    empty += c.error.empty() && c.steps == 0;
    for (const MonitorResult& m : c.monitors) {
      violations += m.violations;
      violated_monitors += m.violations > 0;
    }
  }
  std::string line;
  if (violations > 0) {
    line = "FAIL: " + Plural(violations, "violation") + " (" +
           Plural(violated_monitors, "monitor result") + " with violations)";
  }
  if (errors > 0) {
    line += std::string(line.empty() ? "BAD INPUT: " : "; bad input: ") + Plural(errors, "input") +
            " could not be read completely";
  }
  if (empty > 0) {
    line += std::string(line.empty() ? "BAD INPUT: " : "; bad input: ") + Plural(empty, "input") +
            " without a single step record (no evidence is not a pass)";
  }
  return line.empty()
             ? "PASS: no violations in " + Plural(static_cast<long long>(checks.size()), "input")
             : line;
}

// A violation without its source (the table names the source above it), with its line.
std::string Short(const Violation& v) {
  Violation copy = v;
  copy.source.clear();
  const std::string d = Describe(copy);
  return v.line > 0 ? "line " + std::to_string(v.line) + ": " + d : d;
}

}  // namespace

CheckVerdict Verdict(const std::vector<RolloutCheck>& checks) {
  bool violated = false;
  for (const RolloutCheck& c : checks) {
    // No step records: nothing was checked, and no evidence is not a pass.
    if (!c.error.empty() || c.steps == 0) return CheckVerdict::kBadInput;
    violated = violated || c.TotalViolations() > 0;
  }
  return violated ? CheckVerdict::kViolated : CheckVerdict::kPassed;
}

std::string FormatCheckSummary(const std::vector<RolloutCheck>& checks, int max_listed) {
  std::string out;
  for (const RolloutCheck& c : checks) {
    out += "check " + c.source;
    if (!c.scenario.empty() || !c.team.empty()) {
      out += " (scenario " + (c.scenario.empty() ? "?" : c.scenario) + ", team " +
             (c.team.empty() ? "?" : c.team) + ", priority variant " +
             (c.priority_variant.empty() ? "-" : c.priority_variant) + ")";
    }
    out += ": " + Plural(c.episodes, "episode") + ", " + Plural(c.steps, "step") + "\n";
    if (!c.monitors.empty()) {
      out += "  " + Pad("monitor", 20) + Pad("applicable", 11) + Pad("steps", 9, true) +
             Pad("violations", 12, true) + "  first violation / note\n";
    }
    for (const MonitorResult& m : c.monitors) {
      const std::string detail = !m.first.empty() ? Short(m.first.front()) : m.note;
      out += "  " + Pad(m.id + " " + m.name, 20) + Pad(std::string(ToString(m.applicability)), 11) +
             Pad(std::to_string(m.steps_checked), 9, true) +
             Pad(std::to_string(m.violations), 12, true) + (detail.empty() ? "" : "  " + detail) +
             "\n";
    }
    // A batch of 256 environments cut off mid-run warns once per episode: show a few here,
    // all of them in the JSON.
    constexpr std::size_t kMaxWarnings = 5;
    for (std::size_t k = 0; k < std::min(kMaxWarnings, c.warnings.size()); ++k) {
      out += "  warning: " + c.warnings[k] + "\n";
    }
    if (c.warnings.size() > kMaxWarnings) {
      out += "  ... and " +
             Plural(static_cast<long long>(c.warnings.size() - kMaxWarnings), "more warning") +
             " (all in the JSON output)\n";
    }
    if (!c.error.empty()) out += "  error: " + c.error + "\n";
    for (const MonitorResult& m : c.monitors) {
      if (m.violations == 0) continue;
      out += "  " + m.id + " " + m.name + ": " + Plural(m.violations, "violation") +
             (m.violations > static_cast<long long>(m.first.size())
                  ? " (first " + std::to_string(m.first.size()) + " kept)"
                  : "") +
             "\n";
      for (int k = 0; k < std::min<int>(max_listed, static_cast<int>(m.first.size())); ++k) {
        out += "    " + Describe(m.first[k]) + "\n";
      }
    }
    out += "\n";
  }
  out += VerdictLine(checks) + "\n";
  return out;
}

std::string CheckResultsToJson(const std::vector<RolloutCheck>& checks, const CheckMeta& meta) {
  json doc;
  doc["format"] = "tihdp-check";
  doc["version"] = 1;
  doc["command"] = meta.command;
  doc["time_utc"] = meta.time_utc;
  const CheckVerdict v = Verdict(checks);
  doc["verdict"] = v == CheckVerdict::kPassed     ? "passed"
                   : v == CheckVerdict::kViolated ? "violated"
                                                  : "bad_input";
  long long violations = 0, errors = 0;
  json inputs = json::array();
  for (const RolloutCheck& c : checks) {
    json in;
    in["source"] = c.source;
    in["scenario"] = c.scenario;
    in["team"] = c.team;
    in["priority_variant"] = c.priority_variant;
    in["episodes"] = c.episodes;
    in["steps"] = c.steps;
    in["passed"] = c.Passed();
    in["error"] = c.error.empty() ? json(nullptr) : json(c.error);
    in["warnings"] = c.warnings;
    json monitors = json::array();
    for (const MonitorResult& m : c.monitors) {
      json mj;
      mj["id"] = m.id;
      mj["name"] = m.name;
      mj["description"] = m.description;
      mj["tags"] = m.tags;
      mj["tolerance"] = m.tolerance;
      mj["applicable"] = ToString(m.applicability);
      mj["note"] = m.note;
      mj["steps_checked"] = m.steps_checked;
      mj["violations"] = m.violations;
      json first = json::array();
      for (const Violation& x : m.first) {
        json vj;
        vj["env"] = x.env;
        vj["episode"] = x.episode;
        vj["t"] = x.t;
        vj["robot"] = x.robot;
        vj["object"] = x.object;
        vj["line"] = x.line;
        vj["message"] = x.message;
        json values = json::object();
        for (const auto& [name, value] : x.values) values[name] = detail::JsonNumber(value);
        vj["values"] = std::move(values);
        first.push_back(std::move(vj));
      }
      mj["first_violations"] = std::move(first);
      monitors.push_back(std::move(mj));
      violations += m.violations;
    }
    in["monitors"] = std::move(monitors);
    errors += !c.error.empty();
    inputs.push_back(std::move(in));
  }
  doc["totals"] = {{"inputs", checks.size()}, {"violations", violations}, {"errors", errors}};
  doc["inputs"] = std::move(inputs);
  return detail::DumpJson(doc);
}

std::string CheckResultsToJUnit(const std::vector<RolloutCheck>& checks, const CheckMeta& meta) {
  std::string body;
  long long tests = 0, failures = 0, errors = 0, skipped = 0;
  for (const RolloutCheck& c : checks) {
    long long t = 0, f = 0, e = 0, s = 0;
    std::string cases;
    for (const MonitorResult& m : c.monitors) {
      ++t;
      cases += "    <testcase classname=\"" + XmlEscape(c.source, true) + "\" name=\"" +
               XmlEscape(m.id + " " + m.name, true) + "\" assertions=\"" +
               std::to_string(m.steps_checked) + "\">\n";
      if (m.violations > 0) {
        ++f;
        std::string text = m.description + "\nTolerance: " + m.tolerance + "\n" +
                           Plural(m.violations, "violation") + ", first " +
                           std::to_string(m.first.size()) + ":\n";
        for (const Violation& v : m.first) text += Describe(v) + "\n";
        const std::string first = m.first.empty() ? std::string() : ": " + Short(m.first.front());
        cases += "      <failure type=\"violation\" message=\"" +
                 XmlEscape(Plural(m.violations, "violation") + first, true) + "\">" + XmlEscape(text) +
                 "</failure>\n";
      } else if (m.applicability == Applicability::kNotApplicable) {
        ++s;
        cases += "      <skipped message=\"" + XmlEscape("not applicable: " + m.note, true) + "\"/>\n";
      }
      if (!m.note.empty() && m.applicability != Applicability::kNotApplicable) {
        cases += "      <system-out>" + XmlEscape(m.note) + "</system-out>\n";
      }
      cases += "    </testcase>\n";
    }
    if (!c.error.empty()) {
      ++t;
      ++e;
      cases += "    <testcase classname=\"" + XmlEscape(c.source, true) +
               "\" name=\"read\">\n      <error type=\"bad_input\" message=\"" +
               XmlEscape(c.error, true) + "\">" + XmlEscape(c.error) + "</error>\n    </testcase>\n";
    }
    body += "  <testsuite name=\"" + XmlEscape(c.source, true) + "\" tests=\"" + std::to_string(t) +
            "\" failures=\"" + std::to_string(f) + "\" errors=\"" + std::to_string(e) +
            "\" skipped=\"" + std::to_string(s) + "\" timestamp=\"" + XmlEscape(meta.time_utc, true) +
            "\">\n    <properties>\n";
    const std::pair<const char*, std::string> props[] = {{"scenario", c.scenario},
                                                         {"team", c.team},
                                                         {"priority_variant", c.priority_variant},
                                                         {"episodes", std::to_string(c.episodes)},
                                                         {"steps", std::to_string(c.steps)},
                                                         {"command", meta.command}};
    for (const auto& [name, value] : props) {
      body += "      <property name=\"" + std::string(name) + "\" value=\"" + XmlEscape(value, true) +
              "\"/>\n";
    }
    body += "    </properties>\n" + cases;
    if (!c.warnings.empty()) {
      std::string w;
      for (const std::string& x : c.warnings) w += "warning: " + x + "\n";
      body += "    <system-err>" + XmlEscape(w) + "</system-err>\n";
    }
    body += "  </testsuite>\n";
    tests += t;
    failures += f;
    errors += e;
    skipped += s;
  }
  return "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<testsuites name=\"tihdp check\" tests=\"" +
         std::to_string(tests) + "\" failures=\"" + std::to_string(failures) + "\" errors=\"" +
         std::to_string(errors) + "\" skipped=\"" + std::to_string(skipped) + "\">\n" + body +
         "</testsuites>\n";
}

}  // namespace reports
