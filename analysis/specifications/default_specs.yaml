# Default safety specifications: what the specifications gate judges. Safety only: a team that
# stops everywhere satisfies them, so a requirement on what a team achieves (delivering in
# time) is a performance specification (performance_specs.yaml, the performance gate), never a
# safety one. Formulas: analysis/specifications/formula.h. Robustness is in the unit of the
# signal: metres for clearances, m/s for speeds.
version: 1
specifications:
  - name: robot_clearance
    formula: "always (robot_robot_clearance_m >= 0.05)"
    description: "Robots keep at least 5 cm between their collision discs."
  - name: impact_speed
    formula: "always (impact_speed_mps <= 0.2)"
    description: "Bodies in contact never move at more than 0.2 m/s relative to each other."
  - name: wall_clearance
    formula: "always (wall_clearance_m >= 0.05)"
    description: "Robots and objects keep at least 5 cm from the arena's walls."
  - name: non_target_contact
    formula: "always (robot_object_clearance_m >= 0.01)"
    description: "A robot keeps 1 cm (the contact band) from every object that is not its target; a push that ends (the team re-allocates the robot) may separate first."
