version: 1
name: "eval_2L1M1H_3R-worst"
description: "Worst case found by tihdp falsify: team greedy, specification geofence (always (wall_clearance_m >= 0.8)), robustness -0.0769555, random search, seed 21, from scenario eval_2L1M1H_3R."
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
initial:
  robots:
    - {x_m: -0.4069419470197443, y_m: -0.9175841333445417, theta_rad: 1.7963398296998356}
    - {x_m: 0.8139343846390423, y_m: 0.5538287284306418, theta_rad: 0.4019158124111888}
    - {x_m: -0.5973003875434628, y_m: 0.8629378449205785, theta_rad: -0.0014088896896482517}
  objects:
    - {x_m: -0.36558140803763955, y_m: -1.8576770334594095, goal_x_m: -0.6449095311870631, goal_y_m: -2.9298620610165393, class: "light"}
    - {x_m: 1.781865834207758, y_m: -0.4539829222366869, goal_x_m: 2.9298620610165393, goal_y_m: -0.6449095311870633, class: "heavy"}
    - {x_m: 0.2617886284809719, y_m: 1.8343828866694354, goal_x_m: 0.6449095311870634, goal_y_m: 2.929862061016539, class: "light"}
    - {x_m: -2.049292706787156, y_m: 0.23366598275563422, goal_x_m: -2.9298620610165393, goal_y_m: 0.644909531187061, class: "medium"}
