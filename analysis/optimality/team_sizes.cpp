#include "analysis/optimality/team_sizes.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <sstream>
#include <stdexcept>

#include <IpIpoptApplication.hpp>
#include <IpTNLP.hpp>

namespace analysis::optimality {
namespace {

using Ipopt::Index;
using Ipopt::Number;

constexpr double kPi = std::numbers::pi;
constexpr double kTwoPi = 2 * std::numbers::pi;
/// Ipopt's default "infinite" bound (nlp_lower_bound_inf).
constexpr double kInf = 2e19;

std::string Num(double x) {
  std::ostringstream os;
  os.precision(17);
  os << x;
  return os.str();
}

void RequirePositive(const char* field, double v) {
  if (!std::isfinite(v) || v <= 0) {
    throw std::invalid_argument(std::string("ArrangementParams.") + field +
                                " must be positive and finite, got " + Num(v));
  }
}

void Validate(const ArrangementParams& p) {
  RequirePositive("object_radius_m", p.object_radius_m);
  RequirePositive("robot_radius_m", p.robot_radius_m);
  RequirePositive("max_force_n", p.max_force_n);
  if (!std::isfinite(p.robot_clearance_m) || p.robot_clearance_m < 0) {
    throw std::invalid_argument("ArrangementParams.robot_clearance_m must be >= 0 and finite, got " +
                                Num(p.robot_clearance_m));
  }
  if (p.max_ipopt_iterations < 1) {
    throw std::invalid_argument("ArrangementParams.max_ipopt_iterations must be >= 1, got " +
                                std::to_string(p.max_ipopt_iterations));
  }
}

/// sin of half the minimum angular separation: chord 2 R sin(d / 2) >= 2 r_r + clearance.
/// At 1 or more, two robots cannot both touch the object.
double HalfSeparationSin(const ArrangementParams& p) {
  return (p.robot_radius_m + 0.5 * p.robot_clearance_m) / (p.object_radius_m + p.robot_radius_m);
}

/// Minimum angular separation s of two robot centres on the contact circle.
double MinSeparation(const ArrangementParams& p) {
  return 2 * std::asin(std::min(HalfSeparationSin(p), 1.0));
}

std::string_view StatusName(int s) {
  switch (s) {
    case Ipopt::Solve_Succeeded: return "Solve_Succeeded";
    case Ipopt::Solved_To_Acceptable_Level: return "Solved_To_Acceptable_Level";
    case Ipopt::Infeasible_Problem_Detected: return "Infeasible_Problem_Detected";
    case Ipopt::Search_Direction_Becomes_Too_Small: return "Search_Direction_Becomes_Too_Small";
    case Ipopt::Diverging_Iterates: return "Diverging_Iterates";
    case Ipopt::User_Requested_Stop: return "User_Requested_Stop";
    case Ipopt::Feasible_Point_Found: return "Feasible_Point_Found";
    case Ipopt::Maximum_Iterations_Exceeded: return "Maximum_Iterations_Exceeded";
    case Ipopt::Restoration_Failed: return "Restoration_Failed";
    case Ipopt::Error_In_Step_Computation: return "Error_In_Step_Computation";
    case Ipopt::Maximum_CpuTime_Exceeded: return "Maximum_CpuTime_Exceeded";
    case Ipopt::Not_Enough_Degrees_Of_Freedom: return "Not_Enough_Degrees_Of_Freedom";
    case Ipopt::Invalid_Problem_Definition: return "Invalid_Problem_Definition";
    case Ipopt::Invalid_Option: return "Invalid_Option";
    case Ipopt::Invalid_Number_Detected: return "Invalid_Number_Detected";
    case Ipopt::Unrecoverable_Exception: return "Unrecoverable_Exception";
    case Ipopt::NonIpopt_Exception_Thrown: return "NonIpopt_Exception_Thrown";
    case Ipopt::Insufficient_Memory: return "Insufficient_Memory";
    case Ipopt::Internal_Error: return "Internal_Error";
    default: return "unknown status";
  }
}

// The arrangement NLP for k robots, x = [t_0..t_{k-1}, phi_0..phi_{k-1}] (phi = f / F):
//   min  sum_j phi_j cos t_j                          (= -G / F)
//   s.t. t_{j+1} - t_j >= s              j = 0..k-2   (rows 0..k-2)
//        t_{k-1} - t_0 <= 2 pi - s       if k >= 2    (row k-1)
//        sum_j phi_j sin t_j = 0         if balanced  (last row)
//        0 <= t_j <= 2 pi,  0 <= phi_j <= 1.
// The Hessian of the Lagrangian has entries only at (t_j, t_j) and (phi_j, t_j): the linear
// rows contribute nothing.
class ArrangementNlp : public Ipopt::TNLP {
 public:
  ArrangementNlp(int k, double s, bool balance, std::vector<double> start)
      : k_(k), s_(s), balance_(balance), start_(std::move(start)) {}

