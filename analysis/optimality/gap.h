#pragma once
// The optimality gap of a team's allocation, for teams that do not know weights (and the
// oracle, which does), against the best allocation an auditor who knows them computes.
//
// At every decision step (every decision_period_steps control steps) of every episode the
// allocation the team executes (each robot's target: TIHDP's l*_i, a scripted team's choice,
// from the rollout's internals) is compared with the optimal coalition assignment of the same
// state (coalition.h, Cbc): objects served (an object is served when at least k_l robots
// target it), total approach distance to the pushing positions, agreement per robot. Every
// control step adds to the coalition errors: robot-seconds on objects the team cannot move
// (heavy), robot-seconds on objects with fewer robots than they need (a medium object pushed by
// one robot), and robot-seconds idle while transportable work remains. Per episode: objects
// delivered and the completion time, against the oracle's time-extended plan from the
// episode's initial state (plan.h).
//
// The analyzer is a trace observer (analysis/trace/observer.h, fed by analysis::Drive): a fresh
// run and a rollout file of the same episodes give the same result. Coalition sizes k_l come
// from team_sizes.h. Memory: the report keeps one EpisodeGap per episode (it grows with the
// episodes, ~150 bytes each) and the first max_kept_decisions decisions; the summary covers
// every decision.

#include <array>
#include <limits>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "analysis/optimality/coalition.h"
#include "analysis/optimality/plan.h"
#include "analysis/optimality/time_model.h"
#include "analysis/run/metrics.h"
#include "analysis/trace/observer.h"
#include "analysis/trace/rollout.h"

