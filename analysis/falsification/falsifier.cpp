#include "analysis/falsification/falsifier.h"

#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "analysis/run/drive.h"
#include "analysis/specifications/checker.h"
#include "model/spec_yaml.h"

namespace analysis::falsification {
namespace {

int FindSpec(const specifications::SpecificationSet& specs, const std::string& name) {
  if (specs.specs.empty()) {
    throw std::invalid_argument(specs.source + ": holds no specification");
  }
  if (name.empty()) {
    if (specs.specs.size() == 1) return 0;
    std::string names;
    for (const auto& s : specs.specs) names += (names.empty() ? "" : ", ") + s.name;
    throw std::invalid_argument(specs.source + " holds " + std::to_string(specs.specs.size()) +
                                " specifications; choose one with --spec (" + names + ")");
  }
  for (std::size_t k = 0; k < specs.specs.size(); ++k) {
    if (specs.specs[k].name == name) return static_cast<int>(k);
  }
  std::string names;
  for (const auto& s : specs.specs) names += (names.empty() ? "" : ", ") + s.name;
  throw std::invalid_argument("no specification '" + name + "' in " + specs.source +
                              " (it has: " + names + ")");
}

/// A scenario name for the worst case: the original's, with a suffix, within 64 bytes.
std::string WorstName(const std::string& scenario) {
  const std::string suffix = "-worst";
  return scenario.substr(0, 64 - suffix.size()) + suffix;
}

std::string Shortest(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

}  // namespace

double EpisodeRobustness(const model::ScenarioSpec& spec, const policy::TeamSpec& team,
                         const specifications::SpecificationSet& specs, int spec_index,
                         std::uint64_t seed, const RunOptions& run) {
  const model::Model model = model::Compile(spec);
  specifications::SpecificationSet one;
  one.source = specs.source;
  one.specs.push_back(specs.specs.at(static_cast<std::size_t>(spec_index)));
  RunOptions o = run;
  o.episodes = 1;
  o.seed = seed;
  o.observer = nullptr;
  o.progress = nullptr;
  specifications::SpecificationChecker checker(std::move(one));
  const DriveResult driven = Drive(FreshRun{&model, team, o}, {&checker});
  trace::ThrowIfFailed(driven.end);
  const specifications::SpecReport& report = checker.Result();
  if (report.results.size() != 1) {
    throw std::logic_error("falsifier: expected one specification result, got " +
                           std::to_string(report.results.size()));
  }
  return report.results[0].robustness;
}

FalsificationReport Falsify(const model::Model& model, const policy::TeamSpec& team,
                            const specifications::SpecificationSet& specs,
                            const FalsifyOptions& options, const RunOptions& run,
                            const std::function<void(int, int)>& progress) {
  const int index = FindSpec(specs, options.spec);
  const SearchSpace space(model, options.space);
  const std::uint64_t seed = options.search.seed;
  FalsificationReport rep;
  rep.scenario = model.spec.name;
  rep.team = team.shield.enabled ? team.name + " + shield" : team.name;
  rep.spec = specs.specs[static_cast<std::size_t>(index)].name;
  rep.formula = specs.specs[static_cast<std::size_t>(index)].formula.text;
  rep.spec_source = specs.source;
  rep.seed = seed;
  rep.budget = options.search.budget;
  rep.dimensions = space.dimensions();

  const std::string name = WorstName(model.spec.name);
  const Objective f = [&](const std::vector<double>& x) {
    const Candidate c = space.Decode(x);
    Evaluation e;
    if (!c.feasible()) {
      e.feasible = false;
      e.infeasibility = c.overlap_m;
      return e;
    }
    e.value = EpisodeRobustness(space.Scenario(c, name, ""), team, specs, index, seed, run);
    return e;
  };
  if (!options.run_optimizer && !options.run_random) {
    throw std::invalid_argument("falsifier: neither the optimizer nor random search is to run");
  }
  const int total =
      options.search.budget * ((options.run_optimizer ? 1 : 0) + (options.run_random ? 1 : 0));
  if (options.run_optimizer) {
    rep.optimizer = OptimizerSearch(f, space.lower(), space.upper(), options.search,
                                    [&](int done, int) {
                                      if (progress) progress(done, total);
                                    });
  }
  if (options.run_random) {
    const int offset = rep.optimizer ? rep.optimizer->rollouts : 0;
    rep.random = RandomSearch(f, space.lower(), space.upper(), options.search,
                              [&](int done, int) {
                                if (progress) progress(offset + done, total);
                              });
  }
  const SearchResult* worst = rep.optimizer ? &*rep.optimizer : &*rep.random;
  if (rep.random && rep.random->best_value < worst->best_value) worst = &*rep.random;
  if (worst->rollouts == 0) {
    throw std::runtime_error("falsifier: no feasible configuration was evaluated");
  }
  rep.worst_robustness = worst->best_value;
  rep.worst_method = worst->method;
  const std::string description =
      "Worst case found by tihdp falsify: team " + team.name + ", specification " + rep.spec +
      " (" + rep.formula + "), robustness " + Shortest(rep.worst_robustness) + ", " +
      worst->method + " search, seed " + std::to_string(seed) + ", from scenario " +
      model.spec.name + ".";
  rep.worst_case = space.Scenario(space.Decode(worst->best_x), name, description);
  // The replay goes through the text a user gets, not through the spec in memory.
  const model::ScenarioSpec reread =
      model::LoadSpecFromString(model::SaveSpecToString(rep.worst_case), name + ".yaml");
  rep.replay_robustness = EpisodeRobustness(reread, team, specs, index, seed, run);
  return rep;
}

}  // namespace analysis::falsification
