#pragma once
// Bitwise fingerprints of single environments, for tests that compare runs env by env
// (thread counts, floating-point modes, block widths). Unlike sim::StateHash these cover every
// stored per-env field, warm-start impulses of the walls and the last step's commands and
// penetration included, and they hash the bytes: -0.0f and +0.0f differ.

#include <cstdint>

#include "sim/batch_state.h"
#include "sim/fnv1a.h"

namespace sim::testing {

using EnvHasher = sim::Fnv1a;

/// FNV-1a over every stored field of env `e` (padding envs work too).
inline std::uint64_t EnvHash(const BatchState& s, int e) {
  EnvHasher f;
  const std::size_t P = s.padded_envs();
  for (int i = 0; i < s.num_robots(); ++i) {
    const std::size_t k = s.R(e, i);
    for (const AlignedVector<float>* v :
         {&s.rx, &s.ry, &s.rc, &s.rs, &s.rvx, &s.rvy, &s.rw, &s.cmd_v, &s.cmd_w, &s.imp_wheel_l,
          &s.imp_wheel_r}) {
      f.Add((*v)[k]);
    }
    f.Add(s.cmd_d[k]);
  }
  for (int l = 0; l < s.num_objects(); ++l) {
    const std::size_t k = s.R(e, l);
    for (const AlignedVector<float>* v :
         {&s.ox, &s.oy, &s.oth, &s.ovx, &s.ovy, &s.ow, &s.o_inv_mass, &s.o_inv_inertia,
          &s.o_fric_force, &s.o_fric_torque, &s.gx, &s.gy, &s.imp_fric_x, &s.imp_fric_y,
          &s.imp_fric_w, &s.reward_}) {
      f.Add((*v)[k]);
    }
    f.Add(s.oclass[k]);
    f.Add(s.delivered_[k]);
    f.Add(s.final_delivered_[k]);
  }
  for (const AlignedVector<float>* v :
       {&s.imp_pair_n, &s.imp_pair_t, &s.imp_wall_n, &s.imp_wall_t}) {
    for (std::size_t q = 0; q < v->size() / P; ++q) f.Add((*v)[q * P + e]);
  }
  f.Add(s.t[e]);
  f.Add(s.episode[e]);
  f.Add(s.fallbacks[e]);
  f.Add(s.ep_seed[e]);
  f.Add(s.done_[e]);
  f.Add(s.max_pen[e]);
  return f.value();
}

}  // namespace sim::testing
