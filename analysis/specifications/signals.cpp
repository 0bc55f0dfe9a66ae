#include "analysis/specifications/signals.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace analysis::specifications {
namespace {

constexpr std::array<std::string_view, kNumSignals> kNames = {
    "robot_robot_clearance_m", "robot_object_clearance_m", "object_object_clearance_m",
    "wall_clearance_m",        "impact_speed_mps",         "max_robot_speed_mps",
    "delivered_fraction",      "time_s"};

constexpr double kInf = std::numeric_limits<double>::infinity();

std::string Where(const analysis::trace::EpisodeInfo& info, const analysis::trace::StepRecord& step) {
  return "episode " + std::to_string(info.episode) + " (env " + std::to_string(info.env) +
         "), step " + std::to_string(step.t);
}

struct Body {
  double x, y, vx, vy, r;
};

}  // namespace

std::string_view SignalName(Signal s) { return kNames[static_cast<std::size_t>(s)]; }

bool SignalByName(std::string_view name, Signal* out) {
  for (int k = 0; k < kNumSignals; ++k) {
    if (kNames[static_cast<std::size_t>(k)] == name) {
      *out = static_cast<Signal>(k);
      return true;
    }
  }
  return false;
}

std::string KnownSignals() {
  std::string out;
  for (std::string_view n : kNames) {
    if (!out.empty()) out += ", ";
    out += n;
  }
  return out;
}

void Trace::Append(double t, const Sample& s) {
  if (!time_s.empty() && !(t > time_s.back())) {
    throw std::invalid_argument("trace time " + std::to_string(t) + " s does not exceed the previous " +
                                std::to_string(time_s.back()) + " s");
  }
  time_s.push_back(t);
  samples.push_back(s);
}

