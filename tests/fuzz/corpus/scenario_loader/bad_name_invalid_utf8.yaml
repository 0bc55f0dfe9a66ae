name: a√(z
robots: {count: 3}
objects: {light: 1}
