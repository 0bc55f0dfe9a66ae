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
//     most F_push/2 of traction, so a robot pushing something too heavy stalls;
//   - robot lateral no-slip at the axle (unbounded);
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
    : num_bodies(m.num_bodies), num_pairs(m.num_bodies * (m.num_bodies - 1) / 2) {
  const std::size_t B = m.num_bodies + 1;  // + the static wall body
  for (std::vector<f8>* v : {&px, &py, &px0, &py0, &vx, &vy, &w, &im, &ii}) v->assign(B, f8{});
  radius.assign(B, 0.0f);
  const std::size_t N = m.num_robots, M = m.num_objects;
  for (std::vector<f8>* v : {&c, &s, &target_l, &target_r, &j_l, &j_r, &j_lat}) v->assign(N, f8{});
  for (std::vector<f8>* v : {&mass, &inertia, &fric_f, &fric_t, &j_fx, &j_fy, &j_fw, &th}) {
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
  f8 half_track, wheel_mass, wheel_limit, lateral_mass;
  float margin, slop, beta, max_corr, mu_c, arena;
};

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
      const f8 kn = sc.im[a] + sc.im[b];
      const f8 kt = kn + sc.ii[a] * (k.ra * k.ra) + sc.ii[b] * (k.rb * k.rb);
      k.mass_n = 1.0f / kn;
      k.mass_t = 1.0f / kt;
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
      k.mass_n = 1.0f / sc.im[a];
      k.mass_t = 1.0f / (sc.im[a] + sc.ii[a] * (k.ra * k.ra));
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
  sc.vx[k.a] = Select(on, sc.vx[k.a] - sc.im[k.a] * ix, sc.vx[k.a]);
  sc.vy[k.a] = Select(on, sc.vy[k.a] - sc.im[k.a] * iy, sc.vy[k.a]);
  sc.w[k.a] = Select(on, sc.w[k.a] - sc.ii[k.a] * (k.ra * jt), sc.w[k.a]);
  sc.vx[k.b] = Select(on, sc.vx[k.b] + sc.im[k.b] * ix, sc.vx[k.b]);
  sc.vy[k.b] = Select(on, sc.vy[k.b] + sc.im[k.b] * iy, sc.vy[k.b]);
  sc.w[k.b] = Select(on, sc.w[k.b] - sc.ii[k.b] * (k.rb * jt), sc.w[k.b]);
}

