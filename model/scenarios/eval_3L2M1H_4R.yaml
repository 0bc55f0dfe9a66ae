# Evaluation scenario of the paper (Table III): 3 light, 2 medium, 1 heavy objects, 4 robots.
# Everything else as in train.yaml (the defaults of model/spec.h).
version: 1
name: eval_3L2M1H_4R
description: "Paper Table III, row 4: 3 light + 2 medium + 1 heavy objects, 4 robots."
robots:
  count: 4
objects:
  light: 3
  medium: 2
  heavy: 1
