// The learned team's random draws: inverse-CDF sampling and the per-episode streams.
#include "policy/learned/sampling.h"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <vector>

namespace policy {
namespace {

TEST(InverseCdfTest, SplitsTheUnitIntervalInProportionToTheProbabilities) {
  const std::array<float, 4> p = {0.1f, 0.0f, 0.6f, 0.3f};
  EXPECT_EQ(InverseCdf(p, 0.0), 0);
  EXPECT_EQ(InverseCdf(p, 0.0999), 0);
  EXPECT_EQ(InverseCdf(p, 0.1001), 2);  // never the zero entry 1
  EXPECT_EQ(InverseCdf(p, 0.6999), 2);
  EXPECT_EQ(InverseCdf(p, 0.7001), 3);
  EXPECT_EQ(InverseCdf(p, std::nextafter(1.0, 0.0)), 3);
  // A fine grid of u gives each index its share.
  std::array<int, 4> count{};
  const int n = 100000;
  for (int j = 0; j < n; ++j) ++count[InverseCdf(p, (j + 0.5) / n)];
  for (int k = 0; k < 4; ++k) EXPECT_NEAR(count[k] / double(n), p[k], 1e-4) << "index " << k;
}

TEST(InverseCdfTest, NormalizesProbabilitiesThatDoNotSumToOne) {
  const std::array<float, 3> p = {2.0f, 2.0f, 0.0f};
  EXPECT_EQ(InverseCdf(p, 0.49), 0);
  EXPECT_EQ(InverseCdf(p, 0.51), 1);
  EXPECT_EQ(InverseCdf(p, 0.999999), 1);  // not the zero entry after it
}

TEST(InverseCdfTest, RejectsProbabilitiesThatAreNoDistribution) {
  const std::array<float, 2> zero = {0.0f, 0.0f};
  const std::array<float, 2> negative = {-0.1f, 1.1f};
  const std::array<float, 2> nan = {std::numeric_limits<float>::quiet_NaN(), 1.0f};
  EXPECT_THROW(InverseCdf(zero, 0.5), std::invalid_argument);
  EXPECT_THROW(InverseCdf(negative, 0.5), std::invalid_argument);
  EXPECT_THROW(InverseCdf(nan, 0.5), std::invalid_argument);
}

std::vector<int> Draws(ActionStreams& s, int env, int n) {
  const std::array<float, 9> p = {0.1f, 0.1f, 0.1f, 0.1f, 0.2f, 0.1f, 0.1f, 0.1f, 0.1f};
  std::vector<int> out;
  for (int j = 0; j < n; ++j) out.push_back(s.Draw(env, p));
  return out;
}

TEST(ActionStreamsTest, AnEpisodeDrawsTheSameWhateverEnvItRunsIn) {
  ActionStreams a(4, /*team_seed=*/7), b(2, 7);
  a.Reset(3, /*episode_seed=*/12345);
  b.Reset(0, 12345);
  EXPECT_EQ(Draws(a, 3, 50), Draws(b, 0, 50));
  // Another episode, or another team seed, draws otherwise.
  ActionStreams c(2, 8);
  c.Reset(0, 12345);
  b.Reset(1, 12346);
  a.Reset(3, 12345);
  const std::vector<int> base = Draws(a, 3, 50);
  EXPECT_NE(base, Draws(c, 0, 50));
  EXPECT_NE(base, Draws(b, 1, 50));
}

TEST(ActionStreamsTest, RejectsAnEnvBeyondItsBatch) {
  ActionStreams s(2, 1);
  EXPECT_THROW(s.Reset(2, 1), std::logic_error);
  EXPECT_THROW(Draws(s, -1, 1), std::logic_error);
  EXPECT_THROW(ActionStreams(0, 1), std::invalid_argument);
}

}  // namespace
}  // namespace policy
