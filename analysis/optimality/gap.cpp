#include "analysis/optimality/gap.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "analysis/optimality/team_sizes.h"
#include "analysis/optimality/teams.h"
#include "model/spec_yaml.h"
#include "policy/team_spec.h"
#include "sim/step.h"
#include "sim/transport.h"

namespace analysis::optimality {

struct GapAnalyzer::Open {
  analysis::trace::EpisodeInfo info;
  EpisodeGap gap;
  std::vector<int> k;  ///< Per object: k_l if the team can move it (1 <= k_l <= N), else 0.
  std::vector<model::WeightClass> classes;
  bool completed = false;
};

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::string Where(int env, int episode, int t) {
  return "episode " + std::to_string(episode) + " (env " + std::to_string(env) + "), step " +
         std::to_string(t);
}

model::WeightClass ParseClass(const std::string& name, int env, int episode, int l) {
  for (int c = 0; c < model::kNumWeightClasses; ++c) {
    const auto wc = static_cast<model::WeightClass>(c);
    if (model::ToString(wc) == name) return wc;
  }
  throw std::invalid_argument("episode " + std::to_string(episode) + " (env " + std::to_string(env) +
                              "): object " + std::to_string(l) + " has unknown weight class '" +
                              name + "' (known: light, medium, heavy)");
}

// Distance (m) from a robot to the pushing position of an object: behind it on the line from
// its goal through it, as the push controller and the time model place it.
double ApproachDistance(const TimeModel& tm, const analysis::trace::RobotFrame& r, const analysis::trace::ObjectFrame& o,
                        double goal_x, double goal_y) {
  double ux = goal_x - o.x, uy = goal_y - o.y;
  const double n = std::hypot(ux, uy);
  double px = o.x, py = o.y;
  if (n > 1e-9) {
    ux /= n;
    uy /= n;
    px -= ux * tm.pushing_distance_m;
    py -= uy * tm.pushing_distance_m;
  }
  return std::hypot(r.x - px, r.y - py);
}

double Median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

Interval MeanOrNaN(const std::vector<double>& v) {
  if (v.empty()) return {kNaN, kNaN, kNaN};
  return MeanWithCI95(v);
}

}  // namespace

GapAnalyzer::GapAnalyzer(GapOptions options) : options_(options) {
  if (options_.decision_period_steps < 1) {
    throw std::invalid_argument("decision period = " + std::to_string(options_.decision_period_steps) +
                                " steps: must be >= 1");
  }
  if (options_.max_kept_decisions < 0) {
    throw std::invalid_argument("max_kept_decisions = " + std::to_string(options_.max_kept_decisions) +
                                ": must be >= 0");
  }
}

void GapAnalyzer::BeginTrace(const trace::RolloutHeader& header, const model::Model& model,
                             const std::string& source) {
  model_ = &model;
  open_.clear();
  totals_ = Totals{};
  has_result_ = false;
  report_ = GapReport{};
  report_.team = policy::Describe(header.team);
  report_.source = source;
  report_.scenario = model.spec.name;
  report_.num_robots = model.num_robots;
  report_.num_objects = model.num_objects;
  report_.robots_needed = DeriveTeamSizes(model);
  time_model_ = CalibratedTimeModel(model, report_.robots_needed);
  report_.decision_period_steps = options_.decision_period_steps;
  report_.control_period_s = model.control_dt_s;
}

GapAnalyzer::~GapAnalyzer() = default;

void GapAnalyzer::BeginEpisode(const analysis::trace::EpisodeInfo& info, std::int64_t) {
  if (model_ == nullptr) throw std::logic_error("GapAnalyzer: BeginEpisode outside a trace");
  const int M = model_->num_objects;
  for (std::size_t l = 0; l < info.goal_x.size() && l < info.goal_y.size(); ++l) {
    if (!std::isfinite(info.goal_x[l]) || !std::isfinite(info.goal_y[l])) {
      throw std::invalid_argument("episode " + std::to_string(info.episode) + ": goal of object " +
                                  std::to_string(l) + " is not finite");
    }
  }
  if (static_cast<int>(info.classes.size()) != M || static_cast<int>(info.goal_x.size()) != M ||
      static_cast<int>(info.goal_y.size()) != M) {
    throw std::invalid_argument("episode " + std::to_string(info.episode) + ": " +
                                std::to_string(info.classes.size()) + " objects, the scenario has " +
                                std::to_string(M));
  }
  Open ep;
  ep.info = info;
  ep.gap.env = info.env;
  ep.gap.episode = info.episode;
  for (int l = 0; l < M; ++l) {
    const model::WeightClass c = ParseClass(info.classes[l], info.env, info.episode, l);
    ep.classes.push_back(c);
    const int k = report_.robots_needed[static_cast<int>(c)];
    ep.k.push_back(k >= 1 && k <= model_->num_robots ? k : 0);
  }
  ep.gap.transportable = model_->num_transportable;  // fixed per scenario (sim/transport.h)
  open_[{info.env, info.episode}] = std::move(ep);
}

