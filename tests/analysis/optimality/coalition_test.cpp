#include "analysis/optimality/coalition.h"

#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace analysis::optimality {
namespace {

using ::testing::HasSubstr;

constexpr double kInf = std::numeric_limits<double>::infinity();

CoalitionProblem Problem(const std::vector<std::vector<double>>& d, std::vector<int> k) {
  CoalitionProblem p;
  const int n = static_cast<int>(d.size());
  const int m = static_cast<int>(k.size());
  p.distance.resize(n, m);
  for (int i = 0; i < n; ++i) {
    for (int l = 0; l < m; ++l) p.distance(i, l) = d[i][l];
  }
  p.robots_needed = std::move(k);
  return p;
}

// Empty if `r` is a feasible coalition assignment of `p` whose served / num_served /
// total_distance agree with robot_object; else what is wrong.
std::string CheckAssignment(const CoalitionProblem& p, const CoalitionResult& r) {
  const int n = static_cast<int>(p.distance.rows());
  const int m = static_cast<int>(p.distance.cols());
  if (static_cast<int>(r.robot_object.size()) != n) return "robot_object size";
  if (static_cast<int>(r.served.size()) != m) return "served size";
  std::vector<int> count(m, 0);
  double total = 0;
  for (int i = 0; i < n; ++i) {
    const int l = r.robot_object[i];
    if (l < -1 || l >= m) return "robot " + std::to_string(i) + " has object " + std::to_string(l);
    if (l < 0) continue;
    if (!std::isfinite(p.distance(i, l))) return "forbidden pair of robot " + std::to_string(i);
    ++count[l];
    total += p.distance(i, l);
  }
  int served = 0;
  for (int l = 0; l < m; ++l) {
    if (count[l] != 0 && count[l] != p.robots_needed[l]) {
      return "object " + std::to_string(l) + " has " + std::to_string(count[l]) + " robots";
    }
    if (r.served[l] != (count[l] != 0)) return "served[" + std::to_string(l) + "] wrong";
    served += count[l] != 0 ? 1 : 0;
  }
  if (served != r.num_served) return "num_served wrong";
  if (std::abs(total - r.total_distance) > 1e-12 * (1 + total)) return "total_distance wrong";
  return "";
}

// Both solvers; checks them against each other and returns the ILP's result.
CoalitionResult SolveBoth(const CoalitionProblem& p) {
  const CoalitionResult ilp = SolveCoalitionIlp(p);
  const CoalitionResult ex = SolveCoalitionExhaustive(p);
  EXPECT_EQ(ilp.info.status, SolveStatus::kOptimal) << ilp.info.message;
  EXPECT_EQ(ex.info.status, SolveStatus::kOptimal);
  EXPECT_EQ(CheckAssignment(p, ilp), "");
  EXPECT_EQ(CheckAssignment(p, ex), "");
  EXPECT_EQ(ilp.num_served, ex.num_served);
  EXPECT_NEAR(ilp.total_distance, ex.total_distance, 1e-9);
  return ilp;
}

TEST(CoalitionTest, TwoLightObjectsBeatOneMediumEvenIfFarther) {
  // Robots 0, 1 are next to the medium object (k = 2) and far from the two light ones.
  const CoalitionProblem p = Problem({{1, 10, 20}, {1, 30, 10}}, {2, 1, 1});
  const CoalitionResult r = SolveBoth(p);
  EXPECT_EQ(r.num_served, 2);
  EXPECT_EQ(r.served, (std::vector<bool>{false, true, true}));
  EXPECT_EQ(r.robot_object, (std::vector<int>{1, 2}));
  EXPECT_DOUBLE_EQ(r.total_distance, 20.0);
  EXPECT_EQ(r.info.solver, "cbc");
  EXPECT_EQ(r.info.gap, 0.0);
  EXPECT_EQ(r.info.bound, r.info.objective);
  EXPECT_LT(r.info.objective, -20.0);  // D - 2 W with W > 20
  EXPECT_GE(r.info.seconds, 0.0);
}

TEST(CoalitionTest, EqualCountsAreDecidedByDistance) {
  // One medium object (both robots, total 2) or one light object (one robot, 10): one object
  // served either way, so the shorter total wins even though it uses more robots.
  const CoalitionProblem p = Problem({{1, 10}, {1, 12}}, {2, 1});
  const CoalitionResult r = SolveBoth(p);
  EXPECT_EQ(r.num_served, 1);
  EXPECT_EQ(r.robot_object, (std::vector<int>{0, 0}));
  EXPECT_DOUBLE_EQ(r.total_distance, 2.0);
  // Third robot: now medium (2 robots) + light (1 robot) are both served.
  const CoalitionProblem q = Problem({{1, 10}, {1, 12}, {5, 3}}, {2, 1});
  const CoalitionResult s = SolveBoth(q);
  EXPECT_EQ(s.num_served, 2);
  EXPECT_EQ(s.robot_object, (std::vector<int>{0, 0, 1}));
  EXPECT_DOUBLE_EQ(s.total_distance, 5.0);
}

TEST(CoalitionTest, HeavyObjectNeedingMoreRobotsThanExistIsNeverServed) {
  const CoalitionProblem p = Problem({{0, 5, 1}, {0, 5, 1}, {0, 5, 1}}, {9, 3, 0});
  const CoalitionResult r = SolveBoth(p);
  EXPECT_EQ(r.served, (std::vector<bool>{false, true, false}));  // k = 0 is not served either
  EXPECT_EQ(r.robot_object, (std::vector<int>{1, 1, 1}));
  EXPECT_DOUBLE_EQ(r.total_distance, 15.0);
  // Only the heavy object: nothing can be served, which is optimal, not infeasible.
  const CoalitionProblem heavy = Problem({{0}, {0}, {0}}, {9});
  for (const CoalitionResult& h : {SolveCoalitionIlp(heavy), SolveCoalitionExhaustive(heavy)}) {
    EXPECT_EQ(h.info.status, SolveStatus::kOptimal);
    EXPECT_EQ(h.num_served, 0);
    EXPECT_EQ(h.robot_object, (std::vector<int>{-1, -1, -1}));
    EXPECT_EQ(h.served, (std::vector<bool>{false}));
    EXPECT_EQ(h.total_distance, 0.0);
    EXPECT_EQ(h.info.objective, 0.0);
  }
}

TEST(CoalitionTest, TiesGiveAValidOptimumAndEnumerationBreaksThemByIndex) {
  const CoalitionProblem p = Problem({{1, 1, 1}, {1, 1, 1}}, {1, 1, 1});
  const CoalitionResult r = SolveBoth(p);
  EXPECT_EQ(r.num_served, 2);
  EXPECT_DOUBLE_EQ(r.total_distance, 2.0);
  const CoalitionResult ex = SolveCoalitionExhaustive(p);
  EXPECT_EQ(ex.robot_object, (std::vector<int>{0, 1}));  // first optimal map in order
  EXPECT_EQ(SolveCoalitionExhaustive(p).robot_object, ex.robot_object);
  // Idle robots: three robots, one light object at equal distance: robot 2 takes it (idle
  // comes first for low-index robots).
  const CoalitionResult one = SolveCoalitionExhaustive(Problem({{4}, {4}, {4}}, {1}));
  EXPECT_EQ(one.robot_object, (std::vector<int>{-1, -1, 0}));
}

TEST(CoalitionTest, ForbiddenPairsCanMakeAnObjectUnservable) {
  // Object 0 needs two robots but only robot 0 may approach it; object 1 is free.
  const CoalitionProblem p = Problem({{1, 7}, {kInf, 8}, {kInf, kInf}}, {2, 1});
  const CoalitionResult r = SolveBoth(p);
  EXPECT_EQ(r.served, (std::vector<bool>{false, true}));
  EXPECT_EQ(r.robot_object, (std::vector<int>{1, -1, -1}));
  EXPECT_DOUBLE_EQ(r.total_distance, 7.0);
  // Everything forbidden: all idle, optimal.
  const CoalitionProblem none = Problem({{kInf, kInf}, {kInf, kInf}}, {1, 1});
  const CoalitionResult z = SolveBoth(none);
  EXPECT_EQ(z.num_served, 0);
  EXPECT_EQ(z.robot_object, (std::vector<int>{-1, -1}));
}

TEST(CoalitionTest, NoRobotsOrNoObjects) {
  CoalitionProblem no_robots;
  no_robots.distance.resize(0, 2);
  no_robots.robots_needed = {1, 2};
  CoalitionProblem no_objects;
  no_objects.distance.resize(3, 0);
  for (const CoalitionProblem& p : {no_robots, no_objects, CoalitionProblem{}}) {
    const CoalitionResult r = SolveBoth(p);
    EXPECT_EQ(r.num_served, 0);
    EXPECT_EQ(r.robot_object, std::vector<int>(p.distance.rows(), -1));
    EXPECT_EQ(r.served, std::vector<bool>(p.distance.cols(), false));
  }
}

TEST(CoalitionTest, LargeDistancesKeepTheLexicographicOrderExact) {
  // Distances around 1e6 m differing by 1 m: the count still dominates, and the unit
  // differences are resolved (W is chosen on scaled distances; see coalition.cpp).
  const double b = 1e6;
  const CoalitionProblem p =
      Problem({{b + 3, b + 1, b + 2}, {b + 1, b + 2, b + 4}, {b + 2, b + 3, 4 * b}}, {2, 1, 1});
  const CoalitionResult r = SolveBoth(p);
  EXPECT_EQ(r.num_served, 2);
  EXPECT_EQ(r.robot_object, (std::vector<int>{2, 1, -1}));  // unique: others are >= 2b + 5
  EXPECT_DOUBLE_EQ(r.total_distance, 2 * b + 4);
  // A far second object (1e9 m) is still worth serving.
  const CoalitionResult far = SolveBoth(Problem({{1e9, 1}, {1e9 + 2, 1}}, {1, 1}));
  EXPECT_EQ(far.num_served, 2);
  EXPECT_EQ(far.robot_object, (std::vector<int>{0, 1}));
  EXPECT_DOUBLE_EQ(far.total_distance, 1e9 + 1);
  // Near DBL_MAX the solver still sees coefficients of order 1 (distances scaled by 2^1023).
  const CoalitionResult huge = SolveBoth(Problem({{1.7e308, 1}, {1.7e308, 2}}, {1, 1}));
  EXPECT_EQ(huge.num_served, 2);
  EXPECT_EQ(huge.robot_object, (std::vector<int>{1, 0}));
  EXPECT_EQ(huge.info.objective, -kInf);  // W overflows in metres; documented
}

TEST(CoalitionTest, IlpMatchesEnumerationOnRandomSmallInstances) {
  std::mt19937_64 rng(20261217);
  const int ks[] = {1, 2, 3, 9};
  int served_somewhere = 0, coalitions = 0, with_ties = 0;
  for (int trial = 0; trial < 1000; ++trial) {
    const int n = std::uniform_int_distribution<int>(trial < 10 ? 0 : 1, 4)(rng);
    const int m = std::uniform_int_distribution<int>(trial < 10 ? 0 : 1, 6)(rng);
    const bool ties = trial % 2 == 0;  // small integers: many equal totals
    const double p_forbid = std::uniform_real_distribution<double>(0, 0.4)(rng);
    CoalitionProblem p;
    p.distance.resize(n, m);
    for (int i = 0; i < n; ++i) {
      for (int l = 0; l < m; ++l) {
        const bool forbid = std::uniform_real_distribution<double>(0, 1)(rng) < p_forbid;
        p.distance(i, l) = forbid ? kInf
                           : ties ? std::uniform_int_distribution<int>(0, 3)(rng)
                                  : std::uniform_real_distribution<double>(0, 10)(rng);
      }
    }
    for (int l = 0; l < m; ++l) {
      p.robots_needed.push_back(ks[std::uniform_int_distribution<int>(0, 3)(rng)]);
    }
    SCOPED_TRACE("trial " + std::to_string(trial) + " N=" + std::to_string(n) +
                 " M=" + std::to_string(m));
    const CoalitionResult ilp = SolveBoth(p);
    const CoalitionResult ex = SolveCoalitionExhaustive(p);
    EXPECT_NEAR(ilp.info.objective, ex.info.objective, 1e-9 * (1 + std::abs(ex.info.objective)));
    served_somewhere += ilp.num_served > 0 ? 1 : 0;
    for (int l = 0; l < m; ++l) coalitions += ilp.served[l] && p.robots_needed[l] > 1 ? 1 : 0;
    with_ties += ties ? 1 : 0;
    if (HasFailure()) break;  // one failing instance is enough to read
  }
  // The instances are not trivially empty, and many need true coalitions.
  EXPECT_GT(served_somewhere, 700);
  EXPECT_GT(coalitions, 300);
  EXPECT_EQ(with_ties, 500);
}

TEST(CoalitionTest, NearTiesAreResolvedLikeEnumeration) {
  // Small integers plus perturbations of up to 1e-5 m: many assignments tie on the integer
  // part and differ by ~1e-6 m, which Cbc's default cutoff increment (1e-5) would not see.
  std::mt19937_64 rng(77);
  for (int trial = 0; trial < 300; ++trial) {
    const int n = std::uniform_int_distribution<int>(2, 4)(rng);
    const int m = std::uniform_int_distribution<int>(2, 6)(rng);
    CoalitionProblem p;
    p.distance.resize(n, m);
    for (int i = 0; i < n; ++i) {
      for (int l = 0; l < m; ++l) {
        p.distance(i, l) = std::uniform_int_distribution<int>(0, 3)(rng) +
                           1e-5 * std::uniform_real_distribution<double>(0, 1)(rng);
      }
    }
    for (int l = 0; l < m; ++l) p.robots_needed.push_back(1 + (l % 3 == 2 ? 1 : 0));
    SCOPED_TRACE("trial " + std::to_string(trial));
    SolveBoth(p);
    if (HasFailure()) break;
  }
}

// A larger instance whose LP relaxation is fractional (objects need 2 or 3 robots).
CoalitionProblem LargeProblem(int n, int m, unsigned seed) {
  std::mt19937_64 rng(seed);
  CoalitionProblem p;
  p.distance.resize(n, m);
  for (int i = 0; i < n; ++i) {
    for (int l = 0; l < m; ++l) {
      p.distance(i, l) = std::uniform_real_distribution<double>(0, 50)(rng);
    }
  }
  for (int l = 0; l < m; ++l) p.robots_needed.push_back(2 + l % 2);
  return p;
}

TEST(CoalitionTest, TimeLimitIsReportedNotThrown) {
  const CoalitionProblem p = LargeProblem(60, 80, 7);
  CoalitionOptions options;
  options.time_limit_s = 1e-4;
  const CoalitionResult r = SolveCoalitionIlp(p, options);
  ASSERT_TRUE(r.info.status == SolveStatus::kFeasible || r.info.status == SolveStatus::kNoSolution)
      << ToString(r.info.status) << " " << r.info.message;
  EXPECT_EQ(CheckAssignment(p, r), "");
  EXPECT_LE(r.info.bound, r.info.objective);
  EXPECT_GE(r.info.gap, 0.0);
  if (r.info.status == SolveStatus::kNoSolution) {
    EXPECT_THAT(r.info.message, HasSubstr("time limit"));
    EXPECT_EQ(r.robot_object, std::vector<int>(60, -1));
    EXPECT_EQ(r.info.objective, kInf);
  } else {
    EXPECT_GT(r.info.gap, 0.0);
    EXPECT_TRUE(std::isfinite(r.info.objective));
  }
}

TEST(CoalitionTest, NodeLimitGivesAFeasibleAssignmentWithBoundAndGap) {
  const CoalitionProblem p = LargeProblem(60, 80, 7);
  const CoalitionResult full = SolveCoalitionIlp(p, CoalitionOptions{.time_limit_s = 60});
  ASSERT_EQ(full.info.status, SolveStatus::kOptimal) << full.info.message;
  EXPECT_EQ(CheckAssignment(p, full), "");
  EXPECT_GT(full.info.nodes, 5);  // so a limit of 5 nodes stops it

  const CoalitionResult r =
      SolveCoalitionIlp(p, CoalitionOptions{.time_limit_s = 60, .max_nodes = 5});
  ASSERT_EQ(r.info.status, SolveStatus::kFeasible) << r.info.message;
  EXPECT_EQ(CheckAssignment(p, r), "");
  EXPECT_EQ(r.info.message, "");
  EXPECT_LT(r.info.bound, r.info.objective);
  EXPECT_LE(r.info.bound, full.info.objective + 1e-9);  // a lower bound on the optimum
  EXPECT_GE(r.info.objective, full.info.objective);
  EXPECT_NEAR(r.info.gap, (r.info.objective - r.info.bound) / std::abs(r.info.objective), 1e-15);
  EXPECT_GT(r.info.gap, 0.0);
  EXPECT_LE(r.num_served, full.num_served);

  const CoalitionResult none =
      SolveCoalitionIlp(p, CoalitionOptions{.time_limit_s = 60, .max_nodes = 0});
  ASSERT_TRUE(none.info.status == SolveStatus::kFeasible ||
              none.info.status == SolveStatus::kNoSolution) << ToString(none.info.status);
  EXPECT_EQ(CheckAssignment(p, none), "");
  if (none.info.status == SolveStatus::kNoSolution) {
    EXPECT_EQ(none.info.message, "Cbc stopped (node limit 0) before finding a solution");
    EXPECT_EQ(none.info.gap, kInf);
  }
}

TEST(CoalitionTest, SolverPrintsNothing) {
  const CoalitionProblem p = LargeProblem(8, 10, 3);
  ::testing::internal::CaptureStdout();
  ::testing::internal::CaptureStderr();
  const CoalitionResult r = SolveCoalitionIlp(p);
  CoalitionOptions tiny;
  tiny.time_limit_s = 1e-4;
  const CoalitionResult t = SolveCoalitionIlp(LargeProblem(60, 80, 7), tiny);
  const std::string out = ::testing::internal::GetCapturedStdout();
  const std::string err = ::testing::internal::GetCapturedStderr();
  EXPECT_EQ(out, "");
  EXPECT_EQ(err, "");
  EXPECT_EQ(r.info.status, SolveStatus::kOptimal) << r.info.message;
  EXPECT_GT(r.num_served, 0);
  EXPECT_EQ(CheckAssignment(p, r), "");
  EXPECT_NE(t.info.status, SolveStatus::kError) << t.info.message;
}

std::string ErrorOf(const CoalitionProblem& p, const CoalitionOptions& o = {}) {
  try {
    SolveCoalitionIlp(p, o);
  } catch (const std::invalid_argument& e) {
    std::string ilp = e.what();
    try {
      SolveCoalitionExhaustive(p);
    } catch (const std::invalid_argument& f) {
      EXPECT_EQ(ilp, f.what());
      return ilp;
    }
    return "exhaustive did not throw; ilp: " + ilp;
  }
  return "no throw";
}

TEST(CoalitionTest, BadInputNamesRobotObjectAndValue) {
  CoalitionProblem p = Problem({{1, 2, 3}, {4, 5, 6}}, {1, 1, 1});
  p.distance(1, 2) = std::nan("");
  EXPECT_EQ(ErrorOf(p),
            "CoalitionProblem: distance of robot 1 to object 2 is nan (must be >= 0, or +inf to "
            "forbid the pair)");
  p.distance(1, 2) = 6;
  p.distance(0, 1) = -0.5;
  EXPECT_THAT(ErrorOf(p), HasSubstr("distance of robot 0 to object 1 is -0.5"));
  p.distance(0, 1) = -kInf;
  EXPECT_THAT(ErrorOf(p), HasSubstr("distance of robot 0 to object 1 is -inf"));
  p.distance(0, 1) = 2;
  p.robots_needed = {1, 1};
  EXPECT_EQ(ErrorOf(p),
            "CoalitionProblem: robots_needed has 2 entries but distance has 3 columns (one per "
            "object)");
  EXPECT_THROW(ValidateCoalitionProblem(p), std::invalid_argument);
  p.robots_needed = {1, 1, 1};
  EXPECT_NO_THROW(ValidateCoalitionProblem(p));
  try {
    SolveCoalitionIlp(p, CoalitionOptions{.max_nodes = -1});
    ADD_FAILURE() << "no throw for max_nodes -1";
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()),
              "CoalitionOptions: max_nodes is -1 (must be in [0, 2147483647])");
  }
  for (double limit : {0.0, -1.0, std::nan("")}) {
    CoalitionOptions o;
    o.time_limit_s = limit;
    try {
      SolveCoalitionIlp(p, o);
      ADD_FAILURE() << "no throw for time_limit_s " << limit;
    } catch (const std::invalid_argument& e) {
      EXPECT_THAT(e.what(), HasSubstr("time_limit_s is"));
    }
  }
}

TEST(CoalitionTest, EnumerationRefusesTooManyMaps) {
  CoalitionProblem p;
  p.distance = Eigen::MatrixXd::Ones(10, 6);  // 7^10 ~ 2.8e8 maps
  p.robots_needed.assign(6, 1);
  try {
    SolveCoalitionExhaustive(p);
    ADD_FAILURE() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()),
              "SolveCoalitionExhaustive: (M+1)^N = 7^10 = 282475249 maps exceed the limit of 2e7");
  }
  // The ILP has no such limit.
  const CoalitionResult r = SolveCoalitionIlp(p);
  EXPECT_EQ(r.info.status, SolveStatus::kOptimal);
  EXPECT_EQ(r.num_served, 6);
  EXPECT_DOUBLE_EQ(r.total_distance, 6.0);
}

}  // namespace
}  // namespace analysis::optimality
