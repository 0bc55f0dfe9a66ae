# The paper's training scenario (Table I): 3 robots, 2 light + 1 medium + 1 heavy objects.
# Fields not given here take the defaults documented in model/spec.h; the key physical
# parameters are spelled out as documentation. `tihdp scenario show train` prints every field.
version: 1
name: train
description: >-
  Training scenario of the paper (Table I): 3 TurtleBot3-like robots and 4 disc objects
  (2 light, 1 medium, 1 heavy), goal radius 0.1 m, 400 steps of 0.1 s.
robots:
  count: 3
  max_speed_mps: 0.26          # TurtleBot3 Waffle Pi top speed.
  max_yaw_rate_radps: 1.82
  mass_kg: 1.8
  collision_radius_m: 0.16
  max_push_force_n: 10.0       # Traction limit of one robot.
objects:
  light: 2                     # 0.4 * 1.0 kg * 9.81 / 10 N = 0.39 -> one robot moves it.
  medium: 1                    # 0.4 * 3.5 kg * 9.81 / 10 N = 1.37 -> two robots are needed.
  heavy: 1                     # 0.4 * 20 kg * 9.81 / 10 N = 7.85 -> immovable by 3 robots.
  radius_m: 0.15
  light_mass_kg: 1.0
  medium_mass_kg: 3.5
  heavy_mass_kg: 20.0
  ground_friction: 0.4
task:
  goal_radius_m: 0.1           # D in the paper.
  episode_steps: 400
  control_period_s: 0.1        # 10 Hz control, as on the real robots.
layout:                        # Fig. 3b: robots near 1 m, objects near 2 m, goals on 3 m.
  robot_ring_radius_m: 1.0
  robot_offset_max_m: 0.5
  object_ring_radius_m: 2.0
  object_offset_max_m: 0.3
  goal_ring_radius_m: 3.0
  arena_half_extent_m: 4.0
physics:
  gravity_mps2: 9.81
