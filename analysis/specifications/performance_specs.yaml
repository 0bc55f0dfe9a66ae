# Default performance specifications (`--specs performance`): requirements on what a team
# achieves, reported beside the safety specifications but never part of the safety gate (a
# team that delivers late is not unsafe). The performance gate judges COR against the
# scripted baselines (analysis/gates/gates.h).
version: 1
specifications:
  - name: delivered_in_40s
    formula: "eventually[0, 40] (delivered_fraction >= 1)"
    description: "Every transportable object is delivered within 40 s."
