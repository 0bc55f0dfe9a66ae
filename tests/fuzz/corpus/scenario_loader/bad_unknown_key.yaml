name: t
robots: {count: 3, max_sped_mps: 1}
objects: {light: 1}
