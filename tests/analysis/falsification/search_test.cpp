// The black-box searches (analysis/falsification/search.h) on objectives with known answers.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "analysis/falsification/search.h"

namespace analysis::falsification {
namespace {

using ::testing::HasSubstr;

/// A planted rare violation: robustness is the distance to a point minus a small radius, so
/// only a ball of radius eps (volume ~1e-7 of the box in 6 dimensions) violates.
struct Needle {
  std::vector<double> centre{0.71, 0.23, 0.52, 0.88, 0.35, 0.64};
  double eps = 0.05;
  int calls = 0;
  Evaluation operator()(const std::vector<double>& x) {
    ++calls;
    double d2 = 0;
    for (std::size_t k = 0; k < x.size(); ++k) d2 += (x[k] - centre[k]) * (x[k] - centre[k]);
    return {true, std::sqrt(d2) - eps, 0};
  }
};

const std::vector<double> kLo(6, 0.0), kHi(6, 1.0);

TEST(Search, OptimizerFindsAPlantedRareViolationThatRandomSearchMisses) {
  SearchOptions o;
  o.budget = 300;
  Needle a, b;
  const SearchResult opt = OptimizerSearch(std::ref(a), kLo, kHi, o);
  const SearchResult rnd = RandomSearch(std::ref(b), kLo, kHi, o);
  ASSERT_TRUE(opt.first_violation.has_value());
  EXPECT_LE(*opt.first_violation, 200);
  EXPECT_LT(opt.best_value, 0);
  EXPECT_FALSE(rnd.first_violation.has_value());
  EXPECT_GT(rnd.best_value, 0.1);  // random points in 6-D are far from any given point
  EXPECT_EQ(opt.rollouts, 300);
  EXPECT_EQ(rnd.rollouts, 300);
  EXPECT_EQ(a.calls, 300);
  EXPECT_EQ(b.calls, 300);
  // The running minimum is what the curve shows.
  ASSERT_EQ(opt.best_so_far.size(), 300u);
  for (std::size_t k = 1; k < opt.best_so_far.size(); ++k) {
    EXPECT_LE(opt.best_so_far[k], opt.best_so_far[k - 1]);
  }
  EXPECT_EQ(opt.best_so_far.back(), opt.best_value);
  EXPECT_EQ(opt.values[static_cast<std::size_t>(*opt.first_violation - 1)] < 0, true);
  for (int k = 0; k + 1 < *opt.first_violation; ++k) EXPECT_GE(opt.values[k], 0);
}

TEST(Search, EveryGlobalAndLocalMethodRespectsTheBudget) {
  for (const char* g : {"GN_CRS2_LM", "GN_ISRES", "GN_DIRECT_L", "GN_ESCH"}) {
    for (const char* l : {"LN_BOBYQA", "LN_COBYLA", "LN_SBPLX"}) {
      SearchOptions o;
      o.budget = 60;
      o.global_algorithm = g;
      o.local_algorithm = l;
      Needle n;
      const SearchResult r = OptimizerSearch(std::ref(n), kLo, kHi, o);
      EXPECT_EQ(r.rollouts, 60) << g << " " << l;
      EXPECT_EQ(n.calls, 60) << g << " " << l;
      EXPECT_EQ(r.values.size(), 60u);
      EXPECT_FALSE(r.phases.empty());
    }
  }
}

TEST(Search, IsRepeatableForASeed) {
  SearchOptions o;
  o.budget = 80;
  Needle a, b, c;
  const SearchResult r1 = OptimizerSearch(std::ref(a), kLo, kHi, o);
  const SearchResult r2 = OptimizerSearch(std::ref(b), kLo, kHi, o);
  EXPECT_EQ(r1.values, r2.values);
  o.seed = 2;
  const SearchResult r3 = OptimizerSearch(std::ref(c), kLo, kHi, o);
  EXPECT_NE(r1.values, r3.values);
  Needle d, e;
  EXPECT_EQ(RandomSearch(std::ref(d), kLo, kHi, o).values, RandomSearch(std::ref(e), kLo, kHi, o).values);
}

TEST(Search, InfeasiblePointsCostNoRolloutAndNeverWin) {
  // Points with x0 < 0.5 are infeasible; the unconstrained minimum lies among them.
  int rollouts = 0;
  auto f = [&](const std::vector<double>& x) {
    if (x[0] < 0.5) return Evaluation{false, 0, 0.5 - x[0]};
    ++rollouts;
    return Evaluation{true, x[0] + x[1], 0};
  };
  SearchOptions o;
  o.budget = 100;
  for (const SearchResult& r : {OptimizerSearch(f, {0, 0}, {1, 1}, o), RandomSearch(f, {0, 0}, {1, 1}, o)}) {
    EXPECT_EQ(r.rollouts, 100) << r.method;
    EXPECT_GT(r.rejected, 0) << r.method;
    ASSERT_EQ(r.best_x.size(), 2u);
    EXPECT_GE(r.best_x[0], 0.5) << r.method;
    EXPECT_LT(r.best_value, 0.75) << r.method;  // near the feasible minimum 0.5
  }
  EXPECT_EQ(rollouts, 200);
}

TEST(Search, StopsAtTheFirstViolationWhenAsked) {
  SearchOptions o;
  o.budget = 300;
  o.stop_at_violation = true;
  Needle n;
  const SearchResult r = OptimizerSearch(std::ref(n), kLo, kHi, o);
  ASSERT_TRUE(r.first_violation);
  EXPECT_EQ(r.rollouts, *r.first_violation);
  EXPECT_EQ(n.calls, r.rollouts);
}

TEST(Search, ObjectiveErrorsComeOutUnchanged) {
  int calls = 0;
  auto f = [&](const std::vector<double>&) -> Evaluation {
    if (++calls == 5) throw std::runtime_error("simulator blew up at rollout 5");
    return {true, 1.0, 0};
  };
  SearchOptions o;
  o.budget = 50;
  try {
    OptimizerSearch(f, kLo, kHi, o);
    FAIL() << "expected the objective's exception";
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(), "simulator blew up at rollout 5");
  }
  // No rollout after the error (CRS2 fills its population of 48 without checking for a stop).
  EXPECT_EQ(calls, 5);
  auto nan = [](const std::vector<double>&) { return Evaluation{true, std::nan(""), 0}; };
  EXPECT_THROW(RandomSearch(nan, kLo, kHi, o), std::logic_error);
  EXPECT_THROW(OptimizerSearch(nan, kLo, kHi, o), std::logic_error);
}

TEST(Search, AllInfeasibleGivesUpWithAReason) {
  auto f = [](const std::vector<double>&) { return Evaluation{false, 0, 1.0}; };
  SearchOptions o;
  o.budget = 10;
  EXPECT_THAT([&] { RandomSearch(f, kLo, kHi, o); },
              ::testing::ThrowsMessage<std::runtime_error>(HasSubstr("almost all infeasible")));
  EXPECT_THAT([&] { OptimizerSearch(f, kLo, kHi, o); },
              ::testing::ThrowsMessage<std::runtime_error>(HasSubstr("almost all infeasible")));
}

TEST(Search, BadOptionsAreRefusedWithTheReason) {
  Needle n;
  SearchOptions o;
  o.global_algorithm = "LN_BOBYQA";
  EXPECT_THAT([&] { OptimizerSearch(std::ref(n), kLo, kHi, o); },
              ::testing::ThrowsMessage<std::invalid_argument>(
                  HasSubstr("global algorithm 'LN_BOBYQA' is not a derivative-free global NLopt method; valid: ")));
  o = {};
  o.local_algorithm = "LD_LBFGS";
  EXPECT_THAT([&] { OptimizerSearch(std::ref(n), kLo, kHi, o); },
              ::testing::ThrowsMessage<std::invalid_argument>(HasSubstr("LN_BOBYQA")));
  o = {};
  o.local_algorithm = "LN_AUGLAG";  // needs a subsidiary optimizer
  EXPECT_THROW(OptimizerSearch(std::ref(n), kLo, kHi, o), std::invalid_argument);
  o = {};
  o.population = 7;  // CRS2 needs more than n + 1 = 7 in 6 dimensions
  EXPECT_THAT([&] { OptimizerSearch(std::ref(n), kLo, kHi, o); },
              ::testing::ThrowsMessage<std::invalid_argument>(HasSubstr("population 7 is too small")));
  o = {};
  o.local_step = 0.6;  // BOBYQA refuses bounds closer than two initial steps
  EXPECT_THROW(OptimizerSearch(std::ref(n), kLo, kHi, o), std::invalid_argument);
  o = {};
  o.budget = 0;
  EXPECT_THROW(RandomSearch(std::ref(n), kLo, kHi, o), std::invalid_argument);
  o = {};
  EXPECT_THROW(RandomSearch(std::ref(n), {0, 0}, {1, 0}, o), std::invalid_argument);
  EXPECT_EQ(n.calls, 0);
}

TEST(Search, OneAndZeroDimensions) {
  auto f = [](const std::vector<double>& x) {
    return Evaluation{true, x.empty() ? 2.0 : std::abs(x[0] - 0.3) - 0.01, 0};
  };
  SearchOptions o;
  o.budget = 40;
  const SearchResult one = OptimizerSearch(f, {0}, {1}, o);  // BOBYQA needs 2: COBYLA runs
  EXPECT_LT(one.best_value, 0);
  const SearchResult none = OptimizerSearch(f, {}, {}, o);
  EXPECT_EQ(none.rollouts, 1);
  EXPECT_EQ(none.best_value, 2.0);
  const SearchResult none_random = RandomSearch(f, {}, {}, o);
  EXPECT_EQ(none_random.rollouts, 1);  // one configuration: one rollout, not the whole budget
  EXPECT_EQ(none_random.best_value, 2.0);
}

TEST(Search, InfeasiblePointsRankAboveInfiniteRobustness) {
  // Every feasible point has robustness +infinity (no pair of the signal's kind ever comes
  // close); infeasible points lie at x0 < 0.5. The penalty must rank above what the optimizer
  // sees for +infinity, or it is drawn into the infeasible half and gives up there.
  auto f = [](const std::vector<double>& x) {
    if (x[0] < 0.5) return Evaluation{false, 0, 0.5 - x[0]};
    return Evaluation{true, INFINITY, 0};
  };
  SearchOptions o;
  o.budget = 200;
  o.max_rejections_per_rollout = 5;
  const SearchResult r = OptimizerSearch(f, {0, 0}, {1, 1}, o);
  EXPECT_EQ(r.rollouts, 200);
  EXPECT_LT(r.rejected, 2 * r.rollouts) << "the optimizer went for the infeasible half";
}

}  // namespace
}  // namespace analysis::falsification