  const std::vector<double>& solution() const { return x_; }
  bool finalized() const { return finalized_; }

  bool get_nlp_info(Index& n, Index& m, Index& nnz_jac_g, Index& nnz_h_lag,
                    IndexStyleEnum& index_style) override {
    n = 2 * k_;
    m = NumGapRows() + (balance_ ? 1 : 0);
    nnz_jac_g = 2 * NumGapRows() + (balance_ ? 2 * k_ : 0);
    nnz_h_lag = 2 * k_;
    index_style = C_STYLE;
    return true;
  }

  bool get_bounds_info(Index n, Number* x_l, Number* x_u, Index m, Number* g_l,
                       Number* g_u) override {
    for (int j = 0; j < k_; ++j) {
      x_l[j] = 0;
      x_u[j] = kTwoPi;
      x_l[k_ + j] = 0;
      x_u[k_ + j] = 1;
    }
    for (int r = 0; r + 1 < k_; ++r) {
      g_l[r] = s_;
      g_u[r] = kInf;
    }
    if (k_ >= 2) {
      g_l[k_ - 1] = -kInf;
      g_u[k_ - 1] = kTwoPi - s_;
    }
    if (balance_) g_l[m - 1] = g_u[m - 1] = 0;
    (void)n;
    return true;
  }

  bool get_constraints_linearity(Index m, LinearityType* types) override {
    for (int r = 0; r < m; ++r) types[r] = (balance_ && r == m - 1) ? NON_LINEAR : LINEAR;
    return true;
  }

  bool get_starting_point(Index n, bool init_x, Number* x, bool init_z, Number*, Number*, Index,
                          bool init_lambda, Number*) override {
    if (!init_x || init_z || init_lambda) return false;
    for (int i = 0; i < n; ++i) x[i] = start_[i];
    return true;
  }

  bool eval_f(Index, const Number* x, bool, Number& f) override {
    f = 0;
    for (int j = 0; j < k_; ++j) f += x[k_ + j] * std::cos(x[j]);
    return true;
  }

  bool eval_grad_f(Index, const Number* x, bool, Number* g) override {
    for (int j = 0; j < k_; ++j) {
      g[j] = -x[k_ + j] * std::sin(x[j]);
      g[k_ + j] = std::cos(x[j]);
    }
    return true;
  }

  bool eval_g(Index, const Number* x, bool, Index m, Number* g) override {
    for (int r = 0; r + 1 < k_; ++r) g[r] = x[r + 1] - x[r];
    if (k_ >= 2) g[k_ - 1] = x[k_ - 1] - x[0];
    if (balance_) {
      double lat = 0;
      for (int j = 0; j < k_; ++j) lat += x[k_ + j] * std::sin(x[j]);
      g[m - 1] = lat;
    }
    return true;
  }

