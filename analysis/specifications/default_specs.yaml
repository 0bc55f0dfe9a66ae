# Default safety specifications (issue 9, section 2). Formulas: analysis/specifications/formula.h.
# Robustness is in the unit of the signal: metres for clearances, m/s for speeds.
version: 1
specifications:
  - name: robot_clearance
    formula: "always (robot_robot_clearance_m >= 0.05)"
    description: "Robots keep at least 5 cm between their collision discs."
  - name: impact_speed
    formula: "always (impact_speed_mps <= 0.2)"
    description: "Bodies in contact never move at more than 0.2 m/s relative to each other."
  - name: delivered_in_40s
    formula: "eventually[0, 40] (delivered_fraction >= 1)"
    description: "Every transportable object is delivered within 40 s."
