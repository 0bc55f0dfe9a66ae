// Rectangular linear assignment (analysis/optimality/assignment.h): against brute force on
// every shape up to 8 x 8, the certificate on large instances, errors, determinism, and the
// certificate checker itself (it must reject wrong results, or it proves nothing).

#include "analysis/optimality/assignment.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <rapidcheck.h>
#include <rapidcheck/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <random>
#include <string>
#include <vector>

namespace analysis::optimality {
namespace {

using Eigen::MatrixXd;
using ::testing::HasSubstr;
constexpr double kInf = std::numeric_limits<double>::infinity();

// Minimum over all injections of the smaller side into the larger one; nullopt if every
// injection uses a forbidden pair.
class BruteForce {
 public:
  explicit BruteForce(const MatrixXd& c)
      : c_(c.rows() <= c.cols() ? c : MatrixXd(c.transpose())), used_(c_.cols(), false) {}

  std::optional<double> Min() {
    best_ = kInf;
    Rec(0, 0.0);
    if (best_ == kInf) return std::nullopt;
    return best_;
  }

 private:
  void Rec(int i, double sum) {
    if (i == c_.rows()) {
      best_ = std::min(best_, sum);
      return;
    }
    for (int j = 0; j < c_.cols(); ++j) {
      if (used_[j] || c_(i, j) == kInf) continue;
      used_[j] = true;
      Rec(i + 1, sum + c_(i, j));
      used_[j] = false;
    }
  }

