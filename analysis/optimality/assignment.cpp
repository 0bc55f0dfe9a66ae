#include "analysis/optimality/assignment.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <utility>

#ifdef __AVX2__
#include <immintrin.h>
#endif

// Shortest augmenting paths with dual potentials (Crouse 2016, section IV; the same scheme as
// SciPy's linear_sum_assignment). The solver works on a row-major n x m matrix with n <= m:
// rows are added one at a time; for each, a Dijkstra search over reduced costs
// c_ij - u_i - v_j >= 0 finds the cheapest alternating path to a free column, the duals are
// updated so that the path's edges become tight, and the matching is flipped along the path.
//
// Speed (BENCHMARKS.md, "Linear assignment vs SciPy"): SciPy scans a list of the not yet
// reached columns through an index (a gather per entry) and picks the minimum in the same
// loop, which does not vectorize. Here one Dijkstra step scans all m columns contiguously with
// no branch (AVX2 intrinsics, 4 columns per instruction); reached columns drop out because
// their working potential is set to -infinity for the duration of the search, which makes
// their candidate distance +infinity (costs are never -infinity, so no NaN can arise). A
// second, read-only pass finds the column of the minimum with the tie-break. Duals are updated
// on the reached rows and columns only. Rescanning reached columns is the price: with few of
// them per search (random matrices) it is small, and at worst it doubles the entries scanned
// (all m per step against SciPy's shrinking list); the asymptotics are SciPy's. Measured 2.5-4x
// faster than SciPy from n = 50 to 2000, and 4-6x faster than the same loops in plain C++.

namespace analysis::optimality {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

std::string FormatValue(double x) {
  if (std::isnan(x)) return "nan";
  if (std::isinf(x)) return x > 0 ? "inf" : "-inf";
  std::ostringstream s;
  s.precision(17);
  s << x;
  return s.str();
}

[[noreturn]] void ThrowBadEntry(int row, int col, double x) {
  throw std::invalid_argument("SolveLinearAssignment: cost at row " + std::to_string(row) +
                              ", column " + std::to_string(col) + " is " + FormatValue(x) +
                              " (entries must be finite, or +inf for a forbidden pair)");
}

// Scratch memory of one solve, allocated once (nothing is allocated inside the row loop).
struct Workspace {
  std::vector<double> u, v;         // duals of rows (n) and columns (m)
  std::vector<double> dist;         // tentative path costs of unreached columns (m)
  std::vector<int> path;            // predecessor row of each column on the search tree (m)
  std::vector<int> col4row, row4col;
  std::vector<int> reached;         // columns reached by the current search, in order
  std::vector<double> reached_dist; // their final path costs
  std::vector<double> reached_v;    // their potentials (v is -inf while they are reached)