void GapAnalyzer::Step(int env, int episode, const analysis::trace::StepRecord& step, std::int64_t) {
  const auto it = open_.find({env, episode});
  if (it == open_.end()) {
    throw std::invalid_argument(Where(env, episode, step.t) + ": step of an episode never begun");
  }
  Open& ep = it->second;
  const int N = model_->num_robots, M = model_->num_objects;
  if (static_cast<int>(step.robots.size()) != N || static_cast<int>(step.objects.size()) != M) {
    throw std::invalid_argument(Where(env, episode, step.t) + ": " + std::to_string(step.robots.size()) +
                                " robots and " + std::to_string(step.objects.size()) +
                                " objects, the scenario has " + std::to_string(N) + " and " +
                                std::to_string(M));
  }
  if (static_cast<int>(step.internals.size()) != N) {
    throw std::invalid_argument(Where(env, episode, step.t) +
                                ": no robot targets recorded (internals): the team's allocation "
                                "is unknown");
  }
  for (int i = 0; i < N; ++i) {
    const int target = step.internals[i].target;
    if (target < -1 || target >= M) {
      throw std::invalid_argument(Where(env, episode, step.t) + ": robot " + std::to_string(i) +
                                  " has target " + std::to_string(target) + ", not in [-1, " +
                                  std::to_string(M) + ")");
    }
  }
  // A non-finite pose would vanish inside min/max or reach the solvers unnamed: refused here.
  const auto finite = [&](double v, const char* what, int k) {
    if (!std::isfinite(v)) {
      throw std::invalid_argument(Where(env, episode, step.t) + ": " + what + " " + std::to_string(k) +
                                  " has a non-finite position (" + std::to_string(v) + ")");
    }
  };
  for (int i = 0; i < N; ++i) {
    finite(step.robots[i].x, "robot", i);
    finite(step.robots[i].y, "robot", i);
    finite(step.robots[i].theta, "robot", i);
  }
  for (int l = 0; l < M; ++l) {
    finite(step.objects[l].x, "object", l);
    finite(step.objects[l].y, "object", l);
  }
  const double dt = model_->control_dt_s;
  if (step.t == 0) {
    // The oracle's plan from the initial state, through the same builder the oracle uses.
    sim::BatchState s(*model_, {.num_envs = 1, .seed = 0});
    sim::Configuration c;
    for (const analysis::trace::RobotFrame& r : step.robots) {
      c.robot_x.push_back(r.x);
      c.robot_y.push_back(r.y);
      c.robot_theta.push_back(r.theta);
    }
    for (int l = 0; l < M; ++l) {
      c.object_x.push_back(step.objects[l].x);
      c.object_y.push_back(step.objects[l].y);
    }
    c.goal_x = ep.info.goal_x;
    c.goal_y = ep.info.goal_y;
    c.classes = ep.classes;
    sim::SetConfiguration(*model_, s, 0, c);
    Plan plan;
    try {
      plan = SolveTimeExtendedPlan(BuildPlanProblem(time_model_, *model_, s, 0, report_.robots_needed),
                                   options_.plan);
    } catch (const std::invalid_argument& e) {  // e.g. more robots than the plan handles
      plan.info.status = SolveStatus::kError;
      plan.info.message = e.what();
    }
    ep.gap.oracle_solve = plan.info;
    ep.gap.oracle_planned = plan.num_planned;
    if (plan.info.status == SolveStatus::kOptimal || plan.info.status == SolveStatus::kFeasible) {
      ep.gap.oracle_makespan_s = plan.makespan_s;
    }
  }
  // Delivered and complete as COR and TOCR count them (sim/transport.h); work left for the
  // coalition errors by the team sizes (an object the team can move: k_l >= 1).
  std::vector<unsigned char> flags(M);
  bool work_left = false;
  for (int l = 0; l < M; ++l) {
    flags[l] = step.objects[l].delivered;
    if (ep.k[l] > 0) work_left = work_left || !step.objects[l].delivered;
  }
  const sim::TransportCount transport = sim::CountTransport(*model_, ep.classes, flags);
  ep.gap.delivered = transport.delivered;
  if (!ep.completed && transport.complete()) {
    ep.completed = true;
    ep.gap.completion_s = step.t * dt;
  }
  // The terminal record (t = episode_steps) holds no decision that acts.
  if (step.t >= model_->episode_steps) return;
  std::vector<int> count(M, 0);
  for (int i = 0; i < N; ++i) {
    const int l = step.internals[i].target;
    if (l >= 0) ++count[l];
  }
  for (int i = 0; i < N; ++i) {
    const int l = step.internals[i].target;
    const bool live = l >= 0 && !step.objects[l].delivered;
    if (live && ep.k[l] == 0) ep.gap.heavy_robot_s += dt;
    if (!live && work_left) ep.gap.idle_robot_s += dt;
  }
  for (int l = 0; l < M; ++l) {
    if (!step.objects[l].delivered && ep.k[l] >= 2 && count[l] >= 1 && count[l] < ep.k[l]) {
      ep.gap.undermanned_robot_s += dt * count[l];
    }
  }
  if (step.t % options_.decision_period_steps == 0) Decide(ep, step);
}