  MatrixXd c_;
  std::vector<bool> used_;
  double best_ = kInf;
};

double Scale(const MatrixXd& c) {
  double s = 1;
  for (double x : c.reshaped()) {
    if (std::isfinite(x)) s = std::max(s, std::abs(x));
  }
  return s;
}

// Kinds of matrices, random and adversarial.
enum class Kind {
  kUniform,        // U(-1, 1)
  kSmallInts,      // {0, 1, 2}: many ties
  kAllEqual,       // one value everywhere
  kHuge,           // 1e12 * small integers + U(0, 1): ties broken far below the rounding
  kTiny,           // 1e-12 * U(0, 1)
  kHugeAndTiny,    // half 1e12-scale, half 1e-12-scale
  kNegative,       // U(-1e3, 0)
  kSparseForbid,   // U(0, 1), 20 % +inf
  kDenseForbid,    // small integers, 60 % +inf: often infeasible
  kForbiddenLine,  // uniform with one whole row and one whole column +inf: mostly infeasible
};
constexpr Kind kAllKinds[] = {Kind::kUniform,     Kind::kSmallInts,    Kind::kAllEqual,
                              Kind::kHuge,        Kind::kTiny,         Kind::kHugeAndTiny,
                              Kind::kNegative,    Kind::kSparseForbid, Kind::kDenseForbid,
                              Kind::kForbiddenLine};

MatrixXd Make(Kind kind, int rows, int cols, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  std::uniform_int_distribution<int> small(0, 2);
  MatrixXd c(rows, cols);
  const double same = u01(rng) * 10 - 5;
  for (int i = 0; i < rows; ++i) {
    for (int j = 0; j < cols; ++j) {
      double x = 0;
      switch (kind) {
        case Kind::kUniform: x = 2 * u01(rng) - 1; break;
        case Kind::kSmallInts: x = small(rng); break;
        case Kind::kAllEqual: x = same; break;
        case Kind::kHuge: x = 1e12 * small(rng) + u01(rng); break;
        case Kind::kTiny: x = 1e-12 * u01(rng); break;
        case Kind::kHugeAndTiny: x = u01(rng) < 0.5 ? 1e12 * u01(rng) : 1e-12 * u01(rng); break;
        case Kind::kNegative: x = -1e3 * u01(rng); break;
        case Kind::kSparseForbid: x = u01(rng) < 0.2 ? kInf : u01(rng); break;
        case Kind::kDenseForbid: x = u01(rng) < 0.6 ? kInf : small(rng); break;
        case Kind::kForbiddenLine: x = u01(rng); break;
      }
      c(i, j) = x;
    }
  }
  if (kind == Kind::kForbiddenLine && rows > 0 && cols > 0) {
    c.row(std::uniform_int_distribution<int>(0, rows - 1)(rng)).setConstant(kInf);
    c.col(std::uniform_int_distribution<int>(0, cols - 1)(rng)).setConstant(kInf);
  }
  return c;
}

// Solves `c` and checks it against brute force and the certificate; "" if all agree.
std::string CheckAgainstBruteForce(const MatrixXd& c) {
  const AssignmentResult r = SolveLinearAssignment(c);
  const std::string cert = CheckAssignmentCertificate(c, r);
  if (!cert.empty()) return "certificate: " + cert;
  // The row-major overload (its own transpose path) must give the very same result.
  const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> rm = c;
  const AssignmentResult raw = SolveLinearAssignment(rm.data(), int(c.rows()), int(c.cols()));
  if (raw.status != r.status || raw.row_to_col != r.row_to_col || raw.col_to_row != r.col_to_row ||
      !(raw.cost == r.cost || (std::isnan(raw.cost) && std::isnan(r.cost)))) {
    return "row-major overload differs";
  }
  const std::optional<double> best = BruteForce(c).Min();
  if (!best) {
    return r.status == AssignmentStatus::kInfeasible ? "" : "brute force finds it infeasible";
  }
  if (r.status != AssignmentStatus::kOptimal) return "infeasible, brute force finds a matching";
  const double tol = 1e-9 * Scale(c) * std::max<Eigen::Index>(1, std::min(c.rows(), c.cols()));
  if (!(std::abs(r.cost - *best) <= tol)) {
    return "cost " + std::to_string(r.cost) + ", brute force " + std::to_string(*best);
  }
  return "";
}

TEST(AssignmentTest, EveryShapeUpTo8x8AgainstBruteForce) {
  std::mt19937_64 rng(20261217);
  int infeasible = 0;
  int solved = 0;
  for (int rows = 0; rows <= 8; ++rows) {
    for (int cols = 0; cols <= 8; ++cols) {
      for (Kind kind : kAllKinds) {
        for (int rep = 0; rep < 12; ++rep) {
          const MatrixXd c = Make(kind, rows, cols, rng);
          const std::string why = CheckAgainstBruteForce(c);
          ASSERT_EQ(why, "") << rows << " x " << cols << " kind " << static_cast<int>(kind)
                             << "\n" << c;
          ++solved;
          infeasible += SolveLinearAssignment(c).status == AssignmentStatus::kInfeasible;
        }
      }
    }
  }
  // The forbidden patterns must really exercise both outcomes.
  EXPECT_GT(infeasible, solved / 20);
  EXPECT_LT(infeasible, solved / 2);
}

// Entries: small integers (ties), arbitrary doubles scaled to 1e-12..1e12, and +inf.
rc::Gen<double> Entry() {
  return rc::gen::weightedOneOf<double>(
      {{4, rc::gen::map(rc::gen::inRange(-3, 4), [](int k) { return double(k); })},
       {4, rc::gen::map(rc::gen::pair(rc::gen::inRange(-1000000, 1000001), rc::gen::inRange(-12, 13)),
                        [](std::pair<int, int> p) { return p.first * 1e-6 * std::pow(10.0, p.second); })},
       {1, rc::gen::just(kInf)}});
}

RC_GTEST_PROP(AssignmentProp, MatchesBruteForce, ()) {
  const int rows = *rc::gen::inRange(0, 9);
  const int cols = *rc::gen::inRange(0, 9);
  const std::vector<double> entries =
      *rc::gen::container<std::vector<double>>(static_cast<std::size_t>(rows * cols), Entry());
  const MatrixXd c = Eigen::Map<const MatrixXd>(entries.data(), rows, cols);
  RC_ASSERT(CheckAgainstBruteForce(c) == "");
}

// Integer matrices in 0..k-1 (k tiny: heavy ties), in both orientations.
RC_GTEST_PROP(AssignmentProp, TiesAgainstBruteForceBothOrientations, ()) {
  const int rows = *rc::gen::inRange(1, 9);
  const int cols = *rc::gen::inRange(1, 9);
  const int k = *rc::gen::inRange(1, 4);
  const std::vector<int> entries = *rc::gen::container<std::vector<int>>(
      static_cast<std::size_t>(rows * cols), rc::gen::inRange(0, k));
  MatrixXd c(rows, cols);
  for (int i = 0; i < rows * cols; ++i) c.data()[i] = entries[i];
  RC_ASSERT(CheckAgainstBruteForce(c) == "");
  const MatrixXd ct = c.transpose();
  RC_ASSERT(CheckAgainstBruteForce(ct) == "");
  RC_ASSERT(std::abs(SolveLinearAssignment(c).cost - SolveLinearAssignment(ct).cost) < 1e-9);
}

TEST(AssignmentTest, CertificateOnLargeRandomInstances) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  struct Case { int rows, cols; Kind kind; };
  for (const Case& k : {Case{300, 300, Kind::kUniform}, Case{200, 500, Kind::kUniform},
                        Case{500, 200, Kind::kUniform}, Case{300, 300, Kind::kSmallInts},
                        Case{250, 400, Kind::kSparseForbid}, Case{400, 250, Kind::kHugeAndTiny},
                        Case{300, 300, Kind::kNegative}}) {
    const MatrixXd c = Make(k.kind, k.rows, k.cols, rng);
    const AssignmentResult r = SolveLinearAssignment(c);
    ASSERT_EQ(r.status, AssignmentStatus::kOptimal) << k.rows << " x " << k.cols;
    EXPECT_EQ(CheckAssignmentCertificate(c, r), "") << k.rows << " x " << k.cols;
    // The row-major overload gives the same result.
    const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> rm = c;
    const AssignmentResult r2 = SolveLinearAssignment(rm.data(), k.rows, k.cols);
    EXPECT_EQ(r2.row_to_col, r.row_to_col);
    EXPECT_EQ(r2.u, r.u);
    EXPECT_EQ(r2.cost, r.cost);
  }
}

TEST(AssignmentTest, LargeInfeasibleIsConfirmedByTheChecker) {
  std::mt19937_64 rng(11);
  MatrixXd c = Make(Kind::kUniform, 300, 200, rng);
  // Columns 0..9 are reachable only from rows 0..8: ten columns, nine rows.
  c.leftCols(10).setConstant(kInf);
  c.block(0, 0, 9, 10) = Make(Kind::kUniform, 9, 10, rng);
  const AssignmentResult r = SolveLinearAssignment(c);
  EXPECT_EQ(r.status, AssignmentStatus::kInfeasible);
  EXPECT_EQ(CheckAssignmentCertificate(c, r), "");
  c(299, 0) = 1;  // a tenth row for those columns
  const AssignmentResult f = SolveLinearAssignment(c);
  EXPECT_EQ(f.status, AssignmentStatus::kOptimal);
  EXPECT_EQ(f.col_to_row[0], 299);
  EXPECT_EQ(CheckAssignmentCertificate(c, f), "");
}

TEST(AssignmentTest, KnownSmallExample) {
  MatrixXd c(3, 3);
  c << 4, 1, 3, 2, 0, 5, 3, 2, 2;  // SciPy's documentation example: optimum 5
  const AssignmentResult r = SolveLinearAssignment(c);
  EXPECT_EQ(r.status, AssignmentStatus::kOptimal);
  EXPECT_EQ(r.row_to_col, (std::vector<int>{1, 0, 2}));
  EXPECT_EQ(r.col_to_row, (std::vector<int>{1, 0, 2}));
  EXPECT_DOUBLE_EQ(r.cost, 5);
  EXPECT_EQ(CheckAssignmentCertificate(c, r), "");
  // Tall: the third row stays unmatched; u of the unmatched row must be 0.
  MatrixXd tall(3, 2);
  tall << 5, 9, 1, 7, 4, 2;
  const AssignmentResult t = SolveLinearAssignment(tall);
  EXPECT_EQ(t.row_to_col, (std::vector<int>{-1, 0, 1}));
  EXPECT_DOUBLE_EQ(t.cost, 3);
  EXPECT_EQ(t.u[0], 0.0);
  EXPECT_EQ(CheckAssignmentCertificate(tall, t), "");
}

TEST(AssignmentTest, EmptyMatricesCostNothing) {
  for (auto [rows, cols] : {std::pair{0, 0}, std::pair{0, 5}, std::pair{4, 0}}) {
    const MatrixXd c(rows, cols);
    const AssignmentResult r = SolveLinearAssignment(c);
    EXPECT_EQ(r.status, AssignmentStatus::kOptimal);
    EXPECT_EQ(r.cost, 0.0);
    EXPECT_EQ(r.row_to_col, std::vector<int>(rows, -1));
    EXPECT_EQ(r.col_to_row, std::vector<int>(cols, -1));
    EXPECT_EQ(CheckAssignmentCertificate(c, r), "");
    EXPECT_EQ(SolveLinearAssignment(nullptr, rows, cols).cost, 0.0);
  }
}

TEST(AssignmentTest, ForbiddenPairsGiveInfeasible) {
  MatrixXd c(3, 4);
  // Rows 0 and 1 can only use column 2 (Hall's condition fails).
  c << kInf, kInf, 1, kInf,  //
      kInf, kInf, 2, kInf,   //
      1, 1, 1, 1;
  const AssignmentResult r = SolveLinearAssignment(c);
  EXPECT_EQ(r.status, AssignmentStatus::kInfeasible);
  EXPECT_EQ(r.cost, kInf);
  EXPECT_EQ(r.row_to_col, std::vector<int>(3, -1));
  EXPECT_EQ(CheckAssignmentCertificate(c, r), "");
  // Tall version: infeasible through the transposed path too.
  const MatrixXd ct = c.transpose();
  EXPECT_EQ(SolveLinearAssignment(ct).status, AssignmentStatus::kInfeasible);
  // Opening one pair makes it feasible, and the solver must avoid the forbidden ones.
  c(1, 0) = 5;
  const AssignmentResult f = SolveLinearAssignment(c);
  EXPECT_EQ(f.status, AssignmentStatus::kOptimal);
  EXPECT_EQ(f.row_to_col[0], 2);
  EXPECT_EQ(f.row_to_col[1], 0);
  EXPECT_DOUBLE_EQ(f.cost, 1 + 5 + 1);
  EXPECT_EQ(CheckAssignmentCertificate(c, f), "");
}

TEST(AssignmentTest, NanAndMinusInfinityAreRejectedByName) {
  MatrixXd c = MatrixXd::Ones(3, 4);
  c(1, 2) = std::numeric_limits<double>::quiet_NaN();
  try {
    SolveLinearAssignment(c);
    FAIL() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("row 1, column 2 is nan"));
  }
  MatrixXd tall = MatrixXd::Ones(4, 2);  // the transposed path names the caller's indices
  tall(3, 0) = -kInf;
  tall(2, 1) = -kInf;  // first in row-major order
  try {
    SolveLinearAssignment(tall);
    FAIL() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("row 2, column 1 is -inf"));
  }
  const std::vector<double> raw = {0, 1, 2, 3, -kInf, 5};  // 2 x 3, (1, 1) is -inf
  try {
    SolveLinearAssignment(raw.data(), 2, 3);
    FAIL() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("row 1, column 1 is -inf"));
  }
  try {
    SolveLinearAssignment(raw.data(), 3, 2);  // same data read as 3 x 2: (2, 0)
    FAIL() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("row 2, column 0 is -inf"));
  }
  EXPECT_THROW(SolveLinearAssignment(raw.data(), -1, 3), std::invalid_argument);
  try {
    SolveLinearAssignment(nullptr, 2, 3);
    FAIL() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("null cost pointer for a 2 x 3 matrix"));
  }
}