  Workspace(int n, int m)
      : u(n, 0.0), v(m, 0.0), dist(m), path(m, -1), col4row(n, -1), row4col(m, -1) {
    reached.reserve(m);
    reached_dist.reserve(m);
    reached_v.reserve(m);
  }
};

// The three scans of a search step, each over all m columns. With AVX2 (the project's
// x86-64-v3 baseline) they are written with intrinsics: GCC does not vectorize a min
// reduction over doubles without -ffast-math. The scalar versions compute the same bits
// (the same operations per element; min is exact), so results do not depend on the path.

// First step from row `cur` (u == 0, nothing reached): dist = c - v, path = cur.
double FirstStep(const double* __restrict row, const double* __restrict v,
                 double* __restrict dist, int* __restrict path, int cur, int m) {
  int k = 0;
  double lowest = kInf;
#ifdef __AVX2__
  __m256d low4 = _mm256_set1_pd(kInf);
  const __m128i cur4 = _mm_set1_epi32(cur);
  for (; k + 4 <= m; k += 4) {
    const __m256d d = _mm256_sub_pd(_mm256_loadu_pd(row + k), _mm256_loadu_pd(v + k));
    _mm256_storeu_pd(dist + k, d);
    _mm_storeu_si128(reinterpret_cast<__m128i*>(path + k), cur4);
    low4 = _mm256_min_pd(low4, d);
  }
  alignas(32) double l[4];
  _mm256_store_pd(l, low4);
  lowest = std::min(std::min(l[0], l[1]), std::min(l[2], l[3]));
#endif
  for (; k < m; ++k) {
    const double d = row[k] - v[k];
    dist[k] = d;
    path[k] = cur;
    lowest = std::min(lowest, d);
  }
  return lowest;
}

// Relaxes the edges of row i (dual ui) reached at distance min_val: dist = min(dist, r) with
// r = min_val + (c - ui - v), path = i where it got shorter. Returns the new minimum of dist.
double Relax(const double* __restrict row, double ui, double min_val,
             const double* __restrict v, double* __restrict dist, int* __restrict path, int i,
             int m) {
  int k = 0;
  double lowest = kInf;
#ifdef __AVX2__
  __m256d low4 = _mm256_set1_pd(kInf);
  const __m256d ui4 = _mm256_set1_pd(ui);
  const __m256d min4 = _mm256_set1_pd(min_val);
  const __m128 i4 = _mm_castsi128_ps(_mm_set1_epi32(i));
  for (; k + 4 <= m; k += 4) {
    const __m256d r = _mm256_add_pd(
        min4, _mm256_sub_pd(_mm256_sub_pd(_mm256_loadu_pd(row + k), ui4), _mm256_loadu_pd(v + k)));
    const __m256d old = _mm256_loadu_pd(dist + k);
    const __m256d closer = _mm256_cmp_pd(r, old, _CMP_LT_OQ);
    const __m256d d = _mm256_blendv_pd(old, r, closer);
    _mm256_storeu_pd(dist + k, d);
    // The 4 x 64-bit mask as 4 x 32-bit, for the int path.
    const __m128 lo = _mm_castpd_ps(_mm256_castpd256_pd128(closer));
    const __m128 hi = _mm_castpd_ps(_mm256_extractf128_pd(closer, 1));
    const __m128 closer32 = _mm_shuffle_ps(lo, hi, _MM_SHUFFLE(2, 0, 2, 0));
    __m128i* p = reinterpret_cast<__m128i*>(path + k);
    const __m128 old_path = _mm_castsi128_ps(_mm_loadu_si128(p));
    _mm_storeu_si128(p, _mm_castps_si128(_mm_blendv_ps(old_path, i4, closer32)));
    low4 = _mm256_min_pd(low4, d);
  }
  alignas(32) double l[4];
  _mm256_store_pd(l, low4);
  lowest = std::min(std::min(l[0], l[1]), std::min(l[2], l[3]));
#endif
  for (; k < m; ++k) {
    const double r = min_val + ((row[k] - ui) - v[k]);
    const bool closer = r < dist[k];
    const double d = closer ? r : dist[k];
    dist[k] = d;
    path[k] = closer ? i : path[k];
    lowest = std::min(lowest, d);
  }
  return lowest;
}

// Index of the column of minimum `dist` (== lowest), preferring an unmatched column, then the
// lowest index. Tests 8 columns at a time without a branch, so that the common case (one
// column at the minimum) costs about a compare per column.
int ArgLowest(const double* dist, const int* row4col, int m, double lowest) {
  int first = -1;
  int k = 0;
#ifdef __AVX2__
  const __m256d low4 = _mm256_set1_pd(lowest);
  for (; k + 8 <= m; k += 8) {
    const int hit =
        _mm256_movemask_pd(_mm256_cmp_pd(_mm256_loadu_pd(dist + k), low4, _CMP_EQ_OQ)) |
        _mm256_movemask_pd(_mm256_cmp_pd(_mm256_loadu_pd(dist + k + 4), low4, _CMP_EQ_OQ)) << 4;
    for (int bits = hit; bits != 0; bits &= bits - 1) {
      const int j = k + __builtin_ctz(bits);
      if (row4col[j] < 0) return j;
      if (first < 0) first = j;
    }
  }
#endif
  for (; k < m; ++k) {
    if (dist[k] != lowest) continue;
    if (row4col[k] < 0) return k;
    if (first < 0) first = k;
  }
  return first;
}

// Adds row `cur` to the matching. Returns false if no augmenting path exists (the finite
// entries admit no matching of rows 0..cur: the rows reached, cur and the partners of the
// reached columns, outnumber the columns they can use, which all were reached).
bool Augment(const double* c, int m, int cur, Workspace& w) {
  double* __restrict dist = w.dist.data();
  int* __restrict path = w.path.data();
  double* __restrict v = w.v.data();
  w.reached.clear();
  w.reached_dist.clear();
  w.reached_v.clear();

  // First step, from row cur (u[cur] == 0, no column reached yet): dist = c - v.
  const double* row = c + static_cast<std::ptrdiff_t>(cur) * m;
  double lowest = FirstStep(row, v, dist, path, cur, m);
  double min_val = 0;
  int sink = -1;
  while (true) {
    if (lowest == kInf) {
      // Restore the potentials of the reached columns before giving up.
      for (std::size_t k = 0; k < w.reached.size(); ++k) v[w.reached[k]] = w.reached_v[k];
      return false;
    }
    min_val = lowest;
    const int j = ArgLowest(dist, w.row4col.data(), m, lowest);
    w.reached.push_back(j);
    w.reached_dist.push_back(lowest);
    w.reached_v.push_back(v[j]);
    dist[j] = kInf;
    v[j] = -kInf;  // candidate distances to j are +inf from now on
    if (w.row4col[j] < 0) {
      sink = j;
      break;
    }
    // Relax the edges of the row matched to j.
    const int i = w.row4col[j];
    lowest = Relax(c + static_cast<std::ptrdiff_t>(i) * m, w.u[i], min_val, v, dist, path, i, m);
  }

  // Duals: u[cur] gets the path length; every other reached row i (matched to a reached
  // column j) and j itself shift by min_val - dist_j, which keeps c - u - v >= 0 and makes
  // the search tree tight. The sink shifts by 0.
  w.u[cur] += min_val;
  for (std::size_t k = 0; k < w.reached.size(); ++k) {
    const int j = w.reached[k];
    const double delta = min_val - w.reached_dist[k];
    v[j] = w.reached_v[k] - delta;
    const int i = w.row4col[j];
    if (i >= 0) w.u[i] += delta;
  }

  // Flip the matching along the path from the sink back to cur. The path has at most as
  // many columns as were reached; more means a corrupted search tree (a bug, not bad input):
  // stop loudly instead of looping forever.
  const std::size_t max_len = w.reached.size();
  std::size_t len = 0;
  for (int j = sink;;) {
    if (++len > max_len) {
      std::fprintf(stderr, "SolveLinearAssignment: augmenting path from row %d longer than the "
                   "%zu columns reached (corrupted search tree)\n", cur, max_len);
      std::abort();
    }
    const int i = path[j];
    w.row4col[j] = i;
    std::swap(w.col4row[i], j);
    if (i == cur) break;
  }
  return true;
}

// Solves the row-major n x m problem `c` (n <= m) and fills `out` in the caller's orientation:
// `transposed` means the caller's matrix is c's transpose.
void SolveWide(const double* c, int n, int m, bool transposed, AssignmentResult& out) {
  Workspace w(n, m);
  for (int cur = 0; cur < n; ++cur) {
    if (!Augment(c, m, cur, w)) {
      out.status = AssignmentStatus::kInfeasible;
      return;
    }
  }
  out.status = AssignmentStatus::kOptimal;
  if (transposed) {
    out.col_to_row = std::move(w.col4row);
    out.row_to_col = std::move(w.row4col);
    out.u = std::move(w.v);
    out.v = std::move(w.u);
  } else {
    out.row_to_col = std::move(w.col4row);
    out.col_to_row = std::move(w.row4col);
    out.u = std::move(w.u);
    out.v = std::move(w.v);
  }
}

// Throws for the first (row-major order) NaN or -inf of the caller's matrix, entry (i, j) at
// a[i * row_stride + j * col_stride].
void Validate(const double* a, int rows, int cols, std::ptrdiff_t row_stride,
              std::ptrdiff_t col_stride) {
  // Fast pass in memory order: !(x > -inf) holds exactly for NaN and -inf.
  const std::ptrdiff_t size = static_cast<std::ptrdiff_t>(rows) * cols;
  bool bad = false;
  for (std::ptrdiff_t k = 0; k < size; ++k) bad |= !(a[k] > -kInf);
  if (!bad) return;
  for (int i = 0; i < rows; ++i) {
    for (int j = 0; j < cols; ++j) {
      const double x = a[i * row_stride + j * col_stride];
      if (!(x > -kInf)) ThrowBadEntry(i, j, x);
    }
  }
}

AssignmentResult Empty(int rows, int cols) {
  AssignmentResult r;
  r.row_to_col.assign(rows, -1);
  r.col_to_row.assign(cols, -1);
  r.u.assign(rows, std::numeric_limits<double>::quiet_NaN());
  r.v.assign(cols, std::numeric_limits<double>::quiet_NaN());
  r.cost = kInf;
  return r;
}

// Cost in the caller's orientation (row order), and the result's final shape.
void Finish(const double* a, std::ptrdiff_t row_stride, std::ptrdiff_t col_stride, int rows,
            int cols, AssignmentResult& r) {
  if (r.status != AssignmentStatus::kOptimal) {
    r = Empty(rows, cols);
    return;
  }
  double cost = 0;
  for (int i = 0; i < rows; ++i) {
    const int j = r.row_to_col[i];
    if (j >= 0) cost += a[i * row_stride + j * col_stride];
  }
  r.cost = cost;
}

// Transposes the rows x cols matrix `a` (entry (i, j) at a[i * rs + j * cs]) into the
// row-major cols x rows `t`, in tiles so that both sides stay in cache.
void TransposeInto(const double* a, int rows, int cols, std::ptrdiff_t rs, std::ptrdiff_t cs,
                   std::vector<double>& t) {
  t.resize(static_cast<std::size_t>(rows) * cols);
  constexpr int kTile = 32;
  for (int i0 = 0; i0 < rows; i0 += kTile) {
    const int i1 = std::min(rows, i0 + kTile);
    for (int j0 = 0; j0 < cols; j0 += kTile) {
      const int j1 = std::min(cols, j0 + kTile);
      for (int i = i0; i < i1; ++i) {
        for (int j = j0; j < j1; ++j) {
          t[static_cast<std::size_t>(j) * rows + i] = a[i * rs + j * cs];
        }
      }
    }
  }
}

}  // namespace

