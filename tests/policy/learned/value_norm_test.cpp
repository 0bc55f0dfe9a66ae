#include "policy/learned/value_norm.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>
#include <vector>

namespace policy {
namespace {

TEST(ValueNormTest, FirstBatchIsNormalizedExactlyByTheDebiasedStatistics) {
  ValueNorm vn;
  const std::vector<float> x = {1, 2, 3, 4, 5, 6, 7, 8, 9, 10};
  vn.Update(x);
  EXPECT_NEAR(vn.mean(), 5.5, 1e-9);
  EXPECT_NEAR(vn.variance(), 8.25, 1e-6);  // population variance of 1..10
  double m = 0, s2 = 0;
  for (float v : x) m += vn.Normalize(v);
  for (float v : x) s2 += std::pow(vn.Normalize(v), 2);
  EXPECT_NEAR(m / x.size(), 0.0, 1e-6);
  EXPECT_NEAR(s2 / x.size(), 1.0, 1e-5);
  EXPECT_NEAR(vn.Denormalize(vn.Normalize(3.25f)), 3.25, 1e-5);
}

TEST(ValueNormTest, TracksAShiftedStreamAndClampsTheVariance) {
  ValueNorm vn(0.9);
  for (int k = 0; k < 200; ++k) vn.Update(std::vector<float>{100.0f, 100.0f});
  EXPECT_NEAR(vn.mean(), 100.0, 1e-6);
  EXPECT_DOUBLE_EQ(vn.variance(), 1e-2);  // constant targets: variance floor
  for (int k = 0; k < 400; ++k) vn.Update(std::vector<float>{-3.0f, 5.0f});
  EXPECT_NEAR(vn.mean(), 1.0, 1e-3);
  EXPECT_NEAR(vn.variance(), 16.0, 1e-2);
}

TEST(ValueNormTest, StateRoundTripsAndNonFiniteIsRejected) {
  ValueNorm a;
  a.Update(std::vector<float>{2, 4, 9});
  ValueNorm b;
  b.set_state(a.state());
  EXPECT_EQ(a.Normalize(7.0f), b.Normalize(7.0f));
  EXPECT_THROW(a.Update(std::vector<float>{1, std::numeric_limits<float>::quiet_NaN()}),
               std::invalid_argument);
  EXPECT_EQ(a.state(), b.state());  // the rejected batch left nothing behind
  EXPECT_THROW(ValueNorm(1.0), std::invalid_argument);
}

}  // namespace
}  // namespace policy