  bool eval_jac_g(Index, const Number* x, bool, Index m, Index, Index* row, Index* col,
                  Number* v) override {
    int e = 0;
    for (int r = 0; r + 1 < k_; ++r) {
      if (v == nullptr) {
        row[e] = r, col[e] = r;
        row[e + 1] = r, col[e + 1] = r + 1;
      } else {
        v[e] = -1;
        v[e + 1] = 1;
      }
      e += 2;
    }
    if (k_ >= 2) {
      if (v == nullptr) {
        row[e] = k_ - 1, col[e] = 0;
        row[e + 1] = k_ - 1, col[e + 1] = k_ - 1;
      } else {
        v[e] = -1;
        v[e + 1] = 1;
      }
      e += 2;
    }
    if (balance_) {
      for (int j = 0; j < k_; ++j) {
        if (v == nullptr) {
          row[e] = m - 1, col[e] = j;
          row[e + 1] = m - 1, col[e + 1] = k_ + j;
        } else {
          v[e] = x[k_ + j] * std::cos(x[j]);
          v[e + 1] = std::sin(x[j]);
        }
        e += 2;
      }
    }
    return true;
  }

  bool eval_h(Index, const Number* x, bool, Number sigma, Index m, const Number* lambda, bool,
              Index, Index* row, Index* col, Number* v) override {
    for (int j = 0; j < k_; ++j) {
      if (v == nullptr) {
        row[2 * j] = j, col[2 * j] = j;                 // (t_j, t_j)
        row[2 * j + 1] = k_ + j, col[2 * j + 1] = j;    // (phi_j, t_j), lower triangle
        continue;
      }
      const double c = std::cos(x[j]), sn = std::sin(x[j]), phi = x[k_ + j];
      const double mu = balance_ ? lambda[m - 1] : 0.0;
      // Objective phi cos t: d2/dt2 = -phi cos t, d2/dt dphi = -sin t.
      // Balance phi sin t:   d2/dt2 = -phi sin t, d2/dt dphi =  cos t.
      v[2 * j] = sigma * (-phi * c) + mu * (-phi * sn);
      v[2 * j + 1] = sigma * (-sn) + mu * c;
    }
    return true;
  }

  void finalize_solution(Ipopt::SolverReturn, Index n, const Number* x, const Number*,
                         const Number*, Index, const Number*, const Number*, Number,
                         const Ipopt::IpoptData*, Ipopt::IpoptCalculatedQuantities*) override {
    x_.assign(x, x + n);
    finalized_ = true;
  }

 private:
  int NumGapRows() const { return k_ >= 2 ? k_ : 0; }

