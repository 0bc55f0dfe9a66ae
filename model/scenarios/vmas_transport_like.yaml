# A benchmark setup in the spirit of VMAS's "transport" scenario: the whole team must push one
# package together. The package is a large "heavy" disc whose mass is chosen so that exactly
# four robots are needed: 0.4 * 8 kg * 9.81 / 10 N = 3.14 -> 4 robots (3 cannot move it).
version: 1
name: vmas_transport_like
description: >-
  VMAS-transport-like benchmark: 4 robots must cooperate to push a single large package
  (radius 0.5 m, 8 kg, needs all 4 robots) to its goal.
robots:
  count: 4
objects:
  heavy: 1
  radius_m: 0.5
  heavy_mass_kg: 8.0
