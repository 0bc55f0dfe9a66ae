name: "q \" \u2028 \x01"
robots: {count: 12}
objects: {heavy: 1}
layout: {robot_ring_radius_m: 0.3}