  int k_;
  double s_;
  bool balance_;
  std::vector<double> start_;
  std::vector<double> x_;
  bool finalized_ = false;
};

/// Deterministic starts: arcs centred behind the object (t = pi) or half a gap off centre, with
/// gaps just above s, 1.6 s and the even spread 2 pi / k, alternately at full and half force
/// (six starts, two for k = 1). Each Ipopt solve costs ~10 ms here, nearly all of it fixed
/// overhead, so the starts are few; the tests check the result against the closed form on
/// five geometries for every k that fits (up to 8) and against random arrangements.
std::vector<std::vector<double>> Starts(int k, double s) {
  std::vector<std::vector<double>> starts;
  const double even = kTwoPi / k;
  std::vector<double> gaps;
  if (k == 1) {
    gaps = {0.0};
  } else {
    for (double g : {1.02 * s, 1.6 * s}) {
      if (g < even) gaps.push_back(g);
    }
    gaps.push_back(std::max(s, 0.999 * even));
  }
  bool full = true;
  for (double gap : gaps) {
    for (double shift : {0.0, 0.5 * s}) {
      const double span = gap * (k - 1);
      const double first = kPi + shift - span / 2;
      if (first < 0 || first + span > kTwoPi) continue;
      std::vector<double> x(2 * k);
      for (int j = 0; j < k; ++j) {
        x[j] = first + gap * j;
        x[k + j] = full ? 1.0 : 0.5;
      }
      full = !full;
      starts.push_back(std::move(x));
    }
  }
  return starts;
}

double WrapAngle(double t) {
  double w = std::remainder(t, kTwoPi);  // [-pi, pi]
  if (w <= -kPi) w += kTwoPi;
  return w;
}

/// Turns a solution x into an arrangement: forces clamped to [0, F] (the interior-point
/// iterates sit up to ~1e-8 outside), sums recomputed from the clamped values; false if the
/// chord check fails.
bool Accept(const ArrangementParams& p, int k, const std::vector<double>& x,
            ContactArrangement& out) {
  const double R = p.object_radius_m + p.robot_radius_m;
  // Chord check |p_i - p_j| >= 2 r_r, up to a tolerance looser than Ipopt's (1e-8 on the
  // constraint) but far below a millimetre.
  const double tol = 1e-7 * R;
  for (int i = 0; i < k; ++i) {
    for (int j = i + 1; j < k; ++j) {
      const double dx = R * (std::cos(x[i]) - std::cos(x[j]));
      const double dy = R * (std::sin(x[i]) - std::sin(x[j]));
      if (std::hypot(dx, dy) < 2 * p.robot_radius_m + p.robot_clearance_m - tol) return false;
    }
  }
  std::vector<std::pair<double, double>> robots(k);
  for (int j = 0; j < k; ++j) {
    robots[j] = {WrapAngle(x[j]), std::clamp(x[k + j], 0.0, 1.0) * p.max_force_n};
  }
  std::sort(robots.begin(), robots.end());
  out.contact_angle_rad.clear();
  out.force_n.clear();
  out.goal_force_n = out.lateral_force_n = 0;
  for (const auto& [t, f] : robots) {
    out.contact_angle_rad.push_back(t);
    out.force_n.push_back(f);
    out.goal_force_n += -f * std::cos(t);
    out.lateral_force_n += -f * std::sin(t);
  }
  return true;
}

}  // namespace

int MaxRobotsAround(const ArrangementParams& p) {
  Validate(p);
  const double ratio = HalfSeparationSin(p);
  if (ratio >= 1) return 1;
  const double half = std::asin(ratio);
  return static_cast<int>(std::floor(kPi / half * (1 + 1e-9)));
}

ContactArrangement BestArrangement(const ArrangementParams& p, int k) {
  Validate(p);
  if (k < 1) throw std::invalid_argument("BestArrangement: k must be >= 1, got " + std::to_string(k));
  ContactArrangement best;
  best.k = k;
  best.k_max = MaxRobotsAround(p);
  if (k > best.k_max) {
    best.ipopt_message = "not run: k = " + std::to_string(k) + " robots do not fit around the " +
                         "object (k_max = " + std::to_string(best.k_max) + ")";
    return best;
  }
  const double s = MinSeparation(p);
  // k = k_max exactly at the even spread leaves no slack: the gaps are forced to 2 pi / k,
  // Ipopt may see too few degrees of freedom in the angles; the multi-start still covers it.
  const Ipopt::SmartPtr<Ipopt::IpoptApplication> app = IpoptApplicationFactory();
  app->RethrowNonIpoptException(false);
  app->Options()->SetIntegerValue("print_level", 0);
  app->Options()->SetStringValue("sb", "yes");
  app->Options()->SetNumericValue("tol", 1e-10);
  app->Options()->SetIntegerValue("max_iter", p.max_ipopt_iterations);
  std::istringstream no_options_file;  // never read a stray ipopt.opt from the working dir
  const Ipopt::ApplicationReturnStatus init = app->Initialize(no_options_file);
  if (init != Ipopt::Solve_Succeeded) {
    best.ipopt_status = init;
    best.ipopt_message = std::string("Ipopt failed to initialize: ") +
                         std::string(StatusName(init));
    return best;
  }
  int last_status = -1000;
  int best_status = -1000;
  for (const std::vector<double>& start : Starts(k, s)) {
    ++best.starts;
    Ipopt::SmartPtr<ArrangementNlp> nlp = new ArrangementNlp(k, s, p.balance_lateral, start);
    const Ipopt::ApplicationReturnStatus st = app->OptimizeTNLP(nlp);
    last_status = st;
    if ((st != Ipopt::Solve_Succeeded && st != Ipopt::Solved_To_Acceptable_Level) ||
        !nlp->finalized()) {
      continue;
    }
    ContactArrangement candidate;
    if (!Accept(p, k, nlp->solution(), candidate)) continue;
    if (p.balance_lateral && std::abs(candidate.lateral_force_n) > 1e-6 * p.max_force_n) continue;
    ++best.starts_accepted;
    if (!best.feasible || candidate.goal_force_n > best.goal_force_n) {
      best.feasible = true;
      best.contact_angle_rad = std::move(candidate.contact_angle_rad);
      best.force_n = std::move(candidate.force_n);
      best.goal_force_n = candidate.goal_force_n;
      best.lateral_force_n = candidate.lateral_force_n;
      best_status = st;
    }
  }
  best.ipopt_status = best.feasible ? best_status : last_status;
  best.ipopt_message = std::string(StatusName(best.ipopt_status)) + "; " +
                       std::to_string(best.starts_accepted) + " of " +
                       std::to_string(best.starts) + " starts accepted";
  return best;
}

namespace {

void ValidateSearch(double friction_force_n, int max_team) {
  if (!std::isfinite(friction_force_n) || friction_force_n < 0) {
    throw std::invalid_argument("DeriveTeamSize: friction_force_n must be >= 0 and finite, got " +
                                Num(friction_force_n));
  }
  if (max_team < 1) {
    throw std::invalid_argument("DeriveTeamSize: max_team must be >= 1, got " +
                                std::to_string(max_team));
  }
}

/// Best arrangements for k = 1.. (index k - 1), solved on demand and shared between the
/// weight classes of one model (they differ only in friction).
class ArrangementCache {
 public:
  explicit ArrangementCache(const ArrangementParams& p) : p_(p) {}
  const ContactArrangement& Get(int k) {
    while (static_cast<int>(cache_.size()) < k) {
      cache_.push_back(BestArrangement(p_, static_cast<int>(cache_.size()) + 1));
    }
    return cache_[k - 1];
  }

