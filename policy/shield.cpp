#include "policy/shield.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace policy {
namespace {

constexpr int kMaxSubsteps = detail::kShieldMaxSubsteps;
constexpr double kInf = std::numeric_limits<double>::infinity();
/// How far a robot's path may approach a released object (ShieldMemory) within a step: none
/// but rounding (a turn in place leaves its centre where it is).
constexpr double kReleasedCreepM = 1e-6;

/// |(x, y)| for the arena's lengths and speeds (no overflow to guard against, unlike
/// std::hypot, which costs several times as much).
double Norm(double x, double y) { return std::sqrt(x * x + y * y); }

/// How far body B, if it is an object, comes towards a point in direction -(ux, uy) from it
/// within a step of dt at its velocity now (an object another robot pushes, or one that
/// slides): the impact band is judged on the gap that both motions leave. A robot's own
/// shield takes its side (and the robot clearance keeps robots out of the band).
template <class B>
double ObjectApproach(const B& b, double ux, double uy, double dt) {
  return b.robot ? 0.0 : std::max(0.0, -(ux * b.vx + uy * b.vy)) * dt;
}

/// The robot's predicted path over one control step: its positions after each of the n
/// sub-steps (x[0], y[0]: the start) and its end velocity. The path is straight between them,
/// so a condition linear in the position along it (an approach), or monotone along each
/// straight piece (a pushed object's approach, max(0, linear)), is largest at one of them.
struct Path {
  int n = 0;
  std::array<double, kMaxSubsteps + 1> x, y;
  double vx_end = 0, vy_end = 0;
};

using Drive = detail::ShieldDrive;

Drive DriveOf(const model::Model& m) {
  const double kd = m.half_track_m * m.half_track_m / m.robot_yaw_inertia_kgm2;
  const double h = m.control_dt_s / m.substeps;
  return {m.robot_inv_mass + kd, m.robot_inv_mass - kd, m.wheel_force_max_n * h,
          m.half_track_m, h, m.substeps};
}

/// The wheel impulses (jl, jr) in [-limit, limit]^2 that minimise 1/2 j.K j + j.e (e: the
/// wheel speeds' errors): the unconstrained minimiser if it lies in the box, else the best of
/// the four edges' clamped 1-D minimisers, as the simulator solves them.
void WheelImpulses(const Drive& d, double el, double er, double& jl, double& jr) {
  const double det = d.a * d.a - d.c * d.c;
  jl = -(d.a * el - d.c * er) / det;
  jr = -(d.a * er - d.c * el) / det;
  const double L = d.limit;
  if (std::abs(jl) <= L && std::abs(jr) <= L) return;
  auto cost = [&](double l, double r) {
    return 0.5 * (d.a * (l * l + r * r) + 2 * d.c * l * r) + l * el + r * er;
  };
  double best = kInf;
  for (int side = 0; side < 2; ++side) {
    for (const double bound : {-L, L}) {
      double l = bound, r = bound;
      if (side == 0) {
        r = std::clamp(-(er + d.c * l) / d.a, -L, L);
      } else {
        l = std::clamp(-(el + d.c * r) / d.a, -L, L);
      }
      const double g = cost(l, r);
      if (g < best) {
        best = g;
        jl = l;
        jr = r;
      }
    }
  }
}

/// cos and sin of a sub-step's turn (|x| <= max_yaw_rate h, a few hundredths of a radian):
/// their Taylor series to x^4 and x^5, within 1e-10 of the functions there.
void SmallTurn(double x, double& c, double& s) {
  const double x2 = x * x;
  c = 1 - x2 * (0.5 - x2 / 24);
  s = x * (1 - x2 * (1.0 / 6 - x2 / 120));
}

/// The path from (x, y), heading (cos_t, sin_t), speed v and yaw rate w under command `cmd`,
/// integrated as the simulator integrates it: per sub-step the wheels, then the position
/// along the heading, then the heading.
Path Predict(double x, double y, double cos_t, double sin_t, double v, double w,
             sim::Command cmd, const Drive& d) {
  const double b = d.half_track, h = d.h;
  double ul = v - b * w, ur = v + b * w;
  const double tl = cmd.v_mps - b * cmd.omega_radps, tr = cmd.v_mps + b * cmd.omega_radps;
  Path p;
  p.n = d.substeps;
  p.x[0] = x;
  p.y[0] = y;
  for (int j = 0; j < d.substeps; ++j) {
    if (ul != tl || ur != tr) {  // still ramping
      double jl = 0, jr = 0;
      WheelImpulses(d, ul - tl, ur - tr, jl, jr);
      if (std::abs(jl) < d.limit && std::abs(jr) < d.limit) {
        ul = tl;
        ur = tr;
      } else {
        ul += d.a * jl + d.c * jr;
        ur += d.c * jl + d.a * jr;
      }
      v = 0.5 * (ul + ur);
      w = (ur - ul) / (2 * b);
    }
    x += v * cos_t * h;
    y += v * sin_t * h;
    p.x[j + 1] = x;
    p.y[j + 1] = y;
    double ch = 1, sh = 0;
    SmallTurn(w * h, ch, sh);
    const double cn = cos_t * ch - sin_t * sh;
    sin_t = sin_t * ch + cos_t * sh;
    cos_t = cn;
  }
  p.vx_end = v * cos_t;
  p.vy_end = v * sin_t;
  return p;
}

/// The slack of one pair's condition: `allowed` = gamma h (or gamma h / 2), the largest
/// approach over the step's samples and the approach at its end. Inside the safe set (allowed
/// >= 0) no sample may approach by more than allowed; outside it (a state that contact physics
/// pushed out) the step must not approach at all and must end at least -allowed farther away.
double PairSlack(double allowed, double max_approach, double end_approach) {
  if (allowed >= 0) return allowed - max_approach;
  return std::min(-max_approach, allowed - end_approach);
}

void Check(bool ok, const char* field, double value, const char* why) {
  if (ok) return;
  std::ostringstream s;
  s << "shield: " << field << " = " << value << ": " << why;
  throw std::invalid_argument(s.str());
}

}  // namespace

