// MonitorSuite and monitor selection. The monitors themselves are in monitors_priority.cpp
// (I1..I5) and monitors_physics.cpp (P1..P4, T1, T2). A suite is fed by analysis::Drive
// (analysis/run/drive.h) like every other observer.

#include "analysis/monitors/monitors.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <stdexcept>


namespace analysis {

// --- Violations and contexts. ---

std::string Describe(const Violation& v) {
  std::string s;
  if (!v.source.empty()) {
    s += v.source;
    if (v.line > 0) s += ":" + std::to_string(v.line);
    s += ": ";
  }
  std::string where;
  auto add = [&where](const std::string& part) { where += (where.empty() ? "" : " ") + part; };
  if (v.t >= 0) {
    add("t=" + std::to_string(v.t));
  } else if (v.env >= 0) {
    add("episode info");
  }
  if (v.env >= 0) add("env=" + std::to_string(v.env));
  if (v.episode >= 0) add("episode=" + std::to_string(v.episode));
  if (v.robot >= 0) add("robot=" + std::to_string(v.robot));
  if (v.object >= 0) add("object=" + std::to_string(v.object));
  if (!where.empty()) s += where + ": ";
  return s + v.message;
}

std::string FormatValue(double x) {
  if (std::isnan(x)) return "nan";
  if (std::isinf(x)) return x > 0 ? "inf" : "-inf";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.9g", x);
  return buf;
}

Violation StepContext::At(std::string monitor, int robot, int object, std::string message,
                          std::vector<std::pair<std::string, double>> values) const {
  Violation v;
  v.monitor = std::move(monitor);
  v.source = rollout ? rollout->source : std::string();
  v.line = line;
  v.env = episode ? episode->env : -1;
  v.episode = episode ? episode->episode : -1;
  v.t = step ? step->t : -1;
  v.robot = robot;
  v.object = object;
  v.values = std::move(values);
  v.message = std::move(message);
  return v;
}

void Monitor::ObserveEpisode(const RolloutContext&, const analysis::trace::EpisodeInfo&,
                             std::vector<Violation>&) {}

std::string_view ToString(Applicability a) {
  switch (a) {
    case Applicability::kApplicable: return "yes";
    case Applicability::kPartial: return "partial";
    case Applicability::kNotApplicable: return "n/a";
  }
  return "?";
}

long long RolloutCheck::TotalViolations() const {
  long long n = 0;
  for (const MonitorResult& m : monitors) n += m.violations;
  return n;
}

std::string RolloutCheck::FailureReason() const {
  if (!error.empty()) return error;
  if (const long long n = TotalViolations(); n > 0) return std::to_string(n) + " violation(s)";
  if (steps == 0) return "no step records: nothing was checked (no evidence is not a pass)";
  return {};
}

// --- Selection. ---

std::vector<std::unique_ptr<Monitor>> MakeAllMonitors(const MonitorConfig& config) {
  std::vector<std::unique_ptr<Monitor>> all = MakePriorityMonitors(config);
  for (auto& m : MakePhysicsMonitors(config)) all.push_back(std::move(m));
  all.push_back(MakeShieldMonitor(config));
  return all;
}

namespace {

std::string Lower(std::string_view s) {
  std::string out(s);
  for (char& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

bool Matches(const Monitor& m, const std::string& selector) {
  const std::string s = Lower(selector);
  if (s == "all" || s == Lower(m.id()) || s == Lower(m.name())) return true;
  for (const std::string& tag : m.tags()) {
    if (s == Lower(tag)) return true;
  }
  return false;
}

}  // namespace

std::vector<std::unique_ptr<Monitor>> SelectMonitors(const std::vector<std::string>& selectors,
                                                     const MonitorConfig& config) {
  std::vector<std::unique_ptr<Monitor>> all = MakeAllMonitors(config);
  if (selectors.empty()) return all;
  for (const std::string& s : selectors) {
    const bool any =
        std::any_of(all.begin(), all.end(), [&s](const auto& m) { return Matches(*m, s); });
    if (any) continue;
    std::string ids, tags;
    std::vector<std::string> seen;
    for (const auto& m : all) {
      ids += (ids.empty() ? "" : ", ") + std::string(m->id()) + " (" + std::string(m->name()) + ")";
      for (const std::string& t : m->tags()) {
        if (std::find(seen.begin(), seen.end(), t) != seen.end()) continue;
        seen.push_back(t);
        tags += (tags.empty() ? "" : ", ") + t;
      }
    }
    throw std::invalid_argument("unknown monitor or tag '" + s + "' (monitors: " + ids +
                                "; tags: " + tags + ", all)");
  }
  std::vector<std::unique_ptr<Monitor>> chosen;
  for (auto& m : all) {
    const bool want = std::any_of(selectors.begin(), selectors.end(),
                                  [&m](const std::string& s) { return Matches(*m, s); });
    if (want) chosen.push_back(std::move(m));
  }
  return chosen;
}

// --- MonitorSuite. ---

MonitorSuite::MonitorSuite(std::vector<std::unique_ptr<Monitor>> monitors,
                           const MonitorConfig& config)
    : monitors_(std::move(monitors)), config_(config) {
  if (monitors_.empty()) throw std::invalid_argument("MonitorSuite: no monitors");
  for (const auto& m : monitors_) {
    if (!m) throw std::invalid_argument("MonitorSuite: null monitor");
  }
  if (config_.max_kept_violations < 0) {
    throw std::invalid_argument("MonitorSuite: max_kept_violations must be >= 0");
  }
}

MonitorSuite::MonitorSuite(const std::vector<std::string>& selectors, const MonitorConfig& config)
    : MonitorSuite(SelectMonitors(selectors, config), config) {}

MonitorSuite::~MonitorSuite() = default;
MonitorSuite::MonitorSuite(MonitorSuite&&) noexcept = default;
MonitorSuite& MonitorSuite::operator=(MonitorSuite&&) noexcept = default;

void MonitorSuite::BeginTrace(const trace::RolloutHeader& header, const model::Model& model,
                              const std::string& source) {
  header_ = std::make_unique<trace::RolloutHeader>(header);
  open_.clear();
  episodes_ = steps_ = 0;
  has_result_ = false;
  context_ = RolloutContext{};
  context_.header = header_.get();
  context_.model = &model;
  context_.source = source;
  tally_.assign(monitors_.size(), Tally{});
  for (std::size_t k = 0; k < monitors_.size(); ++k) {
    tally_[k].begin_reason = monitors_[k]->Begin(context_);
  }
  active_ = true;
}

void MonitorSuite::Record(std::size_t k, std::vector<Violation>& found) {
  Tally& t = tally_[k];
  t.violations += static_cast<long long>(found.size());
  for (Violation& v : found) {
    if (static_cast<int>(t.first.size()) >= config_.max_kept_violations) break;
    t.first.push_back(std::move(v));
  }
  found.clear();
}

void MonitorSuite::BeginEpisode(const analysis::trace::EpisodeInfo& info, std::int64_t) {
  if (!active_) throw std::logic_error("MonitorSuite::BeginEpisode outside a rollout");
  const auto M = static_cast<std::size_t>(header_->num_objects);
  if (info.goal_x.size() != M || info.goal_y.size() != M || info.classes.size() != M ||
      info.masses_kg.size() != M) {
    throw std::invalid_argument("MonitorSuite: episode env=" + std::to_string(info.env) +
                                " episode=" + std::to_string(info.episode) +
                                ": goals, classes and masses need " + std::to_string(M) +
                                " entries");
  }
  const auto key = std::make_pair(info.env, info.episode);
  if (open_.count(key)) {
    throw std::invalid_argument("MonitorSuite: episode env=" + std::to_string(info.env) +
                                " episode=" + std::to_string(info.episode) + " already open");
  }
  OpenEpisode& ep = open_[key];
  ep.info = info;
  ++episodes_;
  for (std::size_t k = 0; k < monitors_.size(); ++k) {
    if (!tally_[k].begin_reason.empty()) continue;
    monitors_[k]->ObserveEpisode(context_, ep.info, scratch_);
    Record(k, scratch_);
  }
}

namespace {

void CheckShape(const analysis::trace::RolloutHeader& h, int env, int episode, const analysis::trace::StepRecord& s) {
  auto fail = [&](const std::string& what) {
    throw std::invalid_argument("MonitorSuite: step env=" + std::to_string(env) +
                                " episode=" + std::to_string(episode) +
                                " t=" + std::to_string(s.t) + ": " + what);
  };
  const auto N = static_cast<std::size_t>(h.num_robots),
             M = static_cast<std::size_t>(h.num_objects);
  if (s.robots.size() != N)
    fail("robots has " + std::to_string(s.robots.size()) + " entries, N = " + std::to_string(N));
  if (s.objects.size() != M)
    fail("objects has " + std::to_string(s.objects.size()) + " entries, M = " + std::to_string(M));
  if (!s.internals.empty() && s.internals.size() != N)
    fail("internals must be empty or have N entries");
  for (const policy::RobotInternals& in : s.internals) {
    if (!in.priority.empty() && in.priority.size() != M)
      fail("a priority vector must be empty or have M entries");
  }
}

}  // namespace

void MonitorSuite::Step(int env, int episode, const analysis::trace::StepRecord& step,
                        std::int64_t line) {
  if (!active_) throw std::logic_error("MonitorSuite::ObserveStep outside a rollout");
  const auto it = open_.find({env, episode});
  if (it == open_.end()) {
    throw std::invalid_argument("MonitorSuite: step for episode env=" + std::to_string(env) +
                                " episode=" + std::to_string(episode) + " that is not open");
  }
  OpenEpisode& ep = it->second;
  if (ep.has_previous && step.t <= ep.previous.t) {
    throw std::invalid_argument(
        "MonitorSuite: t = " + std::to_string(step.t) +
        " does not exceed the previous t = " + std::to_string(ep.previous.t));
  }
  CheckShape(*header_, env, episode, step);
  StepContext ctx;
  ctx.rollout = &context_;
  ctx.episode = &ep.info;
  ctx.step = &step;
  ctx.previous = ep.has_previous ? &ep.previous : nullptr;
  ctx.line = line;
  for (std::size_t k = 0; k < monitors_.size(); ++k) {
    Tally& t = tally_[k];
    if (!t.begin_reason.empty()) continue;
    const Coverage c = monitors_[k]->Observe(ctx, scratch_);
    if (c != Coverage::kNone) ++t.checked;
    if (c == Coverage::kPartial) ++t.partial;
    Record(k, scratch_);
  }
  ++steps_;
  ep.previous = step;
  ep.has_previous = true;
}

void MonitorSuite::EndEpisode(int env, int episode, int, std::int64_t) {
  if (!active_) throw std::logic_error("MonitorSuite::EndEpisode outside a rollout");
  if (open_.erase({env, episode}) == 0) {
    throw std::invalid_argument("MonitorSuite: end of episode env=" + std::to_string(env) +
                                " episode=" + std::to_string(episode) + " that is not open");
  }
}

void MonitorSuite::EndTrace(const trace::TraceEnd& end) {
  if (!active_) throw std::logic_error("MonitorSuite::EndTrace outside a trace");
  RolloutCheck out;
  out.source = context_.source;
  out.scenario = header_->scenario_name;
  out.team = header_->team.name;
  out.priority_variant =
      header_->team_priority.layer ? std::string(policy::ToString(header_->team.priority.variant)) : "";
  out.header_team = header_->team;
  out.episodes = episodes_;
  out.steps = steps_;
  out.warnings = end.warnings;
  out.error = end.error;
  for (std::size_t k = 0; k < monitors_.size(); ++k) {
    const Monitor& m = *monitors_[k];
    Tally& t = tally_[k];
    MonitorResult r;
    r.id = m.id();
    r.name = m.name();
    r.description = m.description();
    r.tolerance = m.tolerance();
    r.tags = m.tags();
    r.steps_checked = t.checked;
    r.violations = t.violations;
    r.first = std::move(t.first);
    if (!t.begin_reason.empty()) {
      r.applicability = Applicability::kNotApplicable;
      r.note = t.begin_reason;
    } else if (t.checked == 0) {
      r.applicability = Applicability::kNotApplicable;
      r.note = steps_ == 0 ? "no step records" : m.NotApplicableReason();
    } else {
      r.applicability = t.partial > 0 ? Applicability::kPartial : Applicability::kApplicable;
      r.note = m.Note();
    }
    out.monitors.push_back(std::move(r));
  }
  active_ = false;
  open_.clear();
  context_.model = nullptr;  // valid only until the trace ended
  result_ = std::move(out);
  has_result_ = true;
}

const RolloutCheck& MonitorSuite::Result() const {
  if (!has_result_) throw std::logic_error("MonitorSuite::Result before a trace ended");
  return result_;
}

}  // namespace analysis