 private:
  ArrangementParams p_;
  std::vector<ContactArrangement> cache_;
};

TeamSize Search(const ArrangementParams& p, ArrangementCache& cache, double friction_force_n,
                int max_team) {
  TeamSize out;
  out.friction_n = friction_force_n;
  out.k_max = MaxRobotsAround(p);
  out.k_searched = std::min(out.k_max, max_team);
  // Index, not pointer: the cache grows (and moves its entries) as k grows.
  int strongest = 0;
  for (int k = 1; k <= out.k_searched; ++k) {
    const ContactArrangement& a = cache.Get(k);
    if (a.feasible && a.goal_force_n > friction_force_n) {
      out.robots_needed = k;
      out.arrangement = a;
      return out;
    }
    const ContactArrangement* s = strongest > 0 ? &cache.Get(strongest) : nullptr;
    if (s == nullptr || (a.feasible && (!s->feasible || a.goal_force_n > s->goal_force_n))) {
      strongest = k;
    }
  }
  if (strongest > 0) out.arrangement = cache.Get(strongest);
  return out;
}

}  // namespace

TeamSize DeriveTeamSize(const ArrangementParams& p, double friction_force_n, int max_team) {
  Validate(p);
  ValidateSearch(friction_force_n, max_team);
  ArrangementCache cache(p);
  return Search(p, cache, friction_force_n, max_team);
}

std::array<TeamSize, model::kNumWeightClasses> DeriveTeamSizesDetailed(const model::Model& m) {
  ArrangementParams p;
  p.object_radius_m = m.object_radius_m;
  p.robot_radius_m = m.robot_radius_m;
  p.max_force_n = m.spec.robots.max_push_force_n;
  Validate(p);
  ArrangementCache cache(p);
  std::array<TeamSize, model::kNumWeightClasses> out;
  for (int c = 0; c < model::kNumWeightClasses; ++c) {
    ValidateSearch(m.class_friction_force_n[c], 32);
    out[c] = Search(p, cache, m.class_friction_force_n[c], 32);
  }
  return out;
}

std::array<int, model::kNumWeightClasses> DeriveTeamSizes(const model::Model& m) {
  std::array<int, model::kNumWeightClasses> out{};
  const auto detailed = DeriveTeamSizesDetailed(m);
  for (int c = 0; c < model::kNumWeightClasses; ++c) out[c] = detailed[c].robots_needed;
  return out;
}

namespace detail {

int NumConstraints(const ArrangementParams& p, int k) {
  Validate(p);
  if (k < 1) throw std::invalid_argument("NumConstraints: k must be >= 1, got " + std::to_string(k));
  return (k >= 2 ? k : 0) + (p.balance_lateral ? 1 : 0);
}

double MaxDerivativeError(const ArrangementParams& p, int k, const std::vector<double>& x,
                          double sigma, const std::vector<double>& lambda) {
  const int m = NumConstraints(p, k);
  const int n = 2 * k;
  if (static_cast<int>(x.size()) != n || static_cast<int>(lambda.size()) != m) {
    throw std::invalid_argument("MaxDerivativeError: x must have " + std::to_string(n) +
                                " entries and lambda " + std::to_string(m) + ", got " +
                                std::to_string(x.size()) + " and " +
                                std::to_string(lambda.size()));
  }
  ArrangementNlp nlp(k, MinSeparation(p), p.balance_lateral, x);
  Index nn, mm, nnz_j, nnz_h;
  Ipopt::TNLP::IndexStyleEnum style;
  nlp.get_nlp_info(nn, mm, nnz_j, nnz_h, style);
  std::vector<Index> jr(nnz_j), jc(nnz_j), hr(nnz_h), hc(nnz_h);
  std::vector<Number> jv(nnz_j), hv(nnz_h);
  nlp.eval_jac_g(n, x.data(), true, m, nnz_j, jr.data(), jc.data(), nullptr);
  nlp.eval_jac_g(n, x.data(), true, m, nnz_j, nullptr, nullptr, jv.data());
  nlp.eval_h(n, x.data(), true, sigma, m, lambda.data(), true, nnz_h, hr.data(), hc.data(),
             nullptr);
  nlp.eval_h(n, x.data(), true, sigma, m, lambda.data(), true, nnz_h, nullptr, nullptr,
             hv.data());
  // Dense analytic Jacobian and (symmetric) Hessian.
  std::vector<double> jac(static_cast<std::size_t>(m) * n, 0.0), hess(n * n, 0.0);
  for (int e = 0; e < nnz_j; ++e) jac[jr[e] * n + jc[e]] += jv[e];
  for (int e = 0; e < nnz_h; ++e) {
    hess[hr[e] * n + hc[e]] += hv[e];
    if (hr[e] != hc[e]) hess[hc[e] * n + hr[e]] += hv[e];
  }
  std::vector<double> grad(n);
  nlp.eval_grad_f(n, x.data(), true, grad.data());
  // Gradient of the Lagrangian sigma f + lambda . g at a point, analytically.
  auto lagrangian_grad = [&](const std::vector<double>& at) {
    std::vector<double> gf(n), jvals(nnz_j), out(n);
    nlp.eval_grad_f(n, at.data(), true, gf.data());
    nlp.eval_jac_g(n, at.data(), true, m, nnz_j, nullptr, nullptr, jvals.data());
    for (int i = 0; i < n; ++i) out[i] = sigma * gf[i];
    for (int e = 0; e < nnz_j; ++e) out[jc[e]] += lambda[jr[e]] * jvals[e];
    return out;
  };
  const double h = 1e-6;
  double err = 0;
  for (int i = 0; i < n; ++i) {
    std::vector<double> xp = x, xm = x;
    xp[i] += h;
    xm[i] -= h;
    double fp, fm;
    nlp.eval_f(n, xp.data(), true, fp);
    nlp.eval_f(n, xm.data(), true, fm);
    err = std::max(err, std::abs((fp - fm) / (2 * h) - grad[i]));
    std::vector<double> gp(m), gm(m);
    nlp.eval_g(n, xp.data(), true, m, gp.data());
    nlp.eval_g(n, xm.data(), true, m, gm.data());
    for (int r = 0; r < m; ++r) {
      err = std::max(err, std::abs((gp[r] - gm[r]) / (2 * h) - jac[r * n + i]));
    }
    const std::vector<double> lp = lagrangian_grad(xp), lm = lagrangian_grad(xm);
    for (int r = 0; r < n; ++r) {
      err = std::max(err, std::abs((lp[r] - lm[r]) / (2 * h) - hess[r * n + i]));
    }
  }
  return err;
}

}  // namespace detail

}  // namespace analysis::optimality
