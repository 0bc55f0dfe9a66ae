name: t
robots: {count: 3}
objects: {light: [1, 2}