void GapAnalyzer::Decide(Open& ep, const analysis::trace::StepRecord& step) {
  const int N = model_->num_robots, M = model_->num_objects;
  CoalitionProblem problem;
  problem.distance.resize(N, M);
  problem.robots_needed.assign(M, 0);
  for (int l = 0; l < M; ++l) {
    problem.robots_needed[l] = step.objects[l].delivered ? 0 : ep.k[l];
    for (int i = 0; i < N; ++i) {
      problem.distance(i, l) = ApproachDistance(time_model_, step.robots[i], step.objects[l],
                                                ep.info.goal_x[l], ep.info.goal_y[l]);
    }
  }
  const CoalitionResult best = SolveCoalitionIlp(problem, options_.ilp);
  DecisionGap d;
  d.episode = ep.gap.episode;
  d.t = step.t;
  d.solve = best.info;
  d.optimal_served = best.num_served;
  d.optimal_distance_m = best.total_distance;
  std::vector<int> count(M, 0);
  for (int i = 0; i < N; ++i) {
    const int l = step.internals[i].target;
    if (l >= 0) ++count[l];
  }
  for (int l = 0; l < M; ++l) {
    if (problem.robots_needed[l] > 0 && count[l] >= problem.robots_needed[l]) ++d.team_served;
  }
  for (int i = 0; i < N; ++i) {
    const int l = step.internals[i].target;
    if (l >= 0 && problem.robots_needed[l] > 0 && count[l] >= problem.robots_needed[l]) {
      d.team_distance_m += problem.distance(i, l);
    }
    // A target the optimum cannot use (delivered, immovable) counts as idle (-1).
    const int mine = (l >= 0 && problem.robots_needed[l] > 0) ? l : -1;
    const int theirs = static_cast<std::size_t>(i) < best.robot_object.size() ? best.robot_object[i] : -1;
    d.robots_agreeing += mine == theirs;
  }
  // Only a proven optimum is a yardstick (Summarize leaves the other decisions out).
  d.team_optimal = best.info.status == SolveStatus::kOptimal && d.team_served == d.optimal_served &&
                   std::abs(d.team_distance_m - d.optimal_distance_m) <=
                       1e-6 * std::max(1.0, d.optimal_distance_m);
  ++ep.gap.decisions;
  ep.gap.optimal_decisions += d.team_optimal;
  ep.gap.robots_agreeing += d.robots_agreeing;
  totals_.Add(d);
  if (static_cast<int>(report_.decisions.size()) < options_.max_kept_decisions) {
    report_.decisions.push_back(d);
  } else {
    ++totals_.dropped;
  }
}

void GapAnalyzer::Totals::Add(const DecisionGap& d) {
  ++decisions;
  if (static_cast<int>(ilp_seconds.size()) < kMaxTimedDecisions) ilp_seconds.push_back(d.solve.seconds);
  ilp_max_s = std::max(ilp_max_s, d.solve.seconds);
  if (d.solve.status != SolveStatus::kOptimal) {
    ++ilp_not_optimal;  // no proven optimum to compare with: counted, not compared
    return;
  }
  ++compared;
  served.Add(d.optimal_served - d.team_served);
  if (d.team_served == d.optimal_served) dist.Add(d.team_distance_m - d.optimal_distance_m);
  agree += d.robots_agreeing;
  optimal += d.team_optimal;
}

