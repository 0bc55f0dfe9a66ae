# Held-out team size (issue 21): the objects of Table III row 3 (3 light, 2 medium, 1 heavy) with 8 robots,
# more or fewer than training's 3. Everything else as in train.yaml (the defaults of model/spec.h).
version: 1
name: heldout_3L2M1H_8R
description: "Held out: 3 light + 2 medium + 1 heavy objects, 8 robots."
robots:
  count: 8
objects:
  light: 3
  medium: 2
  heavy: 1
