#pragma once
// One environment laid out by hand, for the observation and reward tests.

#include <vector>

#include "model/model.h"
#include "sim/batch_state.h"
#include "sim/step.h"

namespace tihdp_testing {

struct Pose {
  double x, y, theta;
};
struct Obj {
  double x, y, gx, gy;
};

// One env with the given robots and objects (all light), velocities zero.
inline sim::BatchState MakeState(const model::Model& m, const std::vector<Pose>& robots,
                          const std::vector<Obj>& objects) {
  sim::BatchState s(m, {.num_envs = 1, .seed = 7});
  sim::Configuration c;
  for (const Pose& p : robots) {
    c.robot_x.push_back(p.x);
    c.robot_y.push_back(p.y);
    c.robot_theta.push_back(p.theta);
  }
  for (const Obj& o : objects) {
    c.object_x.push_back(o.x);
    c.object_y.push_back(o.y);
    c.goal_x.push_back(o.gx);
    c.goal_y.push_back(o.gy);
    c.classes.push_back(model::WeightClass::kLight);
  }
  sim::SetConfiguration(m, s, 0, c);
  return s;
}

}  // namespace tihdp_testing
