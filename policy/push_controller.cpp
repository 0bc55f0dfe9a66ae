#include "policy/push_controller.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "policy/shield.h"

namespace policy {

float CoPushSpacing(const model::Model& m, float slack_m) {
  return 2.0f * m.robot_radius_m + static_cast<float>(ShieldConfig{}.clearance_robot_m) + slack_m;
}
namespace {

float Wrap(float a) {
  constexpr float kPi = std::numbers::pi_v<float>;
  while (a > kPi) a -= 2 * kPi;
  while (a < -kPi) a += 2 * kPi;
  return a;
}

}  // namespace

sim::Command PushObject(const model::Model& m, const sim::BatchState& s, int e, int i,
                        int target, const PushParams& params, PushState& st,
                        float lateral_offset_m, const CoalitionAim* aim) {
  const float x = s.robot_x(e, i), y = s.robot_y(e, i);
  const float heading = static_cast<float>(s.robot_theta(e, i));
  bool& pushing = st.pushing;
  const float zx = s.object_x(e, target), zy = s.object_y(e, target);
  float ux = s.goal_x(e, target) - zx, uy = s.goal_y(e, target) - zy;
  const float to_goal = std::hypot(ux, uy);
  if (to_goal < 1e-6f) return {};
  ux /= to_goal;
  uy /= to_goal;
  const float contact = m.object_radius_m + m.robot_radius_m;
  // Work in the frame of a "virtual robot" shifted back onto the object-goal line by the
  // lateral offset; `reach` is the centre distance along the line at contact.
  const float o = std::clamp(lateral_offset_m, -0.9f * contact, 0.9f * contact);
  const float perp_x = -uy, perp_y = ux;
  const float reach = std::sqrt(contact * contact - o * o);
  const float vx = x - perp_x * o, vy = y - perp_y * o;
  const float rx = vx - zx, ry = vy - zy;
  const float along = rx * ux + ry * uy;       // < 0: behind the object
  const float lateral = -rx * uy + ry * ux;    // signed offset from the line
  const float dist = std::hypot(rx, ry);

  // 2. Mode switching with hysteresis.
  if (pushing) {
    if (dist > reach + 0.25f || along > -0.5f * reach ||
        std::abs(lateral) > 0.7f * m.object_radius_m) {
      pushing = false;
    }
  } else if (along < -0.8f * reach && std::abs(lateral) < 0.35f * m.object_radius_m &&
             dist < reach + params.standoff_m + 0.06f) {
    const float line_heading = std::atan2(uy, ux);
    if (std::abs(Wrap(line_heading - heading)) < 0.35f) pushing = true;
  }

  float desired;
  float speed = m.max_speed_mps;
  if (pushing) {
    // Aim through the object centre, over-correcting the angle between robot->object and the
    // object->goal line, so the contact point moves the object back onto the line.
    const float ax = aim ? aim->x : vx, ay = aim ? aim->y : vy;
    const float to_obj = std::atan2(zy - ay, zx - ax);
    const float line = std::atan2(uy, ux);
    const float gain = aim ? params.coalition_overcorrect : params.push_overcorrect;
    desired = Wrap(to_obj + gain * Wrap(to_obj - line));
    if (aim && aim->hold) speed = 0.0f;
  } else {
    // Approach: the standoff point behind the object; detour sideways if not yet behind.
    const float back = reach + params.standoff_m;
    float wx = zx - ux * back, wy = zy - uy * back;
    if (along > -0.8f * reach) {
      const float side = lateral >= 0 ? 1.0f : -1.0f;
      const float clear = contact + 0.15f;
      // Beside and slightly behind the object, so that from there it is "behind".
      wx = zx - uy * side * clear - ux * contact;
      wy = zy + ux * side * clear - uy * contact;
    }
    wx += perp_x * o;
    wy += perp_y * o;
    const float dwx = wx - x, dwy = wy - y;
    const float dw = std::hypot(dwx, dwy);
    if (dw < 0.04f) {
      desired = std::atan2(uy, ux);  // at the standoff point: face along the line
      speed = 0.0f;
    } else {
      desired = std::atan2(dwy, dwx);
      speed = std::min(m.max_speed_mps, 1.5f * dw);
    }
  }
  const float err = Wrap(desired - heading);
  const float omega = std::clamp(params.heading_gain * err, -m.max_yaw_rate_radps,
                                 m.max_yaw_rate_radps);
  const float c = std::cos(err);
  const float v = std::abs(err) < 1.2f ? speed * c * c : 0.0f;
  return {v, omega};
}

void VirtualPushPosition(const model::Model& m, const sim::BatchState& s, int e, int i, int target, float lateral_offset_m,
                         float& x, float& y) {
  const float zx = s.object_x(e, target), zy = s.object_y(e, target);
  float ux = s.goal_x(e, target) - zx, uy = s.goal_y(e, target) - zy;
  const float n = std::hypot(ux, uy);
  x = s.robot_x(e, i);
  y = s.robot_y(e, i);
  if (n < 1e-6f) return;
  ux /= n;
  uy /= n;
  // The offset clamped as PushObject clamps it, so that the point matches its geometry.
  const float contact = m.object_radius_m + m.robot_radius_m;
  const float o = std::clamp(lateral_offset_m, -0.9f * contact, 0.9f * contact);
  x += uy * o;  // minus perp (-uy, ux) times the offset
  y -= ux * o;
}

}  // namespace policy
