name: ../out/x y
robots: {count: 3}
objects: {light: 1}
