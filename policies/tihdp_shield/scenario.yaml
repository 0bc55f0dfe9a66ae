version: 1
name: "train"
description: "Training scenario of the paper (Table I): 3 TurtleBot3-like robots and 4 disc objects (2 light, 1 medium, 1 heavy), goal radius 0.1 m, 400 steps of 0.1 s."
robots:
  count: 3
  max_speed_mps: 0.26
  max_yaw_rate_radps: 1.82
  mass_kg: 1.8
  footprint_length_m: 0.281
  footprint_width_m: 0.306
  collision_radius_m: 0.16
  wheel_track_m: 0.287
  max_push_force_n: 10.0
objects:
  light: 2
  medium: 1
  heavy: 1
  radius_m: 0.15
  light_mass_kg: 1.0
  medium_mass_kg: 3.5
  heavy_mass_kg: 20.0
  ground_friction: 0.4
task:
  goal_radius_m: 0.1
  episode_steps: 400
  control_period_s: 0.1
layout:
  robot_ring_radius_m: 1.0
  robot_offset_max_m: 0.5
  object_ring_radius_m: 2.0
  object_offset_max_m: 0.3
  goal_ring_radius_m: 3.0
  arena_half_extent_m: 4.0
  random_ring_phase: true
  random_heading: true
  shuffle_classes: true
physics:
  substeps: 4
  solver_iterations: 4
  relax_iterations: 1
  gravity_mps2: 9.81
  contact_friction: 0.3
  contact_slop_m: 0.002
  position_correction: 0.3
  max_correction_speed_mps: 0.5
  speculative_margin_m: 0.05