void ValidateShieldConfig(const ShieldConfig& c) {
  auto nonneg = [](double v) { return std::isfinite(v) && v >= 0; };
  Check(std::isfinite(c.gamma) && c.gamma > 0 && c.gamma <= 1, "gamma", c.gamma,
        "must lie in (0, 1] (the barrier's rate: h' >= (1 - gamma) h)");
  Check(nonneg(c.clearance_robot_m), "clearance_robot_m", c.clearance_robot_m,
        "must be finite and >= 0");
  Check(nonneg(c.clearance_object_m), "clearance_object_m", c.clearance_object_m,
        "must be finite and >= 0");
  Check(nonneg(c.clearance_wall_m), "clearance_wall_m", c.clearance_wall_m,
        "must be finite and >= 0");
  Check(nonneg(c.push_contact_m), "push_contact_m", c.push_contact_m, "must be finite and >= 0");
  Check(nonneg(c.release_gap_m), "release_gap_m", c.release_gap_m, "must be finite and >= 0");
  Check(nonneg(c.impact_band_m), "impact_band_m", c.impact_band_m, "must be finite and >= 0");
  Check(nonneg(c.max_impact_speed_mps), "max_impact_speed_mps", c.max_impact_speed_mps,
        "must be finite and >= 0");
  const double largest = std::max({c.clearance_robot_m, c.clearance_object_m, c.clearance_wall_m,
                                   c.push_contact_m, c.impact_band_m});
  Check(std::isfinite(c.sensing_radius_m) && c.sensing_radius_m > largest, "sensing_radius_m",
        c.sensing_radius_m, "must be finite and above every clearance and band");
}

std::string DescribeShield(const ShieldConfig& c) {
  if (!c.enabled) return {};
  std::ostringstream s;
  s << "shield (gamma " << c.gamma << ", sensing " << c.sensing_radius_m << " m)";
  return s.str();
}

double ShieldDistance(const model::Model& model, sim::Command a, sim::Command b) {
  const double dv = (b.v_mps - a.v_mps) / model.max_speed_mps;
  const double dw = (b.omega_radps - a.omega_radps) / model.max_yaw_rate_radps;
  return dv * dv + dw * dw;
}

