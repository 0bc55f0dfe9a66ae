#include "policy/learned/observations.h"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstddef>
#include <stdexcept>
#include <string>

#include "policy/learned/detail/checks.h"

namespace policy {
namespace {

using detail::CheckCommon;
using detail::CheckIndex;
using detail::Fail;

// The nearest-first selection keeps its candidates in a fixed array on the stack (no heap
// allocation in the per-robot, per-step builders). 16 is far above the paper's J = 2, K = 3
// and keeps the insertion into the sorted prefix (O(K) per candidate) cheap.
constexpr int kMaxSlots = kMaxObsSlots;

// Always-on demands of the builders: cheap integer compares, and they keep the fixed arrays
// and the span writes in bounds even when a caller skipped ValidateObsConfig. The messages are
// built in cold, out-of-line functions so that the checks inline to a compare and a branch.
[[noreturn, gnu::cold, gnu::noinline]] void FailSize(const char* fn, const char* what,
                                                     std::size_t got, std::size_t want) {
  Fail(std::string(fn) + ": " + what + " has size " + std::to_string(got) + ", expected " +
       std::to_string(want));
}

[[noreturn, gnu::cold, gnu::noinline]] void FailSlots(const char* fn, const ObsConfig& c) {
  Fail(std::string(fn) + ": obs.j_robots = " + std::to_string(c.j_robots) +
       ", obs.k_objects = " + std::to_string(c.k_objects) + ": each must be in [1, " +
       std::to_string(kMaxSlots) + "]");
}

inline void CheckSize(const char* fn, const char* what, std::size_t got, std::size_t want) {
  if (got != want) [[unlikely]] FailSize(fn, what, got, want);
}

inline void CheckSlots(const char* fn, const ObsConfig& c) {
  if (c.j_robots < 1 || c.j_robots > kMaxSlots || c.k_objects < 1 || c.k_objects > kMaxSlots)
      [[unlikely]] {
    FailSlots(fn, c);
  }
}

// The observing robot: origin and heading (cos, sin) of its frame, and the scales.
struct Frame {
  float x, y, c, s;
  float pos_scale, inv_speed;

