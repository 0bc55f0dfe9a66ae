#include "analysis/optimality/plan.h"

// Branch and bound for the time-extended plan (see plan.h for the model).
//
// Search. A node is a partial schedule: every robot has a free time f_i and a location (its
// start, or the goal of the last object it pushed). A child schedules one more object l with a
// coalition C of exactly k_l robots at the earliest start s = max_{i in C} (f_i + travel) and
// finish s + push_l. Every earliest-start schedule is reached in a canonical order, which
// prunes the rest (all provably safe):
//  - Start order. Children are taken in non-decreasing start time: a child that starts before
//    the last scheduled object cannot share a robot with it (that robot is free only after
//    the last object's finish >= its start), so the two are independent and the swapped order,
//    which the search also enumerates, gives the same schedule. At equal starts, independent
//    objects are taken in increasing object index only.
//  - Twin robots. Robots with equal free time and location (the members of one coalition after
//    it delivered) are interchangeable for the rest of the search: within such a group only
//    the lowest-indexed ones join a coalition first.
// Lower bound of a node (the largest of):
//  - the makespan so far;
//  - per remaining object l: the k_l-th smallest of the robots' earliest arrivals at l plus
//    push_l. Arrivals use travel times closed under detours through other objects (shortest
//    paths over travel + push), so the bound stays valid for travel matrices that violate the
//    triangle inequality;
//  - workload: every remaining object occupies k_l robots for push_l plus their incoming
//    travels (the k_l cheapest of: each robot's travel from its location, once per robot, and
//    the travel from each other remaining object's goal, at most k_o times), and every robot has
//    (makespan - f_i) of time left: makespan >= (sum_i f_i + work) / N;
//  - pairs of remaining objects with k_a + k_b > N share a robot, so one follows the other.
// (A root-only min-cost-flow workload bound, each robot starting one chain, raised a stopped
// N = 8, M = 14 bound by 4.6 %; left out for the file's size.)
// Incumbent: the better of two greedy list schedules (earliest finish first, earliest start
// first, each with the k earliest-arriving robots), improved by a local search over the
// robots' orders (LocalSearch), then every improvement of the search.
// Children are searched in order of their bound.
//
// Tie-break: among plans whose makespans agree within 1e-9 (relative, at least 1e-9 s), the
// smaller sum of finish times is preferred (its own bound, the scheduled finishes plus the
// per-object earliest finishes, prunes as well); remaining ties go to the first plan found
// in the deterministic search order (children sorted by bound, then object, then coalition).

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <numeric>
#include <stdexcept>
#include <string>

