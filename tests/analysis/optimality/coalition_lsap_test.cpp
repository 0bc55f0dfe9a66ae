// The coalition ILP (Cbc) against the linear assignment: with the served set fixed, serving it
// at least cost is a rectangular assignment of robots to object copies (object l replicated k_l
// times). So the ILP's distance must equal the assignment's on its own served set, and no other
// served set of the same size may be cheaper, nor any larger one be feasible.

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "analysis/optimality/assignment.h"
#include "analysis/optimality/coalition.h"

namespace analysis::optimality {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// Least total distance serving exactly the objects in `mask`, or +inf if they cannot all be.
double ServeSet(const CoalitionProblem& p, unsigned mask) {
  std::vector<int> copies;
  const int M = static_cast<int>(p.robots_needed.size());
  for (int l = 0; l < M; ++l) {
    if (mask & (1u << l)) copies.insert(copies.end(), p.robots_needed[l], l);
  }
  const int N = static_cast<int>(p.distance.rows());
  if (static_cast<int>(copies.size()) > N) return kInf;
  Eigen::MatrixXd cost(N, static_cast<int>(copies.size()));
  for (int i = 0; i < N; ++i) {
    for (std::size_t c = 0; c < copies.size(); ++c) cost(i, static_cast<int>(c)) = p.distance(i, copies[c]);
  }
  const AssignmentResult r = SolveLinearAssignment(cost);
  return r.status == AssignmentStatus::kOptimal ? r.cost : kInf;
}

TEST(CoalitionVsAssignmentTest, TheIlpServesTheBestSetAtTheAssignmentsCost) {
  std::mt19937_64 rng(2024);
  std::uniform_real_distribution<double> d(0.0, 5.0);
  std::uniform_int_distribution<int> k(1, 3), n(1, 5), m(1, 5), forbid(0, 9);
  for (int trial = 0; trial < 300; ++trial) {
    CoalitionProblem p;
    const int N = n(rng), M = m(rng);
    p.distance.resize(N, M);
    for (int i = 0; i < N; ++i) {
      for (int l = 0; l < M; ++l) p.distance(i, l) = forbid(rng) == 0 ? kInf : d(rng);
    }
    for (int l = 0; l < M; ++l) p.robots_needed.push_back(k(rng));
    const CoalitionResult ilp = SolveCoalitionIlp(p);
    ASSERT_EQ(ilp.info.status, SolveStatus::kOptimal) << trial;
    unsigned served = 0;
    for (int l = 0; l < M; ++l) served |= ilp.served[l] ? 1u << l : 0u;
    EXPECT_NEAR(ServeSet(p, served), ilp.total_distance, 1e-9) << trial;
    for (unsigned mask = 0; mask < (1u << M); ++mask) {
      const int size = __builtin_popcount(mask);
      const double cost = ServeSet(p, mask);
      if (size > ilp.num_served) EXPECT_EQ(cost, kInf) << trial << " mask " << mask;
      if (size == ilp.num_served) EXPECT_GE(cost, ilp.total_distance - 1e-9) << trial << " mask " << mask;
    }
  }
}

}  // namespace
}  // namespace analysis::optimality
