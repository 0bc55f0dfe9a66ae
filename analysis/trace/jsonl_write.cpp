// RolloutWriter and WriteRollout (format: analysis/trace/format.md).
//
// Step lines are the bulk of a rollout, so they are formatted by hand with std::to_chars
// (shortest representation that reads back to the same double) instead of building a JSON
// document per line: that would cost a heap allocation per number. nlohmann is used only to
// quote strings, which also rejects invalid UTF-8.

#include <charconv>
#include <cmath>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <ostream>
#include <stdexcept>
#include <string>
#include <utility>

#include "analysis/trace/columns.h"
#include "analysis/trace/jsonl.h"

namespace analysis::trace {
namespace {

using Key = std::pair<int, int>;  // (env, episode)

std::string KeyName(int env, int episode) {
  return "env=" + std::to_string(env) + " episode=" + std::to_string(episode);
}

[[noreturn]] void Invalid(const std::string& what) {
  throw std::invalid_argument("RolloutWriter: " + what);
}

void AppendInt(std::string& s, long long v) {
  char buf[24];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  s.append(buf, r.ptr);
}

void AppendU64(std::string& s, std::uint64_t v) {
  char buf[24];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  s.append(buf, r.ptr);
}

// Non-finite values are written as strings: JSON has no literal for them, and nlohmann's own
// dump would write null, which a reader could not tell from a missing value.
void AppendDouble(std::string& s, double v) {
  if (std::isnan(v)) {
    s += "\"nan\"";
  } else if (std::isinf(v)) {
    s += v > 0 ? "\"inf\"" : "\"-inf\"";
  } else if (v == 0 && std::signbit(v)) {
    s += "-0.0";  // to_chars gives "-0", which JSON readers take as the integer 0.
  } else {
    char buf[32];
    const auto r = std::to_chars(buf, buf + sizeof buf, v);
    s.append(buf, r.ptr);
  }
}

// One frame array, column by column as the table says.
template <typename Frame, std::size_t K>
void AppendFrame(std::string& s, const Frame& f, const FrameColumn<Frame> (&columns)[K]) {
  s += '[';
  for (std::size_t k = 0; k < K; ++k) {
    if (k > 0) s += ',';
    const FrameColumn<Frame>& c = columns[k];
    switch (c.kind) {
      case ColumnKind::kReal: AppendDouble(s, f.*c.real); break;
      case ColumnKind::kInt: AppendInt(s, f.*c.integer); break;
      case ColumnKind::kFlag: s += f.*c.flag ? '1' : '0'; break;
    }
  }
  s += ']';
}

void AppendString(std::string& s, const std::string& v, const std::string& field) {
  try {
    s += nlohmann::json(v).dump();
  } catch (const nlohmann::json::exception& e) {
    Invalid(field + " is not valid UTF-8 (" + e.what() + ")");
  }
}

void AppendKey(std::string& s, const char* name) {
  s += ",\"";
  s += name;
  s += "\":";
}

template <typename T, typename F>
void AppendArray(std::string& s, const std::vector<T>& v, F&& each) {
  s += '[';
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (i > 0) s += ',';
    each(v[i]);
  }
  s += ']';
}

// `what` is a callable returning the name: messages are built only on failure, since WriteStep
// runs once per environment and control step.
template <typename Name>
void CheckCount(std::size_t got, int want, const Name& what) {
  if (got != static_cast<std::size_t>(want)) {
    Invalid(what() + " has " + std::to_string(got) + " entries, expected " + std::to_string(want));
  }
}

}  // namespace

struct RolloutWriter::Impl {
  struct Open {
    int last_t = -1;  // t of the last step; -1 before the first (t >= 0).
    int count = 0;
    bool ended = false;
  };

  std::ostream* out = nullptr;
  int num_robots = 0;
  int num_objects = 0;
  std::map<Key, Open> episodes;
  std::string line;  // Reused for every record to avoid a heap allocation per line.

  Open& Find(int env, int episode, const char* what) {
    auto it = episodes.find({env, episode});
    if (it == episodes.end()) {
      Invalid(std::string(what) + " for episode " + KeyName(env, episode) +
              " that was never begun");
    }
    if (it->second.ended) {
      Invalid(std::string(what) + " for episode " + KeyName(env, episode) + " after its end");
    }
    return it->second;
  }