void GapAnalyzer::EndEpisode(int env, int episode, int, std::int64_t) {
  const auto it = open_.find({env, episode});
  if (it == open_.end()) {
    throw std::invalid_argument("episode " + std::to_string(episode) + " (env " + std::to_string(env) +
                                "): ended but never begun");
  }
  report_.episodes.push_back(it->second.gap);
  open_.erase(it);
}

void GapAnalyzer::EndTrace(const trace::TraceEnd& end) {
  if (model_ == nullptr) throw std::logic_error("GapAnalyzer: EndTrace outside a trace");
  report_.warnings.insert(report_.warnings.begin(), end.warnings.begin(), end.warnings.end());
  report_.error = end.error;
  for (auto& [key, ep] : open_) {
    report_.warnings.push_back("episode " + std::to_string(key.second) + " (env " +
                               std::to_string(key.first) +
                               ") incomplete: analysed up to its last record");
    report_.episodes.push_back(ep.gap);
  }
  open_.clear();
  if (totals_.dropped > 0) {
    report_.warnings.push_back(std::to_string(totals_.dropped) + " of " +
                               std::to_string(totals_.decisions) +
                               " decisions not listed (max_kept_decisions = " +
                               std::to_string(options_.max_kept_decisions) +
                               "); the summary covers all");
  }
  // Records of a batch arrive interleaved across environments, those of a file episode after
  // episode: in (episode, t) order the report does not depend on where its records came from.
  std::stable_sort(report_.decisions.begin(), report_.decisions.end(),
                   [](const DecisionGap& a, const DecisionGap& b) {
                     return a.episode != b.episode ? a.episode < b.episode : a.t < b.t;
                   });
  std::stable_sort(report_.episodes.begin(), report_.episodes.end(),
                   [](const EpisodeGap& a, const EpisodeGap& b) { return a.episode < b.episode; });
  report_.summary = Summarize(totals_, report_);
  model_ = nullptr;
  has_result_ = true;
}

const GapReport& GapAnalyzer::Result() const {
  if (!has_result_) throw std::logic_error("GapAnalyzer::Result before a trace ended");
  return report_;
}

GapSummary GapAnalyzer::Summarize(const Totals& t, const GapReport& r) {
  GapSummary s;
  s.episodes = static_cast<int>(r.episodes.size());
  s.decisions = static_cast<int>(t.decisions);
  s.ilp_not_optimal = static_cast<int>(t.ilp_not_optimal);
  if (t.compared > 0) {
    s.optimal_rate = static_cast<double>(t.optimal) / static_cast<double>(t.compared);
    s.agreement_rate = static_cast<double>(t.agree) / (static_cast<double>(t.compared) * r.num_robots);
  }
  s.served_gap = t.served.CI95();
  s.distance_gap_m = t.dist.CI95();
  s.distance_gap_decisions = static_cast<int>(t.dist.count());
  s.ilp_median_s = Median(t.ilp_seconds);
  s.ilp_max_s = t.ilp_max_s;
  std::vector<double> heavy, under, idle, frac, plan, completion, makespan;
  for (const EpisodeGap& e : r.episodes) {
    heavy.push_back(e.heavy_robot_s);
    under.push_back(e.undermanned_robot_s);
    idle.push_back(e.idle_robot_s);
    if (e.transportable > 0) frac.push_back(static_cast<double>(e.delivered) / e.transportable);
    plan.push_back(e.oracle_solve.seconds);
    s.plans_not_optimal += e.oracle_solve.status != SolveStatus::kOptimal;
    if (std::isfinite(e.completion_s)) completion.push_back(e.completion_s);
    if (std::isfinite(e.oracle_makespan_s)) makespan.push_back(e.oracle_makespan_s);
  }
  s.heavy_robot_s = MeanOrNaN(heavy);
  s.undermanned_robot_s = MeanOrNaN(under);
  s.idle_robot_s = MeanOrNaN(idle);
  s.delivered_fraction = MeanOrNaN(frac);
  if (!frac.empty()) {  // a fraction's mean lies in [0, 1]
    s.delivered_fraction.lo = std::max(0.0, s.delivered_fraction.lo);
    s.delivered_fraction.hi = std::min(1.0, s.delivered_fraction.hi);
  }
  s.completed_episodes = static_cast<int>(completion.size());
  s.mean_completion_s = MeanOrNaN(completion).value;
  s.mean_oracle_makespan_s = MeanOrNaN(makespan).value;
  s.plan_median_s = Median(plan);
  s.plan_max_s = plan.empty() ? 0 : *std::max_element(plan.begin(), plan.end());
  return s;
}

}  // namespace analysis::optimality
