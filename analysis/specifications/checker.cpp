#include "analysis/specifications/checker.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "model/spec_yaml.h"
#include "sim/rollout_io.h"

namespace analysis::specifications {

int SpecReport::total_violations() const {
  int n = 0;
  for (const SpecSummary& s : specs) n += s.violations;
  return n;
}

SpecificationChecker::SpecificationChecker(const model::Model& model, SpecificationSet specs,
                                           SignalOptions options)
    : model_(model), specs_(std::move(specs)), options_(options) {
  if (specs_.specs.empty()) {
    throw std::invalid_argument("SpecificationChecker: no specifications (from '" + specs_.source + "')");
  }
  report_.scenario = model.spec.name;
  report_.spec_source = specs_.source;
  for (const Specification& s : specs_.specs) {
    SpecSummary sum;
    sum.name = s.name;
    sum.formula = s.formula.text;
    report_.specs.push_back(sum);
  }
}

void SpecificationChecker::BeginEpisode(const sim::EpisodeInfo& info) {
  Open ep;
  ep.info = info;
  open_[{info.env, info.episode}] = std::move(ep);
}

void SpecificationChecker::Step(int env, int episode, const sim::StepRecord& step) {
  const auto it = open_.find({env, episode});
  if (it == open_.end()) {
    throw std::invalid_argument("episode " + std::to_string(episode) + " (env " + std::to_string(env) +
                                "), step " + std::to_string(step.t) + ": step of an episode never begun");
  }
  const Sample s = ComputeSignals(model_, it->second.info, step, options_);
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

void SpecificationChecker::EndEpisode(int env, int episode, int) {
  const auto it = open_.find({env, episode});
  if (it == open_.end()) {
    throw std::invalid_argument("episode " + std::to_string(episode) + " (env " + std::to_string(env) +
                                "): ended but never begun");
  }
  Close(it->second);
  open_.erase(it);
}

SpecReport SpecificationChecker::Finish() {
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
  return report_;
}

Trace MakeTrace(const model::Model& model, const sim::Episode& episode, const SignalOptions& options) {
  Trace trace;
  for (const sim::StepRecord& step : episode.steps) {
    const Sample s = ComputeSignals(model, episode.info, step, options);
    trace.Append(s[static_cast<int>(Signal::kTime)], s);
  }
  return trace;
}

SpecReport CheckTeam(const model::Model& model, const policy::TeamSpec& team, RunOptions options,
                     const SpecificationSet& specs) {
  SpecificationChecker checker(model, specs);
  RunObserved(model, team, std::move(options), checker);
  SpecReport report = checker.Finish();
  report.team = policy::Describe(team);
  report.source = "fresh run";
  return report;
}

SpecReport CheckRolloutFile(const std::string& path, const SpecificationSet& specs) {
  const sim::Rollout rollout = sim::ReadRolloutFile(path);
  const model::Model model = CompileRolloutScenario(rollout, path);
  SpecificationChecker checker(model, specs);
  FeedRollout(rollout, checker);
  SpecReport report = checker.Finish();
  report.team = rollout.header.team.name;
  report.source = path;
  for (const std::string& w : rollout.warnings) report.warnings.push_back(w);
  return report;
}

}  // namespace analysis::specifications