Shield::Shield(const model::Model& model, ShieldConfig config)
    : model_(&model), config_(config), drive_(DriveOf(model)) {
  ValidateShieldConfig(config_);
  if (model.substeps < 1 || model.substeps > detail::kShieldMaxSubsteps) {
    throw std::invalid_argument("shield: physics.substeps = " + std::to_string(model.substeps) +
                                ": the shield predicts 1 to " +
                                std::to_string(detail::kShieldMaxSubsteps) + " sub-steps");
  }
  const double vmax = model.max_speed_mps, wmax = model.max_yaw_rate_radps;
  for (int iv = -8; iv <= 8; ++iv) {
    for (int iw = -2; iw <= 2; ++iw) {
      grid_.push_back(sim::ApplyLimits(
          model, {static_cast<float>(vmax * iv / 8.0), static_cast<float>(wmax * iw / 2.0)}));
    }
  }
  std::vector<sim::Command> candidates;
  std::vector<std::pair<double, int>> ranked;
  for (int a = 0; a < sim::kNumDiscreteActions; ++a) {
    const sim::Command want = sim::ApplyLimits(model, sim::DiscreteCommand(model, a));
    FillCandidates(want, candidates);
    RankCandidates(want, candidates, ranked);
    std::sort(ranked.begin(), ranked.end());  // by cost, ties by the list's order
    for (const auto& [cost, q] : ranked) {
      discrete_order_[static_cast<std::size_t>(a)].push_back(
          candidates[static_cast<std::size_t>(q)]);
    }
  }
}

void ShieldMemory::Prepare(int num_envs, int num_robots, int num_objects) {
  if (num_envs == envs_ && num_robots == robots_ && num_objects == objects_) return;
  envs_ = num_envs;
  robots_ = num_robots;
  objects_ = num_objects;
  previous_target_.assign(static_cast<std::size_t>(num_envs) * num_robots, -1);
  held_.assign(static_cast<std::size_t>(num_envs) * num_robots * num_objects, 0);
}

void ShieldMemory::ResetEnv(int env) {
  if (env < 0 || env >= envs_) return;
  const std::size_t first = static_cast<std::size_t>(env) * robots_;
  std::fill_n(previous_target_.begin() + static_cast<std::ptrdiff_t>(first), robots_, -1);
  std::fill_n(held_.begin() + static_cast<std::ptrdiff_t>(first * objects_),
              static_cast<std::size_t>(robots_) * objects_, 0);
}