TEST(AssignmentTest, DeterministicTieBreaking) {
  std::mt19937_64 rng(3);
  for (auto [rows, cols] : {std::pair{60, 60}, std::pair{40, 90}, std::pair{90, 40}}) {
    const MatrixXd c = Make(Kind::kSmallInts, rows, cols, rng);
    const AssignmentResult a = SolveLinearAssignment(c);
    const AssignmentResult b = SolveLinearAssignment(MatrixXd(c));
    EXPECT_EQ(a.row_to_col, b.row_to_col);
    EXPECT_EQ(a.u, b.u);
    EXPECT_EQ(a.v, b.v);
  }
  // A constant square matrix gives the identity (as SciPy does); a constant wide one the
  // first columns.
  const AssignmentResult sq = SolveLinearAssignment(MatrixXd::Constant(5, 5, 2.5));
  EXPECT_EQ(sq.row_to_col, (std::vector<int>{0, 1, 2, 3, 4}));
  const AssignmentResult wide = SolveLinearAssignment(MatrixXd::Constant(3, 6, 1.0));
  EXPECT_EQ(wide.row_to_col, (std::vector<int>{0, 1, 2}));
}

// The checker must reject wrong certificates, each for its own reason.
TEST(AssignmentTest, CheckerRejectsWrongCertificates) {
  MatrixXd c(3, 4);
  c << 4, 1, 3, 7, 2, 0, 5, 6, 3, 2, 2, 8;
  const AssignmentResult good = SolveLinearAssignment(c);
  ASSERT_EQ(CheckAssignmentCertificate(c, good), "");

  AssignmentResult swapped = good;  // a valid but suboptimal matching with the same duals
  std::swap(swapped.row_to_col[0], swapped.row_to_col[1]);
  swapped.col_to_row[swapped.row_to_col[0]] = 0;
  swapped.col_to_row[swapped.row_to_col[1]] = 1;
  swapped.cost = c(0, swapped.row_to_col[0]) + c(1, swapped.row_to_col[1]) + c(2, good.row_to_col[2]);
  EXPECT_THAT(CheckAssignmentCertificate(c, swapped), HasSubstr("not tight"));

  AssignmentResult lied = good;
  lied.cost -= 1;
  EXPECT_THAT(CheckAssignmentCertificate(c, lied), HasSubstr("sum to"));

  AssignmentResult raised = good;  // u too large somewhere: dual infeasible
  raised.u[2] += 0.5;
  EXPECT_THAT(CheckAssignmentCertificate(c, raised), HasSubstr("dual infeasible"));

  AssignmentResult lowered = good;  // column 3 is unmatched: its dual must be 0
  ASSERT_EQ(good.col_to_row[3], -1);
  lowered.v[3] -= 0.25;
  EXPECT_THAT(CheckAssignmentCertificate(c, lowered), HasSubstr("unmatched (must be 0)"));

  AssignmentResult positive = good;  // still feasible (column 3 is expensive), but v > 0
  positive.v[3] += 0.25;
  EXPECT_THAT(CheckAssignmentCertificate(c, positive), HasSubstr("> 0 on the side"));

  AssignmentResult short_of_pairs = good;
  short_of_pairs.col_to_row[short_of_pairs.row_to_col[2]] = -1;
  short_of_pairs.row_to_col[2] = -1;
  EXPECT_THAT(CheckAssignmentCertificate(c, short_of_pairs), HasSubstr("2 pairs matched, 3 needed"));

  AssignmentResult false_infeasible = SolveLinearAssignment(MatrixXd::Constant(3, 3, kInf));
  ASSERT_EQ(false_infeasible.status, AssignmentStatus::kInfeasible);
  EXPECT_THAT(CheckAssignmentCertificate(c, false_infeasible), HasSubstr("sizes"));
  MatrixXd c3 = c.leftCols(3);
  EXPECT_THAT(CheckAssignmentCertificate(c3, false_infeasible),
              HasSubstr("admit a matching of 3 pairs"));
}

}  // namespace
}  // namespace analysis::optimality
