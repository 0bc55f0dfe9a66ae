name: &n t
description: *n
robots: {count: 3}
objects: {light: 1}
---
name: u
