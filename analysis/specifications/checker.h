#pragma once
// Checking safety specifications on a trace (an observer, analysis/trace/observer.h, fed by
// analysis::Drive): each episode's signals (signals.h) are collected into a signal trace, and at
// the episode's end every specification is evaluated on it (formula.h) and the signals are
// dropped. A fresh run and a rollout file of the same episodes give the same report. The report
// keeps one SpecResult per (episode, specification): it grows with the episodes (about 60 bytes
// each).

#include <limits>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "analysis/trace/observer.h"
#include "analysis/specifications/formula.h"
#include "analysis/specifications/signals.h"
#include "analysis/specifications/spec_file.h"
#include "model/model.h"
#include "analysis/trace/rollout.h"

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
  std::string source;        ///< The rollout file, or analysis::FreshSource of a fresh run.
  std::string spec_source;   ///< The specification file.
  std::vector<SpecSummary> specs;
  std::vector<SpecResult> results;  ///< In (episode, spec) order.
  std::vector<std::string> warnings;
  std::string error;         ///< Why the trace ended early, or empty.
  int total_violations() const;
  /// No violation, a whole trace, and evidence: at least one (episode, specification) checked.
  bool Passed() const { return error.empty() && total_violations() == 0 && !results.empty(); }
};

/// Accumulates a SpecReport from one trace at a time.
class SpecificationChecker final : public trace::TraceObserver {
 public:
  /// @throws std::invalid_argument if `specs` holds no specification.
  explicit SpecificationChecker(SpecificationSet specs, SignalOptions options = {});
  void BeginTrace(const trace::RolloutHeader& header, const model::Model& model,
                  const std::string& source) override;
  void BeginEpisode(const trace::EpisodeInfo& info, std::int64_t line) override;
  /// @throws std::invalid_argument for a step of an episode never begun or records that do not
  ///   fit the model (ComputeSignals).
  void Step(int env, int episode, const trace::StepRecord& step, std::int64_t line) override;
  void EndEpisode(int env, int episode, int steps, std::int64_t line) override;
  /// Ends the report; episodes never ended are evaluated on what was recorded, with a warning.
  void EndTrace(const trace::TraceEnd& end) override;
  /// The report of the last trace. @throws std::logic_error before a trace ended.
  const SpecReport& Result() const;

 private:
  struct Open {
    analysis::trace::EpisodeInfo info;
    Trace trace;
    EpisodeMemory memory;
  };
  void Close(const Open& ep);
  const model::Model* model_ = nullptr;  ///< During a trace only.
  SpecificationSet specs_;
  SignalOptions options_;
  SpecReport report_;
  bool has_result_ = false;
  std::map<std::pair<int, int>, Open> open_;
};

/// The trace of one recorded episode (e.g. for a falsifier that runs one episode itself).
/// @throws std::invalid_argument as ComputeSignals, or if times do not increase.
Trace MakeTrace(const model::Model& model, const analysis::trace::Episode& episode, const SignalOptions& options = {});

}  // namespace analysis::specifications