Sample ComputeSignals(const model::Model& model, const analysis::trace::EpisodeInfo& info,
                      const analysis::trace::StepRecord& step, const SignalOptions& options,
                      EpisodeMemory* memory) {
  const int N = model.num_robots, M = model.num_objects;
  if (memory != nullptr) memory->held.resize(static_cast<std::size_t>(N) * M, 0);
  if (static_cast<int>(step.robots.size()) != N || static_cast<int>(step.objects.size()) != M) {
    throw std::invalid_argument(Where(info, step) + ": " + std::to_string(step.robots.size()) +
                                " robots and " + std::to_string(step.objects.size()) +
                                " objects, the scenario has " + std::to_string(N) + " and " +
                                std::to_string(M));
  }
  if (static_cast<int>(info.classes.size()) != M) {
    throw std::invalid_argument(Where(info, step) + ": " + std::to_string(info.classes.size()) +
                                " object classes, the scenario has " + std::to_string(M) + " objects");
  }
  const bool has_targets = static_cast<int>(step.internals.size()) == N;
  const double rr = model.robot_radius_m, ro = model.object_radius_m;
  std::vector<Body> bodies;
  bodies.reserve(static_cast<std::size_t>(N + M));
  for (const analysis::trace::RobotFrame& r : step.robots) bodies.push_back({r.x, r.y, r.vx, r.vy, rr});
  for (const analysis::trace::ObjectFrame& o : step.objects) bodies.push_back({o.x, o.y, o.vx, o.vy, ro});
  // A NaN would vanish inside min/max and let a specification pass: refused, named.
  for (std::size_t k = 0; k < bodies.size(); ++k) {
    const Body& b = bodies[k];
    if (!std::isfinite(b.x) || !std::isfinite(b.y) || !std::isfinite(b.vx) || !std::isfinite(b.vy)) {
      const bool robot = static_cast<int>(k) < N;
      throw std::invalid_argument(Where(info, step) + ": " + (robot ? "robot " : "object ") +
                                  std::to_string(robot ? k : k - static_cast<std::size_t>(N)) +
                                  " has a non-finite position or velocity");
    }
  }

  Sample s;
  s.fill(0);
  double rr_c = kInf, ro_c = kInf, oo_c = kInf, wall = kInf, impact = 0, speed = 0;
  const double H = model.arena_half_extent_m;
  for (int a = 0; a < N + M; ++a) {
    const Body& p = bodies[static_cast<std::size_t>(a)];
    wall = std::min(wall, H - std::max(std::abs(p.x), std::abs(p.y)) - p.r);
    if (a < N) speed = std::max(speed, std::hypot(p.vx, p.vy));
    const int target = (a < N && has_targets) ? step.internals[static_cast<std::size_t>(a)].target : -1;
    if (target < -1 || target >= M) {
      throw std::invalid_argument(Where(info, step) + ": robot " + std::to_string(a) + " has target " +
                                  std::to_string(target) + ", not in [-1, " + std::to_string(M) + ")");
    }
    for (int b = a + 1; b < N + M; ++b) {
      const Body& q = bodies[static_cast<std::size_t>(b)];
      const double gap = std::hypot(p.x - q.x, p.y - q.y) - p.r - q.r;
      if (gap <= options.contact_margin_m) {
        impact = std::max(impact, std::hypot(p.vx - q.vx, p.vy - q.vy));
      }
      if (b < N) {
        rr_c = std::min(rr_c, gap);
      } else if (a < N) {
        const bool touching = gap <= options.contact_margin_m;
        bool exempt = b - N == target ||
                      (memory != nullptr && !memory->previous_targets.empty() &&
                       memory->previous_targets[static_cast<std::size_t>(a)] == b - N);
        if (memory != nullptr) {
          unsigned char& held = memory->held[static_cast<std::size_t>(a) * M + (b - N)];
          if (exempt) {
            held = touching;
          } else if (held && touching) {
            exempt = true;
          } else {
            held = 0;
          }
        }
        if (!exempt) ro_c = std::min(ro_c, gap);
      } else {
        oo_c = std::min(oo_c, gap);
      }
    }
  }
  int transportable = 0, delivered = 0;
  for (int l = 0; l < M; ++l) {
    int c = -1;
    for (int k = 0; k < model::kNumWeightClasses; ++k) {
      if (model::ToString(static_cast<model::WeightClass>(k)) == info.classes[static_cast<std::size_t>(l)]) c = k;
    }
    if (c < 0) {
      throw std::invalid_argument(Where(info, step) + ": object " + std::to_string(l) +
                                  " has unknown weight class '" + info.classes[static_cast<std::size_t>(l)] +
                                  "' (known: light, medium, heavy)");
    }
    if (!model.class_transportable[static_cast<std::size_t>(c)]) continue;
    ++transportable;
    delivered += step.objects[static_cast<std::size_t>(l)].delivered;
  }
  if (memory != nullptr) {
    memory->previous_targets.assign(static_cast<std::size_t>(N), -1);
    if (has_targets) {
      for (int i = 0; i < N; ++i) {
        memory->previous_targets[static_cast<std::size_t>(i)] =
            step.internals[static_cast<std::size_t>(i)].target;
      }
    }
  }
  s[static_cast<int>(Signal::kRobotRobotClearance)] = rr_c;
  s[static_cast<int>(Signal::kRobotObjectClearance)] = ro_c;
  s[static_cast<int>(Signal::kObjectObjectClearance)] = oo_c;
  s[static_cast<int>(Signal::kWallClearance)] = wall;
  s[static_cast<int>(Signal::kImpactSpeed)] = impact;
  s[static_cast<int>(Signal::kMaxRobotSpeed)] = speed;
  s[static_cast<int>(Signal::kDeliveredFraction)] =
      transportable == 0 ? 1.0 : static_cast<double>(delivered) / transportable;
  s[static_cast<int>(Signal::kTime)] = step.t * model.spec.task.control_period_s;
  return s;
}

}  // namespace analysis::specifications
