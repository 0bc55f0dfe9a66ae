#include "sim/step.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "sim/detail/solver.h"
#include "sim/fp_env.h"
#include "sim/layout.h"

namespace sim {
namespace {

// Rejects bad commands before anything is stepped, so a throwing Step changes nothing. This
// runs on the caller's thread alone, so the common case is two branch-free scans that the
// compiler vectorizes (one over the discrete actions, one over all continuous values, used
// or not); only a batch that fails them takes the slow path that decides and names the
// culprit (a NaN left in an unused continuous slot is fine, it is just slower).
bool NotFinite(float x) { return !(std::abs(x) <= std::numeric_limits<float>::max()); }

bool CommandBad(int d, float v, float w) {
  return d >= kNumDiscreteActions || (d < 0 && (NotFinite(v) || NotFinite(w)));
}

bool MaybeBad(const Actions& a) {
  const std::size_t n = a.discrete.size();
  unsigned bad = 0;
  for (std::size_t k = 0; k < n; ++k) bad |= a.discrete[k] >= kNumDiscreteActions;
  for (std::size_t k = 0; k < n; ++k) {
    // Both sides always evaluated (no branch), so the loop vectorizes.
    bad |= static_cast<unsigned>(NotFinite(a.v_mps[k])) | NotFinite(a.omega_radps[k]);
  }
  return bad != 0;
}

void ValidateCommands(const BatchState& s, const Actions& a) {
  if (a.num_robots != s.num_robots() || a.padded_envs != s.padded_envs()) {
    throw std::logic_error("Step: actions were made for a different batch");
  }
  if (!MaybeBad(a)) return;
  for (int i = 0; i < s.num_robots(); ++i) {
    for (int e = 0; e < s.padded_envs(); ++e) {
      const std::size_t k = s.R(e, i);
      const int d = a.discrete[k];
      if (d >= kNumDiscreteActions) {
        throw std::invalid_argument("Step: env " + std::to_string(e) + " robot " +
                                    std::to_string(i) + ": discrete action " +
                                    std::to_string(d) + " out of range [0, 9)");
      }
      if (CommandBad(d, a.v_mps[k], a.omega_radps[k])) {
        throw std::invalid_argument("Step: env " + std::to_string(e) + " robot " +
                                    std::to_string(i) + ": command (v, omega) = (" +
                                    std::to_string(a.v_mps[k]) + ", " +
                                    std::to_string(a.omega_radps[k]) + ") is not finite");
      }
    }
  }
}

// Every real env must be inside an episode (same two-speed scan as the commands).
void ValidateEpisodes(const model::Model& m, const BatchState& s) {
  bool any_bad = false;
  for (int e = 0; e < s.num_envs(); ++e) {
    any_bad |= static_cast<int>(s.episode[e] < 0) | (s.t[e] >= m.episode_steps);
  }
  if (!any_bad) return;
  for (int e = 0; e < s.num_envs(); ++e) {
    if (s.episode[e] < 0) {
      throw std::logic_error("Step: env " + std::to_string(e) +
                             " was never reset (call ResetAll first)");
    }
    if (s.t[e] >= m.episode_steps) {
      throw std::logic_error("Step: env " + std::to_string(e) +
                             " has ended its episode; reset it (ResetDone) or use auto_reset");
    }
  }
}

// The nine discrete actions after the limits: computed once per Step instead of per robot.
struct DiscreteTable {
  explicit DiscreteTable(const model::Model& m) {
    for (int d = 0; d < kNumDiscreteActions; ++d) {
      limited[d] = ApplyLimits(m, DiscreteCommand(m, d));
    }
  }
  Command limited[kNumDiscreteActions];
};

// Commands of envs [begin, end) -> limited (v, omega), written to the state ("applied").
void ApplyCommands(const model::Model& m, BatchState& s, const Actions& a,
                   const DiscreteTable& table, int begin, int end) {
  for (int i = 0; i < s.num_robots(); ++i) {
    for (int e = begin; e < end; ++e) {
      const std::size_t k = s.R(e, i);
      const int d = a.discrete[k];
      const Command c =
          d >= 0 ? table.limited[d] : ApplyLimits(m, Command{a.v_mps[k], a.omega_radps[k]});
      s.cmd_v[k] = c.v_mps;
      s.cmd_w[k] = c.omega_radps;
      s.cmd_d[k] = static_cast<std::int8_t>(d);
    }
  }
}

void ClearEnvDynamics(BatchState& s, int env) {
  const int N = s.num_robots(), M = s.num_objects();
  for (int i = 0; i < N; ++i) {
    const std::size_t k = s.R(env, i);
    s.rvx[k] = s.rvy[k] = s.rw[k] = 0.0f;
    s.cmd_v[k] = s.cmd_w[k] = 0.0f;
    s.cmd_d[k] = -1;
    s.imp_wheel_l[k] = s.imp_wheel_r[k] = 0.0f;
  }
  for (int l = 0; l < M; ++l) {
    const std::size_t k = s.R(env, l);
    s.ovx[k] = s.ovy[k] = s.ow[k] = s.oth[k] = 0.0f;
    s.imp_fric_x[k] = s.imp_fric_y[k] = s.imp_fric_w[k] = 0.0f;
    s.reward_[k] = 0.0f;
  }
  const std::size_t P = s.padded_envs();
  for (std::size_t q = 0; q < s.imp_pair_n.size() / P; ++q) {
    s.imp_pair_n[q * P + env] = s.imp_pair_t[q * P + env] = 0.0f;
  }
  for (std::size_t q = 0; q < s.imp_wall_n.size() / P; ++q) {
    s.imp_wall_n[q * P + env] = s.imp_wall_t[q * P + env] = 0.0f;
  }
}

void RequireFinite(const std::vector<double>& v, const char* field) {
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (!std::isfinite(v[i])) {
      throw std::invalid_argument(std::string("SetConfiguration: ") + field + "[" +
                                  std::to_string(i) + "] is not finite");
    }
  }
}

void RequireSize(std::size_t got, int want, const char* field) {
  if (got != static_cast<std::size_t>(want)) {
    throw std::invalid_argument(std::string("SetConfiguration: ") + field + " has " +
                                std::to_string(got) + " entries, the model has " +
                                std::to_string(want));
  }
}

// Writes a configuration into env and starts its episode (t = 0).
void StartEpisode(const model::Model& m, BatchState& s, int env, const Configuration& c) {
  ClearEnvDynamics(s, env);
  for (int i = 0; i < m.num_robots; ++i) {
    const std::size_t k = s.R(env, i);
    s.rx[k] = static_cast<float>(c.robot_x[i]);
    s.ry[k] = static_cast<float>(c.robot_y[i]);
    s.rc[k] = static_cast<float>(std::cos(c.robot_theta[i]));
    s.rs[k] = static_cast<float>(std::sin(c.robot_theta[i]));
  }
  for (int l = 0; l < m.num_objects; ++l) {
    const std::size_t k = s.R(env, l);
    const int cls = static_cast<int>(c.classes[l]);
    s.ox[k] = static_cast<float>(c.object_x[l]);
    s.oy[k] = static_cast<float>(c.object_y[l]);
    s.gx[k] = static_cast<float>(c.goal_x[l]);
    s.gy[k] = static_cast<float>(c.goal_y[l]);
    s.oclass[k] = static_cast<std::uint8_t>(cls);
    s.o_inv_mass[k] = m.class_inv_mass[cls];
    s.o_inv_inertia[k] = m.class_inv_inertia[cls];
    s.o_fric_force[k] = m.class_friction_force_n[cls];
    s.o_fric_torque[k] = m.class_friction_torque_nm[cls];
    const double dx = c.goal_x[l] - s.ox[k], dy = c.goal_y[l] - s.oy[k];
    s.delivered_[k] = std::sqrt(dx * dx + dy * dy) <= m.goal_radius_m ? 1 : 0;
  }
  s.t[env] = 0;
  s.episode[env] += 1;
  s.max_pen[env] = 0.0f;
}

void CheckEnv(const BatchState& s, int env) {
  if (env < 0 || env >= s.padded_envs()) {
    throw std::out_of_range("env " + std::to_string(env) + " out of range [0, " +
                            std::to_string(s.num_envs()) + ")");
  }
}

// The entry points' bodies, called with the simulator's floating-point mode already set.
void ResetEnvWithSeedImpl(const model::Model& m, BatchState& s, int env, std::uint64_t seed) {
  Pcg32 rng(seed);
  bool fallback = false;
  const Configuration c = m.spec.initial ? InitialConfiguration(m) : SampleLayout(m, rng, &fallback);
  StartEpisode(m, s, env, c);
  s.ep_seed[env] = seed;
  if (fallback) s.fallbacks[env] += 1;
}

void ResetEnvImpl(const model::Model& m, BatchState& s, int env) {
  ResetEnvWithSeedImpl(m, s, env, s.rng[env].Next64());
}

// Everything one block of envs does in a step: padding upkeep, commands, physics, the
// episode clock and auto-reset. Blocks touch only their own envs' entries, so blocks run on
// any thread in any order with the same bits. False if the physics went non-finite; then the
// block's envs are left exactly as the physics produced them (no clock, no reset).
bool StepOneBlock(const model::Model& m, BatchState& s, const Actions& a,
                  const DiscreteTable& table, int block, detail::Scratch& sc, bool auto_reset) {
  const int lo = block * kLanes, hi = lo + kLanes;
  // Padding environments are internal: keep them running without bothering the caller.
  for (int e = std::max(lo, s.num_envs()); e < hi; ++e) {
    if (s.episode[e] < 0 || s.t[e] >= m.episode_steps) ResetEnvImpl(m, s, e);
  }
  ApplyCommands(m, s, a, table, lo, hi);
  if (!detail::StepBlock(m, s, block, sc)) return false;
  for (int e = lo; e < hi; ++e) {
    s.t[e] += 1;
    s.done_[e] = s.t[e] >= m.episode_steps ? 1 : 0;
    if (auto_reset && s.done_[e]) {
      for (int l = 0; l < m.num_objects; ++l) {
        s.final_delivered_[s.R(e, l)] = s.delivered_[s.R(e, l)];
      }
      ResetEnvImpl(m, s, e);
    }
  }
  return true;
}

}  // namespace