AssignmentResult SolveLinearAssignment(const double* cost_row_major, int rows, int cols) {
  if (rows < 0 || cols < 0) {
    throw std::invalid_argument("SolveLinearAssignment: rows and cols must be >= 0 (got " +
                                std::to_string(rows) + " x " + std::to_string(cols) + ")");
  }
  AssignmentResult r;
  if (rows == 0 || cols == 0) {
    r.status = AssignmentStatus::kOptimal;
    r.row_to_col.assign(rows, -1);
    r.col_to_row.assign(cols, -1);
    r.u.assign(rows, 0.0);
    r.v.assign(cols, 0.0);
    return r;
  }
  if (cost_row_major == nullptr) {
    throw std::invalid_argument("SolveLinearAssignment: null cost pointer for a " +
                                std::to_string(rows) + " x " + std::to_string(cols) + " matrix");
  }
  Validate(cost_row_major, rows, cols, cols, 1);
  if (rows <= cols) {
    SolveWide(cost_row_major, rows, cols, /*transposed=*/false, r);
  } else {
    std::vector<double> t;
    TransposeInto(cost_row_major, rows, cols, cols, 1, t);
    SolveWide(t.data(), cols, rows, /*transposed=*/true, r);
  }
  Finish(cost_row_major, cols, 1, rows, cols, r);
  return r;
}

