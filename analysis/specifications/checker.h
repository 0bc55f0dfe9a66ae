#pragma once
// Checking safety specifications on the record stream of a run (analysis::RunObserver): each
// episode's signals (signals.h) are collected into a trace, and at the episode's end every
// specification is evaluated on it (formula.h). A fresh run and a rollout file of the same
// episodes give the same report.

#include <limits>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "analysis/run/runner.h"
#include "analysis/specifications/formula.h"
#include "analysis/specifications/signals.h"
#include "analysis/specifications/spec_file.h"
#include "model/model.h"
#include "sim/rollout.h"

namespace analysis::specifications {

/// One specification on one episode.
struct SpecResult {
  int episode = 0;
  int env = 0;
  int spec = 0;              ///< Index into SpecReport::specs.
  double robustness = 0;     ///< rho at t = 0; < 0: violated.
  bool violated = false;
  ViolationTime when;        ///< NaN if not violated (formula.h, Evaluate).
  int steps = 0;             ///< Records in the trace.
};

/// Per specification, over episodes.
struct SpecSummary {
  std::string name;
  std::string formula;       ///< As written.
  int episodes = 0;
  int violations = 0;
  double min_robustness = std::numeric_limits<double>::quiet_NaN();
  int min_episode = -1;      ///< Episode of min_robustness (the lowest index on a tie).
  double mean_robustness = std::numeric_limits<double>::quiet_NaN();  ///< Over finite values.
};

struct SpecReport {
  std::string scenario;
  std::string team;
  std::string source;        ///< "fresh run" or the rollout file.
  std::string spec_source;   ///< The specification file.
  std::vector<SpecSummary> specs;
  std::vector<SpecResult> results;  ///< In (episode, spec) order.
  std::vector<std::string> warnings;
  int total_violations() const;
};

/// Accumulates a SpecReport from a record stream.
class SpecificationChecker final : public RunObserver {
 public:
  /// @throws std::invalid_argument if `specs` holds no specification.
  SpecificationChecker(const model::Model& model, SpecificationSet specs, SignalOptions options = {});
  void BeginEpisode(const sim::EpisodeInfo& info) override;
  /// @throws std::invalid_argument for a step of an episode never begun or records that do not
  ///   fit the model (ComputeSignals).
  void Step(int env, int episode, const sim::StepRecord& step) override;
  void EndEpisode(int env, int episode, int steps) override;
  /// The report; episodes never ended are evaluated on what was recorded, with a warning.
  SpecReport Finish();

 private:
  struct Open {
    sim::EpisodeInfo info;
    Trace trace;
  };
  void Close(const Open& ep);
  const model::Model& model_;
  SpecificationSet specs_;
  SignalOptions options_;
  SpecReport report_;
  std::map<std::pair<int, int>, Open> open_;
};

/// The trace of one recorded episode (e.g. for a falsifier that runs one episode itself).
/// @throws std::invalid_argument as ComputeSignals, or if times do not increase.
Trace MakeTrace(const model::Model& model, const sim::Episode& episode, const SignalOptions& options = {});

/// Runs `options.episodes` fresh episodes of `team` and checks them.
/// @throws std::invalid_argument for bad options (options.observer must be null).
SpecReport CheckTeam(const model::Model& model, const policy::TeamSpec& team, RunOptions options,
                     const SpecificationSet& specs);

/// Checks a recorded rollout; its scenario is compiled from the header's YAML.
/// @throws sim::RolloutError, model::SpecError, std::invalid_argument.
SpecReport CheckRolloutFile(const std::string& path, const SpecificationSet& specs);

}  // namespace analysis::specifications