void ResetEnvWithSeed(const model::Model& m, BatchState& s, int env, std::uint64_t seed) {
  const FpEnvGuard fp;
  s.CheckModel(m);
  CheckEnv(s, env);
  ResetEnvWithSeedImpl(m, s, env, seed);
}

void ResetEnv(const model::Model& m, BatchState& s, int env) {
  const FpEnvGuard fp;
  s.CheckModel(m);
  CheckEnv(s, env);
  ResetEnvImpl(m, s, env);
}

void ResetAll(const model::Model& m, BatchState& s) {
  const FpEnvGuard fp;
  s.CheckModel(m);
  for (int e = 0; e < s.padded_envs(); ++e) {
    ResetEnvImpl(m, s, e);
    s.done_[e] = 0;
  }
}

void ResetDone(const model::Model& m, BatchState& s) {
  const FpEnvGuard fp;
  s.CheckModel(m);
  for (int e = 0; e < s.padded_envs(); ++e) {
    if (s.done_[e] || s.t[e] >= m.episode_steps) ResetEnvImpl(m, s, e);
  }
}

void SetConfiguration(const model::Model& m, BatchState& s, int env, const Configuration& c) {
  const FpEnvGuard fp;
  s.CheckModel(m);
  CheckEnv(s, env);
  RequireSize(c.robot_x.size(), m.num_robots, "robot_x");
  RequireSize(c.robot_y.size(), m.num_robots, "robot_y");
  RequireSize(c.robot_theta.size(), m.num_robots, "robot_theta");
  RequireSize(c.object_x.size(), m.num_objects, "object_x");
  RequireSize(c.object_y.size(), m.num_objects, "object_y");
  RequireSize(c.goal_x.size(), m.num_objects, "goal_x");
  RequireSize(c.goal_y.size(), m.num_objects, "goal_y");
  RequireSize(c.classes.size(), m.num_objects, "classes");
  RequireFinite(c.robot_x, "robot_x");
  RequireFinite(c.robot_y, "robot_y");
  RequireFinite(c.robot_theta, "robot_theta");
  RequireFinite(c.object_x, "object_x");
  RequireFinite(c.object_y, "object_y");
  RequireFinite(c.goal_x, "goal_x");
  RequireFinite(c.goal_y, "goal_y");
  for (std::size_t l = 0; l < c.classes.size(); ++l) {
    if (static_cast<int>(c.classes[l]) >= model::kNumWeightClasses) {
      throw std::invalid_argument("SetConfiguration: classes[" + std::to_string(l) +
                                  "] is not a weight class");
    }
  }
  StartEpisode(m, s, env, c);
  s.ep_seed[env] = 0;
  s.done_[env] = 0;
}