void Shield::Sense(const sim::BatchState& s, std::span<const int> targets, int env, int i,
                   ShieldMemory& memory, Neighbourhood& n) const {
  const model::Model& m = *model_;
  const int N = m.num_robots, M = m.num_objects;
  n.bodies.clear();
  n.pushed = n.target = -1;
  const double xi = s.robot_x(env, i), yi = s.robot_y(env, i), ri = m.robot_radius_m;
  const std::size_t slot = static_cast<std::size_t>(env) * N + i;
  const int target = targets[slot];
  const int previous = memory.previous_target_[slot];
  unsigned char* held = memory.held_.data() + slot * M;
  // Beyond this centre distance a body is not sensed (with room for rounding: the exact test
  // follows), which spares the square root of most of them.
  const double far_sq = [&] {
    const double r = config_.sensing_radius_m + ri + std::max(m.robot_radius_m, m.object_radius_m);
    return r * r * (1 + 1e-9);
  }();
  auto sense = [&](Body b) {
    const double dx = b.x - xi, dy = b.y - yi;
    if (dx * dx + dy * dy > far_sq) {
      if (!b.robot) held[b.index] = 0;  // not touching
      return;
    }
    b.d = Norm(dx, dy);
    const double gap = b.d - ri - b.r;
    if (!b.robot) {
      // A push that ends: touching since it was the target (the audit's and S1's rule).
      unsigned char& h = held[b.index];
      const bool touching = gap <= config_.release_gap_m;
      if (b.index == target) {
        h = touching;
      } else {
        h = touching && (h != 0 || b.index == previous);
        b.released = h != 0;
      }
    }
    if (gap > config_.sensing_radius_m) return;
    if (!b.robot && b.index == target) {
      n.target = static_cast<int>(n.bodies.size());
      if (gap <= config_.push_contact_m) n.pushed = n.target;
    }
    n.bodies.push_back(b);
  };
  for (int j = 0; j < N; ++j) {
    if (j == i) continue;
    sense({s.robot_x(env, j), s.robot_y(env, j), s.robot_vx(env, j), s.robot_vy(env, j),
           static_cast<double>(m.robot_radius_m), true, j});
  }
  for (int l = 0; l < M; ++l) {
    sense({s.object_x(env, l), s.object_y(env, l), s.object_vx(env, l), s.object_vy(env, l),
           static_cast<double>(m.object_radius_m), false, l});
  }
  // Whose motion another robot may change: every robot, and an object another sensed robot
  // touches (before the bodies out of reach are dropped: the toucher may be one).
  for (Body& b : n.bodies) {
    b.shared = b.robot;
    for (const Body& r : n.bodies) {
      if (!b.shared && !b.robot && r.robot &&
          Norm(b.x - r.x, b.y - r.y) - b.r - r.r <= config_.push_contact_m) {
        b.shared = true;
      }
    }
  }
  // Only what can bind a command matters (a speed-up, never a change of decision): a body whose
  // every condition holds whatever the command has a positive slack, and the decisions depend
  // on the slacks' signs and, in the fallback, on the smallest (negative) one. A step moves the
  // robot (or its pushed object) by at most A = max(v_max, |v0|) dt plus the slide, so a pair
  // condition (gamma / 2)(gap - c) >= A holds beyond gap = c + 2 A / gamma, and the impact
  // condition needs an end gap within the band.
  const double v0 = Norm(s.robot_vx(env, i), s.robot_vy(env, i));
  const double mu_g = m.class_friction_force_n[0] * m.class_inv_mass[0];
  const double vmax = std::max<double>(m.max_speed_mps, v0);
  const double reach_step = vmax * m.control_dt_s + (mu_g > 0 ? vmax * vmax / (2 * mu_g) : 1.0);
  const double c_max = std::max({config_.clearance_robot_m, config_.clearance_object_m});
  const double reach =
      1.5 * std::max(c_max + 2 * reach_step / config_.gamma, config_.impact_band_m + reach_step);
  // A released object may be pushed on only while nothing could come within its clearance by
  // it (gap >= c + 2 A / gamma for every other sensed body, as for the pushed object's
  // conditions below, and the walls out of reach): it is nobody's pushed object, so no
  // condition guards what it hits.
  for (Body& b : n.bodies) {
    if (!b.released) continue;
    const double need = 2 * reach_step / config_.gamma;
    const double H = m.arena_half_extent_m;
    b.push_ok = H - std::max(std::abs(b.x), std::abs(b.y)) - b.r - config_.clearance_wall_m > need;
    for (const Body& o : n.bodies) {
      if (!b.push_ok) break;
      if (&o == &b) continue;
      b.push_ok = Norm(o.x - b.x, o.y - b.y) - o.r - b.r - config_.clearance_object_m > need;
    }
  }
  const Body* pushed = n.pushed >= 0 ? &n.bodies[static_cast<std::size_t>(n.pushed)] : nullptr;
  const Body pushed_copy = pushed != nullptr ? *pushed : Body{};
  std::size_t keep = 0;
  int kept_target = -1, pushed_at = -1;
  for (std::size_t k = 0; k < n.bodies.size(); ++k) {
    const Body& b = n.bodies[k];
    const bool special =
        static_cast<int>(k) == n.target || static_cast<int>(k) == n.pushed || b.released;
    // An object's own motion brings it into the impact band too (ObjectApproach).
    const double b_reach = reach + (b.robot ? 0.0 : Norm(b.vx, b.vy) * m.control_dt_s);
    bool near = b.d - ri - b.r <= b_reach;
    if (!near && pushed != nullptr) {
      near = Norm(b.x - pushed_copy.x, b.y - pushed_copy.y) - pushed_copy.r - b.r <= b_reach;
    }
    if (!near && !special) continue;
    if (static_cast<int>(k) == n.target) kept_target = static_cast<int>(keep);
    if (static_cast<int>(k) == n.pushed) pushed_at = static_cast<int>(keep);
    n.bodies[keep++] = b;
  }
  n.bodies.resize(keep);
  n.target = kept_target;
  n.pushed = pushed_at;

  // What every candidate shares.
  const double ci = s.robot_cos(env, i), si = s.robot_sin(env, i);
  const double norm = Norm(ci, si) > 0 ? Norm(ci, si) : 1.0;
  n.x = xi;
  n.y = yi;
  n.cos_t = ci / norm;
  n.sin_t = si / norm;
  n.v = s.robot_vx(env, i) * ci + s.robot_vy(env, i) * si;
  n.omega = s.robot_omega(env, i);
  n.vx = s.robot_vx(env, i);
  n.vy = s.robot_vy(env, i);
  const Body* p = n.pushed >= 0 ? &n.bodies[static_cast<std::size_t>(n.pushed)] : nullptr;
  if (p != nullptr) {
    n.push_x = p->x - xi;
    n.push_y = p->y - yi;
    n.push_len = std::max(1e-9, Norm(n.push_x, n.push_y));
    const double v2 = p->vx * p->vx + p->vy * p->vy;
    n.slide = mu_g > 0 ? v2 / (2 * mu_g) : 0.0;
  }
  for (Body& b : n.bodies) {
    const double ux0 = b.x - xi, uy0 = b.y - yi;
    const double d = std::max(1e-9, b.d);
    b.ux = ux0 / d;
    b.uy = uy0 / d;
    b.gap = d - ri - b.r;
    if (p != nullptr) {
      const double lx0 = b.x - p->x, ly0 = b.y - p->y;
      const double dl = std::max(1e-9, Norm(lx0, ly0));
      b.lux = lx0 / dl;
      b.luy = ly0 / dl;
      b.lgap = dl - p->r - b.r;
    }
  }
  // A wall condition gamma (d - c) >= approach holds for every command when the wall lies
  // beyond what a step can cover (the robot's A = max(v_max, |v0|) dt; its pushed object's A
  // plus the slide), with room for rounding: skipping it changes no slack's sign.
  const double H = m.arena_half_extent_m, cw = config_.clearance_wall_m;
  auto far = [&](double x, double y, double r, double a) {
    return config_.gamma * (H - std::max(std::abs(x), std::abs(y)) - r - cw) > 1.5 * a + 1e-6;
  };
  const double step = vmax * m.control_dt_s;
  n.walls_far = far(xi, yi, ri, step);
  n.pushed_walls_far = p == nullptr || far(p->x, p->y, p->r, step + n.slide);
}

