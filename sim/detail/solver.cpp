// Rigid discs on a plane, solved with sequential impulses (Catto, "Iterative Dynamics with
// Temporal Coherence", 2005; Box2D v3's soft step: solve with bias, integrate, relax).
//
// Per sub-step of length h, as named stages:
//   1. Collide      disc-disc and disc-wall contacts within a speculative margin.
//   2. Warm start   apply last sub-step's impulses (contacts, motors, friction).
//   3. Solve        velocity iterations with a Baumgarte push-out bias on penetration.
//   4. Integrate    positions and headings from the solved velocities.
//   5. Relax        iterations without push-out bias, removing the bias velocity again.
// Constraints, all velocity-level with bounded impulses:
//   - robot wheels: each wheel drives its ground speed to the commanded wheel speed with at
//     most F_push/2 of traction, so a robot pushing something too heavy stalls; the two wheels
//     are solved together, exactly (a 2x2 box-constrained problem), because one after the other
//     they converge slowly when the track is narrow (the yaw mode is then much heavier than the
//     forward mode: with a 1 cm track a robot overshot its yaw-rate limit, 1.92 for 1.82 rad/s);
//   - robot lateral no-slip at the axle (unbounded): built into the robot's coordinates rather
//     than solved as a constraint. A robot moves only along its heading (forward speed u, yaw
//     rate w; its world velocity is u (cos, sin)), so every impulse on it acts through
//     u += (P . heading) / m, and contacts see a robot as infinitely heavy sideways. As a
//     solved row (last in each iteration, to hold exactly), no-slip took back every sideways
//     push a contact had just given a robot, so contacts on the side of a robot converged only
//     geometrically over the iterations while its neighbours' motors kept driving in: overlaps
//     reached 10.8 mm (prioritized, eval_3L2M1H_4R) and 12.6 mm (8 greedy robots); now each
//     contact sees the robot's true effective mass and no-slip holds in any solve order;
//   - object ground friction: Coulomb with stiction, |impulse| <= mu m g h (a 2-D friction
//     constraint toward zero velocity), and a torsional limit (2/3) mu m g r h;
//   - contacts: inelastic normal impulse >= 0 and Coulomb friction |t| <= mu_c n.
// There are no applied forces: without a contact or a motor, nothing accelerates.
//
// Every lane is an environment; all lanes run the same operations, so a lane's bits do not
// depend on the other lanes. Branches are per block (skip a pair when no lane is near it);
// per-lane differences are masks, and masked lanes are left exactly unchanged.

#include "sim/detail/solver.h"

#include <cmath>

