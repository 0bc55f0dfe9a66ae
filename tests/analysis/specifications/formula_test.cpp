#include "analysis/specifications/formula.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace analysis::specifications {
namespace {

using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

constexpr double kInf = std::numeric_limits<double>::infinity();

/// A trace sampled every 0.1 s whose robot_robot_clearance_m takes `x` and delivered_fraction `d`.
Trace MakeTrace(const std::vector<double>& x, const std::vector<double>& d = {}) {
  Trace t;
  for (std::size_t k = 0; k < x.size(); ++k) {
    Sample s{};
    s[static_cast<int>(Signal::kRobotRobotClearance)] = x[k];
    s[static_cast<int>(Signal::kDeliveredFraction)] = d.empty() ? 0 : d[k];
    s[static_cast<int>(Signal::kTime)] = 0.1 * static_cast<double>(k);
    t.Append(0.1 * static_cast<double>(k), s);
  }
  return t;
}

double Rho(const char* f, const Trace& t) { return Robustness(ParseFormula(f), t); }

TEST(FormulaRobustnessTest, AtomsAreSignedMargins) {
  const Trace t = MakeTrace({0.30, 0.10});
  EXPECT_DOUBLE_EQ(Rho("robot_robot_clearance_m >= 0.05", t), 0.25);
  EXPECT_DOUBLE_EQ(Rho("robot_robot_clearance_m > 0.05", t), 0.25);
  EXPECT_DOUBLE_EQ(Rho("robot_robot_clearance_m <= 0.05", t), -0.25);
  EXPECT_DOUBLE_EQ(Rho("robot_robot_clearance_m < 0.5", t), 0.2);
  EXPECT_DOUBLE_EQ(Rho("not robot_robot_clearance_m < 0.5", t), -0.2);
  EXPECT_DOUBLE_EQ(Rho("robot_robot_clearance_m >= -1e-1", t), 0.4);
}

TEST(FormulaRobustnessTest, BooleanConnectives) {
  const Trace t = MakeTrace({0.30}, {0.5});
  // x - 0.05 = 0.25, d - 1 = -0.5
  EXPECT_DOUBLE_EQ(Rho("robot_robot_clearance_m >= 0.05 and delivered_fraction >= 1", t), -0.5);
  EXPECT_DOUBLE_EQ(Rho("robot_robot_clearance_m >= 0.05 && delivered_fraction >= 1", t), -0.5);
  EXPECT_DOUBLE_EQ(Rho("robot_robot_clearance_m >= 0.05 or delivered_fraction >= 1", t), 0.25);
  EXPECT_DOUBLE_EQ(Rho("delivered_fraction >= 1 || robot_robot_clearance_m >= 0.05", t), 0.25);
  // implies: max(-rho(p), rho(q))
  EXPECT_DOUBLE_EQ(Rho("robot_robot_clearance_m >= 0.05 implies delivered_fraction >= 1", t), -0.25);
  EXPECT_DOUBLE_EQ(Rho("delivered_fraction >= 1 -> robot_robot_clearance_m >= 0.05", t), 0.5);
  EXPECT_DOUBLE_EQ(Rho("!(robot_robot_clearance_m >= 0.05)", t), -0.25);
}

TEST(FormulaRobustnessTest, PrecedenceNotAndOrImplies) {
  const Trace t = MakeTrace({0.30}, {0.5});
  // and binds tighter than or: a or (b and c)
  EXPECT_DOUBLE_EQ(Rho("delivered_fraction >= 1 or robot_robot_clearance_m >= 0.05 and "
                       "robot_robot_clearance_m >= 0.2", t), 0.1);
  // implies is right associative and loosest: p -> (q -> r)
  EXPECT_EQ(ToString(ParseFormula("time_s > 1 -> time_s > 2 -> time_s > 3 or time_s > 4")),
            "((time_s > 1) implies ((time_s > 2) implies ((time_s > 3) or (time_s > 4))))");
  EXPECT_EQ(ToString(ParseFormula("not always[0, 2] time_s < 1 and G time_s < 3")),
            "((not (always[0, 2] (time_s < 1))) and (always (time_s < 3)))");
}

TEST(FormulaRobustnessTest, AlwaysAndEventuallyOverTheWholeTrace) {
  const Trace t = MakeTrace({0.30, 0.20, 0.02, 0.40});
  EXPECT_NEAR(Rho("always (robot_robot_clearance_m >= 0.05)", t), -0.03, 1e-12);
  EXPECT_NEAR(Rho("eventually (robot_robot_clearance_m >= 0.05)", t), 0.35, 1e-12);
  EXPECT_NEAR(Rho("G robot_robot_clearance_m >= 0.05", t), -0.03, 1e-12);
  EXPECT_NEAR(Rho("F robot_robot_clearance_m <= 0.05", t), 0.03, 1e-12);
  // The signal of `always` at k is the min over the future [k, end].
  const std::vector<double> s = RobustnessSignal(ParseFormula("always robot_robot_clearance_m >= 0"), t);
  ASSERT_EQ(s.size(), 4u);
  EXPECT_DOUBLE_EQ(s[0], 0.02);
  EXPECT_DOUBLE_EQ(s[2], 0.02);
  EXPECT_DOUBLE_EQ(s[3], 0.40);
}

TEST(FormulaRobustnessTest, BoundedWindowsAreRelativeAndInclusive) {
  // t = 0, 0.1, ..., 0.5
  const Trace t = MakeTrace({0.5, 0.4, 0.1, 0.05, 0.9, 0.0});
  // [0.1, 0.3] from t = 0: samples 1..3 (0.3 included although 3 * 0.1 != 0.3 exactly)
  EXPECT_DOUBLE_EQ(Rho("always[0.1, 0.3] robot_robot_clearance_m >= 0", t), 0.05);
  EXPECT_DOUBLE_EQ(Rho("eventually[0.1, 0.3] robot_robot_clearance_m >= 0", t), 0.4);
  EXPECT_DOUBLE_EQ(Rho("eventually[0.4, 0.4] robot_robot_clearance_m >= 0", t), 0.9);
  EXPECT_DOUBLE_EQ(Rho("always[0, inf] robot_robot_clearance_m >= 0", t), 0.0);
  // Nested: at every k in [0, 0.2], something >= 0.3 within the next 0.1 s.
  // k=0: max(0.5,0.4)=0.5; k=1: max(0.4,0.1)=0.4; k=2: max(0.1,0.05)=0.1 -> min 0.1; minus 0.3
  EXPECT_NEAR(Rho("always[0, 0.2] eventually[0, 0.1] robot_robot_clearance_m >= 0.3", t), -0.2, 1e-12);
  // A window past the end holds no sample.
  EXPECT_EQ(Rho("always[1, 2] robot_robot_clearance_m >= 0", t), kInf);
  EXPECT_EQ(Rho("eventually[1, 2] robot_robot_clearance_m >= 0", t), -kInf);
}

TEST(FormulaRobustnessTest, Until) {
  // p: x >= 0.2; q: d >= 1
  const Trace t = MakeTrace({0.5, 0.4, 0.3, 0.1}, {0, 0, 1, 1});
  // j = 2: min(q=0, p over 0..1 = 0.2) = 0; j = 3: min(0, p over 0..2 = 0.1) = 0; j<2: q=-1
  EXPECT_NEAR(Rho("robot_robot_clearance_m >= 0.2 until delivered_fraction >= 1", t), 0.0, 1e-12);
  // q never: -1
  EXPECT_NEAR(Rho("robot_robot_clearance_m >= 0.2 until[0, 0.1] delivered_fraction >= 1", t), -1.0, 1e-12);
  // p fails before q: p: x >= 0.45 holds at 0 only -> j=2: min(0, min(0.05, -0.05)) = -0.05
  EXPECT_NEAR(Rho("robot_robot_clearance_m >= 0.45 until delivered_fraction >= 1", t), -0.05, 1e-12);
  // p must hold from t_k on, also before the window opens: p fails at 0.1, q holds from 0.2.
  const Trace late = MakeTrace({0.5, 0.1, 0.3, 0.3}, {0, 0, 1, 1});
  EXPECT_NEAR(Rho("robot_robot_clearance_m >= 0.2 until[0.2, 0.3] delivered_fraction >= 1", late), -0.1, 1e-12);
  EXPECT_NEAR(Rho("robot_robot_clearance_m >= 0.05 until[0.2, 0.3] delivered_fraction >= 1", late), 0.0, 1e-12);
}

TEST(FormulaRobustnessTest, ViolationTimes) {
  const Trace t = MakeTrace({0.30, 0.04, 0.20, 0.01, 0.40}, {0, 0, 0.5, 0.5, 0.5});
  const Evaluation a = Evaluate(ParseFormula("always (robot_robot_clearance_m >= 0.05)"), t);
  EXPECT_TRUE(a.violated);
  EXPECT_NEAR(a.robustness, -0.04, 1e-12);
  EXPECT_DOUBLE_EQ(a.when.first_s, 0.1);  // first negative
  EXPECT_DOUBLE_EQ(a.when.worst_s, 0.30000000000000004);  // the minimum, at sample 3
  const Evaluation e = Evaluate(ParseFormula("eventually[0, 0.25] delivered_fraction >= 1"), t);
  EXPECT_TRUE(e.violated);
  EXPECT_DOUBLE_EQ(e.robustness, -0.5);
  EXPECT_DOUBLE_EQ(e.when.first_s, 0.2);  // the deadline: last sample of the window
  const Evaluation ok = Evaluate(ParseFormula("always (robot_robot_clearance_m >= 0)"), t);
  EXPECT_FALSE(ok.violated);
  EXPECT_TRUE(std::isnan(ok.when.first_s));
  const Evaluation atom = Evaluate(ParseFormula("delivered_fraction >= 1"), t);
  EXPECT_TRUE(atom.violated);
  EXPECT_DOUBLE_EQ(atom.when.first_s, 0.0);
}

TEST(FormulaRobustnessTest, EmptyTraceAndFormulaAreRejected) {
  EXPECT_THAT([] { Robustness(ParseFormula("time_s >= 0"), Trace{}); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("robustness on an empty trace (0 samples)")));
  EXPECT_THAT([] { Robustness(Formula{}, MakeTrace({1})); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("robustness of an empty formula")));
  Trace t = MakeTrace({1, 2});
  EXPECT_THAT([&] { t.Append(0.1, Sample{}); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("does not exceed the previous")));
}

TEST(FormulaParseTest, CanonicalFormRoundTrips) {
  for (const char* f : {"always (robot_robot_clearance_m >= 0.05)",
                        "eventually[0, 40] (delivered_fraction >= 1)",
                        "G[1.5, inf] (wall_clearance_m > 0) and not F impact_speed_mps >= 0.2",
                        "(max_robot_speed_mps <= 0.3) until[0, 5] (time_s >= 2) or object_object_clearance_m < -1"}) {
    const std::string once = ToString(ParseFormula(f));
    EXPECT_EQ(ToString(ParseFormula(once)), once) << f;
  }
  EXPECT_EQ(ToString(ParseFormula("eventually[0, 40] (delivered_fraction >= 1)")),
            "(eventually[0, 40] (delivered_fraction >= 1))");
}

void ExpectError(const char* text, const std::string& message) {
  try {
    ParseFormula(text);
    ADD_FAILURE() << "no error for: " << text;
  } catch (const FormulaError& e) {
    EXPECT_EQ(std::string(e.what()), message) << text;
  }
}

TEST(FormulaParseTest, ErrorsNameTheColumnAndTheToken) {
  ExpectError("always (clearence >= 0.05)",
              "col 9: unknown signal 'clearence' (known: robot_robot_clearance_m, "
              "robot_object_clearance_m, object_object_clearance_m, wall_clearance_m, "
              "impact_speed_mps, max_robot_speed_mps, delivered_fraction, time_s)");
  ExpectError("", "col 1: empty formula");
  ExpectError("always (time_s >= 1", "col 20: expected ')' to close '(' at col 8, got end of formula");
  ExpectError("time_s = 1", "col 8: unexpected character '='");
  ExpectError("time_s 1", "col 8: expected a comparison (<, <=, >, >=) after 'time_s', got '1'");
  ExpectError("time_s >= fast", "col 11: expected a number after '>=', got 'fast'");
  ExpectError("time_s >= 0.05m", "col 11: malformed number '0.05m'");
  ExpectError("time_s >= 1 time_s", "col 13: unexpected 'time_s' after a complete formula");
  ExpectError("always[5, 2] time_s >= 0",
              "col 7: interval [5, 2]: the lower bound exceeds the upper bound");
  ExpectError("always[-1, 2] time_s >= 0", "col 8: interval lower bound -1 s is negative");
  ExpectError("always[0 2] time_s >= 0", "col 10: expected ',' in the interval, got '2'");
  ExpectError("always[0, x] time_s >= 0",
              "col 11: expected the interval's upper bound (seconds or inf), got 'x'");
  ExpectError("always[0, 1 time_s >= 0", "col 13: expected ']' to close '[' at col 7, got 'time_s'");
  ExpectError("and time_s >= 0",
              "col 1: expected a signal, 'not', 'always', 'eventually' or '(', got 'and'");
  ExpectError("time_s >= 0 and", "col 16: expected a signal, 'not', 'always', 'eventually' or '(', "
                                 "got end of formula");
  EXPECT_THROW(ParseFormula(std::string(200, '(') + "time_s >= 0" + std::string(200, ')')), FormulaError);
}

}  // namespace
}  // namespace analysis::specifications