Configuration GetConfiguration(const BatchState& s, int env) {
  const FpEnvGuard fp;  // headings come from atan2, whose bits depend on the rounding mode
  CheckEnv(s, env);
  Configuration c;
  for (int i = 0; i < s.num_robots(); ++i) {
    c.robot_x.push_back(s.robot_x(env, i));
    c.robot_y.push_back(s.robot_y(env, i));
    c.robot_theta.push_back(s.robot_theta(env, i));
  }
  for (int l = 0; l < s.num_objects(); ++l) {
    c.object_x.push_back(s.object_x(env, l));
    c.object_y.push_back(s.object_y(env, l));
    c.goal_x.push_back(s.goal_x(env, l));
    c.goal_y.push_back(s.goal_y(env, l));
    c.classes.push_back(s.true_class(env, l));
  }
  return c;
}

void Step(const model::Model& m, BatchState& s, const Actions& a, ThreadPool* pool,
          const StepOptions& options) {
  const FpEnvGuard fp;
  s.CheckModel(m);
  // Validation first and whole, so a throwing Step changes nothing; all else is per block.
  ValidateEpisodes(m, s);
  ValidateCommands(s, a);
  const DiscreteTable table(m);
  const int num_blocks = s.num_blocks();
  const int threads = pool ? pool->num_threads() : 1;
  if (static_cast<int>(s.scratch.size()) < threads) s.scratch.resize(threads);
  std::vector<std::uint8_t> bad_block(num_blocks, 0);
  // Blocks [lo, hi) on thread `thread`, with that thread's scratch. Each thread sets the
  // simulator's floating-point mode itself: MXCSR is per thread, and a pool worker carries
  // whatever mode its creator had (see sim/fp_env.h).
  auto run = [&](int lo, int hi, int thread) {
    const FpEnvGuard worker_fp;
    // Allocated by the thread that uses it (its own malloc arena), so no cache line of one
    // thread's scratch is shared with another's.
    if (!s.scratch[thread]) s.scratch[thread] = std::make_unique<detail::Scratch>(m);
    detail::Scratch& sc = *s.scratch[thread];
    for (int b = lo; b < hi; ++b) {
      if (!StepOneBlock(m, s, a, table, b, sc, options.auto_reset)) bad_block[b] = 1;
    }
  };
  if (threads > 1) {
    // Pieces of 16 envs (~10 us of work): small enough to balance the threads, and a whole
    // number of 64-byte cache lines of every state array, so no line is written by two
    // threads. Any block may run on any thread: the scratch carries nothing between blocks.
    constexpr int kGrain = std::max(1, 16 / kLanes);
    pool->ParallelFor(num_blocks, kGrain, run);
  } else {
    run(0, num_blocks, 0);
  }
  for (int b = 0; b < num_blocks; ++b) {
    if (bad_block[b]) {
      throw std::runtime_error("Step: the physics produced a non-finite value in envs [" +
                               std::to_string(b * kLanes) + ", " +
                               std::to_string(b * kLanes + kLanes) + ") of scenario '" +
                               m.spec.name + "' (a simulator bug; state kept for inspection)");
    }
  }
}

}  // namespace sim
