name: t
robots:
  count:
  mass_kg: 2
objects: {light: 1}