AssignmentResult SolveLinearAssignment(const Eigen::MatrixXd& cost) {
  const int rows = static_cast<int>(cost.rows());
  const int cols = static_cast<int>(cost.cols());
  if (rows == 0 || cols == 0) return SolveLinearAssignment(nullptr, rows, cols);
  // Column-major: entry (i, j) at data[i + j * rows], i.e. row-major storage of the transpose.
  const double* a = cost.data();
  Validate(a, rows, cols, 1, rows);
  AssignmentResult r;
  if (rows > cols) {
    SolveWide(a, cols, rows, /*transposed=*/true, r);  // no copy
  } else {
    std::vector<double> t;
    TransposeInto(a, cols, rows, rows, 1, t);  // the transpose of C^T: C, row-major
    SolveWide(t.data(), rows, cols, /*transposed=*/false, r);
  }
  Finish(a, 1, rows, rows, cols, r);
  return r;
}

namespace {

// Maximum-cardinality matching on the finite entries by Kuhn's augmenting paths (depth-first,
// O(rows * entries)); deliberately unrelated to the solver, for checking kInfeasible.
class FiniteMatcher {
 public:
  explicit FiniteMatcher(const Eigen::MatrixXd& c)
      : c_(c), col_owner_(c.cols(), -1), seen_(c.cols(), 0) {}

