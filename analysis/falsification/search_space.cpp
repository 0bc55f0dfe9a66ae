#include "analysis/falsification/search_space.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <numeric>
#include <stdexcept>

#include "sim/layout.h"

namespace analysis::falsification {
namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;
constexpr double kClearanceM = 0.01;  // as the random layout (sim/layout.cpp)

std::string Exact(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

}  // namespace

SearchSpace::SearchSpace(const model::Model& model, const SearchSpaceOptions& options)
    : model_(model), options_(options) {
  if (model.spec.initial) {
    throw std::invalid_argument("scenario '" + model.spec.name +
                                "' has an explicit initial configuration: there is no spawn "
                                "region to search (remove its initial section)");
  }
  if (!(options.mass_perturbation >= 0 && options.mass_perturbation <= 0.9)) {
    throw std::invalid_argument("mass perturbation must be in [0, 0.9] (got " +
                                Exact(options.mass_perturbation) + ")");
  }
  // Both extremes of the perturbation must still be valid scenarios (e.g. a heavier heavy class
  // may need more robots than the checks allow): refuse up front, not mid-search.
  for (const double scale : {1.0 - options.mass_perturbation, 1.0 + options.mass_perturbation}) {
    model::ScenarioSpec s = model.spec;
    s.objects.light_mass_kg *= scale;
    s.objects.medium_mass_kg *= scale;
    s.objects.heavy_mass_kg *= scale;
    try {
      model::Validate(s);
    } catch (const std::exception& e) {
      throw std::invalid_argument("mass perturbation " + Exact(options.mass_perturbation) +
                                  ": the masses scaled by " + Exact(scale) +
                                  " do not make a valid scenario: " + e.what());
    }
  }
  const model::LayoutSpec& L = model.layout;
  const int N = model.num_robots, M = model.num_objects;
  auto add = [&](std::string name, double lo, double hi) {
    dims_.push_back({std::move(name), lo, hi});
    return static_cast<int>(dims_.size()) - 1;
  };
  if (L.random_ring_phase) {
    phase_r_ = add("phase_robots", 0.0, kTwoPi);
    phase_o_ = add("phase_objects", 0.0, kTwoPi);
  }
  robots_ = L.robot_offset_max_m > 0 ? static_cast<int>(dims_.size()) : -1;
  if (robots_ >= 0) {
    for (int i = 0; i < N; ++i) {
      add("robot" + std::to_string(i) + ".u", -1.0, 1.0);
      add("robot" + std::to_string(i) + ".v", -1.0, 1.0);
    }
  }
  if (L.random_heading) {
    headings_ = static_cast<int>(dims_.size());
    for (int i = 0; i < N; ++i) {
      add("robot" + std::to_string(i) + ".heading", -std::numbers::pi, std::numbers::pi);
    }
  }
  objects_ = L.object_offset_max_m > 0 ? static_cast<int>(dims_.size()) : -1;
  if (objects_ >= 0) {
    for (int l = 0; l < M; ++l) {
      add("object" + std::to_string(l) + ".u", -1.0, 1.0);
      add("object" + std::to_string(l) + ".v", -1.0, 1.0);
    }
  }
  const bool mixed = std::any_of(model.base_classes.begin(), model.base_classes.end(),
                                 [&](model::WeightClass c) { return c != model.base_classes[0]; });
  if (L.shuffle_classes && mixed) {
    keys_ = static_cast<int>(dims_.size());
    for (int l = 0; l < M; ++l) add("object" + std::to_string(l) + ".key", 0.0, 1.0);
  }
  if (options.mass_perturbation > 0) {
    masses_ = static_cast<int>(dims_.size());
    for (int k = 0; k < model::kNumWeightClasses; ++k) {
      const auto c = static_cast<model::WeightClass>(k);
      if (std::find(model.base_classes.begin(), model.base_classes.end(), c) ==
          model.base_classes.end()) {
        continue;
      }
      mass_classes_.push_back(k);
      add("mass." + std::string(model::ToString(c)), 1.0 - options.mass_perturbation,
          1.0 + options.mass_perturbation);
    }
  }
}

std::vector<double> SearchSpace::lower() const {
  std::vector<double> v;
  for (const Dimension& d : dims_) v.push_back(d.lo);
  return v;
}

std::vector<double> SearchSpace::upper() const {
  std::vector<double> v;
  for (const Dimension& d : dims_) v.push_back(d.hi);
  return v;
}

Candidate SearchSpace::Decode(const std::vector<double>& x) const {
  if (x.size() != dims_.size()) {
    throw std::invalid_argument("search point has " + std::to_string(x.size()) +
                                " values, the space has " + std::to_string(dims_.size()));
  }
  for (std::size_t k = 0; k < x.size(); ++k) {
    if (!std::isfinite(x[k]) || x[k] < dims_[k].lo || x[k] > dims_[k].hi) {
      throw std::invalid_argument("search point: " + dims_[k].name + " = " + Exact(x[k]) +
                                  " is outside [" + Exact(dims_[k].lo) + ", " +
                                  Exact(dims_[k].hi) + "]");
    }
  }
  const model::LayoutSpec& L = model_.layout;
  const int N = model_.num_robots, M = model_.num_objects;
  Candidate c;
  sim::Configuration& cf = c.config;
  const double phase_r = phase_r_ >= 0 ? x[phase_r_] : 0.0;
  const double phase_o = phase_o_ >= 0 ? x[phase_o_] : 0.0;
  // Reference point on a ring plus the offset of the (u, v) square mapped onto the L1 ball.
  auto place = [&](double radius, double angle, double offset_max, int at, double& px,
                   double& py) {
    const double ux = std::cos(angle), uy = std::sin(angle);
    double radial = 0, tangential = 0;
    if (at >= 0) {
      radial = offset_max * (x[at] + x[at + 1]) / 2;
      tangential = offset_max * (x[at] - x[at + 1]) / 2;
    }
    px = (radius + radial) * ux - tangential * uy;
    py = (radius + radial) * uy + tangential * ux;
  };
  cf.robot_x.resize(N);
  cf.robot_y.resize(N);
  cf.robot_theta.resize(N);
  for (int i = 0; i < N; ++i) {
    const double a = phase_r + kTwoPi * i / N;
    place(L.robot_ring_radius_m, a, L.robot_offset_max_m, robots_ >= 0 ? robots_ + 2 * i : -1,
          cf.robot_x[i], cf.robot_y[i]);
    cf.robot_theta[i] = headings_ >= 0 ? x[headings_ + i] : std::remainder(a, kTwoPi);
  }
  cf.object_x.resize(M);
  cf.object_y.resize(M);
  cf.goal_x.resize(M);
  cf.goal_y.resize(M);
  for (int l = 0; l < M; ++l) {
    const double a = phase_o + kTwoPi * l / M;
    place(L.object_ring_radius_m, a, L.object_offset_max_m, objects_ >= 0 ? objects_ + 2 * l : -1,
          cf.object_x[l], cf.object_y[l]);
    cf.goal_x[l] = L.goal_ring_radius_m * std::cos(a);
    cf.goal_y[l] = L.goal_ring_radius_m * std::sin(a);
  }
  cf.classes = model_.base_classes;
  if (keys_ >= 0) {
    std::vector<int> order(M);
    std::iota(order.begin(), order.end(), 0);
    std::stable_sort(order.begin(), order.end(),
                     [&](int a, int b) { return x[keys_ + a] < x[keys_ + b]; });
    for (int k = 0; k < M; ++k) cf.classes[order[k]] = model_.base_classes[k];
  }
  if (masses_ >= 0) {
    for (std::size_t k = 0; k < mass_classes_.size(); ++k) {
      c.mass_scale[mass_classes_[k]] = x[masses_ + static_cast<int>(k)];
    }
  }
  // Closest approach against the layout's clearance.
  std::vector<std::array<double, 3>> bodies;
  for (int i = 0; i < N; ++i) bodies.push_back({cf.robot_x[i], cf.robot_y[i], model_.robot_radius_m});
  for (int l = 0; l < M; ++l) bodies.push_back({cf.object_x[l], cf.object_y[l], model_.object_radius_m});
  for (std::size_t a = 0; a < bodies.size(); ++a) {
    for (std::size_t b = a + 1; b < bodies.size(); ++b) {
      const double d = std::hypot(bodies[a][0] - bodies[b][0], bodies[a][1] - bodies[b][1]);
      c.overlap_m = std::max(c.overlap_m, bodies[a][2] + bodies[b][2] + kClearanceM - d);
    }
  }
  return c;
}

model::ScenarioSpec SearchSpace::Scenario(const Candidate& candidate, const std::string& name,
                                          const std::string& description) const {
  model::ScenarioSpec spec = model_.spec;
  spec.source = {};
  spec.name = name;
  spec.description = description;
  spec.initial = sim::ToInitialSpec(model_, candidate.config);
  spec.objects.light_mass_kg *= candidate.mass_scale[0];
  spec.objects.medium_mass_kg *= candidate.mass_scale[1];
  spec.objects.heavy_mass_kg *= candidate.mass_scale[2];
  return spec;
}

}  // namespace analysis::falsification
