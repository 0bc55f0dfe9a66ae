#pragma once
// The physics of one block of kLanes environments over one control step (internal).

#include <vector>

#include "model/model.h"
#include "sim/batch_state.h"
#include "sim/detail/simd.h"

namespace sim::detail {

/// A contact between body a and body b (b == num_bodies: the static arena wall).
struct Contact {
  int a, b;
  int slot;         ///< Warm-start slot: pair index, or num_pairs + body * 4 + wall.
  float ra, rb;     ///< Radii (rb = 0 for a wall).
  f8 nx, ny;        ///< Unit normal from a to b.
  f8 sep0;          ///< Separation at the start of the sub-step (< 0: penetration).
  f8 mass_n, mass_t;  ///< Effective masses (0 where the bodies cannot move along the row).
  f8 impulse_n, impulse_t;
  m8 active;        ///< Lanes where the bodies are within the speculative margin.
};

/// Working memory for one thread: the block's bodies, constraints and contacts.
struct Scratch {
  explicit Scratch(const model::Model& m);
  int num_bodies, num_pairs, num_robots;
  // Bodies (robots, then objects, then one static body for the walls).
  std::vector<f8> px, py, px0, py0, vx, vy, w, im, ii;
  std::vector<float> radius;
  // Robots: heading, wheel targets, accumulated impulses.
  std::vector<f8> c, s, target_l, target_r, j_l, j_r;
  // Objects: mass, inertia, friction limits, accumulated friction impulses, angle.
  std::vector<f8> mass, inertia, fric_f, fric_t, j_fx, j_fy, j_fw, th;
  // Objects: displacement of the sub-step that backward Euler misses while friction alone
  // decelerates the object (see Integrate in solver.cpp).
  std::vector<f8> dx_fric, dy_fric, scale_fric;
  // Warm-start impulses of all contact slots.
  std::vector<f8> slot_n, slot_t;
  std::vector<Contact> contacts;
};

/// Advances environments [block*kLanes, block*kLanes + kLanes) by one control step (all
/// sub-steps) using the commands in state.cmd_v / cmd_w, then evaluates the task layer
/// (delivery flags and rewards). Returns true if every value stayed finite.
bool StepBlock(const model::Model& m, BatchState& state, int block, Scratch& scratch);

}  // namespace sim::detail
