#!/usr/bin/env bash
# Issue 21's table: COR / TOCR, collision-gate events, safety-specification violations and the
# shield's intervention rate per scenario and team, with and without the shield, 128 episodes
# each (seed 1), on the four Table III scenarios and three held-out team sizes.
# Usage: [POLICY=FILE.pt] [TABLE=DIR] scripts/experiments/shield_table.sh [EPISODES]
#   POLICY: the learned column (default policies/tihdp/policy.pt); TABLE: the output folder
#   (default runs/shield_table; writes TABLE/table.md; resumable: a cell whose three outputs
#   exist is not run again). One core: -j 1.
set -euo pipefail
cd "$(dirname "$0")/../.."
N=${1:-128}
# A copy of the program (T) and its learned backend: a rebuild while this runs changes nothing.
source scripts/experiments/frozen_tihdp.sh
POLICY=${POLICY:-policies/tihdp/policy.pt}
TABLE=${TABLE:-runs/shield_table}
[ -f "$POLICY" ] || { echo "shield_table.sh: POLICY=$POLICY: no such file" >&2; exit 2; }
OUT=$TABLE/cells
mkdir -p "$OUT"
scenarios=(eval_2L1M1H_3R eval_3L1M1H_3R eval_3L2M1H_3R eval_3L2M1H_4R
           examples/scenarios/heldout_3L2M1H_2R.yaml examples/scenarios/heldout_3L2M1H_5R.yaml
           examples/scenarios/heldout_3L2M1H_8R.yaml)
teams=("--policy $POLICY" "-t prioritized" "-t oracle")
for s in "${scenarios[@]}"; do
  for team in "${teams[@]}"; do
    for shield in "" "--shield"; do
      name="$(basename "$s" .yaml)_$(echo "$team" | sed 's/.*[ /]//; s/\.pt$//')${shield:+_shield}"
      [ -s "$OUT/$name.specs" ] && continue
      tmp=$(mktemp -d)
      $T rollout -s "$s" $team $shield -n "$N" -j 1 -q -o "$tmp/r.jsonl" > "$OUT/$name.rollout.tmp"
      $T audit collisions --rollouts "$tmp/r.jsonl" -q --json '' > "$OUT/$name.collisions.tmp" || true
      $T audit specs --rollouts "$tmp/r.jsonl" -q --json '' > "$OUT/$name.specs.tmp" || true
      rm -rf "$tmp"
      for k in rollout collisions specs; do mv "$OUT/$name.$k.tmp" "$OUT/$name.$k"; done
      echo "done: $name"
    done
  done
done
POLICY="$POLICY" python3 scripts/experiments/shield_table.py "$OUT" > "$TABLE/table.md"
echo "table: $TABLE/table.md"
