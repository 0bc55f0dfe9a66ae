#pragma once
// Scenarios built in code for tests (default physics; only the counts differ).

#include "model/model.h"

namespace tihdp_testing {

/// `robots` robots and the given object counts, defaults everywhere else.
inline model::Model MakeModel(int robots, int light, int medium, int heavy,
                              int episode_steps = 400) {
  model::ScenarioSpec spec;
  spec.name = "test";
  spec.robots.count = robots;
  spec.objects.light = light;
  spec.objects.medium = medium;
  spec.objects.heavy = heavy;
  spec.task.episode_steps = episode_steps;
  return model::Compile(spec);
}

}  // namespace tihdp_testing
