name: t
description: "tab\there, nul \0, esc \e"
robots: {count: 3}
objects: {light: 1}