  int Size() {
    int pairs = 0;
    for (int i = 0; i < c_.rows(); ++i) {
      std::fill(seen_.begin(), seen_.end(), 0);
      pairs += TryRow(i) ? 1 : 0;
    }
    return pairs;
  }

 private:
  bool TryRow(int i) {
    for (int j = 0; j < c_.cols(); ++j) {
      if (!std::isfinite(c_(i, j)) || seen_[j]) continue;
      seen_[j] = 1;
      if (col_owner_[j] < 0 || TryRow(col_owner_[j])) {
        col_owner_[j] = i;
        return true;
      }
    }
    return false;
  }

  const Eigen::MatrixXd& c_;
  std::vector<int> col_owner_;
  std::vector<char> seen_;
};

std::string At(int i, int j) {
  return "(" + std::to_string(i) + ", " + std::to_string(j) + ")";
}

}  // namespace

std::string CheckAssignmentCertificate(const Eigen::MatrixXd& cost, const AssignmentResult& r,
                                       double tol) {
  const int rows = static_cast<int>(cost.rows());
  const int cols = static_cast<int>(cost.cols());
  const int pairs_needed = std::min(rows, cols);
  double scale = 1;
  for (int j = 0; j < cols; ++j) {
    for (int i = 0; i < rows; ++i) {
      const double x = cost(i, j);
      if (!(x > -kInf)) return "cost" + At(i, j) + " is " + FormatValue(x);
      if (x != kInf) scale = std::max(scale, std::abs(x));
    }
  }
  const double eps = tol * scale;                              // per entry
  const double eps_sum = eps * std::max(1, rows + cols);       // for sums
  if (static_cast<int>(r.row_to_col.size()) != rows ||
      static_cast<int>(r.col_to_row.size()) != cols ||
      static_cast<int>(r.u.size()) != rows || static_cast<int>(r.v.size()) != cols) {
    return "sizes: row_to_col " + std::to_string(r.row_to_col.size()) + ", col_to_row " +
           std::to_string(r.col_to_row.size()) + ", u " + std::to_string(r.u.size()) + ", v " +
           std::to_string(r.v.size()) + " for a " + std::to_string(rows) + " x " +
           std::to_string(cols) + " matrix";
  }

  if (r.status == AssignmentStatus::kInfeasible) {
    for (int i = 0; i < rows; ++i) {
      if (r.row_to_col[i] != -1) return "infeasible, yet row " + std::to_string(i) + " is matched";
    }
    for (int j = 0; j < cols; ++j) {
      if (r.col_to_row[j] != -1) return "infeasible, yet column " + std::to_string(j) + " is matched";
    }
    if (r.cost != kInf) return "infeasible, yet cost " + FormatValue(r.cost);
    const int max_pairs = FiniteMatcher(cost).Size();
    if (max_pairs >= pairs_needed) {
      return "reported infeasible, but the finite entries admit a matching of " +
             std::to_string(max_pairs) + " pairs";
    }
    return "";
  }

  // A matching of min(rows, cols) pairs on finite entries, both directions consistent.
  int pairs = 0;
  double sum = 0;
  for (int i = 0; i < rows; ++i) {
    const int j = r.row_to_col[i];
    if (j == -1) continue;
    if (j < -1 || j >= cols) return "row_to_col[" + std::to_string(i) + "] = " + std::to_string(j);
    if (r.col_to_row[j] != i) {
      return "row_to_col[" + std::to_string(i) + "] = " + std::to_string(j) + " but col_to_row[" +
             std::to_string(j) + "] = " + std::to_string(r.col_to_row[j]);
    }
    if (cost(i, j) == kInf) return "forbidden pair " + At(i, j) + " matched";
    ++pairs;
    sum += cost(i, j);
  }
  for (int j = 0; j < cols; ++j) {
    const int i = r.col_to_row[j];
    if (i == -1) continue;
    if (i < -1 || i >= rows || r.row_to_col[i] != j) {
      return "col_to_row[" + std::to_string(j) + "] = " + std::to_string(i) +
             " has no matching row_to_col entry";
    }
  }
  if (pairs != pairs_needed) {
    return std::to_string(pairs) + " pairs matched, " + std::to_string(pairs_needed) + " needed";
  }
  if (!(std::abs(sum - r.cost) <= eps_sum)) {
    return "cost " + FormatValue(r.cost) + " but the matched entries sum to " + FormatValue(sum);
  }

  // Dual feasibility, complementary slackness, and the sign conditions of the side that has
  // unmatched elements (its constraints are <= 1, so its duals are <= 0, and 0 if unmatched).
  for (int i = 0; i < rows; ++i) {
    if (!std::isfinite(r.u[i])) return "u[" + std::to_string(i) + "] = " + FormatValue(r.u[i]);
  }
  for (int j = 0; j < cols; ++j) {
    if (!std::isfinite(r.v[j])) return "v[" + std::to_string(j) + "] = " + FormatValue(r.v[j]);
  }
  for (int j = 0; j < cols; ++j) {
    for (int i = 0; i < rows; ++i) {
      const double c = cost(i, j);
      if (c == kInf) continue;
      const double slack = c - r.u[i] - r.v[j];
      if (slack < -eps) {
        return "dual infeasible at " + At(i, j) + ": u + v exceeds the cost by " +
               FormatValue(-slack);
      }
      if (r.row_to_col[i] == j && slack > eps) {
        return "matched pair " + At(i, j) + " not tight: slack " + FormatValue(slack);
      }
    }
  }
  const bool short_rows = rows < cols;  // columns have unmatched elements
  const std::vector<double>& side = short_rows ? r.v : r.u;
  const std::vector<int>& side_match = short_rows ? r.col_to_row : r.row_to_col;
  const char* name = short_rows ? "v" : "u";
  if (rows != cols) {
    for (std::size_t k = 0; k < side.size(); ++k) {
      if (side[k] > eps) {
        return std::string(name) + "[" + std::to_string(k) + "] = " + FormatValue(side[k]) +
               " > 0 on the side with unmatched elements";
      }
      if (side_match[k] == -1 && std::abs(side[k]) > eps) {
        return std::string(name) + "[" + std::to_string(k) + "] = " + FormatValue(side[k]) +
               " but it is unmatched (must be 0)";
      }
    }
  }
  double dual = 0;
  for (double x : r.u) dual += x;
  for (double x : r.v) dual += x;
  if (!(std::abs(dual - r.cost) <= eps_sum)) {
    return "duality gap: sum(u) + sum(v) = " + FormatValue(dual) + ", cost " + FormatValue(r.cost);
  }
  return "";
}

}  // namespace analysis::optimality
