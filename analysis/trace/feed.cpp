#include "analysis/trace/feed.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <istream>
#include <memory>
#include <stdexcept>

#include "model/error.h"
#include "model/spec_yaml.h"

namespace analysis::trace {
namespace {

// Shortest text that reads back to the value; a float-valued double (the model's numbers are
// float) as the float it is ("0.16", not "0.15999999642372131").
std::string Num(double x) {
  char buf[64];
  const float f = static_cast<float>(x);
  const auto r = static_cast<double>(f) == x ? std::to_chars(buf, buf + sizeof buf, f)
                                             : std::to_chars(buf, buf + sizeof buf, x);
  return std::string(buf, r.ptr);
}

// A record an observer rejects is bad input of the trace, located at its line.
RolloutError Located(const std::string& source, std::int64_t line, const std::string& why) {
  // A message that already names the source keeps its own location.
  std::string reason = why;
  if (reason.rfind(source + ": ", 0) == 0) reason = reason.substr(source.size() + 2);
  return RolloutError(source, line, reason);
}

}  // namespace

model::Model CompileTraceScenario(const RolloutHeader& h, const std::string& source) {
  const auto fail = [&](const std::string& why) -> model::Model {
    throw RolloutError(source, 1, "header: " + why);
  };
  if (h.scenario_yaml.empty()) {
    return fail("scenario_yaml is empty: the trace does not say which scenario it ran on, so "
                "it cannot be analysed");
  }
  const model::Model m = [&] {
    try {
      return model::Compile(
          model::LoadSpecFromString(h.scenario_yaml, source + " (header scenario_yaml)"));
    } catch (const model::SpecError& e) {
      return fail(std::string("scenario_yaml does not compile: ") + e.what());
    }
  }();
  if (h.num_robots != m.num_robots || h.num_objects != m.num_objects) {
    return fail("num_robots " + std::to_string(h.num_robots) + " and num_objects " +
                std::to_string(h.num_objects) + " differ from its scenario's " +
                std::to_string(m.num_robots) + " and " + std::to_string(m.num_objects));
  }
  // The writer records the model's own values, converted to double: equal to the bit, up to
  // float rounding for a file written by another tool.
  const auto same = [&](const char* field, double header, double model) {
    if (std::abs(header - model) > 1e-6 * std::max(1.0, std::abs(model))) {
      fail(std::string(field) + " " + Num(header) + " differs from its scenario's " + Num(model));
    }
  };
  same("control_period_s", h.control_period_s, m.control_dt_s);
  same("goal_radius_m", h.goal_radius_m, m.goal_radius_m);
  same("robot_radius_m", h.robot_radius_m, m.robot_radius_m);
  same("object_radius_m", h.object_radius_m, m.object_radius_m);
  same("arena_half_extent_m", h.arena_half_extent_m, m.arena_half_extent_m);
  return m;
}

TraceEnd FeedStream(std::istream& in, const std::string& source, TraceObserver& observer,
                    const FeedOptions& options, std::uintmax_t total_bytes) {
  RolloutReader reader(in, source, options.reader);
  const model::Model model = CompileTraceScenario(reader.header(), source);
  observer.BeginTrace(reader.header(), model, source);
  TraceEnd end;
  RolloutRecord record;
  try {
    while (reader.Next(&record)) {
      switch (record.kind) {
        case RolloutRecord::Kind::kEpisodeBegin:
          ++end.episodes;
          observer.BeginEpisode(record.info, record.line);
          break;
        case RolloutRecord::Kind::kStep:
          ++end.steps;
          observer.Step(record.env, record.episode, record.step, record.line);
          break;
        case RolloutRecord::Kind::kEpisodeEnd:
          observer.EndEpisode(record.env, record.episode, record.steps, record.line);
          break;
      }
      // Every 1024 records (two or three train episodes): often enough for a bar, and the
      // seek that reads the position is cheap at that rate.
      if (options.progress && total_bytes > 0 && ((end.steps + end.episodes) & 1023) == 0) {
        const std::streamoff pos = in.rdbuf()->pubseekoff(0, std::ios::cur, std::ios::in);
        if (pos > 0) options.progress(std::min(1.0, static_cast<double>(pos) / total_bytes));
      }
    }
    end.warnings = reader.EndOfInputWarnings();
  } catch (const RolloutError& e) {
    end.error_kind = TraceError::kBadInput;
    end.error = e.what();
    end.failure = std::current_exception();
  } catch (const std::invalid_argument& e) {
    const RolloutError located = Located(source, record.line, e.what());
    end.error_kind = TraceError::kBadInput;
    end.error = located.what();
    end.failure = std::make_exception_ptr(located);
  }
  observer.EndTrace(end);
  if (options.progress) options.progress(1.0);
  return end;
}

TraceEnd FeedFile(const std::string& path, TraceObserver& observer, const FeedOptions& options) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) {
    throw RolloutError(path, 0, "is a directory, not a rollout file");
  }
  std::ifstream file(path, std::ios::binary);
  if (!file) throw RolloutError(path, 0, "cannot open for reading");
  const std::uintmax_t size = std::filesystem::file_size(path, ec);
  return FeedStream(file, path, observer, options, ec ? 0 : size);
}

TraceEnd FeedRollout(const Rollout& rollout, const model::Model& model, const std::string& source,
                     TraceObserver& observer) {
  observer.BeginTrace(rollout.header, model, source);
  TraceEnd end;
  end.warnings = rollout.warnings;
  try {
    for (const Episode& ep : rollout.episodes) {
      ++end.episodes;
      observer.BeginEpisode(ep.info, 0);
      for (const StepRecord& step : ep.steps) {
        ++end.steps;
        observer.Step(ep.info.env, ep.info.episode, step, 0);
      }
      if (ep.complete) {
        observer.EndEpisode(ep.info.env, ep.info.episode, static_cast<int>(ep.steps.size()), 0);
      }
    }
  } catch (const std::invalid_argument& e) {
    const RolloutError located = Located(source, 0, e.what());
    end.error_kind = TraceError::kBadInput;
    end.error = located.what();
    end.failure = std::make_exception_ptr(located);
  }
  observer.EndTrace(end);
  return end;
}

}  // namespace analysis::trace