namespace sim::detail {

Scratch::Scratch(const model::Model& m)
    : num_bodies(m.num_bodies),
      num_pairs(m.num_bodies * (m.num_bodies - 1) / 2),
      num_robots(m.num_robots) {
  const std::size_t B = m.num_bodies + 1;  // + the static wall body
  for (std::vector<f8>* v : {&px, &py, &px0, &py0, &vx, &vy, &w, &im, &ii}) v->assign(B, f8{});
  radius.assign(B, 0.0f);
  const std::size_t N = m.num_robots, M = m.num_objects;
  for (std::vector<f8>* v : {&c, &s, &target_l, &target_r, &j_l, &j_r}) v->assign(N, f8{});
  for (std::vector<f8>* v : {&mass, &inertia, &fric_f, &fric_t, &j_fx, &j_fy, &j_fw, &th,
                             &dx_fric, &dy_fric, &scale_fric}) {
    v->assign(M, f8{});
  }
  const std::size_t slots = num_pairs + m.num_bodies * 4;
  slot_n.assign(slots, f8{});
  slot_t.assign(slots, f8{});
  contacts.reserve(slots);
}

namespace {

struct Params {
  float h, inv_h;
  f8 half_track, wheel_limit;
  float margin, slop, beta, max_corr, mu_c, arena;
};

inline f8 Abs(f8 x) { return Select(x < f8{}, -x, x); }

/// 1 / x where x > 0, else 0: the effective mass of a row along which nothing can move (a
/// robot side-on to a wall: it cannot slide sideways) is infinite, and such a row can apply
/// no impulse that changes anything; 0 makes it inert instead of dividing by zero.
inline f8 InvOrZero(f8 x) {
  const m8 ok = x > f8{};
  return Select(ok, 1.0f / Select(ok, x, Splat(1.0f)), f8{});
}

/// Inverse mass of body `b` along unit direction (nx, ny), as the solver uses it: a robot
/// moves only along its heading, so its true value is im (n . heading)^2, which is used down to
/// (n . heading)^2 = 1/4 (60 degrees off the heading) and floored there. Near side-on the true
/// effective mass diverges: one solve would send the robot along its heading at v / |n . h|
/// to close a normal speed v, and warm-started into the next sub-step after the robot had
/// turned a little, such an impulse launched robots pressed side by side at tens of m/s. With
/// the floor a side-on row converges over the iterations instead (each step at most closes
/// the gap, never overshoots), as free bodies would.
inline f8 InvMassAlong(const Scratch& sc, int b, f8 nx, f8 ny) {
  if (b >= sc.num_robots) return sc.im[b];
  const f8 along = nx * sc.c[b] + ny * sc.s[b];
  return sc.im[b] * Max(along * along, Splat(0.25f));
}

/// Linear impulse (ix, iy) applied to body b: robots take only its component along the heading.
/// Only lanes in `on` change (see ApplyContactImpulse).
inline void ApplyLinear(Scratch& sc, int b, f8 ix, f8 iy, m8 on) {
  if (b >= sc.num_robots) {
    sc.vx[b] = Select(on, sc.vx[b] + sc.im[b] * ix, sc.vx[b]);
    sc.vy[b] = Select(on, sc.vy[b] + sc.im[b] * iy, sc.vy[b]);
    return;
  }
  const f8 du = sc.im[b] * (ix * sc.c[b] + iy * sc.s[b]);
  sc.vx[b] = Select(on, sc.vx[b] + du * sc.c[b], sc.vx[b]);
  sc.vy[b] = Select(on, sc.vy[b] + du * sc.s[b], sc.vy[b]);
}

// --- Stage 1: collide. ---
void Collide(Scratch& sc, const Params& p, f8& max_pen) {
  sc.contacts.clear();
  const int B = sc.num_bodies;
  const f8 zero{};
  const f8 margin = Splat(p.margin);
  int slot = 0;
  for (int a = 0; a < B; ++a) {
    for (int b = a + 1; b < B; ++b, ++slot) {
      const f8 dx = sc.px[b] - sc.px[a];
      const f8 dy = sc.py[b] - sc.py[a];
      const f8 d = Sqrt(dx * dx + dy * dy);
      const f8 sep = d - (sc.radius[a] + sc.radius[b]);
      const m8 active = sep < margin;
      if (!Any(active)) {
        sc.slot_n[slot] = zero;
        sc.slot_t[slot] = zero;
        continue;
      }
      Contact k;
      k.a = a;
      k.b = b;
      k.slot = slot;
      k.ra = sc.radius[a];
      k.rb = sc.radius[b];
      // Coincident centres (only reachable through an explicit bad configuration): push
      // apart along +x rather than divide by zero.
      const m8 ok = d > Splat(1e-7f);
      const f8 safe_d = Select(ok, d, Splat(1.0f));
      k.nx = Select(ok, dx / safe_d, Splat(1.0f));
      k.ny = Select(ok, dy / safe_d, zero);
      k.sep0 = sep;
      k.active = active;
      const f8 tx = -k.ny, ty = k.nx;
      const f8 kn = InvMassAlong(sc, a, k.nx, k.ny) + InvMassAlong(sc, b, k.nx, k.ny);
      const f8 kt = InvMassAlong(sc, a, tx, ty) + InvMassAlong(sc, b, tx, ty) +
                    sc.ii[a] * (k.ra * k.ra) + sc.ii[b] * (k.rb * k.rb);
      k.mass_n = InvOrZero(kn);
      k.mass_t = InvOrZero(kt);
      k.impulse_n = Select(active, sc.slot_n[slot], zero);
      k.impulse_t = Select(active, sc.slot_t[slot], zero);
      max_pen = Select(active, Max(max_pen, -sep), max_pen);  // as if skipped elsewhere
      sc.contacts.push_back(k);
    }
  }
  // Walls of the square arena: normals +x, -x, +y, -y from the body to the wall.
  const int wall_body = B;
  static constexpr float kWallNx[4] = {1, -1, 0, 0};
  static constexpr float kWallNy[4] = {0, 0, 1, -1};
  for (int a = 0; a < B; ++a) {
    for (int wall = 0; wall < 4; ++wall) {
      const int s = sc.num_pairs + a * 4 + wall;
      const f8 along = wall < 2 ? sc.px[a] * kWallNx[wall] : sc.py[a] * kWallNy[wall];
      const f8 sep = (p.arena - sc.radius[a]) - along;
      const m8 active = sep < margin;
      if (!Any(active)) {
        sc.slot_n[s] = zero;
        sc.slot_t[s] = zero;
        continue;
      }
      Contact k;
      k.a = a;
      k.b = wall_body;
      k.slot = s;
      k.ra = sc.radius[a];
      k.rb = 0.0f;
      k.nx = Splat(kWallNx[wall]);
      k.ny = Splat(kWallNy[wall]);
      k.sep0 = sep;
      k.active = active;
      k.mass_n = InvOrZero(InvMassAlong(sc, a, k.nx, k.ny));
      k.mass_t = InvOrZero(InvMassAlong(sc, a, -k.ny, k.nx) + sc.ii[a] * (k.ra * k.ra));
      k.impulse_n = Select(active, sc.slot_n[s], zero);
      k.impulse_t = Select(active, sc.slot_t[s], zero);
      max_pen = Select(active, Max(max_pen, -sep), max_pen);  // as if skipped elsewhere
      sc.contacts.push_back(k);
    }
  }
}

// Applies impulse (jn * n + jt * t) to b and its opposite to a, at the contact points.
// Lanes outside the contact keep their velocities exactly: adding a zero impulse is not a
// no-op in IEEE arithmetic (-0.0f - -0.0f is +0.0f), and such a lane must come out as if the
// pair had been skipped, which it is when no lane of the block is near it (the bits of an env
// must not depend on its block-mates or on the block width).
inline void ApplyContactImpulse(Scratch& sc, const Contact& k, f8 jn, f8 jt) {
  const f8 tx = -k.ny, ty = k.nx;
  const f8 ix = jn * k.nx + jt * tx;
  const f8 iy = jn * k.ny + jt * ty;
  const m8 on = k.active;
  ApplyLinear(sc, k.a, -ix, -iy, on);
  sc.w[k.a] = Select(on, sc.w[k.a] - sc.ii[k.a] * (k.ra * jt), sc.w[k.a]);
  ApplyLinear(sc, k.b, ix, iy, on);
  sc.w[k.b] = Select(on, sc.w[k.b] - sc.ii[k.b] * (k.rb * jt), sc.w[k.b]);
}

// --- Stage 2: warm start. ---
void WarmStart(Scratch& sc, const model::Model& m, const Params& p) {
  for (int i = 0; i < m.num_robots; ++i) {
    const f8 jf = sc.j_l[i] + sc.j_r[i];
    const f8 jw = (sc.j_r[i] - sc.j_l[i]) * p.half_track;
    sc.vx[i] += sc.im[i] * (jf * sc.c[i]);
    sc.vy[i] += sc.im[i] * (jf * sc.s[i]);
    sc.w[i] += sc.ii[i] * jw;
  }
  for (int l = 0; l < m.num_objects; ++l) {
    const int b = m.num_robots + l;
    sc.vx[b] += sc.im[b] * sc.j_fx[l];
    sc.vy[b] += sc.im[b] * sc.j_fy[l];
    sc.w[b] += sc.ii[b] * sc.j_fw[l];
  }
  for (const Contact& k : sc.contacts) ApplyContactImpulse(sc, k, k.impulse_n, k.impulse_t);
}

// Robot i: the two wheel motors (traction-limited), solved together and exactly.
//
// With accumulated wheel impulses (jl, jr) in the box [-lim, lim]^2 and wheel speed errors
// (eL, eR) = (u - ht w - target_l, u + ht w - target_r), increments (dl, dr) change the
// errors by K (dl, dr) with K = [[a, b], [b, a]], a = im + ht^2 ii, b = im - ht^2 ii: the sum
// dl + dr drives the forward mode (stiffness im), the difference the yaw mode (ht^2 ii). The
// new impulses minimise the convex g = 1/2 d.K d + d.e over the box: the unconstrained
// minimiser if it lies in the box, else the best of the four edges' clamped 1-D minimisers
// (the minimum of a convex function over a box it does not contain lies on an edge).
inline void ApplyWheels(Scratch& sc, int i, f8 dl, f8 dr, f8 ht) {
  const f8 du = sc.im[i] * (dl + dr);
  sc.vx[i] += du * sc.c[i];
  sc.vy[i] += du * sc.s[i];
  sc.w[i] += sc.ii[i] * (ht * (dr - dl));
}

inline void SolveRobot(Scratch& sc, int i, const Params& p) {
  const f8 c = sc.c[i], s = sc.s[i];
  const f8 im = sc.im[i], ht = p.half_track;
  const f8 kd = ht * ht * sc.ii[i];  // yaw-mode compliance of a wheel impulse
  const f8 ka = im + kd, kb = im - kd, inv_ka = 1.0f / ka;
  const f8 u = c * sc.vx[i] + s * sc.vy[i];
  const f8 el = u - ht * sc.w[i] - sc.target_l[i];
  const f8 er = u + ht * sc.w[i] - sc.target_r[i];
  const f8 jl = sc.j_l[i], jr = sc.j_r[i];
  const f8 lim = p.wheel_limit;
  const f8 dsum = -(el + er) / (2.0f * im);
  const f8 ddiff = (el - er) / (2.0f * kd);
  f8 best_l = jl + 0.5f * (dsum - ddiff);
  f8 best_r = jr + 0.5f * (dsum + ddiff);
  const m8 inside = (Abs(best_l) <= lim) & (Abs(best_r) <= lim);
  // Per block: lanes inside the box keep the interior solution either way, so skipping the
  // edges when every lane is inside changes no lane's bits.
  if (!Any(~inside)) {
    ApplyWheels(sc, i, best_l - jl, best_r - jr, ht);
    sc.j_l[i] = best_l;
    sc.j_r[i] = best_r;
    return;
  }
  auto cost = [&](f8 dl, f8 dr) {
    const f8 ds = dl + dr, dd = dr - dl;
    return 0.5f * (im * ds * ds + kd * dd * dd) + dl * el + dr * er;
  };
  f8 best_cost = Splat(__builtin_inff());
  f8 edge_l = best_l, edge_r = best_r;
  for (int side = 0; side < 2; ++side) {
    for (int end = 0; end < 2; ++end) {
      const f8 bound = end == 0 ? -lim : lim;
      f8 l, r;
      if (side == 0) {  // left wheel at its bound, right wheel free
        l = bound;
        r = Clamp(jr - (er + kb * (l - jl)) * inv_ka, -lim, lim);
      } else {
        r = bound;
        l = Clamp(jl - (el + kb * (r - jr)) * inv_ka, -lim, lim);
      }
      const f8 g = cost(l - jl, r - jr);
      const m8 better = g < best_cost;
      best_cost = Select(better, g, best_cost);
      edge_l = Select(better, l, edge_l);
      edge_r = Select(better, r, edge_r);
    }
  }
  best_l = Select(inside, best_l, edge_l);
  best_r = Select(inside, best_r, edge_r);
  ApplyWheels(sc, i, best_l - jl, best_r - jr, ht);
  sc.j_l[i] = best_l;
  sc.j_r[i] = best_r;
}

// Object l: Coulomb ground friction with stiction (linear disc limit, torsional limit).
inline void SolveGroundFriction(Scratch& sc, const model::Model& m, int l, float h) {
  const int b = m.num_robots + l;
  const f8 jx = sc.j_fx[l] - sc.mass[l] * sc.vx[b];
  const f8 jy = sc.j_fy[l] - sc.mass[l] * sc.vy[b];
  const f8 limit = sc.fric_f[l] * h;
  const f8 mag2 = jx * jx + jy * jy;
  const m8 over = mag2 > limit * limit;
  const f8 scale = Select(over, limit / Sqrt(Select(over, mag2, Splat(1.0f))), Splat(1.0f));
  const f8 nx = jx * scale, ny = jy * scale;
  sc.vx[b] += sc.im[b] * (nx - sc.j_fx[l]);
  sc.vy[b] += sc.im[b] * (ny - sc.j_fy[l]);
  sc.j_fx[l] = nx;
  sc.j_fy[l] = ny;
  const f8 tlim = sc.fric_t[l] * h;
  const f8 jw = Clamp(sc.j_fw[l] - sc.inertia[l] * sc.w[b], -tlim, tlim);
  sc.w[b] += sc.ii[b] * (jw - sc.j_fw[l]);
  sc.j_fw[l] = jw;
}

inline void SolveContact(Scratch& sc, Contact& k, const Params& p, bool use_bias) {
  const f8 zero{};
  const int a = k.a, b = k.b;
  // Current separation: start-of-sub-step value plus the relative displacement since then.
  const f8 sep = k.sep0 + ((sc.px[b] - sc.px0[b]) - (sc.px[a] - sc.px0[a])) * k.nx +
                 ((sc.py[b] - sc.py0[b]) - (sc.py[a] - sc.py0[a])) * k.ny;
  // Speculative (sep > 0): allow closing only as far as the gap. Penetrating: push out.
  const f8 push = use_bias ? Max(Min(sep + p.slop, zero) * (p.beta * p.inv_h), Splat(-p.max_corr))
                           : zero;
  const f8 bias = Select(sep > zero, sep * p.inv_h, push);
  {
    const f8 vn = (sc.vx[b] - sc.vx[a]) * k.nx + (sc.vy[b] - sc.vy[a]) * k.ny;
    const f8 jn = Select(k.active, Max(k.impulse_n - k.mass_n * (vn + bias), zero), zero);
    const f8 dj = jn - k.impulse_n;
    k.impulse_n = jn;
    ApplyContactImpulse(sc, k, dj, zero);
  }
  {
    const f8 tx = -k.ny, ty = k.nx;
    const f8 vt = (sc.vx[b] - sc.vx[a]) * tx + (sc.vy[b] - sc.vy[a]) * ty - k.rb * sc.w[b] -
                  k.ra * sc.w[a];
    const f8 lim = p.mu_c * k.impulse_n;
    const f8 jt = Clamp(k.impulse_t - k.mass_t * vt, -lim, lim);
    const f8 dj = jt - k.impulse_t;
    k.impulse_t = jt;
    ApplyContactImpulse(sc, k, zero, dj);
  }
}

// Order: motors, contacts, ground friction. Gauss-Seidel leaves the rows solved last most
// exactly satisfied. Ground friction last makes stiction exact: an object pushed below
// mu m g ends every iteration at rest (with friction first, the contacts solved after it
// left it creeping, 46 um over 10 s). Contacts after the motors: a motor solved last drove
// its robot back into what the contacts had just stopped it at (overlaps up to 12.6 mm);
// friction after the contacts only slows objects, which opens contacts rather than closing
// them. No-slip holds by construction in any order (see ApplyLinear).
void Iterate(Scratch& sc, const model::Model& m, const Params& p, bool use_bias) {
  for (int i = 0; i < m.num_robots; ++i) SolveRobot(sc, i, p);
  for (Contact& k : sc.contacts) SolveContact(sc, k, p, use_bias);
  for (int l = 0; l < m.num_objects; ++l) SolveGroundFriction(sc, m, l, p.h);
}

// cos and sin of a, for |a| <= 0.5: Taylor series to 7th order, exact to float precision.
inline void CosSinSmall(f8 a, f8& ca, f8& sa) {
  const f8 a2 = a * a;
  ca = 1.0f - a2 * (1.0f / 2 - a2 * (1.0f / 24 - a2 * (1.0f / 720)));
  sa = a * (1.0f - a2 * (1.0f / 6 - a2 * (1.0f / 120 - a2 * (1.0f / 5040))));
}

// cos and sin of any finite a, the same operations in every lane: reduce to [-pi, pi], take an
// eighth (|a / 8| <= 0.393, where the series is exact) and double the angle three times.
// Lanes with |a| <= 0.5 use the series directly (one rounding step instead of four).
inline void CosSin(f8 a, f8& ca, f8& sa) {
  CosSinSmall(a, ca, sa);
  const m8 large = Abs(a) > Splat(0.5f);
  if (!Any(large)) return;
  constexpr float kTwoPi = 6.28318530717958647692f;
  f8 turns = a * (1.0f / kTwoPi);
  for (int k = 0; k < kLanes; ++k) turns[k] = __builtin_rintf(turns[k]);
  f8 cb, sb;
  CosSinSmall((a - turns * kTwoPi) * 0.125f, cb, sb);
  for (int k = 0; k < 3; ++k) {
    const f8 c2 = cb * cb - sb * sb;
    sb = 2.0f * sb * cb;
    cb = c2;
  }
  ca = Select(large, cb, ca);
  sa = Select(large, sb, sa);
}

// --- Stage 4: integrate positions and headings.
//
// Positions: x += h v, which the speculative contacts assume (they let a gap close only as far
// as h v). For an object that friction alone decelerates during the sub-step, this backward
// Euler step misses displacement: friction brings its speed down linearly over the time t_f it
// acts (t_f = h while sliding, shorter in the sub-step it stops in), so it travels
// h v_end - dv_f t_f / 2 (dv_f = friction impulse / m, t_f = h |j_f| / (mu m g h)), about
// mu g h^2 / 2 more than h v_end per sub-step: a slide stopped short by about v0 h / 2 (34 %
// at 0.26 m/s, 96 % at 0.1 m/s). The term is added where the object carries no contact
// impulse (a push or a collision acts impulsively here, and a pushed object moves with its
// pusher), and is scaled down so that no speculative contact closes past touching.
// Headings: rotated by w h exactly (any angle) and renormalized; a robot's velocity turns with
// it (it has no sideways velocity), which keeps the no-slip condition exact after the update.
void Integrate(Scratch& sc, const model::Model& m, const Params& p) {
  const f8 zero{}, one = Splat(1.0f);
  const float h = p.h;
  const int N = m.num_robots;
  m8 sliding{};
  for (int l = 0; l < m.num_objects; ++l) {
    const int b = N + l;
    const f8 jmag = Sqrt(sc.j_fx[l] * sc.j_fx[l] + sc.j_fy[l] * sc.j_fy[l]);
    sliding |= jmag > zero;
    // t_f / (2 m) in units of h: |j| / (2 m limit), 0 on a frictionless floor.
    const f8 k = Splat(0.5f * h) * sc.im[b] * jmag * InvOrZero(sc.fric_f[l] * h);
    sc.dx_fric[l] = -k * sc.j_fx[l];
    sc.dy_fric[l] = -k * sc.j_fy[l];
    sc.scale_fric[l] = one;
  }
  // Per block: with no friction impulse in any lane every term is zero, whatever the scale.
  if (Any(sliding)) {
    for (const Contact& k : sc.contacts) {
      const int a = k.a, b = k.b;
      const bool a_obj = a >= N && a < sc.num_bodies, b_obj = b >= N && b < sc.num_bodies;
      if (!a_obj && !b_obj) continue;
      const m8 pushed = k.active & (k.impulse_n > zero);
      const f8 dax = a_obj ? sc.dx_fric[a - N] : zero, day = a_obj ? sc.dy_fric[a - N] : zero;
      const f8 dbx = b_obj ? sc.dx_fric[b - N] : zero, dby = b_obj ? sc.dy_fric[b - N] : zero;
      // Separation after x += h v, and how much the friction terms would close it further.
      const f8 sep = k.sep0 + h * ((sc.vx[b] - sc.vx[a]) * k.nx + (sc.vy[b] - sc.vy[a]) * k.ny);
      const f8 closing = (dax - dbx) * k.nx + (day - dby) * k.ny;
      const m8 limited = k.active & (closing > zero) & (sep < closing);
      const f8 fit = Select(limited, Max(sep, zero) / Select(limited, closing, one), one);
      const f8 scale = Select(pushed, zero, fit);
      if (a_obj) sc.scale_fric[a - N] = Min(sc.scale_fric[a - N], scale);
      if (b_obj) sc.scale_fric[b - N] = Min(sc.scale_fric[b - N], scale);
    }
  }
  for (int b = 0; b < sc.num_bodies; ++b) {
    sc.px[b] += h * sc.vx[b];
    sc.py[b] += h * sc.vy[b];
  }
  for (int l = 0; l < m.num_objects; ++l) {
    const int b = N + l;
    sc.px[b] += sc.scale_fric[l] * sc.dx_fric[l];
    sc.py[b] += sc.scale_fric[l] * sc.dy_fric[l];
    const f8 jw = sc.j_fw[l];
    const f8 dth = Splat(-0.5f * h) * sc.ii[b] * jw * Abs(jw) * InvOrZero(sc.fric_t[l] * h);
    sc.th[l] += h * sc.w[b] + sc.scale_fric[l] * dth;
  }
  for (int i = 0; i < N; ++i) {
    f8 ca, sa;
    CosSin(h * sc.w[i], ca, sa);
    const f8 c = sc.c[i] * ca - sc.s[i] * sa;
    const f8 s = sc.s[i] * ca + sc.c[i] * sa;
    const f8 inv = 1.0f / Sqrt(c * c + s * s);
    const f8 u = sc.c[i] * sc.vx[i] + sc.s[i] * sc.vy[i];
    sc.c[i] = c * inv;
    sc.s[i] = s * inv;
    sc.vx[i] = u * sc.c[i];
    sc.vy[i] = u * sc.s[i];
  }
}

void LoadBlock(const model::Model& m, const BatchState& st, int block, Scratch& sc) {
  const std::size_t P = st.padded_envs();
  const std::size_t off = static_cast<std::size_t>(block) * kLanes;
  const f8 zero{};
  for (int i = 0; i < m.num_robots; ++i) {
    const std::size_t k = i * P + off;
    sc.px[i] = Load(&st.rx[k]);
    sc.py[i] = Load(&st.ry[k]);
    sc.w[i] = Load(&st.rw[k]);
    sc.c[i] = Load(&st.rc[k]);
    sc.s[i] = Load(&st.rs[k]);
    // A robot's velocity lies along its heading (no-slip); a state set from outside with a
    // sideways component loses it here, as its wheels would take it.
    const f8 u = sc.c[i] * Load(&st.rvx[k]) + sc.s[i] * Load(&st.rvy[k]);
    sc.vx[i] = u * sc.c[i];
    sc.vy[i] = u * sc.s[i];
    sc.im[i] = Splat(m.robot_inv_mass);
    sc.ii[i] = Splat(m.robot_inv_inertia);
    sc.radius[i] = m.robot_radius_m;
    const f8 v = Load(&st.cmd_v[k]), w = Load(&st.cmd_w[k]);
    sc.target_l[i] = v - m.half_track_m * w;
    sc.target_r[i] = v + m.half_track_m * w;
    sc.j_l[i] = Load(&st.imp_wheel_l[k]);
    sc.j_r[i] = Load(&st.imp_wheel_r[k]);
  }
  for (int l = 0; l < m.num_objects; ++l) {
    const std::size_t k = l * P + off;
    const int b = m.num_robots + l;
    sc.px[b] = Load(&st.ox[k]);
    sc.py[b] = Load(&st.oy[k]);
    sc.vx[b] = Load(&st.ovx[k]);
    sc.vy[b] = Load(&st.ovy[k]);
    sc.w[b] = Load(&st.ow[k]);
    sc.th[l] = Load(&st.oth[k]);
    sc.im[b] = Load(&st.o_inv_mass[k]);
    sc.ii[b] = Load(&st.o_inv_inertia[k]);
    sc.mass[l] = 1.0f / sc.im[b];
    sc.inertia[l] = 1.0f / sc.ii[b];
    sc.fric_f[l] = Load(&st.o_fric_force[k]);
    sc.fric_t[l] = Load(&st.o_fric_torque[k]);
    sc.radius[b] = m.object_radius_m;
    sc.j_fx[l] = Load(&st.imp_fric_x[k]);
    sc.j_fy[l] = Load(&st.imp_fric_y[k]);
    sc.j_fw[l] = Load(&st.imp_fric_w[k]);
  }
  const int wall = m.num_bodies;
  sc.px[wall] = sc.py[wall] = sc.vx[wall] = sc.vy[wall] = sc.w[wall] = zero;
  sc.px0[wall] = sc.py0[wall] = sc.im[wall] = sc.ii[wall] = zero;
  for (int p = 0; p < sc.num_pairs; ++p) {
    sc.slot_n[p] = Load(&st.imp_pair_n[p * P + off]);
    sc.slot_t[p] = Load(&st.imp_pair_t[p * P + off]);
  }
  for (int q = 0; q < m.num_bodies * 4; ++q) {
    sc.slot_n[sc.num_pairs + q] = Load(&st.imp_wall_n[q * P + off]);
    sc.slot_t[sc.num_pairs + q] = Load(&st.imp_wall_t[q * P + off]);
  }
}

void StoreBack(const model::Model& m, BatchState& st, int block, const Scratch& sc) {
  const std::size_t P = st.padded_envs();
  const std::size_t off = static_cast<std::size_t>(block) * kLanes;
  for (int i = 0; i < m.num_robots; ++i) {
    const std::size_t k = i * P + off;
    Store(&st.rx[k], sc.px[i]);
    Store(&st.ry[k], sc.py[i]);
    Store(&st.rvx[k], sc.vx[i]);
    Store(&st.rvy[k], sc.vy[i]);
    Store(&st.rw[k], sc.w[i]);
    Store(&st.rc[k], sc.c[i]);
    Store(&st.rs[k], sc.s[i]);
    Store(&st.imp_wheel_l[k], sc.j_l[i]);
    Store(&st.imp_wheel_r[k], sc.j_r[i]);
  }
  for (int l = 0; l < m.num_objects; ++l) {
    const std::size_t k = l * P + off;
    const int b = m.num_robots + l;
    Store(&st.ox[k], sc.px[b]);
    Store(&st.oy[k], sc.py[b]);
    Store(&st.ovx[k], sc.vx[b]);
    Store(&st.ovy[k], sc.vy[b]);
    Store(&st.ow[k], sc.w[b]);
    Store(&st.oth[k], sc.th[l]);
    Store(&st.imp_fric_x[k], sc.j_fx[l]);
    Store(&st.imp_fric_y[k], sc.j_fy[l]);
    Store(&st.imp_fric_w[k], sc.j_fw[l]);
  }
  for (int p = 0; p < sc.num_pairs; ++p) {
    Store(&st.imp_pair_n[p * P + off], sc.slot_n[p]);
    Store(&st.imp_pair_t[p * P + off], sc.slot_t[p]);
  }
  for (int q = 0; q < m.num_bodies * 4; ++q) {
    Store(&st.imp_wall_n[q * P + off], sc.slot_n[sc.num_pairs + q]);
    Store(&st.imp_wall_t[q * P + off], sc.slot_t[sc.num_pairs + q]);
  }
}

// Task layer (paper eq. 1): r_l = w_l . (z*_l - z_l) / ||z*_l - z_l||, and delivery
// ||z_l - z*_l|| <= D, evaluated on the state at the end of the control step. At the goal
// centre itself the direction is undefined and r_l = 0.
void TaskLayer(const model::Model& m, BatchState& st, int block, const Scratch& sc) {
  const std::size_t P = st.padded_envs();
  const std::size_t off = static_cast<std::size_t>(block) * kLanes;
  const f8 zero{};
  for (int l = 0; l < m.num_objects; ++l) {
    const std::size_t k = l * P + off;
    const int b = m.num_robots + l;
    const f8 dx = Load(&st.gx[k]) - sc.px[b];
    const f8 dy = Load(&st.gy[k]) - sc.py[b];
    const f8 d = Sqrt(dx * dx + dy * dy);
    const m8 ok = d > Splat(1e-9f);
    const f8 r = Select(ok, (sc.vx[b] * dx + sc.vy[b] * dy) / Select(ok, d, Splat(1.0f)), zero);
    Store(&st.reward_[k], r);
    const m8 del = d <= Splat(m.goal_radius_m);
    for (int e = 0; e < kLanes; ++e) st.delivered_[k + e] = del[e] ? 1 : 0;
  }
}

bool AllFinite(const Scratch& sc) {
  // x - x is 0 for finite x and NaN for NaN or +-inf.
  m8 bad{};
  for (int b = 0; b < sc.num_bodies; ++b) {
    for (const f8* v : {&sc.px[b], &sc.py[b], &sc.vx[b], &sc.vy[b], &sc.w[b]}) {
      bad |= ((*v - *v) != f8{});
    }
  }
  return !Any(bad);
}

}  // namespace

bool StepBlock(const model::Model& m, BatchState& st, int block, Scratch& sc) {
  Params p;
  p.h = m.substep_dt_s;
  p.inv_h = 1.0f / p.h;
  p.half_track = Splat(m.half_track_m);
  p.wheel_limit = Splat(m.wheel_force_max_n * p.h);
  p.margin = m.speculative_margin_m;
  p.slop = m.contact_slop_m;
  p.beta = m.position_correction;
  p.max_corr = m.max_correction_speed_mps;
  p.mu_c = m.contact_friction;
  p.arena = m.arena_half_extent_m;

  LoadBlock(m, st, block, sc);
  f8 max_pen{};
  for (int sub = 0; sub < m.substeps; ++sub) {
    Collide(sc, p, max_pen);
    for (int b = 0; b < sc.num_bodies; ++b) {
      sc.px0[b] = sc.px[b];
      sc.py0[b] = sc.py[b];
    }
    WarmStart(sc, m, p);
    for (int it = 0; it < m.solver_iterations; ++it) Iterate(sc, m, p, /*use_bias=*/true);
    Integrate(sc, m, p);
    for (int it = 0; it < m.relax_iterations; ++it) Iterate(sc, m, p, /*use_bias=*/false);
    // Lanes outside a contact store +0, as a skipped pair does, whatever the solver made of
    // their unused impulses.
    for (const Contact& k : sc.contacts) {
      sc.slot_n[k.slot] = Select(k.active, k.impulse_n, f8{});
      sc.slot_t[k.slot] = Select(k.active, k.impulse_t, f8{});
    }
  }
  StoreBack(m, st, block, sc);
  TaskLayer(m, st, block, sc);
  Store(&st.max_pen[static_cast<std::size_t>(block) * kLanes], max_pen);
  return AllFinite(sc);
}

}  // namespace sim::detail
