# Evaluation scenario of the paper (Table III): 3 light, 2 medium, 1 heavy objects, 3 robots.
# Everything else as in train.yaml (the defaults of model/spec.h).
version: 1
name: eval_3L2M1H_3R
description: "Paper Table III, row 3: 3 light + 2 medium + 1 heavy objects, 3 robots."
robots:
  count: 3
objects:
  light: 3
  medium: 2
  heavy: 1
