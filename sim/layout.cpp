#include "sim/layout.h"

#include <cmath>
#include <stdexcept>
#include <string>
#include <numbers>

#include "sim/tolerances.h"

namespace sim {
namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;
constexpr double kClearance = 0.01;  // m between entities in a fresh layout
// m between two robots: the robot_clearance specification's (a layout must not break a safety
// specification before anyone moves).
constexpr double kRobotClearance = kSafetyClearanceM;
constexpr int kAttempts = 64;

struct Placed {
  double x, y, r;
  bool robot;
};

bool Overlaps(const std::vector<Placed>& placed, double x, double y, double r, bool robot) {
  for (const Placed& p : placed) {
    const double c = robot && p.robot ? kRobotClearance : kClearance;
    const double dx = x - p.x, dy = y - p.y, min = r + p.r + c;
    if (dx * dx + dy * dy < min * min) return true;
  }
  return false;
}

// Reference point at `angle` on a ring of `radius`, moved by up to `offset_max` in one of the
// four directions (front = radially outward, back, left, right = tangential).
void OffsetPoint(Pcg32& rng, double radius, double angle, double offset_max, bool offset,
                 double& x, double& y) {
  const double ux = std::cos(angle), uy = std::sin(angle);
  x = radius * ux;
  y = radius * uy;
  if (!offset || offset_max <= 0) return;
  const std::uint32_t dir = rng.Below(4);
  const double d = rng.Uniform(0.0, offset_max);
  switch (dir) {
    case 0: x += d * ux; y += d * uy; break;    // front
    case 1: x -= d * ux; y -= d * uy; break;    // back
    case 2: x -= d * uy; y += d * ux; break;    // left
    default: x += d * uy; y -= d * ux; break;   // right
  }
}

}  // namespace

Configuration SampleLayout(const model::Model& m, Pcg32& rng, bool* fallback) {
  const model::LayoutSpec& L = m.layout;
  const int N = m.num_robots, M = m.num_objects;
  Configuration c;
  c.robot_x.resize(N);
  c.robot_y.resize(N);
  c.robot_theta.resize(N);
  c.object_x.resize(M);
  c.object_y.resize(M);
  c.goal_x.resize(M);
  c.goal_y.resize(M);
  c.classes = m.base_classes;
  if (L.shuffle_classes) {
    for (int i = M - 1; i > 0; --i) std::swap(c.classes[i], c.classes[rng.Below(i + 1)]);
  }
  const double phase_r = L.random_ring_phase ? rng.Uniform(0.0, kTwoPi) : 0.0;
  const double phase_o = L.random_ring_phase ? rng.Uniform(0.0, kTwoPi) : 0.0;
  for (int i = 0; i < N; ++i) {
    const double a = phase_r + kTwoPi * i / N;
    c.robot_theta[i] = L.random_heading ? rng.Uniform(-std::numbers::pi, std::numbers::pi)
                                        : std::remainder(a, kTwoPi);
  }
  for (int l = 0; l < M; ++l) {
    const double a = phase_o + kTwoPi * l / M;
    c.goal_x[l] = L.goal_ring_radius_m * std::cos(a);
    c.goal_y[l] = L.goal_ring_radius_m * std::sin(a);
  }
  *fallback = false;
  std::vector<Placed> placed;
  placed.reserve(N + M);
  for (int attempt = 0; attempt <= kAttempts; ++attempt) {
    const bool offset = attempt < kAttempts;  // the last "attempt" is the reference layout
    placed.clear();
    bool ok = true;
    for (int i = 0; i < N && ok; ++i) {
      OffsetPoint(rng, L.robot_ring_radius_m, phase_r + kTwoPi * i / N, L.robot_offset_max_m,
                  offset, c.robot_x[i], c.robot_y[i]);
      ok = !offset || !Overlaps(placed, c.robot_x[i], c.robot_y[i], m.robot_radius_m, true);
      placed.push_back({c.robot_x[i], c.robot_y[i], m.robot_radius_m, true});
    }
    for (int l = 0; l < M && ok; ++l) {
      OffsetPoint(rng, L.object_ring_radius_m, phase_o + kTwoPi * l / M, L.object_offset_max_m,
                  offset, c.object_x[l], c.object_y[l]);
      ok = !offset || !Overlaps(placed, c.object_x[l], c.object_y[l], m.object_radius_m, false);
      placed.push_back({c.object_x[l], c.object_y[l], m.object_radius_m, false});
    }
    if (ok) {
      *fallback = !offset;
      break;
    }
  }
  return c;
}

Configuration InitialConfiguration(const model::Model& m) {
  if (!m.spec.initial) {
    throw std::logic_error("InitialConfiguration: scenario '" + m.spec.name +
                           "' has no initial configuration");
  }
  const model::InitialSpec& init = *m.spec.initial;
  Configuration c;
  for (const model::InitialRobot& r : init.robots) {
    c.robot_x.push_back(r.x_m);
    c.robot_y.push_back(r.y_m);
    c.robot_theta.push_back(r.theta_rad);
  }
  for (const model::InitialObject& o : init.objects) {
    c.object_x.push_back(o.x_m);
    c.object_y.push_back(o.y_m);
    c.goal_x.push_back(o.goal_x_m);
    c.goal_y.push_back(o.goal_y_m);
    c.classes.push_back(o.weight_class == "light"    ? model::WeightClass::kLight
                        : o.weight_class == "medium" ? model::WeightClass::kMedium
                                                     : model::WeightClass::kHeavy);
  }
  return c;
}

model::InitialSpec ToInitialSpec(const model::Model& m, const Configuration& c) {
  const std::size_t N = static_cast<std::size_t>(m.num_robots);
  const std::size_t M = static_cast<std::size_t>(m.num_objects);
  if (c.robot_x.size() != N || c.robot_y.size() != N || c.robot_theta.size() != N ||
      c.object_x.size() != M || c.object_y.size() != M || c.goal_x.size() != M ||
      c.goal_y.size() != M || c.classes.size() != M) {
    throw std::invalid_argument("ToInitialSpec: configuration sizes do not match scenario '" +
                                m.spec.name + "' (" + std::to_string(N) + " robots, " +
                                std::to_string(M) + " objects)");
  }
  model::InitialSpec init;
  for (std::size_t i = 0; i < N; ++i) {
    init.robots.push_back({c.robot_x[i], c.robot_y[i], c.robot_theta[i]});
  }
  for (std::size_t l = 0; l < M; ++l) {
    init.objects.push_back({c.object_x[l], c.object_y[l], c.goal_x[l], c.goal_y[l],
                            std::string(model::ToString(c.classes[l]))});
  }
  return init;
}

}  // namespace sim
