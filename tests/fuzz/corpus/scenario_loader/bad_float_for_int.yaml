name: t
robots:
  count: 2.5
objects: {light: 1}
