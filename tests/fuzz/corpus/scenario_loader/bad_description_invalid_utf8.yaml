name: t
description: "overÀ¯ong, surrogate í €, too big ô€€"
robots: {count: 3}
objects: {light: 1}
