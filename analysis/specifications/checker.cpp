#include "analysis/specifications/checker.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "policy/team_spec.h"

namespace analysis::specifications {

int SpecReport::total_violations() const {
  int n = 0;
  for (const SpecSummary& s : specs) n += s.violations;
  return n;
}

SpecificationChecker::SpecificationChecker(SpecificationSet specs, SignalOptions options)
    : specs_(std::move(specs)), options_(options) {
  if (specs_.specs.empty()) {
    throw std::invalid_argument("SpecificationChecker: no specifications (from '" + specs_.source + "')");
  }
}

void SpecificationChecker::BeginTrace(const trace::RolloutHeader& header,
                                      const model::Model& model, const std::string& source) {
  model_ = &model;
  open_.clear();
  has_result_ = false;
  report_ = SpecReport{};
  report_.scenario = model.spec.name;
  report_.team = policy::Describe(header.team);
  report_.source = source;
  report_.spec_source = specs_.source;
  for (const Specification& s : specs_.specs) {
    SpecSummary sum;
    sum.name = s.name;
    sum.formula = s.formula.text;
    report_.specs.push_back(sum);
  }
}

void SpecificationChecker::BeginEpisode(const analysis::trace::EpisodeInfo& info, std::int64_t) {
  if (model_ == nullptr) throw std::logic_error("SpecificationChecker: BeginEpisode outside a trace");
  Open ep;
  ep.info = info;
  open_[{info.env, info.episode}] = std::move(ep);
}

void SpecificationChecker::Step(int env, int episode, const analysis::trace::StepRecord& step,
                                std::int64_t) {
  const auto it = open_.find({env, episode});
  if (it == open_.end()) {
    throw std::invalid_argument("episode " + std::to_string(episode) + " (env " + std::to_string(env) +
                                "), step " + std::to_string(step.t) + ": step of an episode never begun");
  }
  const Sample s = ComputeSignals(*model_, it->second.info, step, options_, &it->second.memory);
  it->second.trace.Append(s[static_cast<int>(Signal::kTime)], s);
}

void SpecificationChecker::Close(const Open& ep) {
  if (ep.trace.size() == 0) {
    report_.warnings.push_back("episode " + std::to_string(ep.info.episode) + " (env " +
                               std::to_string(ep.info.env) + ") has no records: not checked");
    return;
  }
  for (std::size_t k = 0; k < specs_.specs.size(); ++k) {
    const Evaluation e = Evaluate(specs_.specs[k].formula, ep.trace);
    SpecResult r;
    r.episode = ep.info.episode;
    r.env = ep.info.env;
    r.spec = static_cast<int>(k);
    r.robustness = e.robustness;
    r.violated = e.violated;
    r.when = e.when;
    r.steps = ep.trace.size();
    report_.results.push_back(r);
  }
}

void SpecificationChecker::EndEpisode(int env, int episode, int, std::int64_t) {
  const auto it = open_.find({env, episode});
  if (it == open_.end()) {
    throw std::invalid_argument("episode " + std::to_string(episode) + " (env " + std::to_string(env) +
                                "): ended but never begun");
  }
  Close(it->second);
  open_.erase(it);
}

void SpecificationChecker::EndTrace(const trace::TraceEnd& end) {
  if (model_ == nullptr) throw std::logic_error("SpecificationChecker: EndTrace outside a trace");
  report_.warnings.insert(report_.warnings.begin(), end.warnings.begin(), end.warnings.end());
  report_.error = end.error;
  for (const auto& [key, ep] : open_) {
    report_.warnings.push_back("episode " + std::to_string(key.second) + " (env " +
                               std::to_string(key.first) + ") incomplete: checked up to its last record");
    Close(ep);
  }
  open_.clear();
  // Records of a batch arrive interleaved across environments: sorting makes the report
  // independent of where the records came from.
  std::stable_sort(report_.results.begin(), report_.results.end(), [](const SpecResult& a, const SpecResult& b) {
    return a.episode != b.episode ? a.episode < b.episode : a.spec < b.spec;
  });
  for (SpecSummary& s : report_.specs) s = SpecSummary{s.name, s.formula};
  std::vector<double> sum(report_.specs.size(), 0);
  std::vector<int> finite(report_.specs.size(), 0);
  for (const SpecResult& r : report_.results) {
    SpecSummary& s = report_.specs[static_cast<std::size_t>(r.spec)];
    ++s.episodes;
    s.violations += r.violated;
    if (s.min_episode < 0 || r.robustness < s.min_robustness) {
      s.min_robustness = r.robustness;
      s.min_episode = r.episode;
    }
    if (std::isfinite(r.robustness)) {
      sum[static_cast<std::size_t>(r.spec)] += r.robustness;
      ++finite[static_cast<std::size_t>(r.spec)];
    }
  }
  for (std::size_t k = 0; k < report_.specs.size(); ++k) {
    if (finite[k] > 0) report_.specs[k].mean_robustness = sum[k] / finite[k];
  }
  model_ = nullptr;
  has_result_ = true;
}

const SpecReport& SpecificationChecker::Result() const {
  if (!has_result_) throw std::logic_error("SpecificationChecker::Result before a trace ended");
  return report_;
}

Trace MakeTrace(const model::Model& model, const analysis::trace::Episode& episode, const SignalOptions& options) {
  Trace trace;
  EpisodeMemory memory;
  for (const analysis::trace::StepRecord& step : episode.steps) {
    const Sample s = ComputeSignals(model, episode.info, step, options, &memory);
    trace.Append(s[static_cast<int>(Signal::kTime)], s);
  }
  return trace;
}

}  // namespace analysis::specifications
