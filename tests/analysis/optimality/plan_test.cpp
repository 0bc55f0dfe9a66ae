// The time-extended plan's branch and bound against brute force over every coalition choice
// and every per-robot order on tiny instances, its plans' validity, its proofs on the paper's
// sizes (N = 4, M = 6) and its bound and gap when stopped early.

#include "analysis/optimality/plan.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <random>
#include <vector>

namespace analysis::optimality {
namespace {

using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Geometric instances (robots and objects in a 5 m square, goals near the objects, 0.25 m/s
// travel plus 2 s overhead, 0.2 m/s push) or, with metric = false, independent uniform times
// in [0, 10] s (no triangle inequality). k_l drawn from `ks`.
PlanProblem RandomProblem(int N, int M, const std::vector<int>& ks, bool metric,
                          std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(0, 5), t(0, 10);
  std::uniform_int_distribution<std::size_t> pick(0, ks.size() - 1);
  PlanProblem p;
  p.start_travel_s.resize(N, M);
  p.between_travel_s.resize(M, M);
  p.push_s.resize(M);
  p.robots_needed.resize(M);
  std::vector<double> rx(N), ry(N), ox(M), oy(M), gx(M), gy(M);
  for (int i = 0; i < N; ++i) rx[i] = u(rng), ry[i] = u(rng);
  for (int l = 0; l < M; ++l) {
    ox[l] = u(rng), oy[l] = u(rng);
    gx[l] = ox[l] + u(rng) / 3, gy[l] = oy[l] + u(rng) / 3;
  }
  for (int l = 0; l < M; ++l) {
    p.robots_needed[l] = ks[pick(rng)];
    p.push_s[l] = metric ? std::hypot(gx[l] - ox[l], gy[l] - oy[l]) / 0.2 : t(rng);
    for (int i = 0; i < N; ++i)
      p.start_travel_s(i, l) =
          metric ? std::hypot(ox[l] - rx[i], oy[l] - ry[i]) / 0.25 + 2 : t(rng);
    for (int a = 0; a < M; ++a)
      p.between_travel_s(a, l) =
          metric ? std::hypot(ox[l] - gx[a], oy[l] - gy[a]) / 0.25 + 2 : t(rng);
  }
  return p;
}

bool IsPlanned(const PlanProblem& p, int l) {
  return p.robots_needed[l] >= 1 && p.robots_needed[l] <= p.start_travel_s.rows();
}

// Independent of EvaluateSchedule: earliest starts by repeated relaxation (longest paths over
// the precedence graph); nullopt-like NaN if the orders deadlock. Also returns the sum of
// finishes.
std::pair<double, double> Relaxation(const PlanProblem& p,
                                     const std::vector<std::vector<int>>& seq) {
  const int N = static_cast<int>(seq.size()), M = static_cast<int>(p.push_s.size());
  std::vector<double> start(M, 0), prev(M, -1);
  for (int it = 0; it <= M + 1; ++it) {
    prev = start;
    for (int i = 0; i < N; ++i) {
      for (std::size_t j = 0; j < seq[i].size(); ++j) {
        const int l = seq[i][j];
        const double arrive = j == 0 ? p.start_travel_s(i, l)
                                     : start[seq[i][j - 1]] + p.push_s[seq[i][j - 1]] +
                                           p.between_travel_s(seq[i][j - 1], l);
        start[l] = std::max(start[l], arrive);
      }
    }
    if (start == prev) break;
    if (it == M + 1) return {kNaN, kNaN};
  }
  double mk = 0, sum = 0;
  for (int l = 0; l < M; ++l) {
    if (!IsPlanned(p, l)) continue;
    mk = std::max(mk, start[l] + p.push_s[l]);
    sum += start[l] + p.push_s[l];
  }
  return {mk, sum};
}

// Brute force: every coalition per planned object, every order per robot. Returns the best
// (makespan, sum of finishes), lexicographic with the solver's tolerance.
std::pair<double, double> BruteForce(const PlanProblem& p) {
  const int N = static_cast<int>(p.start_travel_s.rows()), M = static_cast<int>(p.push_s.size());
  std::vector<int> planned;
  for (int l = 0; l < M; ++l)
    if (IsPlanned(p, l)) planned.push_back(l);
  double best_mk = std::numeric_limits<double>::infinity(), best_sum = best_mk;
  std::vector<std::vector<int>> seq(N);
  std::function<void(std::size_t)> assign = [&](std::size_t j) {
    if (j == planned.size()) {
      std::vector<std::vector<int>> s = seq;
      for (auto& v : s) std::sort(v.begin(), v.end());
      std::function<void(int)> order = [&](int i) {
        if (i == N) {
          double mk;
          try {
            mk = EvaluateSchedule(p, s);
          } catch (const std::invalid_argument&) {
            return;  // deadlock
          }
          const auto [rmk, rsum] = Relaxation(p, s);
          EXPECT_NEAR(mk, rmk, 1e-9);
          const double tol = 1e-9 * std::max(1.0, best_mk);
          if (mk < best_mk - tol || (mk <= best_mk + tol && rsum < best_sum)) {
            if (mk < best_mk - tol) best_sum = rsum;
            best_mk = std::min(best_mk, mk);
            best_sum = std::min(best_sum, rsum);
          }
          return;
        }
        do order(i + 1);
        while (std::next_permutation(s[i].begin(), s[i].end()));
      };
      order(0);
      return;
    }
    const int l = planned[j], k = p.robots_needed[l];
    for (unsigned c = 0; c < (1u << N); ++c) {
      if (__builtin_popcount(c) != k) continue;
      for (int i = 0; i < N; ++i)
        if (c >> i & 1u) seq[i].push_back(l);
      assign(j + 1);
      for (int i = 0; i < N; ++i)
        if (c >> i & 1u) seq[i].pop_back();
    }
  };
  assign(0);
  if (planned.empty()) return {0, 0};
  return {best_mk, best_sum};
}

// Every planned object once with exactly k_l robots (ascending), start = the last member's
// arrival (no member arrives later), finish = start + push, tasks by start time, and the
// robot sequences agree with the tasks.
void ExpectValid(const PlanProblem& p, const Plan& plan) {
  const int N = static_cast<int>(p.start_travel_s.rows()), M = static_cast<int>(p.push_s.size());
  std::vector<int> seen(M, 0);
  std::vector<double> free(N, 0);
  std::vector<int> loc(N, -1);
  std::vector<std::vector<int>> seq(N);
  double mk = 0, prev_start = 0;
  for (const PlannedTask& t : plan.tasks) {
    ASSERT_GE(t.object, 0);
    ASSERT_LT(t.object, M);
    ASSERT_TRUE(IsPlanned(p, t.object)) << t.object;
    ++seen[t.object];
    ASSERT_EQ(static_cast<int>(t.robots.size()), p.robots_needed[t.object]);
    EXPECT_TRUE(std::is_sorted(t.robots.begin(), t.robots.end()));
    EXPECT_GE(t.start_s, prev_start);
    prev_start = t.start_s;
    double last = 0;
    for (int i : t.robots) {
      const double arrive = free[i] + (loc[i] < 0 ? p.start_travel_s(i, t.object)
                                                  : p.between_travel_s(loc[i], t.object));
      EXPECT_GE(t.start_s, arrive - 1e-9) << "object " << t.object << " robot " << i;
      last = std::max(last, arrive);
    }
    EXPECT_NEAR(t.start_s, last, 1e-9) << "earliest start";
    EXPECT_NEAR(t.finish_s, t.start_s + p.push_s[t.object], 1e-9);
    for (int i : t.robots) {
      free[i] = t.finish_s;
      loc[i] = t.object;
      seq[i].push_back(t.object);
    }
    mk = std::max(mk, t.finish_s);
  }
  int planned = 0;
  for (int l = 0; l < M; ++l) {
    EXPECT_EQ(seen[l], IsPlanned(p, l) ? 1 : 0) << "object " << l;
    planned += IsPlanned(p, l);
  }
  EXPECT_EQ(plan.num_planned, planned);
  EXPECT_EQ(plan.robot_sequence, seq);
  EXPECT_NEAR(plan.makespan_s, mk, 1e-9);
  EXPECT_NEAR(plan.info.objective, plan.makespan_s, 1e-12);
  EXPECT_NEAR(EvaluateSchedule(p, plan.robot_sequence), plan.makespan_s, 1e-9);
  EXPECT_LE(plan.info.bound, plan.info.objective + 1e-9);
  EXPECT_EQ(plan.info.solver, "branch-and-bound");
}

double SumOfFinishes(const Plan& plan) {
  double s = 0;
  for (const PlannedTask& t : plan.tasks) s += t.finish_s;
  return s;
}

TEST(PlanTest, MatchesBruteForceOnTinyInstances) {
  std::mt19937_64 rng(7);
  int cases = 0;
  for (int rep = 0; rep < 60; ++rep) {
    for (int N = 1; N <= 3; ++N) {
      for (int M = 1; M <= 4; ++M) {
        if (N == 3 && M == 4 && rep % 3) continue;  // the slowest brute force: fewer cases
        const bool metric = rep % 2 == 0;
        const PlanProblem p = RandomProblem(N, M, {1, 2}, metric, rng);
        const Plan plan = SolveTimeExtendedPlan(p);
        ExpectValid(p, plan);
        EXPECT_EQ(plan.info.status, SolveStatus::kOptimal);
        const auto [mk, sum] = BruteForce(p);
        EXPECT_NEAR(plan.makespan_s, mk, 1e-9) << "N " << N << " M " << M << " rep " << rep;
        EXPECT_NEAR(SumOfFinishes(plan), sum, 1e-7) << "tie-break, N " << N << " M " << M;
        // The root's bounds (a search stopped at once) are below the optimum.
        const Plan root = SolveTimeExtendedPlan(p, {.node_limit = 1});
        EXPECT_LE(root.info.bound, mk + 1e-9) << "N " << N << " M " << M << " rep " << rep;
        EXPECT_GE(root.makespan_s, mk - 1e-9);
        ++cases;
      }
    }
  }
  EXPECT_GT(cases, 500);
}

// Many equal times: ties everywhere (the canonical order's equal-start rule, twin robots).
TEST(PlanTest, MatchesBruteForceWithTies) {
  std::mt19937_64 rng(8);
  std::uniform_int_distribution<int> small(0, 2);
  for (int rep = 0; rep < 150; ++rep) {
    const int N = 2 + rep % 2, M = 2 + rep % 3;
    PlanProblem p = RandomProblem(N, M, {1, 2}, false, rng);
    for (int i = 0; i < N; ++i)
      for (int l = 0; l < M; ++l) p.start_travel_s(i, l) = small(rng);
    for (int a = 0; a < M; ++a)
      for (int b = 0; b < M; ++b) p.between_travel_s(a, b) = small(rng);
    for (int l = 0; l < M; ++l) p.push_s[l] = small(rng);
    const Plan plan = SolveTimeExtendedPlan(p);
    ExpectValid(p, plan);
    const auto [mk, sum] = BruteForce(p);
    EXPECT_NEAR(plan.makespan_s, mk, 1e-9) << "rep " << rep;
    EXPECT_NEAR(SumOfFinishes(plan), sum, 1e-9) << "rep " << rep;
  }
}

// A coalition waits for its last member: robot 1 is 10 s away, robot 0 only 1 s.
TEST(PlanTest, CoalitionWaitsForItsLastMember) {
  PlanProblem p;
  // clang-format off
  p.start_travel_s.resize(2, 2);
  p.start_travel_s << 1, 3,
                      10, 50;
  p.between_travel_s.resize(2, 2);
  p.between_travel_s << 0, 4,
                        4, 0;
  // clang-format on
  p.push_s = {5, 2};
  p.robots_needed = {2, 1};
  const Plan plan = SolveTimeExtendedPlan(p);
  ExpectValid(p, plan);
  // Robot 0 does object 1 first (3 + 2 = 5), then joins robot 1 at object 0: start
  // max(5 + 4, 10) = 10, finish 15. Waiting for robot 1 at object 0 first would give 15 + 4 +
  // 2 = 21.
  EXPECT_DOUBLE_EQ(plan.makespan_s, 15);
  ASSERT_EQ(plan.tasks.size(), 2u);
  EXPECT_EQ(plan.tasks[1].object, 0);
  EXPECT_EQ(plan.tasks[1].robots, (std::vector<int>{0, 1}));
  EXPECT_DOUBLE_EQ(plan.tasks[1].start_s, 10);
  EXPECT_EQ(plan.robot_sequence, (std::vector<std::vector<int>>{{1, 0}, {0}}));
  EXPECT_DOUBLE_EQ(EvaluateSchedule(p, {{0, 1}, {0}}), 21);
}

TEST(PlanTest, ObjectsNeedingNoneOrTooManyRobotsAreNotPlanned) {
  std::mt19937_64 rng(3);
  PlanProblem p = RandomProblem(2, 5, {1}, true, rng);
  p.robots_needed = {1, 0, 3, -1, 2};  // objects 1, 2 (k > N = 2) and 3 are left out
  const Plan plan = SolveTimeExtendedPlan(p);
  ExpectValid(p, plan);
  EXPECT_EQ(plan.num_planned, 2);
  for (const PlannedTask& t : plan.tasks) EXPECT_TRUE(t.object == 0 || t.object == 4);

  p.robots_needed = {0, 0, 3, 3, 0};
  const Plan none = SolveTimeExtendedPlan(p);
  EXPECT_EQ(none.num_planned, 0);
  EXPECT_EQ(none.makespan_s, 0);
  EXPECT_TRUE(none.tasks.empty());
  EXPECT_EQ(none.robot_sequence.size(), 2u);
  EXPECT_EQ(none.info.status, SolveStatus::kOptimal);
  EXPECT_EQ(EvaluateSchedule(p, {{}, {}}), 0);
}

// The paper's sizes: every instance proven optimal within the default 2 s. The solve times
// are printed (no assertion on wall time).
TEST(PlanTest, PaperSizesAreProvenOptimal) {
  std::mt19937_64 rng(11);
  std::vector<double> secs;
  long long max_nodes = 0;
  const std::vector<std::vector<int>> mixes = {{1}, {2}, {1, 2}, {1, 1, 2, 5}};
  for (int rep = 0; rep < 60; ++rep) {
    const PlanProblem p = RandomProblem(4, 6, mixes[rep % mixes.size()], rep % 3 != 2, rng);
    const Plan plan = SolveTimeExtendedPlan(p);
    ExpectValid(p, plan);
    EXPECT_EQ(plan.info.status, SolveStatus::kOptimal) << "rep " << rep;
    EXPECT_EQ(plan.info.gap, 0);
    EXPECT_DOUBLE_EQ(plan.info.bound, plan.info.objective);
    secs.push_back(plan.info.seconds);
    max_nodes = std::max(max_nodes, plan.info.nodes);
  }
  std::sort(secs.begin(), secs.end());
  std::printf("N=4, M=6: %zu instances, solve time median %.4f s, max %.4f s, max nodes %lld\n",
              secs.size(), secs[secs.size() / 2], secs.back(), max_nodes);
}

TEST(PlanTest, LargeInstanceStopsWithBoundAndGap) {
  std::mt19937_64 rng(5);
  const PlanProblem p = RandomProblem(8, 14, {1, 2, 3}, true, rng);
  // Deterministic stop (node limit) and a wall-time stop.
  for (const PlanOptions o :
       {PlanOptions{.time_limit_s = 60, .node_limit = 3000}, PlanOptions{.time_limit_s = 0.02}}) {
    const Plan plan = SolveTimeExtendedPlan(p, o);
    ExpectValid(p, plan);
    EXPECT_EQ(plan.info.status, SolveStatus::kFeasible);
    EXPECT_GT(plan.info.bound, 0);
    EXPECT_LT(plan.info.bound, plan.info.objective);
    EXPECT_GT(plan.info.gap, 0);
    EXPECT_LT(plan.info.gap, 1);
    EXPECT_NEAR(plan.info.gap, (plan.info.objective - plan.info.bound) / plan.info.objective,
                1e-12);
    std::printf("N=8, M=14 (%s): objective %.2f s, bound %.2f s, gap %.3f, %lld nodes, %.3f s\n",
                o.node_limit ? "3000 nodes" : "0.02 s", plan.info.objective, plan.info.bound,
                plan.info.gap, plan.info.nodes, plan.info.seconds);
  }
  // Many robots and wide coalitions (C(16, 8) = 12870 per object): the clock is watched
  // within a node, so the search still stops near its limit (printed, not asserted).
  const PlanProblem wide = RandomProblem(16, 24, {1, 4, 8}, true, rng);
  const Plan plan = SolveTimeExtendedPlan(wide, {.time_limit_s = 0.05});
  ExpectValid(wide, plan);
  EXPECT_EQ(plan.info.status, SolveStatus::kFeasible);
  EXPECT_LT(plan.info.bound, plan.info.objective);
  std::printf("N=16, M=24 (0.05 s): objective %.2f s, bound %.2f s, gap %.3f, %lld nodes, %.3f s\n",
              plan.info.objective, plan.info.bound, plan.info.gap, plan.info.nodes,
              plan.info.seconds);
}

// The bound of a stopped search is a valid lower bound: compare with the proven optimum of
// instances that a short search cannot finish.
TEST(PlanTest, StoppedBoundIsBelowTheOptimum) {
  std::mt19937_64 rng(6);
  int stopped = 0;
  for (int rep = 0; rep < 20; ++rep) {
    const PlanProblem p = RandomProblem(4, 6, {1, 2}, rep % 2 == 0, rng);
    const Plan full = SolveTimeExtendedPlan(p, {.time_limit_s = 60});
    ASSERT_EQ(full.info.status, SolveStatus::kOptimal);
    const Plan part = SolveTimeExtendedPlan(p, {.time_limit_s = 60, .node_limit = 20});
    ExpectValid(p, part);
    EXPECT_LE(part.info.bound, full.makespan_s + 1e-9) << "rep " << rep;
    EXPECT_GE(part.makespan_s, full.makespan_s - 1e-9);
    stopped += part.info.status == SolveStatus::kFeasible;
  }
  EXPECT_GT(stopped, 10);
}

TEST(PlanTest, BadInputIsNamed) {
  std::mt19937_64 rng(1);
  const PlanProblem good = RandomProblem(2, 3, {1}, true, rng);
  auto expect = [](const PlanProblem& p, const char* msg) {
    EXPECT_THAT([&] { SolveTimeExtendedPlan(p); },
                ThrowsMessage<std::invalid_argument>(HasSubstr(msg)));
    EXPECT_THAT(
        [&] {
          EvaluateSchedule(p, {{}, {}});
        },
        ThrowsMessage<std::invalid_argument>(HasSubstr(msg)));
  };
  PlanProblem p = good;
  p.start_travel_s(1, 2) = kNaN;
  expect(p, "start_travel_s(1, 2) = nan, must be finite and >= 0");
  p = good;
  p.between_travel_s(2, 0) = -1;
  expect(p, "between_travel_s(2, 0) = -1");
  p = good;
  p.push_s[1] = std::numeric_limits<double>::infinity();
  expect(p, "push_s(1) = inf");
  p = good;
  p.robots_needed.pop_back();
  expect(p, "robots_needed has 2 entries, expected 3");
  p = good;
  p.between_travel_s.resize(3, 2);
  p.between_travel_s.setZero();
  expect(p, "between_travel_s is 3 x 2, expected 3 x 3");
  p = good;
  p.start_travel_s.resize(2, 4);
  p.start_travel_s.setZero();
  expect(p, "start_travel_s is 2 x 4, expected N x 3");
  EXPECT_THAT([&] { SolveTimeExtendedPlan(good, {.time_limit_s = kNaN}); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("time_limit_s = nan")));
  EXPECT_THAT([&] { SolveTimeExtendedPlan(good, {.node_limit = -2}); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("node_limit = -2")));
}

TEST(PlanTest, EvaluateScheduleRejectsBadSchedules) {
  std::mt19937_64 rng(2);
  PlanProblem p = RandomProblem(2, 3, {1}, true, rng);
  p.robots_needed = {2, 2, 0};
  auto expect = [&](const std::vector<std::vector<int>>& s, const char* msg) {
    EXPECT_THAT([&] { EvaluateSchedule(p, s); },
                ThrowsMessage<std::invalid_argument>(HasSubstr(msg)));
  };
  expect({{0, 1}, {1, 0}}, "deadlock");
  expect({{0, 1}, {0}}, "object 1 has a coalition of 1 robots, expected 2");
  expect({{0, 1, 2}, {0, 1}},
         "object 2 has a coalition of 1 robots, expected 0 (not planned: k = 0");
  expect({{0, 1, 0}, {0, 1}}, "robot 0 lists object 0 twice");
  expect({{0, 1, 3}, {0, 1}}, "robot 0 lists object 3, out of range [0, 3)");
  expect({{0, 1}}, "robot_sequence has 1 entries, expected N = 2");
  // Both orders are fine when they agree: robots meet at 0, then at 1.
  const double t = EvaluateSchedule(p, {{0, 1}, {0, 1}});
  const double s0 = std::max(p.start_travel_s(0, 0), p.start_travel_s(1, 0)) + p.push_s[0];
  EXPECT_DOUBLE_EQ(t, s0 + p.between_travel_s(0, 1) + p.push_s[1]);
}

}  // namespace
}  // namespace analysis::optimality

namespace analysis::optimality {
namespace {
// Beyond the paper's sizes (on demand: --gtest_also_run_disabled_tests): how often the
// default 2 s prove optimality.
TEST(PlanTest, DISABLED_Scaling) {
  std::mt19937_64 rng(13);
  for (const auto& [N, M] : {std::pair{4, 7}, std::pair{4, 8}, std::pair{5, 8}, std::pair{6, 10}}) {
    int optimal = 0;
    double worst_gap = 0, max_s = 0;
    for (int rep = 0; rep < 10; ++rep) {
      const Plan plan = SolveTimeExtendedPlan(RandomProblem(N, M, {1, 2}, true, rng));
      optimal += plan.info.status == SolveStatus::kOptimal;
      worst_gap = std::max(worst_gap, plan.info.gap);
      max_s = std::max(max_s, plan.info.seconds);
    }
    std::printf("N=%d M=%d: %d of 10 optimal, worst gap %.3f, max %.2f s\n", N, M, optimal,
                worst_gap, max_s);
  }
}
}  // namespace
}  // namespace analysis::optimality