ShieldSlack Shield::SlackOf(const Neighbourhood& n, sim::Command c, double floor) const {
  const model::Model& m = *model_;
  const ShieldConfig& k = config_;
  const double dt = m.control_dt_s;
  const double xi = n.x, yi = n.y;
  const Path p = Predict(xi, yi, n.cos_t, n.sin_t, n.v, n.omega, c, drive_);
  const double ri = m.robot_radius_m;
  ShieldSlack worst;
  auto bound = [&worst](double slack, ShieldCondition c) {
    if (slack < worst.slack) worst = {slack, c};
  };
  // The impact condition's speed margin (m/s) of a mover that ends at (ex, ey) and moves at
  // (x0, y0) now, against body B.
  const double S = k.max_impact_speed_mps;
  auto ImpactSlack = [S](double ex, double ey, double x0, double y0, const Body& B) {
    const double alone = S - Norm(ex - B.vx, ey - B.vy);
    if (!B.shared) return alone;
    return std::min(alone, 0.5 * S - Norm(ex - 0.5 * (x0 + B.vx), ey - 0.5 * (y0 + B.vy)));
  };

  // Walls (the map): x = +-H, y = +-H.
  const double H = m.arena_half_extent_m;
  // `extra`: an approach in any direction on top of the path (a pushed object's slide).
  auto walls = [&](double r, auto&& dx, auto&& dy, double x0, double y0, double extra,
                   ShieldCondition kind) {
    double ax = -kInf, bx = -kInf, ay = -kInf, by = -kInf;  // approach to +x, -x, +y, -y
    for (int q = 0; q <= p.n; ++q) {
      ax = std::max(ax, dx(q));
      bx = std::max(bx, -dx(q));
      ay = std::max(ay, dy(q));
      by = std::max(by, -dy(q));
    }
    const double ex = dx(p.n), ey = dy(p.n);
    const double cw = k.clearance_wall_m;
    bound(PairSlack(k.gamma * (H - x0 - r - cw), ax + extra, ex + extra), kind);
    bound(PairSlack(k.gamma * (H + x0 - r - cw), bx + extra, -ex + extra), kind);
    bound(PairSlack(k.gamma * (H - y0 - r - cw), ay + extra, ey + extra), kind);
    bound(PairSlack(k.gamma * (H + y0 - r - cw), by + extra, -ey + extra), kind);
  };
  if (!n.walls_far) {
    walls(
        ri, [&](int q) { return p.x[q] - xi; }, [&](int q) { return p.y[q] - yi; }, xi, yi, 0.0,
        ShieldCondition::kWall);
    if (worst.slack < floor) return worst;
  }

  // The pushed object moves with the robot along the line of centres, plus its slide.
  const Body* pushed = n.pushed >= 0 ? &n.bodies[static_cast<std::size_t>(n.pushed)] : nullptr;
  std::array<double, kMaxSubsteps + 1> push_dx, push_dy;  // filled up to p.n if pushed
  const double slide = n.slide;
  if (pushed != nullptr) {
    const double nx = n.push_x / n.push_len, ny = n.push_y / n.push_len;
    for (int q = 0; q <= p.n; ++q) {
      const double along = std::max(0.0, nx * (p.x[q] - xi) + ny * (p.y[q] - yi));
      push_dx[q] = nx * along;
      push_dy[q] = ny * along;
    }
    if (!n.pushed_walls_far) {
      walls(
          pushed->r, [&](int q) { return push_dx[q]; }, [&](int q) { return push_dy[q]; },
          pushed->x, pushed->y, slide, ShieldCondition::kPushedWall);
    }
  }

  for (std::size_t b = 0; b < n.bodies.size(); ++b) {
    const Body& B = n.bodies[b];
    const double ux = B.ux, uy = B.uy, gap = B.gap;
    double approach = -kInf;
    for (int q = 0; q <= p.n; ++q) {
      approach = std::max(approach, ux * (p.x[q] - xi) + uy * (p.y[q] - yi));
    }
    const double end_approach = ux * (p.x[p.n] - xi) + uy * (p.y[p.n] - yi);
    const bool is_target = static_cast<int>(b) == n.target;
    if (!is_target && !B.released) {
      const double c_ab = B.robot ? k.clearance_robot_m : k.clearance_object_m;
      bound(PairSlack(0.5 * k.gamma * (gap - c_ab), approach, end_approach),
            B.robot ? ShieldCondition::kRobot : ShieldCondition::kObject);
    } else if (!is_target && !B.push_ok) {
      // A released object near other bodies: the robot may turn away or leave, not push it
      // on (a robot drove one into another robot: non_target_contact on eval_3L2M1H_4R).
      bound(PairSlack(kReleasedCreepM, approach, end_approach), ShieldCondition::kObject);
    }
    // Impact: slow wherever the step may end in contact: the end velocity within S of B's
    // velocity now. With a body that another may move too, each side also takes half: its
    // end velocity within S / 2 of the pair's mean velocity now; the other side's condition
    // is the same with the roles swapped, so the two end velocities differ by at most S
    // (triangle inequality), and by at most S plus B's change if B's side cannot keep its
    // half (a pushed object whose pusher falls back).
    // A robot already touching the object it pushes (within release_gap_m) does not strike
    // it by pushing harder: the contact keeps their closing speed along the line of centres
    // at 0 (the object takes the robot's speed there, or stops the robot if it cannot move),
    // so that component of the robot's velocities (now and at the end) does not count; what
    // they slide past each other, and a retreat, still do. Arriving at it is an impact.
    if (gap - end_approach - ObjectApproach(B, ux, uy, dt) <= k.impact_band_m) {
      double ex = p.vx_end, ey = p.vy_end, x0 = n.vx, y0 = n.vy;
      if (static_cast<int>(b) == n.pushed && gap <= k.release_gap_m) {
        const double nx = n.push_x / n.push_len, ny = n.push_y / n.push_len;
        auto pushing = [&](double& vx, double& vy) {
          const double closing = nx * (vx - B.vx) + ny * (vy - B.vy);
          if (closing > 0) {
            vx -= closing * nx;
            vy -= closing * ny;
          }
        };
        pushing(ex, ey);
        pushing(x0, y0);
      }
      bound(ImpactSlack(ex, ey, x0, y0, B) * dt, ShieldCondition::kImpact);
    }
    // The pushed object against this body (not itself; not a robot that pushes it too).
    if (pushed != nullptr && static_cast<int>(b) != n.pushed) {
      const double lux = B.lux, luy = B.luy, lgap = B.lgap;
      const bool co_pusher = B.robot && lgap <= k.push_contact_m;
      if (!co_pusher) {
        double la = -kInf;
        for (int q = 0; q <= p.n; ++q) la = std::max(la, lux * push_dx[q] + luy * push_dy[q]);
        const double le = lux * push_dx[p.n] + luy * push_dy[p.n];
        bound(PairSlack(0.5 * k.gamma * (lgap - k.clearance_object_m), la + slide, le + slide),
              ShieldCondition::kPushedObject);
      }
      // Its impact on a body it may touch at the step's end, a co-pusher included (the
      // falsifier found a robot driven into its partner's object at 0.26 m/s): the object takes
      // the robot's velocity along the line of centres when the robot drives into it.
      const double le = lux * push_dx[p.n] + luy * push_dy[p.n];
      if (lgap - le - slide - ObjectApproach(B, lux, luy, dt) <= k.impact_band_m) {
        const double nx = n.push_x, ny = n.push_y, nl = n.push_len;
        const double closing = (nx * (p.vx_end - pushed->vx) + ny * (p.vy_end - pushed->vy)) / nl;
        const double ovx = pushed->vx + (closing > 0 ? closing * nx / nl : 0.0);
        const double ovy = pushed->vy + (closing > 0 ? closing * ny / nl : 0.0);
        bound(ImpactSlack(ovx, ovy, pushed->vx, pushed->vy, B) * dt,
              ShieldCondition::kPushedObject);
      }
    }
    if (worst.slack < floor) return worst;
  }
  return worst;
}