  // One write per line, so a follower never sees a record split across two writes.
  void Emit(bool flush) {
    line += '\n';
    out->write(line.data(), static_cast<std::streamsize>(line.size()));
    if (flush) out->flush();
    if (!*out) throw std::runtime_error("RolloutWriter: write to the output stream failed");
  }
};

RolloutWriter::RolloutWriter(std::ostream& out, const RolloutHeader& h)
    : impl_(std::make_unique<Impl>()) {
  if (h.version != kRolloutFormatVersion) {
    Invalid("header.version is " + std::to_string(h.version) + "; this writer writes version " +
            std::to_string(kRolloutFormatVersion));
  }
  if (h.num_robots < 0 || h.num_robots > kMaxRolloutRobots) {
    Invalid("header.num_robots = " + std::to_string(h.num_robots) + " out of [0, " +
            std::to_string(kMaxRolloutRobots) + "]");
  }
  if (h.num_objects < 0 || h.num_objects > kMaxRolloutObjects) {
    Invalid("header.num_objects = " + std::to_string(h.num_objects) + " out of [0, " +
            std::to_string(kMaxRolloutObjects) + "]");
  }
  impl_->out = &out;
  impl_->num_robots = h.num_robots;
  impl_->num_objects = h.num_objects;
  std::string& s = impl_->line;
  s = "{\"type\":\"header\",\"format\":\"";
  s += kRolloutFormatName;
  s += "\",\"version\":";
  AppendInt(s, kRolloutFormatVersion);
  AppendKey(s, "scenario_name");
  AppendString(s, h.scenario_name, "header.scenario_name");
  AppendKey(s, "scenario_yaml");
  AppendString(s, h.scenario_yaml, "header.scenario_yaml");
  AppendKey(s, "team");
  s += "{\"name\":";
  AppendString(s, h.team.name, "header.team.name");
  AppendKey(s, "seed");
  AppendU64(s, h.team.seed);
  AppendKey(s, "priority");
  if (!h.team_priority.layer) {
    s += "null";
  } else {
    // k_phi and communication are null only in a file converted from version 1 (or from a
    // source that did not record them); this toolkit always knows them.
    const policy::PriorityConfig& p = h.team.priority;
    s += "{\"variant\":";
    AppendString(s, std::string(policy::ToString(p.variant)), "header.team.priority.variant");
    AppendKey(s, "k_phi");
    if (h.team_priority.k_phi) {
      AppendDouble(s, p.k_phi);
    } else {
      s += "null";
    }
    AppendKey(s, "communication");
    s += !h.team_priority.communication ? "null" : p.communication ? "true" : "false";
    s += '}';
  }
  AppendKey(s, "policy_file");
  AppendString(s, h.team.policy_file, "header.team.policy_file");
  if (h.team.shield.enabled) {  // optional: absent means no shield
    const policy::ShieldConfig& c = h.team.shield;
    AppendKey(s, "shield");
    s += '{';
    const std::pair<const char*, double> fields[] = {
        {"sensing_radius_m", c.sensing_radius_m},     {"gamma", c.gamma},
        {"clearance_robot_m", c.clearance_robot_m},   {"clearance_object_m", c.clearance_object_m},
        {"clearance_wall_m", c.clearance_wall_m},     {"push_contact_m", c.push_contact_m},
        {"release_gap_m", c.release_gap_m},           {"impact_band_m", c.impact_band_m},
        {"max_impact_speed_mps", c.max_impact_speed_mps}};
    bool first = true;
    for (const auto& [name, value] : fields) {
      if (!first) s += ',';
      first = false;
      s += '"';
      s += name;
      s += "\":";
      AppendDouble(s, value);
    }
    s += '}';
  }
  s += '}';
  AppendKey(s, "producer");
  s += "{\"tool\":";
  AppendString(s, h.producer.tool, "header.producer.tool");
  AppendKey(s, "commit");
  AppendString(s, h.producer.commit, "header.producer.commit");
  AppendKey(s, "build_type");
  AppendString(s, h.producer.build_type, "header.producer.build_type");
  AppendKey(s, "cpu");
  AppendString(s, h.producer.cpu, "header.producer.cpu");
  s += '}';
  AppendKey(s, "seed");
  AppendU64(s, h.seed);
  AppendKey(s, "num_robots");
  AppendInt(s, h.num_robots);
  AppendKey(s, "num_objects");
  AppendInt(s, h.num_objects);
  AppendKey(s, "control_period_s");
  AppendDouble(s, h.control_period_s);
  AppendKey(s, "goal_radius_m");
  AppendDouble(s, h.goal_radius_m);
  AppendKey(s, "robot_radius_m");
  AppendDouble(s, h.robot_radius_m);
  AppendKey(s, "object_radius_m");
  AppendDouble(s, h.object_radius_m);
  AppendKey(s, "arena_half_extent_m");
  AppendDouble(s, h.arena_half_extent_m);
  s += '}';
  impl_->Emit(/*flush=*/true);
}

