name: "ab\0cd"
robots: {count: 3}
objects: {light: 1}