void Shield::FillCandidates(sim::Command want, std::vector<sim::Command>& out) const {
  out.clear();
  for (int q = 7; q >= 0; --q) out.push_back({want.v_mps * q / 8.0f, want.omega_radps});
  out.insert(out.end(), grid_.begin(), grid_.end());
}

void Shield::RankCandidates(sim::Command want, std::span<const sim::Command> candidates,
                            std::vector<std::pair<double, int>>& out) const {
  out.resize(candidates.size());
  for (std::size_t q = 0; q < candidates.size(); ++q) {
    out[q] = {ShieldDistance(*model_, want, candidates[q]), static_cast<int>(q)};
  }
}

sim::Command Shield::Fallback(const Neighbourhood& n,
                              std::span<const sim::Command> order) const {
  // Every slack in full, but only while it may beat the best so far.
  sim::Command fallback{};
  double fallback_slack = -kInf;
  for (const sim::Command& c : order) {
    const double slack = SlackOf(n, c, fallback_slack).slack;
    if (slack > fallback_slack) {  // ties: the closer one, seen first
      fallback_slack = slack;
      fallback = c;
    }
  }
  return fallback;
}

std::vector<sim::Command> Shield::Candidates(sim::Command want) const {
  std::vector<sim::Command> candidates;
  FillCandidates(want, candidates);
  return candidates;
}