RolloutWriter::~RolloutWriter() {
  if (impl_ == nullptr) return;
  try {
    impl_->out->flush();
  } catch (...) {
    // A destructor must not throw; callers who need to know call Flush() first.
  }
}

RolloutWriter::RolloutWriter(RolloutWriter&&) noexcept = default;
RolloutWriter& RolloutWriter::operator=(RolloutWriter&&) noexcept = default;

void RolloutWriter::BeginEpisode(const EpisodeInfo& info) {
  Impl& m = *impl_;
  if (info.env < 0 || info.episode < 0) {
    Invalid("episode " + KeyName(info.env, info.episode) + ": indices must be >= 0");
  }
  const std::string what = "episode " + KeyName(info.env, info.episode);
  CheckCount(info.classes.size(), m.num_objects, [&] { return what + " classes"; });
  CheckCount(info.masses_kg.size(), m.num_objects, [&] { return what + " masses_kg"; });
  CheckCount(info.goal_x.size(), m.num_objects, [&] { return what + " goal_x"; });
  CheckCount(info.goal_y.size(), m.num_objects, [&] { return what + " goal_y"; });
  if (m.episodes.count({info.env, info.episode}) != 0) Invalid(what + " was already begun");

  std::string& s = m.line;
  s = "{\"type\":\"episode\"";
  AppendKey(s, "env");
  AppendInt(s, info.env);
  AppendKey(s, "episode");
  AppendInt(s, info.episode);
  AppendKey(s, "seed");
  AppendU64(s, info.seed);
  AppendKey(s, "classes");
  AppendArray(s, info.classes, [&](const std::string& c) { AppendString(s, c, what + " class"); });
  AppendKey(s, "masses_kg");
  AppendArray(s, info.masses_kg, [&](double v) { AppendDouble(s, v); });
  AppendKey(s, "goals");
  s += '[';
  for (std::size_t l = 0; l < info.goal_x.size(); ++l) {
    s += l > 0 ? ",[" : "[";
    AppendDouble(s, info.goal_x[l]);
    s += ',';
    AppendDouble(s, info.goal_y[l]);
    s += ']';
  }
  s += "]}";
  // Register only once the line is complete, so a failed call leaves no trace.
  m.episodes.emplace(Key{info.env, info.episode}, Impl::Open{});
  m.Emit(/*flush=*/false);
}

