// The dynamic task-priority layer against the paper's equations, step by step by hand.
// Numbers in the comments are exact decimal arithmetic; the code computes in IEEE doubles, so
// values are compared to 1e-15 (a few units in the last place) unless they are exact.

#include "policy/priority_layer.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cfloat>
#include <cmath>
#include <functional>
#include <limits>
#include <utility>
#include <stdexcept>
#include <string>
#include <vector>

namespace policy {
namespace {

using ::testing::ElementsAre;
using ::testing::HasSubstr;

constexpr double kTol = 1e-15;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

PriorityConfig Config(PriorityVariant v, double k = 0.1, bool com = true) { return {v, k, com}; }

PriorityInput Input(int N, int M, std::vector<double> phi, std::vector<int> target,
                    std::vector<int> cbar, std::vector<int> alpha, std::vector<int> beta,
                    std::vector<unsigned char> delivered) {
  return {N, M, std::move(phi), std::move(target), std::move(cbar), std::move(alpha),
          std::move(beta), std::move(delivered)};
}

void ExpectRow(const std::vector<double>& v, std::size_t first, std::vector<double> want) {
  for (std::size_t l = 0; l < want.size(); ++l) {
    EXPECT_NEAR(v[first + l], want[l], kTol) << "entry " << first + l;
  }
}

// N = 2, M = 3, k = 0.1, nothing delivered.
//   robot 0: phi = (0.5, 0.3, 0.2), target 0, cbar (+1, -1, 0),
//            alpha 1 (requests its target 0), beta 0
//   robot 1: phi = (0.2, 0.2, 0.6), target 2, cbar (0, 0, -1), alpha 0, beta 1 (responds)
PriorityInput TwoRobotsThreeObjects() {
  return Input(2, 3, {0.5, 0.3, 0.2, 0.2, 0.2, 0.6}, {0, 2}, {1, -1, 0, 0, 0, -1}, {1, 0}, {0, 1},
               {0, 0, 0});
}

TEST(PriorityLayerTest, HandComputedStepMatchesTheEquations) {
  // requests: d_0 = e_0, d_1 = 0, so sum_j d_j = (1, 0, 0).
  // robot 0 (sigma 0): phi' = 0.9 (0.5, 0.3, 0.2) + 0.1 (1, -1, 0) = (0.55, 0.17, 0.18), sum 0.9,
  //   phi = (0.55, 0.17, 0.18) / 0.9 = (11/18, 17/90, 0.2) = (0.6111.., 0.1888.., 0.2), target 0.
  // robot 1 (sigma 1): phi' = 0.9 (0.2, 0.2, 0.6) + 0.1 ((0, 0, -1) + (1, 0, 0))
  //   = (0.28, 0.18, 0.44), sum 0.9, phi = (14/45, 0.2, 22/45) = (0.3111.., 0.2, 0.4888..),
  //   target 2.
  // Nothing goes negative, so both variants agree.
  for (PriorityVariant v : {PriorityVariant::kPaper, PriorityVariant::kProjected}) {
    SCOPED_TRACE(std::string(ToString(v)));
    const PriorityOutput out = UpdatePriorities(Config(v), TwoRobotsThreeObjects());
    EXPECT_THAT(out.requests, ElementsAre(1, 0, 0));
    ExpectRow(out.phi_raw, 0, {0.55, 0.17, 0.18});
    ExpectRow(out.phi_raw, 3, {0.28, 0.18, 0.44});
    ExpectRow(out.phi, 0, {11.0 / 18, 17.0 / 90, 0.2});
    ExpectRow(out.phi, 3, {14.0 / 45, 0.2, 22.0 / 45});
    EXPECT_THAT(out.target, ElementsAre(0, 2));
  }
}

TEST(PriorityLayerTest, CommunicationOffMeansNoResponse) {
  // Same input without communication: sigma_1 = 0, so robot 1 ignores robot 0's request:
  //   phi' = 0.9 (0.2, 0.2, 0.6) + 0.1 (0, 0, -1) = (0.18, 0.18, 0.44), sum 0.8,
  //   phi = (0.225, 0.225, 0.55). Robot 0 (beta 0) is unchanged. Requests are still reported.
  const PriorityOutput out =
      UpdatePriorities(Config(PriorityVariant::kProjected, 0.1, false), TwoRobotsThreeObjects());
  EXPECT_THAT(out.requests, ElementsAre(1, 0, 0));
  ExpectRow(out.phi_raw, 3, {0.18, 0.18, 0.44});
  ExpectRow(out.phi, 3, {0.225, 0.225, 0.55});
  ExpectRow(out.phi, 0, {11.0 / 18, 17.0 / 90, 0.2});
  EXPECT_THAT(out.target, ElementsAre(0, 2));
}

TEST(PriorityLayerTest, OwnRequestIsCounted) {
  // N = 1, M = 2: the robot requests its target 0 and responds. sum_{j=1..N} d_j includes j = i:
  //   phi' = 0.9 (0.6, 0.4) + 0.1 (0 + 1, 0) = (0.64, 0.36), sum 1, phi = (0.64, 0.36).
  PriorityOutput out = UpdatePriorities(
      Config(PriorityVariant::kProjected),
      Input(1, 2, {0.6, 0.4}, {0}, {0, 0}, {1}, {1}, {0, 0}));
  EXPECT_THAT(out.requests, ElementsAre(1, 0));
  ExpectRow(out.phi, 0, {0.64, 0.36});
  // Two requesters of object 0 (N = 2, both alpha = 1 with target 0): robot 0 gets 0.1 * 2:
  //   phi' = (0.54 + 0.2, 0.36) = (0.74, 0.36), sum 1.1, phi = (37/55, 18/55).
  out = UpdatePriorities(Config(PriorityVariant::kProjected),
                         Input(2, 2, {0.6, 0.4, 0.5, 0.5}, {0, 0}, {0, 0, 0, 0}, {1, 1}, {1, 0},
                               {0, 0}));
  EXPECT_THAT(out.requests, ElementsAre(2, 0));
  ExpectRow(out.phi_raw, 0, {0.74, 0.36});
  ExpectRow(out.phi, 0, {37.0 / 55, 18.0 / 55});
  // Robot 1 does not respond (beta 0): 0.9 (0.5, 0.5) normalizes back to (0.5, 0.5).
  ExpectRow(out.phi, 2, {0.5, 0.5});
}

TEST(PriorityLayerTest, RobotWithoutTargetDoesNotRequest) {
  const PriorityOutput out = UpdatePriorities(
      Config(PriorityVariant::kProjected),
      Input(1, 2, {0.0, 0.0}, {-1}, {0, 1}, {1}, {1}, {0, 0}));
  EXPECT_THAT(out.requests, ElementsAre(0, 0));
  // phi' = (0, 0.1): the command alone, normalized to (0, 1).
  ExpectRow(out.phi, 0, {0.0, 1.0});
  EXPECT_THAT(out.target, ElementsAre(1));
}

TEST(PriorityLayerTest, DeliveredObjectsGoToZero) {
  // phi = (0.2, 0.5, 0.3), object 1 delivered, no command, no communication:
  //   phi' = (0.18, 0, 0.27), sum 0.45, phi = (0.4, 0, 0.6), target 2. phi_1 is exactly 0.
  for (PriorityVariant v : {PriorityVariant::kPaper, PriorityVariant::kProjected}) {
    SCOPED_TRACE(std::string(ToString(v)));
    const PriorityOutput out = UpdatePriorities(
        Config(v), Input(1, 3, {0.2, 0.5, 0.3}, {1}, {0, 0, 0}, {0}, {0}, {0, 1, 0}));
    ExpectRow(out.phi_raw, 0, {0.18, 0.0, 0.27});
    ExpectRow(out.phi, 0, {0.4, 0.0, 0.6});
    EXPECT_EQ(out.phi[1], 0.0);
    EXPECT_THAT(out.target, ElementsAre(2));
  }
}

TEST(PriorityLayerTest, UndeliveredAgainObjectReEnters) {
  // Object 1 was delivered (phi_1 = 0) and is pushed off its goal: it is updated again.
  // With cbar_1 = +1: phi' = (0.36, 0.1, 0.54), sum 1, phi = (0.36, 0.1, 0.54).
  PriorityOutput out = UpdatePriorities(
      Config(PriorityVariant::kProjected),
      Input(1, 3, {0.4, 0.0, 0.6}, {2}, {0, 1, 0}, {0}, {0}, {0, 0, 0}));
  ExpectRow(out.phi, 0, {0.36, 0.1, 0.54});
  // Without a command it re-enters with priority 0 (eligible, but not preferred).
  out = UpdatePriorities(Config(PriorityVariant::kProjected),
                         Input(1, 3, {0.4, 0.0, 0.6}, {2}, {0, 0, 0}, {0}, {0}, {0, 0, 0}));
  ExpectRow(out.phi, 0, {0.4, 0.0, 0.6});
  // Object 0 (all the mass) is delivered now and object 1 (priority 0) is the only undelivered
  // one: phi' = (0, 0), so the uniform fallback gives object 1 all the mass.
  out = UpdatePriorities(Config(PriorityVariant::kProjected),
                         Input(1, 2, {1.0, 0.0}, {0}, {0, 0}, {0}, {0}, {1, 0}));
  EXPECT_THAT(out.phi, ElementsAre(0.0, 1.0));
  EXPECT_THAT(out.target, ElementsAre(1));
}

TEST(PriorityLayerTest, ProjectedClampsNegativePriorities) {
  // phi = (0.05, 0.95), cbar = (-1, 0): phi' = (0.045 - 0.1, 0.855) = (-0.055, 0.855).
  //   paper:     sum 0.8, phi = (-0.06875, 1.06875): negative, above 1.
  //   projected: clamped (0, 0.855), phi = (0, 1).
  const PriorityInput in = Input(1, 2, {0.05, 0.95}, {1}, {-1, 0}, {0}, {0}, {0, 0});
  const PriorityOutput paper = UpdatePriorities(Config(PriorityVariant::kPaper), in);
  ExpectRow(paper.phi_raw, 0, {-0.055, 0.855});
  ExpectRow(paper.phi, 0, {-0.06875, 1.06875});
  const PriorityOutput proj = UpdatePriorities(Config(PriorityVariant::kProjected), in);
  ExpectRow(proj.phi_raw, 0, {0.0, 0.855});  // phi_raw of kProjected is the clamped phi'
  EXPECT_THAT(proj.phi, ElementsAre(0.0, 1.0));
  EXPECT_THAT(proj.target, ElementsAre(1));
}

TEST(PriorityLayerTest, ProjectedAllClampedFallsBackToUniformOverUndelivered) {
  // Object 2 (which held 0.9) is now delivered and objects 0, 1 are pushed down:
  //   phi' = (0.045 - 0.1, 0.045 - 0.1, 0) -> clamped (0, 0, 0), sum 0 -> uniform over the
  //   undelivered objects: (0.5, 0.5, 0), target 0 (tie, lowest index).
  const PriorityInput in = Input(1, 3, {0.05, 0.05, 0.9}, {2}, {-1, -1, 0}, {0}, {0}, {0, 0, 1});
  const PriorityOutput out = UpdatePriorities(Config(PriorityVariant::kProjected), in);
  EXPECT_THAT(out.phi_raw, ElementsAre(0.0, 0.0, 0.0));
  EXPECT_THAT(out.phi, ElementsAre(0.5, 0.5, 0.0));
  EXPECT_THAT(out.target, ElementsAre(0));
}

TEST(PriorityLayerTest, AllDeliveredMeansZeroPrioritiesAndNoTarget) {
  const PriorityInput in = Input(2, 2, {0.5, 0.5, 1.0, 0.0}, {0, 0}, {1, -1, 0, 0}, {1, 0}, {1, 1},
                                 {1, 1});
  const PriorityOutput proj = UpdatePriorities(Config(PriorityVariant::kProjected), in);
  EXPECT_THAT(proj.phi, ElementsAre(0.0, 0.0, 0.0, 0.0));
  EXPECT_THAT(proj.target, ElementsAre(-1, -1));
  EXPECT_THAT(proj.requests, ElementsAre(1, 0));  // the request is still reported
  // The paper's normalization divides 0 by 0.
  const PriorityOutput paper = UpdatePriorities(Config(PriorityVariant::kPaper), in);
  for (double x : paper.phi) EXPECT_TRUE(std::isnan(x)) << x;
  EXPECT_THAT(paper.target, ElementsAre(-1, -1));
}

TEST(PriorityLayerTest, EmptySizesAreAccepted) {
  const PriorityOutput none = UpdatePriorities(Config(PriorityVariant::kProjected),
                                               Input(0, 3, {}, {}, {}, {}, {}, {0, 0, 0}));
  EXPECT_TRUE(none.phi.empty());
  EXPECT_THAT(none.requests, ElementsAre(0, 0, 0));
  const PriorityOutput no_objects = UpdatePriorities(Config(PriorityVariant::kPaper),
                                                     Input(1, 0, {}, {-1}, {}, {1}, {1}, {}));
  EXPECT_THAT(no_objects.target, ElementsAre(-1));
}

TEST(PriorityLayerTest, TieBreakingPicksTheLowestIndex) {
  const std::vector<double> a = {0.3, 0.3, 0.4}, b = {0.4, 0.2, 0.4}, z = {-0.0, 0.0};
  EXPECT_EQ(ArgmaxTarget(a), 2);
  EXPECT_EQ(ArgmaxTarget(b), 0);
  EXPECT_EQ(ArgmaxTarget(z), 0);  // -0 == +0: a tie
  // Through the update: the uniform state stays uniform without commands; target 0.
  const PriorityOutput out = UpdatePriorities(
      Config(PriorityVariant::kProjected),
      Input(1, 4, {0.25, 0.25, 0.25, 0.25}, {0}, {0, 0, 0, 0}, {0}, {0}, {0, 0, 0, 0}));
  EXPECT_THAT(out.target, ElementsAre(0));
  // Restricted to undelivered objects: the delivered maximum does not count.
  const std::vector<unsigned char> d = {1, 0, 0};
  EXPECT_EQ(ArgmaxTarget(b, d), 2);
  const std::vector<unsigned char> all = {1, 1, 1};
  EXPECT_EQ(ArgmaxTarget(b, all), -1);
}

TEST(PriorityLayerTest, NonFiniteEntriesNeverWin) {
  const std::vector<double> nan_first = {kNaN, 0.1, 0.2}, nan_mid = {0.1, kNaN, 0.05};
  EXPECT_EQ(ArgmaxTarget(nan_first), 2);
  EXPECT_EQ(ArgmaxTarget(nan_mid), 0);
  const std::vector<double> all_nan = {kNaN, kNaN}, empty = {};
  EXPECT_EQ(ArgmaxTarget(all_nan), -1);
  EXPECT_EQ(ArgmaxTarget(empty), -1);
  // Infinities are skipped as well ("if no entry is finite, the target is -1").
  const std::vector<double> inf = {kInf, 0.3, -kInf};
  EXPECT_EQ(ArgmaxTarget(inf), 1);
  const std::vector<double> only_inf = {kInf, -kInf};
  EXPECT_EQ(ArgmaxTarget(only_inf), -1);
}

TEST(PriorityLayerTest, MapCommandsPlacesCommandsByObjectId) {
  // K = 3 neighbours: object 2 gets +1, padding skipped, object 0 gets -1; object 1 stays 0.
  const std::vector<int> ids = {2, -1, 0}, c = {1, -1, -1};
  EXPECT_THAT(MapCommands(3, ids, c), ElementsAre(-1, 0, 1));
  // Padding commands are not looked at.
  const std::vector<int> pad_ids = {-1, 1}, pad_c = {0, 1};
  EXPECT_THAT(MapCommands(2, pad_ids, pad_c), ElementsAre(0, 1));
  EXPECT_THAT(MapCommands(2, std::vector<int>{}, std::vector<int>{}), ElementsAre(0, 0));
}

std::string MapCommandsError(int M, std::vector<int> ids, std::vector<int> c) {
  try {
    MapCommands(M, ids, c);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "(no exception)";
}

TEST(PriorityLayerTest, MapCommandsRejectsBadInput) {
  EXPECT_THAT(MapCommandsError(3, {0, 1}, {1}), HasSubstr("MapCommands: 2 ids but 1 commands"));
  EXPECT_THAT(MapCommandsError(3, {2, 2}, {1, -1}),
              HasSubstr("MapCommands: object 2 appears twice among the neighbours"));
  EXPECT_THAT(MapCommandsError(3, {0, 3}, {1, 1}),
              HasSubstr("MapCommands: ids[1] = 3 is not an object index"));
  EXPECT_THAT(MapCommandsError(3, {-2}, {1}),
              HasSubstr("MapCommands: ids[0] = -2 is not an object index"));
  EXPECT_THAT(MapCommandsError(3, {1, 0}, {1, 0}), HasSubstr("MapCommands: c[1] must be -1 or 1"));
  EXPECT_THAT(MapCommandsError(3, {1}, {2}), HasSubstr("MapCommands: c[0] must be -1 or 1"));
}

TEST(PriorityLayerTest, InitialPrioritiesAreUniformOverUndelivered) {
  const std::vector<unsigned char> d = {0, 1, 0};
  const PriorityOutput out = InitialPriorities(2, d);
  EXPECT_THAT(out.phi, ElementsAre(0.5, 0.0, 0.5, 0.5, 0.0, 0.5));
  EXPECT_THAT(out.target, ElementsAre(0, 0));
  EXPECT_THAT(out.requests, ElementsAre(0, 0, 0));
  EXPECT_EQ(out.phi_raw, out.phi);
  const std::vector<unsigned char> first_delivered = {1, 0, 0, 0};
  const PriorityOutput third = InitialPriorities(1, first_delivered);
  EXPECT_NEAR(third.phi[1], 1.0 / 3, kTol);
  EXPECT_THAT(third.target, ElementsAre(1));
  const std::vector<unsigned char> all = {1, 1};
  const PriorityOutput none = InitialPriorities(2, all);
  EXPECT_THAT(none.phi, ElementsAre(0.0, 0.0, 0.0, 0.0));
  EXPECT_THAT(none.target, ElementsAre(-1, -1));
  EXPECT_TRUE(InitialPriorities(0, d).phi.empty());
}

TEST(PriorityLayerTest, VariantNamesRoundTrip) {
  EXPECT_EQ(ToString(PriorityVariant::kPaper), "paper");
  EXPECT_EQ(ToString(PriorityVariant::kProjected), "projected");
  EXPECT_EQ(ParsePriorityVariant("paper"), PriorityVariant::kPaper);
  EXPECT_EQ(ParsePriorityVariant("projected"), PriorityVariant::kProjected);
  try {
    ParsePriorityVariant("Paper");
    ADD_FAILURE() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("unknown priority variant 'Paper' (known: paper, projected)"));
  }
}

// The message of UpdatePriorities for `in` (modified by `edit`) and config `cfg`.
template <typename Edit>
std::string UpdateError(Edit edit, PriorityConfig cfg = Config(PriorityVariant::kProjected)) {
  PriorityInput in = TwoRobotsThreeObjects();
  edit(cfg, in);
  try {
    UpdatePriorities(cfg, in);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "(no exception)";
}

TEST(PriorityLayerTest, EveryValidationErrorNamesTheField) {
  auto k = [](double value) {
    return UpdateError([value](PriorityConfig& c, PriorityInput&) { c.k_phi = value; });
  };
  for (double bad : {0.0, 1.0, -0.5, 1.5, kNaN, kInf, -kInf}) {
    EXPECT_THAT(k(bad), HasSubstr("UpdatePriorities: k_phi must lie in (0, 1) (got "));
  }
  EXPECT_THAT(k(kNaN), HasSubstr("(got nan)"));
  EXPECT_THAT(k(1.5), HasSubstr("(got 1.500000)"));
  EXPECT_THAT(UpdateError([](PriorityConfig&, PriorityInput& in) { in.num_robots = -1; }),
              HasSubstr("UpdatePriorities: negative robot or object count"));
  EXPECT_THAT(UpdateError([](PriorityConfig&, PriorityInput& in) { in.num_objects = -3; }),
              HasSubstr("UpdatePriorities: negative robot or object count"));

  // One edit of the valid input per row, and the message it must produce.
  using Edit = std::function<void(PriorityInput&)>;
  const std::vector<std::pair<Edit, std::string>> cases = {
      {[](PriorityInput& in) { in.phi.pop_back(); }, "phi has 5 entries, expected 6"},
      {[](PriorityInput& in) { in.cbar.push_back(0); }, "cbar has 7 entries, expected 6"},
      {[](PriorityInput& in) { in.target.pop_back(); }, "target has 1 entries, expected 2"},
      {[](PriorityInput& in) { in.alpha.clear(); }, "alpha has 0 entries, expected 2"},
      {[](PriorityInput& in) { in.beta.push_back(0); }, "beta has 3 entries, expected 2"},
      {[](PriorityInput& in) { in.delivered.pop_back(); }, "delivered has 2 entries, expected 3"},
      {[](PriorityInput& in) { in.phi[4] = kNaN; }, "phi[4] is not finite (nan)"},
      {[](PriorityInput& in) { in.phi[0] = kInf; }, "phi[0] is not finite (inf)"},
      {[](PriorityInput& in) { in.phi[5] = -kInf; }, "phi[5] is not finite (-inf)"},
      {[](PriorityInput& in) { in.cbar[2] = 2; }, "cbar[2] must be -1, 0 or 1"},
      {[](PriorityInput& in) { in.cbar[5] = -2; }, "cbar[5] must be -1, 0 or 1"},
      {[](PriorityInput& in) { in.alpha[1] = 2; }, "alpha[1] must be 0 or 1"},
      {[](PriorityInput& in) { in.beta[0] = -1; }, "beta[0] must be 0 or 1"},
      {[](PriorityInput& in) { in.target[0] = 3; },
       "target[0] must be -1 or an object index below 3"},
      {[](PriorityInput& in) { in.target[1] = -2; },
       "target[1] must be -1 or an object index below 3"},
      {[](PriorityInput& in) { in.delivered[1] = 2; }, "delivered[1] must be 0 or 1"},
  };
  for (const auto& c : cases) {
    const Edit& edit = c.first;  // not a structured binding: clang 14 cannot capture those
    EXPECT_THAT(UpdateError([&edit](PriorityConfig&, PriorityInput& in) { edit(in); }),
                HasSubstr("UpdatePriorities: " + c.second));
  }
}

TEST(PriorityLayerTest, ExtremeButFiniteKIsAccepted) {
  // The smallest denormal and the largest double below 1 are inside (0, 1).
  for (double k : {std::numeric_limits<double>::denorm_min(), 1.0 - DBL_EPSILON / 2}) {
    const PriorityOutput out =
        UpdatePriorities(Config(PriorityVariant::kProjected, k), TwoRobotsThreeObjects());
    double sum = 0;
    for (int l = 0; l < 3; ++l) sum += out.phi[l];
    EXPECT_NEAR(sum, 1.0, 1e-12) << "k = " << k;
  }
}

// ---- Regression: normalizer overflow ------------------------------------------------------
// Found by the property suite (analysis/properties/): kProjected exists to keep phi on the
// simplex, and UpdatePriorities promises that non-finite values are rejected at the boundary
// rather than propagated. A finite but huge phi passes the validation, and the normalizer
// overflowed: sum_l phi' = 0.9 DBL_MAX + 0.9 DBL_MAX = +inf, so phi = phi' / inf = (0, 0), off
// the simplex, silently. Fixed in f50f0c4 (normalize by the row maximum when the sum
// overflows); either fix would pass: reject the input, or return the simplex point (0.5, 0.5).
TEST(PriorityLayerBugTest, ProjectedNormalizerOverflowLeavesTheSimplex) {
  const PriorityInput in = Input(1, 2, {DBL_MAX, DBL_MAX}, {0}, {0, 0}, {0}, {0}, {0, 0});
  try {
    const PriorityOutput out = UpdatePriorities(Config(PriorityVariant::kProjected), in);
    EXPECT_NEAR(out.phi[0] + out.phi[1], 1.0, 1e-12)
        << "phi = (" << out.phi[0] << ", " << out.phi[1] << "), phi' = (" << out.phi_raw[0]
        << ", " << out.phi_raw[1] << ")";
    EXPECT_EQ(out.phi[0], out.phi[1]);
    EXPECT_THAT(out.target, ElementsAre(0));
  } catch (const std::invalid_argument& e) {
    SUCCEED() << e.what();
  }
}

}  // namespace
}  // namespace policy

namespace policy {
namespace {

TEST(PriorityLayerEdgeTest, HelperFunctionsRejectBadSizesAndFlags) {
  // These read out of bounds / threw std::length_error before (found in review).
  const std::vector<double> row = {0.5, 0.5};
  const std::vector<unsigned char> short_mask = {0};
  EXPECT_THROW(ArgmaxTarget(row, short_mask), std::invalid_argument);
  const std::vector<unsigned char> bad = {0, 2};
  EXPECT_THROW(InitialPriorities(1, bad), std::invalid_argument);
  EXPECT_THROW(InitialPriorities(-1, short_mask), std::invalid_argument);
  EXPECT_THROW(MapCommands(-1, {}, {}), std::invalid_argument);
}

}  // namespace
}  // namespace policy