// --- Stage 2: warm start. ---
void WarmStart(Scratch& sc, const model::Model& m, const Params& p) {
  for (int i = 0; i < m.num_robots; ++i) {
    const f8 jf = sc.j_l[i] + sc.j_r[i];
    const f8 jw = (sc.j_r[i] - sc.j_l[i]) * p.half_track;
    sc.vx[i] += sc.im[i] * (jf * sc.c[i] - sc.j_lat[i] * sc.s[i]);
    sc.vy[i] += sc.im[i] * (jf * sc.s[i] + sc.j_lat[i] * sc.c[i]);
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

// Robot i: lateral no-slip, then the two wheel motors (traction-limited).
inline void SolveRobot(Scratch& sc, int i, const Params& p) {
  const f8 c = sc.c[i], s = sc.s[i];
  {
    const f8 v_lat = c * sc.vy[i] - s * sc.vx[i];
    const f8 dj = -v_lat * p.lateral_mass;
    sc.j_lat[i] += dj;
    sc.vx[i] -= sc.im[i] * (dj * s);
    sc.vy[i] += sc.im[i] * (dj * c);
  }
  const f8 lim = p.wheel_limit;
  for (int side = 0; side < 2; ++side) {
    // Left wheel sits at +half_track (body y), so its ground speed is v - half_track * w.
    const f8 sign = Splat(side == 0 ? -1.0f : 1.0f);
    f8& j = side == 0 ? sc.j_l[i] : sc.j_r[i];
    const f8 target = side == 0 ? sc.target_l[i] : sc.target_r[i];
    const f8 v_wheel = c * sc.vx[i] + s * sc.vy[i] + sign * p.half_track * sc.w[i];
    const f8 j_new = Clamp(j - p.wheel_mass * (v_wheel - target), -lim, lim);
    const f8 dj = j_new - j;
    j = j_new;
    sc.vx[i] += sc.im[i] * (dj * c);
    sc.vy[i] += sc.im[i] * (dj * s);
    sc.w[i] += sc.ii[i] * (sign * p.half_track * dj);
  }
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

// Robots last: Gauss-Seidel leaves the constraints solved last most exactly satisfied, and
// "no lateral slip" must hold at the end of the step even for a robot pressed by contacts
// (solved first, contacts left robots sliding sideways at up to 0.1 m/s in pile-ups).
void Iterate(Scratch& sc, const model::Model& m, const Params& p, bool use_bias) {
  for (int l = 0; l < m.num_objects; ++l) SolveGroundFriction(sc, m, l, p.h);
  for (Contact& k : sc.contacts) SolveContact(sc, k, p, use_bias);
  for (int i = 0; i < m.num_robots; ++i) SolveRobot(sc, i, p);
}

// --- Stage 4: integrate positions; headings rotate by w h (Taylor series to 7th order,
// exact to float precision for |w h| < 0.5, then renormalized). ---
void Integrate(Scratch& sc, const model::Model& m, float h) {
  for (int b = 0; b < sc.num_bodies; ++b) {
    sc.px[b] += h * sc.vx[b];
    sc.py[b] += h * sc.vy[b];
  }
  for (int i = 0; i < m.num_robots; ++i) {
    const f8 a = h * sc.w[i];
    const f8 a2 = a * a;
    const f8 ca = 1.0f - a2 * (1.0f / 2 - a2 * (1.0f / 24 - a2 * (1.0f / 720)));
    const f8 sa = a * (1.0f - a2 * (1.0f / 6 - a2 * (1.0f / 120 - a2 * (1.0f / 5040))));
    const f8 c = sc.c[i] * ca - sc.s[i] * sa;
    const f8 s = sc.s[i] * ca + sc.c[i] * sa;
    const f8 inv = 1.0f / Sqrt(c * c + s * s);
    sc.c[i] = c * inv;
    sc.s[i] = s * inv;
  }
  for (int l = 0; l < m.num_objects; ++l) sc.th[l] += h * sc.w[m.num_robots + l];
}

void LoadBlock(const model::Model& m, const BatchState& st, int block, Scratch& sc) {
  const std::size_t P = st.padded_envs();
  const std::size_t off = static_cast<std::size_t>(block) * kLanes;
  const f8 zero{};
  for (int i = 0; i < m.num_robots; ++i) {
    const std::size_t k = i * P + off;
    sc.px[i] = Load(&st.rx[k]);
    sc.py[i] = Load(&st.ry[k]);
    sc.vx[i] = Load(&st.rvx[k]);
    sc.vy[i] = Load(&st.rvy[k]);
    sc.w[i] = Load(&st.rw[k]);
    sc.c[i] = Load(&st.rc[k]);
    sc.s[i] = Load(&st.rs[k]);
    sc.im[i] = Splat(m.robot_inv_mass);
    sc.ii[i] = Splat(m.robot_inv_inertia);
    sc.radius[i] = m.robot_radius_m;
    const f8 v = Load(&st.cmd_v[k]), w = Load(&st.cmd_w[k]);
    sc.target_l[i] = v - m.half_track_m * w;
    sc.target_r[i] = v + m.half_track_m * w;
    sc.j_l[i] = Load(&st.imp_wheel_l[k]);
    sc.j_r[i] = Load(&st.imp_wheel_r[k]);
    sc.j_lat[i] = Load(&st.imp_lateral[k]);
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
    Store(&st.imp_lateral[k], sc.j_lat[i]);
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
  p.wheel_mass = Splat(1.0f / (m.robot_inv_mass +
                               m.half_track_m * m.half_track_m * m.robot_inv_inertia));
  p.wheel_limit = Splat(m.wheel_force_max_n * p.h);
  p.lateral_mass = Splat(m.robot_mass_kg);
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
    Integrate(sc, m, p.h);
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
