# Held-out team size (issue 21): the objects of Table III row 3 (3 light, 2 medium, 1 heavy) with 2 robots,
# more or fewer than training's 3. Everything else as in train.yaml (the defaults of model/spec.h).
version: 1
name: heldout_3L2M1H_2R
description: "Held out: 3 light + 2 medium + 1 heavy objects, 2 robots."
robots:
  count: 2
objects:
  light: 3
  medium: 2
  heavy: 1