namespace analysis::optimality {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

std::string Num(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

void CheckTime(double v, const char* field, int a, int b) {
  if (!(v >= 0) || !std::isfinite(v)) {
    throw std::invalid_argument("PlanProblem: " + std::string(field) + "(" + std::to_string(a) +
                                (b >= 0 ? ", " + std::to_string(b) : "") + ") = " + Num(v) +
                                ", must be finite and >= 0");
  }
}

[[noreturn]] void Fail(const std::string& what) { throw std::invalid_argument(what); }
std::string Str(long long v) { return std::to_string(v); }

int ValidatedRobotCount(const PlanProblem& p) {  // checks sizes and values
  const int M = static_cast<int>(p.push_s.size());
  const int N = static_cast<int>(p.start_travel_s.rows());
  const std::string m = Str(M) + " (M = push_s.size())";
  if (p.start_travel_s.cols() != M) {
    Fail("PlanProblem: start_travel_s is " + Str(N) + " x " + Str(p.start_travel_s.cols()) +
         ", expected N x " + m);
  }
  if (p.between_travel_s.rows() != M || p.between_travel_s.cols() != M) {
    Fail("PlanProblem: between_travel_s is " + Str(p.between_travel_s.rows()) + " x " +
         Str(p.between_travel_s.cols()) + ", expected " + Str(M) + " x " + m);
  }
  if (static_cast<int>(p.robots_needed.size()) != M) {
    Fail("PlanProblem: robots_needed has " + Str(p.robots_needed.size()) + " entries, expected " +
         m);
  }
  if (N > kMaxPlanRobots) {
    Fail("PlanProblem: " + Str(N) + " robots, at most " + Str(kMaxPlanRobots) + " are supported");
  }
  for (int i = 0; i < N; ++i)
    for (int l = 0; l < M; ++l) CheckTime(p.start_travel_s(i, l), "start_travel_s", i, l);
  for (int a = 0; a < M; ++a)
    for (int b = 0; b < M; ++b) CheckTime(p.between_travel_s(a, b), "between_travel_s", a, b);
  for (int l = 0; l < M; ++l) CheckTime(p.push_s[l], "push_s", l, -1);
  return N;
}

bool Planned(const PlanProblem& p, int l, int N) {
  return p.robots_needed[l] >= 1 && p.robots_needed[l] <= N;
}

struct Task {
  int l;            // compact index
  std::uint32_t c;  // coalition bitmask
  double s, f;
};

// Earliest starts of per-robot orders over P objects (times row-major: S is N x P, B is P x P):
// an object starts once it is next in every member's order (objects nobody lists are
// skipped). `tasks` gets them in an order that respects every robot's order; false if the
// orders deadlock.
bool EarliestStarts(int N, int P, const std::vector<double>& S, const std::vector<double>& B,
                    const std::vector<double>& push, const std::vector<std::vector<int>>& seq,
                    std::vector<Task>& tasks, double& mk, double& sum) {
  std::vector<std::uint32_t> members(P, 0);
  for (int i = 0; i < N; ++i)
    for (int l : seq[i]) members[l] |= 1u << i;
  std::vector<std::size_t> pos(N, 0);
  std::vector<double> f(N, 0);
  std::vector<int> loc(N, -1);
  int left = 0;
  for (int l = 0; l < P; ++l) left += members[l] != 0;
  tasks.clear();
  mk = sum = 0;
  while (left > 0) {
    bool progress = false;
    for (int l = 0; l < P; ++l) {
      bool ready = members[l] != 0;
      double st = 0;
      for (int i = 0; i < N && ready; ++i) {
        if (!(members[l] >> i & 1u)) continue;
        ready = pos[i] < seq[i].size() && seq[i][pos[i]] == l;
        if (ready) st = std::max(st, f[i] + (loc[i] < 0 ? S[i * P + l] : B[loc[i] * P + l]));
      }
      if (!ready) continue;
      const Task t{l, members[l], st, st + push[l]};
      for (int i = 0; i < N; ++i)
        if (members[l] >> i & 1u) f[i] = t.f, loc[i] = l, ++pos[i];
      members[l] = 0;
      tasks.push_back(t);
      mk = std::max(mk, t.f);
      sum += t.f;
      --left;
      progress = true;
    }
    if (!progress) return false;
  }
  return true;
}

class Solver {
 public:
  Solver(const PlanProblem& p, int N, const PlanOptions& o) : N_(N), opt_(o) {
    const int M = static_cast<int>(p.push_s.size());
    for (int l = 0; l < M; ++l)
      if (Planned(p, l, N)) obj_.push_back(l);
    P_ = static_cast<int>(obj_.size());
    k_.resize(P_);
    push_.resize(P_);
    S_.assign(static_cast<std::size_t>(N_) * P_, 0);
    B_.assign(static_cast<std::size_t>(P_) * P_, 0);
    for (int a = 0; a < P_; ++a) {
      k_[a] = p.robots_needed[obj_[a]];
      push_[a] = p.push_s[obj_[a]];
      for (int i = 0; i < N_; ++i) S_[i * P_ + a] = p.start_travel_s(i, obj_[a]);
      for (int b = 0; b < P_; ++b) B_[a * P_ + b] = p.between_travel_s(obj_[a], obj_[b]);
    }
    Close();
    f_.assign(N_, 0);
    loc_.assign(N_, -1);
    done_.assign(P_, 0);
    arr_.resize(N_);
    lf_.resize(P_);
  }

  Plan Run() {
    const auto t0 = std::chrono::steady_clock::now();
    start_ = t0;
    Plan plan;
    plan.robot_sequence.assign(N_, {});
    if (P_ > 0) {
      Greedy(true);
      Greedy(false);
      LocalSearch();
      double sum_lb;
      root_bound_ = Bound(&sum_lb);
      Explore(root_bound_);
    }
    const double secs =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    SolveInfo& info = plan.info;
    info.solver = "branch-and-bound";
    info.seconds = secs;
    info.nodes = nodes_;
    info.objective = P_ > 0 ? best_mk_ : 0.0;
    if (!stopped_ || P_ == 0) {
      info.status = SolveStatus::kOptimal;
      info.bound = info.objective;
      info.gap = 0;
    } else {
      const double bound = std::min(std::max(root_bound_, std::min(best_mk_, frontier_)), best_mk_);
      info.bound = bound;
      info.gap = (info.objective - bound) / std::max(std::abs(info.objective), 1e-9);
      info.status = info.gap <= 1e-9 ? SolveStatus::kOptimal : SolveStatus::kFeasible;
      if (info.status == SolveStatus::kOptimal) info.gap = 0;
    }
    std::vector<Task> tasks = best_;
    std::stable_sort(tasks.begin(), tasks.end(),
                     [](const Task& a, const Task& b) { return a.s < b.s; });
    for (const Task& t : tasks) {
      PlannedTask& pt = plan.tasks.emplace_back();
      pt.object = obj_[t.l];
      pt.start_s = t.s;
      pt.finish_s = t.f;
      for (int i = 0; i < N_; ++i)
        if (t.c >> i & 1u) pt.robots.push_back(i), plan.robot_sequence[i].push_back(pt.object);
    }
    plan.makespan_s = info.objective;
    plan.num_planned = P_;
    return plan;
  }

 private:
  double Travel(int i, int l) const { return loc_[i] < 0 ? S_[i * P_ + l] : B_[loc_[i] * P_ + l]; }
  double Closed(int i, int l) const {
    return loc_[i] < 0 ? DS_[i * P_ + l] : DB_[loc_[i] * P_ + l];
  }

  // Travel times closed under detours: from goal a (or start of robot i) to the pushing
  // position of l, possibly pushing other objects on the way.
  void Close() {
    std::vector<double> Z(static_cast<std::size_t>(P_) * P_);
    for (int a = 0; a < P_; ++a)
      for (int b = 0; b < P_; ++b) Z[a * P_ + b] = B_[a * P_ + b] + push_[b];
    for (int c = 0; c < P_; ++c)
      for (int a = 0; a < P_; ++a)
        for (int b = 0; b < P_; ++b)
          Z[a * P_ + b] = std::min(Z[a * P_ + b], Z[a * P_ + c] + Z[c * P_ + b]);
    DB_ = B_;
    for (int a = 0; a < P_; ++a)
      for (int l = 0; l < P_; ++l)
        for (int c = 0; c < P_; ++c)
          DB_[a * P_ + l] = std::min(DB_[a * P_ + l], Z[a * P_ + c] + B_[c * P_ + l]);
    DS_ = S_;
    for (int i = 0; i < N_; ++i)
      for (int l = 0; l < P_; ++l)
        for (int c = 0; c < P_; ++c)
          DS_[i * P_ + l] = std::min(DS_[i * P_ + l], S_[i * P_ + c] + push_[c] + DB_[c * P_ + l]);
  }

  // Lower bound on the makespan of every completion of the current node; *sum_lb bounds the
  // sum of finish times.
  double Bound(double* sum_lb) {
    double mk = cur_mk_, sum = cur_sum_, work = 0;
    double free_sum = 0;
    for (int i = 0; i < N_; ++i) free_sum += f_[i];
    for (int l = 0; l < P_; ++l) {
      if (done_[l]) continue;
      // The k_l members' incoming travels: each from its own robot's location (once per
      // robot) or from the goal of a remaining object o (at most k_o members follow o).
      in_.clear();
      for (int i = 0; i < N_; ++i) {
        arr_[i] = f_[i] + Closed(i, l);
        in_.push_back(Travel(i, l));
      }
      for (int o = 0; o < P_; ++o)
        if (!done_[o] && o != l)
          for (int r = 0; r < std::min(k_[o], k_[l]); ++r) in_.push_back(B_[o * P_ + l]);
      std::nth_element(arr_.begin(), arr_.begin() + (k_[l] - 1), arr_.end());
      lf_[l] = arr_[k_[l] - 1] + push_[l];
      mk = std::max(mk, lf_[l]);
      sum += lf_[l];
      std::partial_sort(in_.begin(), in_.begin() + k_[l], in_.end());
      work += k_[l] * push_[l];
      for (int r = 0; r < k_[l]; ++r) work += in_[r];
    }
    mk = std::max(mk, (free_sum + work) / N_);
    for (int a = 0; a < P_; ++a) {
      if (done_[a]) continue;
      for (int b = a + 1; b < P_; ++b) {
        if (done_[b] || k_[a] + k_[b] <= N_) continue;
        mk = std::max(
            mk, std::min(lf_[a] + DB_[a * P_ + b] + push_[b], lf_[b] + DB_[b * P_ + a] + push_[a]));
      }
    }
    *sum_lb = sum;
    return mk;
  }

  double Tol(double v) const { return 1e-9 * std::max(1.0, std::abs(v)); }
  bool Better(double mk, double sum) const {
    if (!have_best_) return true;
    if (mk < best_mk_ - Tol(best_mk_)) return true;
    return mk <= best_mk_ + Tol(best_mk_) && sum < best_sum_ - Tol(best_sum_);
  }
  // A node with these bounds cannot improve on the incumbent.
  bool Prunable(double lb, double sum_lb) const {
    if (!have_best_) return false;
    if (lb > best_mk_ + Tol(best_mk_)) return true;
    return lb >= best_mk_ - Tol(best_mk_) && sum_lb >= best_sum_ - Tol(best_sum_);
  }

  struct Saved {
    std::vector<double> f;
    std::vector<int> loc;
    double mk = 0, sum = 0;
  };
  void Apply(const Task& t, Saved& sv) {
    sv.f = f_, sv.loc = loc_, sv.mk = cur_mk_, sv.sum = cur_sum_;
    for (int i = 0; i < N_; ++i)
      if (t.c >> i & 1u) f_[i] = t.f, loc_[i] = t.l;
    done_[t.l] = 1;
    cur_mk_ = std::max(cur_mk_, t.f);
    cur_sum_ += t.f;
    path_.push_back(t);
  }
  void Undo(const Task& t, const Saved& sv) {
    f_ = sv.f, loc_ = sv.loc, cur_mk_ = sv.mk, cur_sum_ = sv.sum;
    done_[t.l] = 0;
    path_.pop_back();
  }

  void Offer() {
    if (Better(cur_mk_, cur_sum_)) {
      have_best_ = true;
      best_mk_ = cur_mk_;
      best_sum_ = cur_sum_;
      best_ = path_;
    }
  }

  // List scheduling: the object with the earliest finish (or start), its k earliest robots.
  void Greedy(bool by_finish) {
    Saved sv, root;
    root.f = f_, root.loc = loc_;
    std::vector<int> order(N_);
    for (int step = 0; step < P_; ++step) {
      Task best{-1, 0, kInf, kInf};
      for (int l = 0; l < P_; ++l) {
        if (done_[l]) continue;
        std::iota(order.begin(), order.end(), 0);
        std::stable_sort(order.begin(), order.end(),
                         [&](int a, int b) { return f_[a] + Travel(a, l) < f_[b] + Travel(b, l); });
        std::uint32_t c = 0;
        double s = 0;
        for (int j = 0; j < k_[l]; ++j) {
          c |= 1u << order[j];
          s = std::max(s, f_[order[j]] + Travel(order[j], l));
        }
        const Task t{l, c, s, s + push_[l]};
        if ((by_finish ? t.f < best.f : t.s < best.s) || best.l < 0) best = t;
      }
      Apply(best, sv);
    }
    Offer();
    for (int j = P_ - 1; j >= 0; --j) Undo(path_[j], root);  // back to the root
  }

  // Improves the incumbent before the search: moves one object within a robot's order, or
  // hands one member's place in a coalition to another robot (at every position of its
  // order), first improvement, until no move improves or a tenth of the time limit is used.
  void LocalSearch() {
    std::vector<std::vector<int>> seq(N_);
    for (const Task& t : best_)
      for (int i = 0; i < N_; ++i)
        if (t.c >> i & 1u) seq[i].push_back(t.l);
    std::vector<Task> tasks;
    double mk, sum;
    const auto budget_over = [&] {
      return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count() >=
             0.1 * opt_.time_limit_s;
    };
    const auto try_seq = [&](const std::vector<std::vector<int>>& cand) {
      if (!EarliestStarts(N_, P_, S_, B_, push_, cand, tasks, mk, sum) || !Better(mk, sum)) {
        return false;
      }
      best_mk_ = mk;
      best_sum_ = sum;
      best_ = tasks;
      seq = cand;
      return true;
    };
    for (bool improved = true; improved && !budget_over();) {
      improved = false;
      for (int i = 0; i < N_ && !improved; ++i) {
        for (std::size_t a = 0; a < seq[i].size() && !improved; ++a) {
          const int l = seq[i][a];
          // Within robot i's order.
          for (std::size_t b = 0; b < seq[i].size() && !improved; ++b) {
            if (b == a) continue;
            std::vector<std::vector<int>> cand = seq;
            cand[i].erase(cand[i].begin() + a);
            cand[i].insert(cand[i].begin() + b, l);
            improved = try_seq(cand);
          }
          // To another robot j not in l's coalition.
          for (int j = 0; j < N_ && !improved; ++j) {
            if (j == i || std::find(seq[j].begin(), seq[j].end(), l) != seq[j].end()) continue;
            for (std::size_t b = 0; b <= seq[j].size() && !improved; ++b) {
              std::vector<std::vector<int>> cand = seq;
              cand[i].erase(cand[i].begin() + a);
              cand[j].insert(cand[j].begin() + b, l);
              improved = try_seq(cand);
            }
          }
        }
      }
    }
  }

  bool TimeUp() {
    if (stopped_) return true;
    if (opt_.node_limit > 0 && nodes_ >= opt_.node_limit) stopped_ = true;
    {  // every node: a clock read (~25 ns) is small against a node's children's bounds
      const double el =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
      if (el >= opt_.time_limit_s) stopped_ = true;
    }
    return stopped_;
  }

  struct Child {
    double lb, sum_lb;
    Task t;
  };

  void Explore(double node_lb) {
    ++nodes_;
    if (path_.size() == static_cast<std::size_t>(P_)) {
      Offer();
      return;
    }
    if (TimeUp()) {
      frontier_ = std::min(frontier_, node_lb);
      return;
    }
    // A copy: Apply below grows path_.
    const bool has_last = !path_.empty();
    const Task last = has_last ? path_.back() : Task{-1, 0, 0, 0};
    // A child's per-object earliest finishes are at least this node's (its robots are free
    // later, and the closed travel times obey the triangle inequality): a quick bound that
    // skips most children's full bound.
    double node_sum;
    Bound(&node_sum);
    const std::vector<double> node_lf = lf_;
    int top = -1;
    double first = -kInf, second = -kInf;
    for (int o = 0; o < P_; ++o) {
      if (done_[o]) continue;
      if (node_lf[o] > first) {
        second = first;
        first = node_lf[o];
        top = o;
      } else {
        second = std::max(second, node_lf[o]);
      }
    }
    std::vector<Child> kids;
    long long generated = 0;
    Saved sv;
    for (int l = 0; l < P_; ++l) {
      if (done_[l]) continue;
      const int k = k_[l];
      const double others = l == top ? second : first;
      // All k-subsets of N robots (Gosper's hack), ascending.
      for (std::uint32_t c = (1u << k) - 1; c < (1u << N_);) {
        // Many robots make many coalitions: watch the clock within a node too.
        if ((++generated & 1023) == 0 && TimeUp()) {
          frontier_ = std::min(frontier_, node_lb);
          return;
        }
        bool ok = true;
        double s = 0;
        for (int i = 0; i < N_ && ok; ++i) {
          if (!(c >> i & 1u)) continue;
          s = std::max(s, f_[i] + Travel(i, l));
          // Twin rule: a lower-indexed twin outside the coalition.
          for (int j = 0; j < i && ok; ++j)
            if (!(c >> j & 1u) && loc_[j] >= 0 && loc_[j] == loc_[i] && f_[j] == f_[i]) ok = false;
        }
        if (ok && has_last) {
          if (s < last.s)
            ok = false;
          else if (s == last.s && (c & last.c) == 0 && l < last.l)
            ok = false;
        }
        if (ok) {
          const Task t{l, c, s, s + push_[l]};
          ok = !Prunable(std::max({cur_mk_, t.f, others}), node_sum - node_lf[l] + t.f);
        }
        if (ok) {
          const Task t{l, c, s, s + push_[l]};
          Apply(t, sv);
          double sum_lb;
          const double lb = Bound(&sum_lb);
          Undo(t, sv);
          if (!Prunable(lb, sum_lb)) kids.push_back({lb, sum_lb, t});
        }
        const std::uint32_t u = c & (~c + 1u), v = c + u;
        if (v == 0) break;
        c = v + (((v ^ c) / u) >> 2);
      }
    }
    std::sort(kids.begin(), kids.end(), [](const Child& a, const Child& b) {
      if (a.lb != b.lb) return a.lb < b.lb;
      if (a.sum_lb != b.sum_lb) return a.sum_lb < b.sum_lb;
      if (a.t.l != b.t.l) return a.t.l < b.t.l;
      return a.t.c < b.t.c;
    });
    for (const Child& ch : kids) {
      if (stopped_) {
        frontier_ = std::min(frontier_, ch.lb);
        continue;
      }
      if (Prunable(ch.lb, ch.sum_lb)) continue;
      Apply(ch.t, sv);
      Explore(ch.lb);
      Undo(ch.t, sv);
    }
  }

  int N_, P_ = 0;
  PlanOptions opt_;
  std::vector<int> obj_, k_;
  std::vector<double> push_, S_, B_, DS_, DB_;
  // Node state.
  std::vector<double> f_;
  std::vector<int> loc_;
  std::vector<char> done_;
  double cur_mk_ = 0, cur_sum_ = 0;
  std::vector<Task> path_;
  // Scratch.
  std::vector<double> arr_, lf_, in_;
  // Incumbent and search bookkeeping.
  bool have_best_ = false;
  double best_mk_ = kInf, best_sum_ = kInf;
  std::vector<Task> best_;
  long long nodes_ = 0;
  bool stopped_ = false;
  double frontier_ = kInf, root_bound_ = 0;
  std::chrono::steady_clock::time_point start_;
};

}  // namespace

Plan SolveTimeExtendedPlan(const PlanProblem& problem, const PlanOptions& options) {
  const int N = ValidatedRobotCount(problem);
  const std::string o = "PlanOptions: ";
  if (!(options.time_limit_s >= 0))
    Fail(o + "time_limit_s = " + Num(options.time_limit_s) + ", must be >= 0");
  if (options.node_limit < 0)
    Fail(o + "node_limit = " + Str(options.node_limit) + ", must be >= 0");
  return Solver(problem, N, options).Run();
}

double EvaluateSchedule(const PlanProblem& p, const std::vector<std::vector<int>>& seq) {
  const int N = ValidatedRobotCount(p);
  const int M = static_cast<int>(p.push_s.size());
  const std::string me = "EvaluateSchedule: ";
  if (static_cast<int>(seq.size()) != N) {
    Fail(me + "robot_sequence has " + Str(seq.size()) + " entries, expected N = " + Str(N));
  }
  std::vector<int> count(M, 0);
  for (int i = 0; i < N; ++i) {
    std::vector<char> seen(M, 0);
    for (int l : seq[i]) {
      const std::string lists = me + "robot " + Str(i) + " lists object " + Str(l);
      if (l < 0 || l >= M) Fail(lists + ", out of range [0, " + Str(M) + ")");
      if (seen[l]) Fail(lists + " twice");
      seen[l] = 1;
      ++count[l];
    }
  }
  for (int l = 0; l < M; ++l) {
    const int want = Planned(p, l, N) ? p.robots_needed[l] : 0;
    if (count[l] != want) {
      Fail(me + "object " + Str(l) + " has a coalition of " + Str(count[l]) + " robots, expected " +
           Str(want) +
           (want == 0 ? " (not planned: k = " + Str(p.robots_needed[l]) + ", N = " + Str(N) + ")"
                      : ""));
    }
  }
  std::vector<double> S(static_cast<std::size_t>(N) * M), B(static_cast<std::size_t>(M) * M);
  for (int i = 0; i < N; ++i)
    for (int l = 0; l < M; ++l) S[i * M + l] = p.start_travel_s(i, l);
  for (int a = 0; a < M; ++a)
    for (int b = 0; b < M; ++b) B[a * M + b] = p.between_travel_s(a, b);
  std::vector<Task> tasks;
  double makespan, sum;
  if (!EarliestStarts(N, M, S, B, p.push_s, seq, tasks, makespan, sum)) {
    int listed = 0;
    for (int l = 0; l < M; ++l) listed += count[l] > 0;
    Fail(me + "the robots' orders deadlock (" + Str(listed - static_cast<int>(tasks.size())) +
         " objects can never start)");
  }
  return makespan;
}

}  // namespace analysis::optimality