void RolloutWriter::WriteStep(int env, int episode, const StepRecord& step) {
  Impl& m = *impl_;
  Impl::Open& open = m.Find(env, episode, "step");
  const auto what = [&] {
    return "step t=" + std::to_string(step.t) + " of " + KeyName(env, episode);
  };
  if (step.t < 0) Invalid(what() + ": t must be >= 0");
  if (open.count > 0 && step.t <= open.last_t) {
    Invalid(what() + ": t does not increase (previous t=" + std::to_string(open.last_t) + ")");
  }
  if (open.count == std::numeric_limits<int>::max()) Invalid(what() + ": too many steps");
  CheckCount(step.robots.size(), m.num_robots, [&] { return what() + " robots"; });
  CheckCount(step.objects.size(), m.num_objects, [&] { return what() + " objects"; });
  if (!step.internals.empty()) {
    CheckCount(step.internals.size(), m.num_robots, [&] { return what() + " internals"; });
  }
  for (std::size_t i = 0; i < step.internals.size(); ++i) {
    const policy::RobotInternals& in = step.internals[i];
    const auto w = [&] { return what() + " internals[" + std::to_string(i) + "]"; };
    if (!in.priority.empty()) {
      CheckCount(in.priority.size(), m.num_objects, [&] { return w() + ".priority"; });
    }
    if (in.c.size() > static_cast<std::size_t>(kMaxRolloutPriorityCommands)) {
      Invalid(w() + ".c has " + std::to_string(in.c.size()) + " entries, more than " +
              std::to_string(kMaxRolloutPriorityCommands));
    }
  }

  std::string& s = m.line;
  s = "{\"type\":\"step\"";
  AppendKey(s, "env");
  AppendInt(s, env);
  AppendKey(s, "episode");
  AppendInt(s, episode);
  AppendKey(s, "t");
  AppendInt(s, step.t);
  AppendKey(s, "robots");
  AppendArray(s, step.robots, [&](const RobotFrame& r) { AppendFrame(s, r, kRobotColumns); });
  AppendKey(s, "objects");
  AppendArray(s, step.objects, [&](const ObjectFrame& o) { AppendFrame(s, o, kObjectColumns); });
  if (!step.internals.empty()) {
    AppendKey(s, "internals");
    AppendArray(s, step.internals, [&](const policy::RobotInternals& in) {
      s += "{\"priority\":";
      AppendArray(s, in.priority, [&](double v) { AppendDouble(s, v); });
      AppendKey(s, "target");
      AppendInt(s, in.target);
      AppendKey(s, "alpha");
      AppendInt(s, in.alpha);
      AppendKey(s, "beta");
      AppendInt(s, in.beta);
      AppendKey(s, "c");
      AppendArray(s, in.c, [&](int v) { AppendInt(s, v); });
      if (in.shield) {  // [chosen v, chosen omega, chosen discrete, sent v, sent omega, action, condition]
        const policy::ShieldDecision& d = *in.shield;
        AppendKey(s, "shield");
        s += '[';
        AppendDouble(s, d.chosen.v_mps);
        s += ',';
        AppendDouble(s, d.chosen.omega_radps);
        s += ',';
        AppendInt(s, d.chosen_discrete);
        s += ',';
        AppendDouble(s, d.sent.v_mps);
        s += ',';
        AppendDouble(s, d.sent.omega_radps);
        s += ',';
        AppendInt(s, static_cast<int>(d.action));
        s += ',';
        AppendInt(s, static_cast<int>(d.condition));
        s += ']';
      }
      s += '}';
    });
  }
  s += '}';
  m.Emit(/*flush=*/false);
  open.last_t = step.t;
  ++open.count;
}

void RolloutWriter::EndEpisode(int env, int episode, int steps) {
  Impl& m = *impl_;
  Impl::Open& open = m.Find(env, episode, "episode end");
  if (steps != open.count) {
    Invalid("episode end of " + KeyName(env, episode) + ": steps = " + std::to_string(steps) +
            " but " + std::to_string(open.count) + " steps were written");
  }
  std::string& s = m.line;
  s = "{\"type\":\"episode_end\"";
  AppendKey(s, "env");
  AppendInt(s, env);
  AppendKey(s, "episode");
  AppendInt(s, episode);
  AppendKey(s, "steps");
  AppendInt(s, steps);
  s += '}';
  m.Emit(/*flush=*/true);
  open.ended = true;
}

void RolloutWriter::Flush() {
  impl_->out->flush();
  if (!*impl_->out) throw std::runtime_error("RolloutWriter: flush of the output stream failed");
}

void WriteRollout(std::ostream& out, const Rollout& rollout) {
  RolloutWriter writer(out, rollout.header);
  for (const Episode& ep : rollout.episodes) {
    writer.BeginEpisode(ep.info);
    for (const StepRecord& step : ep.steps) writer.WriteStep(ep.info.env, ep.info.episode, step);
    // An incomplete episode stays incomplete: writing its end would claim data the file never
    // had.
    if (ep.complete) {
      if (ep.steps.size() > static_cast<std::size_t>(std::numeric_limits<int>::max())) {
        Invalid("episode " + KeyName(ep.info.env, ep.info.episode) + " has too many steps");
      }
      writer.EndEpisode(ep.info.env, ep.info.episode, static_cast<int>(ep.steps.size()));
    }
  }
  writer.Flush();
}

}  // namespace analysis::trace
