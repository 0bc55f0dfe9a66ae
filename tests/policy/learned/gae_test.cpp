#include "policy/learned/gae.h"

#include <gtest/gtest.h>

#include <stdexcept>

namespace policy {
namespace {

// T = 3 steps, B = 1, gamma 0.9, lambda 0.8, by hand:
//   V = [1, 2, 3, 4(bootstrap)], r = [1, 0, 2], no episode end:
//   delta_2 = 2 + 0.9*4 - 3 = 2.6            A_2 = 2.6
//   delta_1 = 0 + 0.9*3 - 2 = 0.7            A_1 = 0.7 + 0.72*2.6 = 2.572
//   delta_0 = 1 + 0.9*2 - 1 = 1.8            A_0 = 1.8 + 0.72*2.572 = 3.65184
TEST(GaeTest, MatchesAHandComputedExample) {
  const std::vector<float> r = {1, 0, 2}, v = {1, 2, 3, 4}, d = {0, 0, 0};
  const GaeResult g = ComputeGae(r, v, d, 1, 0.9, 0.8);
  ASSERT_EQ(g.advantages.size(), 3u);
  EXPECT_NEAR(g.advantages[2], 2.6, 1e-6);
  EXPECT_NEAR(g.advantages[1], 2.572, 1e-6);
  EXPECT_NEAR(g.advantages[0], 3.65184, 1e-5);
  EXPECT_NEAR(g.returns[0], 3.65184 + 1, 1e-5);
  EXPECT_NEAR(g.returns[2], 2.6 + 3, 1e-6);
}

// An episode ending with step 1 cuts both the bootstrap and the recursion there:
//   delta_1 = 0 - 2 = -2 (V_2 belongs to the next episode), A_1 = -2,
//   A_0 = 1.8 + 0.72 * (-2) = 0.36, A_2 as before = 2.6.
TEST(GaeTest, EpisodeEndStopsBootstrapAndRecursion) {
  const std::vector<float> r = {1, 0, 2}, v = {1, 2, 3, 4}, d = {0, 1, 0};
  const GaeResult g = ComputeGae(r, v, d, 1, 0.9, 0.8);
  EXPECT_NEAR(g.advantages[2], 2.6, 1e-6);
  EXPECT_NEAR(g.advantages[1], -2.0, 1e-6);
  EXPECT_NEAR(g.advantages[0], 0.36, 1e-6);
}

// Columns of a [T, B] buffer are independent: column b of a batch equals the same column run
// alone, and lambda = 1 with gamma = 1 gives the Monte Carlo return minus the value.
TEST(GaeTest, ColumnsAreIndependentAndLambdaOneIsMonteCarlo) {
  const std::vector<float> r = {1, 10, 2, 20, 3, 30};  // [T=3, B=2]
  const std::vector<float> v = {0.5f, 5, 1, 7, 2, 9, 0, 0};
  const std::vector<float> d = {0, 0, 0, 0, 1, 1};
  const GaeResult g = ComputeGae(r, v, d, 2, 1.0, 1.0);
  EXPECT_NEAR(g.returns[0], 1 + 2 + 3, 1e-6);
  EXPECT_NEAR(g.returns[1], 10 + 20 + 30, 1e-5);
  EXPECT_NEAR(g.advantages[1], 60 - 5, 1e-5);
  const GaeResult one = ComputeGae(std::vector<float>{10, 20, 30}, std::vector<float>{5, 7, 9, 0},
                                   std::vector<float>{0, 0, 1}, 1, 1.0, 1.0);
  for (int t = 0; t < 3; ++t) EXPECT_FLOAT_EQ(one.advantages[t], g.advantages[t * 2 + 1]);
}

TEST(GaeTest, RejectsMismatchedSizesAndBadFactors) {
  const std::vector<float> r = {1, 2}, v = {1, 2}, d = {0, 0};
  EXPECT_THROW(ComputeGae(r, v, d, 1, 0.9, 0.9), std::invalid_argument);  // values too short
  const std::vector<float> v3 = {1, 2, 3};
  try {
    ComputeGae(r, v3, d, 1, 1.5, 0.9);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("gamma"), std::string::npos);
  }
  EXPECT_THROW(ComputeGae(r, v3, d, 0, 0.9, 0.9), std::invalid_argument);
}

}  // namespace
}  // namespace policy