  // p_R = R(theta)^T (p_W - x_W), times pos_scale.
  void Pos(float wx, float wy, float* out) const {
    const float dx = wx - x, dy = wy - y;
    out[0] = (c * dx + s * dy) * pos_scale;
    out[1] = (-s * dx + c * dy) * pos_scale;
  }
  // v_R = R(theta)^T v_W, divided by max speed.
  void Vel(float vx, float vy, float* out) const {
    out[0] = (c * vx + s * vy) * inv_speed;
    out[1] = (-s * vx + c * vy) * inv_speed;
  }
};

Frame MakeFrame(const model::Model& m, const sim::BatchState& st, const ObsConfig& c, int env,
                int i) {
  return {st.robot_x(env, i), st.robot_y(env, i), st.robot_cos(env, i), st.robot_sin(env, i),
          c.pos_scale,        1.0f / m.max_speed_mps};
}

float* WriteOwn(const model::Model& m, const sim::BatchState& st, int env, int i, float* p) {
  p[0] = st.applied_v(env, i) / m.max_speed_mps;
  p[1] = st.applied_omega(env, i) / m.max_yaw_rate_radps;
  return p + kOwnFeatures;
}

float* WriteRobotSlot(const sim::BatchState& st, const Frame& f, int env, int j, float* p) {
  p[0] = 1.0f;
  f.Pos(st.robot_x(env, j), st.robot_y(env, j), p + 1);
  f.Vel(st.robot_vx(env, j), st.robot_vy(env, j), p + 3);
  return p + kRobotSlot;
}

float* WriteObjectSlot(const sim::BatchState& st, const Frame& f, int env, int l, bool present,
                       bool with_goal, float* p) {
  p[0] = present ? 1.0f : 0.0f;
  f.Pos(st.object_x(env, l), st.object_y(env, l), p + 1);
  if (with_goal) {
    f.Pos(st.goal_x(env, l), st.goal_y(env, l), p + 3);
  } else {
    p[3] = p[4] = 0.0f;
  }
  f.Vel(st.object_vx(env, l), st.object_vy(env, l), p + 5);
  return p + kObjectSlot;
}

float* WriteZeros(float* p, int n) {
  for (int q = 0; q < n; ++q) p[q] = 0.0f;
  return p + n;
}

float Dist2(float ax, float ay, float bx, float by) {
  const float dx = bx - ax, dy = by - ay;
  return dx * dx + dy * dy;
}

// The `cap` smallest distances seen so far, ascending; ties keep the earlier candidate first
// (candidates are offered in index order, so lower index first).
struct Nearest {
  explicit Nearest(int cap) : cap(cap) {}
  void Offer(float d2, int id) {
    if (count == cap && !(d2 < dist[count - 1])) return;
    int q = count < cap ? count++ : cap - 1;
    while (q > 0 && d2 < dist[q - 1]) {  // strict: an equal distance stays in front
      dist[q] = dist[q - 1];
      ids[q] = ids[q - 1];
      --q;
    }
    dist[q] = d2;
    ids[q] = id;
  }
  int cap;
  int count = 0;
  std::array<float, kMaxSlots> dist{};
  std::array<int, kMaxSlots> ids{};
};

// The nearest other robot of `i` (-1 if N == 1) and the nearest object other than `skip`
// (-1 if there is none), delivered or not.
int NearestOtherRobot(const sim::BatchState& st, int env, int i) {
  const float x = st.robot_x(env, i), y = st.robot_y(env, i);
  Nearest n(1);
  for (int j = 0; j < st.num_robots(); ++j) {
    if (j != i) n.Offer(Dist2(x, y, st.robot_x(env, j), st.robot_y(env, j)), j);
  }
  return n.count > 0 ? n.ids[0] : -1;
}


}  // namespace

int NearestObjectExcept(const sim::BatchState& st, int env, int i, int skip) {
  CheckIndex("NearestObjectExcept", "env", env, st.num_envs());
  CheckIndex("NearestObjectExcept", "robot", i, st.num_robots());
  const float x = st.robot_x(env, i), y = st.robot_y(env, i);
  Nearest n(1);
  for (int l = 0; l < st.num_objects(); ++l) {
    if (l != skip) n.Offer(Dist2(x, y, st.object_x(env, l), st.object_y(env, l)), l);
  }
  return n.count > 0 ? n.ids[0] : -1;
}

void ValidateObsConfig(const ObsConfig& config) {
  auto slots = [](const char* field, int v) {
    if (v < 1 || v > kMaxSlots) {
      Fail(std::string("obs.") + field + " = " + std::to_string(v) + ": must be in [1, " +
           std::to_string(kMaxSlots) + "]");
    }
  };
  auto positive = [](const char* field, float v) {
    if (!std::isfinite(v) || !(v > 0.0f)) {
      char buf[32];
      const auto res = std::to_chars(buf, buf + sizeof buf, v);  // shortest: "-0.5", "nan"
      Fail(std::string("obs.") + field + " = " + std::string(buf, res.ptr) +
           ": must be finite and > 0");
    }
  };
  slots("j_robots", config.j_robots);
  slots("k_objects", config.k_objects);
  positive("pos_scale", config.pos_scale);
  positive("near_m", config.near_m);
  if (!(std::isfinite(config.approach_bonus) && config.approach_bonus >= 0.0f)) {
    char buf[32];
    const auto res = std::to_chars(buf, buf + sizeof buf, config.approach_bonus);
    Fail("obs.approach_bonus = " + std::string(buf, res.ptr) + ": must be finite and >= 0");
  }
  for (const auto& [field, v] : {std::pair<const char*, float>{"push_shaping", config.push_shaping},
                                 {"delivery_bonus", config.delivery_bonus}}) {
    if (!(std::isfinite(v) && v >= 0.0f)) {
      char buf[32];
      const auto res = std::to_chars(buf, buf + sizeof buf, v);
      Fail(std::string("obs.") + field + " = " + std::string(buf, res.ptr) +
           ": must be finite and >= 0");
    }
  }
}

int HigherLocalObsSize(const ObsConfig& config) {
  return kOwnFeatures + kRobotSlot * config.j_robots + kObjectSlot * config.k_objects;
}

int HigherGlobalObsSize(int num_robots, int num_objects) {
  return kOwnFeatures + kRobotSlot * (num_robots - 1) + kObjectSlot * num_objects;
}

int LowerObsSize() { return kOwnFeatures + kRobotSlot + 2 * kObjectSlot; }

int CriticStateSize(int num_robots, int num_objects) {
  return 1 + kCriticRobot * num_robots + kCriticObject * num_objects;
}

void BuildHigherLocalObs(const model::Model& model, const sim::BatchState& state,
                         const ObsConfig& config, int env, int robot, std::span<float> row,
                         std::span<int> ids) {
  static constexpr const char* kFn = "BuildHigherLocalObs";
  CheckCommon(kFn, model, state, env);
  CheckIndex(kFn, "robot", robot, state.num_robots());
  CheckSlots(kFn, config);
  CheckSize(kFn, "row", row.size(), static_cast<std::size_t>(HigherLocalObsSize(config)));
  CheckSize(kFn, "ids", ids.size(), static_cast<std::size_t>(config.k_objects));

  const Frame f = MakeFrame(model, state, config, env, robot);
  Nearest robots(config.j_robots), objects(config.k_objects);
  for (int j = 0; j < state.num_robots(); ++j) {
    if (j != robot) robots.Offer(Dist2(f.x, f.y, state.robot_x(env, j), state.robot_y(env, j)), j);
  }
  for (int l = 0; l < state.num_objects(); ++l) {
    if (!state.delivered(env, l)) {
      objects.Offer(Dist2(f.x, f.y, state.object_x(env, l), state.object_y(env, l)), l);
    }
  }

  float* p = WriteOwn(model, state, env, robot, row.data());
  for (int q = 0; q < config.j_robots; ++q) {
    p = q < robots.count ? WriteRobotSlot(state, f, env, robots.ids[q], p)
                         : WriteZeros(p, kRobotSlot);
  }
  for (int q = 0; q < config.k_objects; ++q) {
    if (q < objects.count) {
      ids[q] = objects.ids[q];
      p = WriteObjectSlot(state, f, env, objects.ids[q], true, true, p);
    } else {
      ids[q] = -1;
      p = WriteZeros(p, kObjectSlot);
    }
  }
}

void BuildHigherGlobalObs(const model::Model& model, const sim::BatchState& state,
                          const ObsConfig& config, int env, int robot, std::span<float> row) {
  static constexpr const char* kFn = "BuildHigherGlobalObs";
  CheckCommon(kFn, model, state, env);
  CheckIndex(kFn, "robot", robot, state.num_robots());
  const int n = state.num_robots(), m = state.num_objects();
  CheckSize(kFn, "row", row.size(), static_cast<std::size_t>(HigherGlobalObsSize(n, m)));

  const Frame f = MakeFrame(model, state, config, env, robot);
  float* p = WriteOwn(model, state, env, robot, row.data());
  for (int j = 0; j < n; ++j) {
    if (j != robot) p = WriteRobotSlot(state, f, env, j, p);
  }
  for (int l = 0; l < m; ++l) {
    p = WriteObjectSlot(state, f, env, l, !state.delivered(env, l), true, p);
  }
}

void BuildLowerObs(const model::Model& model, const sim::BatchState& state,
                   const ObsConfig& config, int env, int robot, int target,
                   std::span<float> row) {
  static constexpr const char* kFn = "BuildLowerObs";
  CheckCommon(kFn, model, state, env);
  CheckIndex(kFn, "robot", robot, state.num_robots());
  if (target != -1) CheckIndex(kFn, "target", target, state.num_objects());
  CheckSize(kFn, "row", row.size(), static_cast<std::size_t>(LowerObsSize()));

  const Frame f = MakeFrame(model, state, config, env, robot);
  float* p = WriteOwn(model, state, env, robot, row.data());
  const int other = NearestOtherRobot(state, env, robot);
  p = other >= 0 ? WriteRobotSlot(state, f, env, other, p) : WriteZeros(p, kRobotSlot);
  p = target >= 0 ? WriteObjectSlot(state, f, env, target, true, true, p)
                  : WriteZeros(p, kObjectSlot);
  const int near = NearestObjectExcept(state, env, robot, target);
  if (near >= 0) {
    WriteObjectSlot(state, f, env, near, true, false, p);
  } else {
    WriteZeros(p, kObjectSlot);
  }
}

void BuildCriticState(const model::Model& model, const sim::BatchState& state,
                      const ObsConfig& config, int env, std::span<float> row) {
  static constexpr const char* kFn = "BuildCriticState";
  CheckCommon(kFn, model, state, env);
  const int n = state.num_robots(), m = state.num_objects();
  CheckSize(kFn, "row", row.size(), static_cast<std::size_t>(CriticStateSize(n, m)));

  const float ps = config.pos_scale, iv = 1.0f / model.max_speed_mps;
  float* p = row.data();
  *p++ = static_cast<float>(state.step_in_episode(env)) / static_cast<float>(model.episode_steps);
  for (int i = 0; i < n; ++i) {
    p[0] = state.robot_x(env, i) * ps;
    p[1] = state.robot_y(env, i) * ps;
    p[2] = state.robot_cos(env, i);
    p[3] = state.robot_sin(env, i);
    p[4] = state.robot_vx(env, i) * iv;
    p[5] = state.robot_vy(env, i) * iv;
    p += kCriticRobot;
  }
  for (int l = 0; l < m; ++l) {
    p[0] = state.object_x(env, l) * ps;
    p[1] = state.object_y(env, l) * ps;
    p[2] = state.goal_x(env, l) * ps;
    p[3] = state.goal_y(env, l) * ps;
    p[4] = state.object_vx(env, l) * iv;
    p[5] = state.object_vy(env, l) * iv;
    p[6] = state.delivered(env, l) ? 1.0f : 0.0f;
    p += kCriticObject;
  }
}

}  // namespace policy