namespace analysis::optimality {

struct GapOptions {
  /// The allocation is compared every this many control steps (10: once per second).
  int decision_period_steps = 10;
  CoalitionOptions ilp;
  PlanOptions plan;  ///< The oracle's plan per episode.
  /// Decisions listed in the report (the first ones in stream order; about 40 per episode).
  /// The summary counts all of them.
  int max_kept_decisions = 20000;
};

/// One decision: the team's allocation against the optimal one from the same state.
struct DecisionGap {
  int episode = 0;
  int t = 0;                      ///< Control step.
  int team_served = 0;            ///< Objects with at least k_l robots targeting them.
  int optimal_served = 0;
  /// Approach distance (m) of the robots on served objects; with more than k_l robots on an
  /// object all of them count (the extra ones are wasted effort).
  double team_distance_m = 0;
  double optimal_distance_m = 0;
  int robots_agreeing = 0;        ///< Robots whose target is the optimal allocation's.
  bool team_optimal = false;      ///< Same served count and distance (within 1e-6 relative).
  SolveInfo solve;                ///< The ILP's status and time.
};

struct EpisodeGap {
  int env = 0;
  int episode = 0;
  /// Transportable objects and those delivered at the end, as COR counts them
  /// (sim/transport.h).
  int transportable = 0;
  int delivered = 0;
  /// First time (s) every transportable object was delivered; NaN if never.
  double completion_s = std::numeric_limits<double>::quiet_NaN();
  double oracle_makespan_s = std::numeric_limits<double>::quiet_NaN();  ///< Plan from t = 0.
  int oracle_planned = 0;
  SolveInfo oracle_solve;
  double heavy_robot_s = 0;       ///< Robot-seconds targeting objects the team cannot move.
  double undermanned_robot_s = 0; ///< Robot-seconds on objects with 1 <= robots < k_l.
  double idle_robot_s = 0;        ///< Robot-seconds without a live target while work remains.
  int decisions = 0;
  int optimal_decisions = 0;
  int robots_agreeing = 0;        ///< Summed over decisions.
};

struct GapSummary {
  int episodes = 0;
  int decisions = 0;
  /// The rates and gaps below are over the decisions whose ILP was proven optimal; the others
  /// are only counted (ilp_not_optimal).
  double agreement_rate = 0;      ///< Robots agreeing / robot-decisions.
  double optimal_rate = 0;        ///< Decisions whose allocation is optimal.
  Interval served_gap;            ///< optimal_served - team_served, per decision.
  /// team - optimal distance (m), over decisions with equal served counts; NaN if none.
  Interval distance_gap_m;
  int distance_gap_decisions = 0;
  Interval heavy_robot_s, undermanned_robot_s, idle_robot_s;  ///< Per episode.
  Interval delivered_fraction;    ///< Per episode (COR).
  int completed_episodes = 0;
  double mean_completion_s = std::numeric_limits<double>::quiet_NaN();  ///< Completed ones.
  double mean_oracle_makespan_s = std::numeric_limits<double>::quiet_NaN();
  double ilp_median_s = 0, ilp_max_s = 0;    ///< Solve time per decision.
  double plan_median_s = 0, plan_max_s = 0;  ///< Solve time per oracle plan.
  int ilp_not_optimal = 0;        ///< Decisions whose ILP stopped before proving optimality.
  int plans_not_optimal = 0;
};

struct GapReport {
  std::string scenario;
  std::string team;               ///< Team description (policy::Describe or the rollout's).
  std::string source;             ///< The rollout file, or analysis::FreshSource of a fresh run.
  int num_robots = 0, num_objects = 0;
  std::array<int, model::kNumWeightClasses> robots_needed{};  ///< k per class, 0: immovable.
  int decision_period_steps = 0;
  double control_period_s = 0;
  std::vector<DecisionGap> decisions;  ///< In (episode, t) order.
  std::vector<EpisodeGap> episodes;    ///< In episode order.
  GapSummary summary;
  std::vector<std::string> warnings;
  std::string error;  ///< Why the trace ended early, or empty.
};

/// Accumulates a GapReport from one trace at a time.
class GapAnalyzer final : public trace::TraceObserver {
 public:
  /// @throws std::invalid_argument if options.decision_period_steps < 1 or
  ///   max_kept_decisions < 0.
  explicit GapAnalyzer(GapOptions options);
  ~GapAnalyzer() override;
  GapAnalyzer(const GapAnalyzer&) = delete;
  GapAnalyzer& operator=(const GapAnalyzer&) = delete;
  void BeginTrace(const trace::RolloutHeader& header, const model::Model& model,
                  const std::string& source) override;
  void BeginEpisode(const trace::EpisodeInfo& info, std::int64_t line) override;
  /// @throws std::invalid_argument if the record has no targets (internals), sizes differ
  ///   from the model, a position is not finite, or a class name is unknown, naming the
  ///   episode and step.
  void Step(int env, int episode, const trace::StepRecord& step, std::int64_t line) override;
  void EndEpisode(int env, int episode, int steps, std::int64_t line) override;
  /// Ends the report, with its summary. Episodes never ended are reported with a warning.
  void EndTrace(const trace::TraceEnd& end) override;
  /// The report of the last trace. @throws std::logic_error before a trace ended.
  const GapReport& Result() const;

 private:
  struct Open;  // an episode being analysed (gap.cpp)
  /// The decisions' part of the summary, accumulated as they come.
  struct Totals {
    /// ILP solve times kept for the median (the first ones; the maximum covers all).
    static constexpr int kMaxTimedDecisions = 100000;
    long long decisions = 0, compared = 0, ilp_not_optimal = 0, agree = 0, optimal = 0;
    long long dropped = 0;  ///< Decisions beyond max_kept_decisions.
    RunningMean served, dist;
    std::vector<double> ilp_seconds;
    double ilp_max_s = 0;
    void Add(const DecisionGap& d);
  };
  static GapSummary Summarize(const Totals& totals, const GapReport& report);
  void Decide(Open& ep, const trace::StepRecord& step);
  const model::Model* model_ = nullptr;  ///< During a trace only.
  GapOptions options_;
  TimeModel time_model_;
  GapReport report_;
  Totals totals_;
  bool has_result_ = false;
  std::map<std::pair<int, int>, Open> open_;
};

}  // namespace analysis::optimality
