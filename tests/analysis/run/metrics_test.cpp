#include "analysis/run/metrics.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace analysis {
namespace {

TEST(MetricsTest, StudentQuantilesMatchTables) {
  EXPECT_NEAR(StudentT975(1), 12.706, 1e-3);
  EXPECT_NEAR(StudentT975(10), 2.228, 1e-3);
  EXPECT_NEAR(StudentT975(30), 2.042, 1e-3);
  EXPECT_NEAR(StudentT975(31), 2.0395, 1e-4);   // expansion takes over here
  EXPECT_NEAR(StudentT975(127), 1.9788, 1e-4);  // 128 episodes, as in the paper
  EXPECT_NEAR(StudentT975(100000), 1.95997, 1e-4);
  EXPECT_THROW(StudentT975(0), std::invalid_argument);
}

TEST(MetricsTest, MeanIntervalOfKnownSample) {
  const std::vector<double> x = {1, 2, 3, 4, 5};  // mean 3, sd sqrt(2.5)
  const Interval i = MeanWithCI95(x);
  EXPECT_DOUBLE_EQ(i.value, 3.0);
  EXPECT_NEAR(i.hi - i.value, 2.776445 * std::sqrt(2.5) / std::sqrt(5.0), 1e-5);
  EXPECT_NEAR(i.value - i.lo, i.hi - i.value, 1e-12);
  EXPECT_THROW(MeanWithCI95(std::vector<double>{}), std::invalid_argument);
}

TEST(MetricsTest, WilsonIntervalAtTheEdges) {
  const Interval zero = WilsonCI95(0, 128);
  EXPECT_EQ(zero.value, 0.0);
  EXPECT_EQ(zero.lo, 0.0);
  EXPECT_NEAR(zero.hi, 0.0291, 1e-4);
  const Interval half = WilsonCI95(64, 128);
  EXPECT_NEAR(half.lo, 0.4143, 1e-3);
  EXPECT_NEAR(half.hi, 0.5857, 1e-3);
  EXPECT_THROW(WilsonCI95(3, 2), std::invalid_argument);
}

TEST(MetricsTest, CorAndTocrFromOutcomes) {
  std::vector<EpisodeOutcome> o(4);
  o[0] = {3, 3, 3, 0};
  o[1] = {2, 3, 2, 0};
  o[2] = {0, 3, 0, 0};
  o[3] = {3, 3, 3, 0};
  const TransportMetrics m = ComputeMetrics(o);
  EXPECT_EQ(m.episodes, 4);
  EXPECT_NEAR(m.cor.value, (1 + 2.0 / 3 + 0 + 1) / 4, 1e-12);
  EXPECT_DOUBLE_EQ(m.tocr.value, 0.5);
  EXPECT_GE(m.cor.lo, 0.0);
  EXPECT_LE(m.cor.hi, 1.0);
  o[2].transportable = 0;
  EXPECT_THAT([&] { ComputeMetrics(o); },
              ::testing::ThrowsMessage<std::invalid_argument>(
                  ::testing::HasSubstr("episode 2: no transportable object: COR is undefined")));
}

}  // namespace
}  // namespace analysis