std::array<double, 2> Shield::PredictEnd(const sim::BatchState& s, int env, int i,
                                         sim::Command command) const {
  const model::Model& m = *model_;
  if (env < 0 || env >= s.num_envs() || i < 0 || i >= m.num_robots) {
    throw std::invalid_argument("Shield::PredictEnd: env " + std::to_string(env) + " or robot " +
                                std::to_string(i) + " out of range");
  }
  const double ci = s.robot_cos(env, i), si = s.robot_sin(env, i);
  const double norm = Norm(ci, si) > 0 ? Norm(ci, si) : 1.0;
  const double v = s.robot_vx(env, i) * ci + s.robot_vy(env, i) * si;
  const Path p = Predict(s.robot_x(env, i), s.robot_y(env, i), ci / norm, si / norm, v,
                         s.robot_omega(env, i), command, drive_);
  return {p.x[p.n], p.y[p.n]};
}

ShieldSlack Shield::Evaluate(const sim::BatchState& state, std::span<const int> targets, int env,
                             int robot, const ShieldMemory& memory, sim::Command command) const {
  const model::Model& m = *model_;
  if (env < 0 || env >= state.num_envs() || robot < 0 || robot >= m.num_robots ||
      targets.size() < static_cast<std::size_t>(state.num_envs()) * m.num_robots) {
    throw std::invalid_argument("Shield::Evaluate: env " + std::to_string(env) + ", robot " +
                                std::to_string(robot) + " or " + std::to_string(targets.size()) +
                                " targets out of range");
  }
  ShieldMemory copy = memory;
  copy.Prepare(state.num_envs(), m.num_robots, m.num_objects);
  Neighbourhood n;
  Sense(state, targets, env, robot, copy, n);
  return SlackOf(n, command);
}

