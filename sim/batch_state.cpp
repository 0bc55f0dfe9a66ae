#include "sim/batch_state.h"

#include <cmath>
#include <stdexcept>
#include <string>

#include "sim/detail/solver.h"
#include "sim/fnv1a.h"

namespace sim {

BatchState::BatchState(const model::Model& model, const BatchOptions& options)
    : num_envs_(options.num_envs),
      padded_(0),
      num_robots_(model.num_robots),
      num_objects_(model.num_objects),
      seed_(options.seed),
      fingerprint_(model.fingerprint) {
  if (options.num_envs < 1) {
    throw std::invalid_argument("BatchState: num_envs must be >= 1 (got " +
                                std::to_string(options.num_envs) + ")");
  }
  padded_ = (num_envs_ + kLanes - 1) / kLanes * kLanes;
  const std::size_t P = padded_;
  const std::size_t N = num_robots_, M = num_objects_;
  const std::size_t B = N + M;
  const std::size_t pairs = B * (B - 1) / 2;
  for (AlignedVector<float>* v : {&rx, &ry, &rc, &rs, &rvx, &rvy, &rw, &cmd_v, &cmd_w,
                                  &imp_wheel_l, &imp_wheel_r}) {
    v->assign(N * P, 0.0f);
  }
  for (AlignedVector<float>* v : {&ox, &oy, &oth, &ovx, &ovy, &ow, &o_inv_mass, &o_inv_inertia,
                                  &o_fric_force, &o_fric_torque, &gx, &gy, &imp_fric_x,
                                  &imp_fric_y, &imp_fric_w, &reward_}) {
    v->assign(M * P, 0.0f);
  }
  rc.assign(N * P, 1.0f);
  cmd_d.assign(N * P, -1);
  oclass.assign(M * P, 0);
  delivered_.assign(M * P, 0);
  final_delivered_.assign(M * P, 0);
  imp_pair_n.assign(pairs * P, 0.0f);
  imp_pair_t.assign(pairs * P, 0.0f);
  imp_wall_n.assign(B * 4 * P, 0.0f);
  imp_wall_t.assign(B * 4 * P, 0.0f);
  t.assign(P, 0);
  episode.assign(P, -1);
  fallbacks.assign(P, 0);
  ep_seed.assign(P, 0);
  done_.assign(P, 0);
  max_pen.assign(P, 0.0f);
  rng.resize(P);
  for (std::size_t e = 0; e < P; ++e) rng[e] = Pcg32(DeriveSeed(options.seed, e));
}

BatchState::~BatchState() = default;
BatchState::BatchState(BatchState&&) noexcept = default;
BatchState& BatchState::operator=(BatchState&&) noexcept = default;

void BatchState::CheckModel(const model::Model& model) const {
  if (model.fingerprint != fingerprint_ || model.num_robots != num_robots_ ||
      model.num_objects != num_objects_) {
    throw std::logic_error("BatchState was created for a different model (scenario '" +
                           model.spec.name + "' does not match)");
  }
}

double BatchState::robot_theta(int env, int i) const {
  return std::atan2(static_cast<double>(rs[R(env, i)]), static_cast<double>(rc[R(env, i)]));
}

std::uint64_t StateHash(const BatchState& s) {
  Fnv1a f;
  for (int e = 0; e < s.num_envs(); ++e) {
    for (int i = 0; i < s.num_robots(); ++i) {
      const std::size_t k = s.R(e, i);
      for (const AlignedVector<float>* v : {&s.rx, &s.ry, &s.rc, &s.rs, &s.rvx, &s.rvy, &s.rw,
                                            &s.imp_wheel_l, &s.imp_wheel_r}) {
        f.Add((*v)[k]);
      }
    }
    for (int l = 0; l < s.num_objects(); ++l) {
      const std::size_t k = s.R(e, l);
      for (const AlignedVector<float>* v : {&s.ox, &s.oy, &s.oth, &s.ovx, &s.ovy, &s.ow, &s.gx,
                                            &s.gy, &s.reward_, &s.imp_fric_x, &s.imp_fric_y,
                                            &s.imp_fric_w}) {
        f.Add((*v)[k]);
      }
      f.Add(s.delivered_[k]);
      f.Add(s.oclass[k]);
    }
    const std::size_t pairs = s.imp_pair_n.size() / s.padded_envs();
    for (std::size_t p = 0; p < pairs; ++p) {
      f.Add(s.imp_pair_n[p * s.padded_envs() + e]);
      f.Add(s.imp_pair_t[p * s.padded_envs() + e]);
    }
    f.Add(s.t[e]);
    f.Add(s.episode[e]);
    f.Add(s.ep_seed[e]);
  }
  return f.value();
}

}  // namespace sim
