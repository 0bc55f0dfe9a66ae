#!/usr/bin/env bash
# Issue 21: the falsifier against the shielded teams. For each team (prioritized, the shipped
# TIHDP policy, the oracle) and each default safety specification: `tihdp falsify --shield
# --budget 1000 --mass-perturbation 0.2` on eval_2L1M1H_3R (the optimizer and uniform random
# search, 1000 rollouts each). Writes runs/falsify_shield/TEAM_SPEC.{txt,json} and the worst
# case as TEAM_SPEC-worst.yaml; resumable (a pair whose .txt exists is not run again). One core.
# Usage: [POLICY=FILE.pt] [OUT=DIR] scripts/experiments/falsify_shield.sh [BUDGET]
#   POLICY: the learned team (default policies/tihdp/policy.pt); OUT: the output folder
#   (default runs/falsify_shield).
set -euo pipefail
cd "$(dirname "$0")/../.."
BUDGET=${1:-1000}
# A copy of the program (T) and its learned backend: a rebuild while this runs changes nothing.
source scripts/experiments/frozen_tihdp.sh
POLICY=${POLICY:-policies/tihdp/policy.pt}
OUT=${OUT:-runs/falsify_shield}
[ -f "$POLICY" ] || { echo "falsify_shield.sh: POLICY=$POLICY: no such file" >&2; exit 2; }
mkdir -p "$OUT"
for team in "-t prioritized" "--policy $POLICY" "-t oracle"; do
  for spec in robot_clearance impact_speed non_target_contact wall_clearance; do
    name=$(echo "$team" | sed 's/.*[ /]//; s/\.pt$//')_$spec
    [ -s "$OUT/$name.txt" ] && continue
    # Exit 1 is a violation found: a result, not a failure.
    "$T" falsify $team --shield --spec "$spec" --budget "$BUDGET" --mass-perturbation 0.2 \
      -q --out "$OUT/$name-worst.yaml" --json "$OUT/$name.json" > "$OUT/$name.tmp" 2>&1 || [ $? -eq 1 ]
    mv "$OUT/$name.tmp" "$OUT/$name.txt"
    echo "done: $name"
  done
done