void Shield::Filter(const sim::BatchState& state, std::span<const int> targets,
                    sim::Actions& actions, std::vector<ShieldDecision>* decisions,
                    ShieldMemory& memory) const {
  const model::Model& m = *model_;
  const int N = m.num_robots, E = state.num_envs();
  if (targets.size() < static_cast<std::size_t>(E) * N) {
    throw std::invalid_argument("Shield::Filter: " + std::to_string(targets.size()) +
                                " targets for " + std::to_string(E) + " envs x " +
                                std::to_string(N) + " robots");
  }
  if (decisions != nullptr) decisions->assign(static_cast<std::size_t>(E) * N, ShieldDecision{});
  memory.Prepare(E, N, m.num_objects);
  Neighbourhood n;
  std::vector<sim::Command> candidates;
  std::vector<sim::Command> ordered;
  std::vector<std::pair<double, int>> ranked;
  for (int env = 0; env < E; ++env) {
    for (int i = 0; i < N; ++i) {
      const std::size_t a = static_cast<std::size_t>(i) * actions.padded_envs + env;
      const int discrete = actions.discrete[a];
      const sim::Command want = sim::ApplyLimits(
          m, discrete >= 0 ? sim::DiscreteCommand(m, discrete)
                           : sim::Command{actions.v_mps[a], actions.omega_radps[a]});
      ShieldDecision d;
      d.chosen = d.sent = want;
      d.chosen_discrete = discrete;
      Sense(state, targets, env, i, memory, n);
      memory.previous_target_[static_cast<std::size_t>(env) * N + i] =
          targets[static_cast<std::size_t>(env) * N + i];
      const ShieldSlack own = SlackOf(n, want);
      if (own.slack < 0) {  // replace it
        d.condition = own.condition;
        // Closest first (ties: the list's order): the first feasible candidate is the answer.
        // Each is only asked whether it is feasible (SlackOf stops at its first broken
        // condition); only when none is does the fallback need them all, in order.
        auto feasible_ = [&](sim::Command c) { return SlackOf(n, c, 0.0).slack >= 0; };
        bool feasible = false;
        std::span<const sim::Command> order;
        if (discrete >= 0 && discrete < sim::kNumDiscreteActions) {
          order = discrete_order_[static_cast<std::size_t>(discrete)];
          for (const sim::Command& c : order) {
            if ((feasible = feasible_(c))) {
              d.sent = c;
              break;
            }
          }
        } else {
          // Popped from a heap: the first feasible candidate usually comes after a few, so
          // sorting all of them would be wasted.
          FillCandidates(want, candidates);
          RankCandidates(want, candidates, ranked);
          std::make_heap(ranked.begin(), ranked.end(), std::greater<>());
          ordered.clear();
          for (auto end = ranked.end(); end != ranked.begin(); --end) {
            std::pop_heap(ranked.begin(), end, std::greater<>());
            ordered.push_back(candidates[static_cast<std::size_t>((end - 1)->second)]);
            if ((feasible = feasible_(ordered.back()))) {
              d.sent = ordered.back();
              break;
            }
          }
          order = ordered;
        }
        if (!feasible) d.sent = Fallback(n, order);
        d.action = feasible ? ShieldAction::kReplaced : ShieldAction::kFallback;
        actions.SetContinuous(env, i, d.sent.v_mps, d.sent.omega_radps);
      }
      if (decisions != nullptr) (*decisions)[static_cast<std::size_t>(env) * N + i] = d;
    }
  }
}

const char* ToString(ShieldCondition c) {
  switch (c) {
    case ShieldCondition::kNone: return "none";
    case ShieldCondition::kRobot: return "robot";
    case ShieldCondition::kObject: return "object";
    case ShieldCondition::kWall: return "wall";
    case ShieldCondition::kImpact: return "impact";
    case ShieldCondition::kPushedObject: return "pushed-object";
    case ShieldCondition::kPushedWall: return "pushed-wall";
  }
  return "?";
}

const char* ToString(ShieldAction a) {
  switch (a) {
    case ShieldAction::kPassed: return "passed";
    case ShieldAction::kReplaced: return "replaced";
    case ShieldAction::kFallback: return "fallback";
  }
  return "?";
}

}  // namespace policy
