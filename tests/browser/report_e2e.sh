#!/usr/bin/env bash
# The browser test on a report the C++ side wrote: `tihdp report` on a small run (the shipped
# policy as the audited team, greedy and the oracle beside it), then the headless Chromium test
# on its report.html, then the fixtures (run.sh). Usage: report_e2e.sh TIHDP OUTDIR
set -euo pipefail
HERE=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
ROOT=$(cd "$HERE/../.." && pwd)
TIHDP=$1
OUT=$2
rm -rf "$OUT"
mkdir -p "$OUT"
cd "$ROOT"  # the shipped policy and training logs are found from the repository root
set +e
"$TIHDP" report -q --baselines greedy,oracle -s eval_2L1M1H_3R -n 4 --proof-max-objects 3 \
  --proof-max-robots 2 --falsify-budget 6 --out "$OUT/report" > "$OUT/report.log" 2>&1
rc=$?
set -e
cat "$OUT/report.log"
# 0 or 1 is a verdict; anything else is a failure of the command itself.
if [ "$rc" -ne 0 ] && [ "$rc" -ne 1 ]; then
  echo "report_e2e: tihdp report exited $rc" >&2
  exit 1
fi
grep -q "^verdict: " "$OUT/report.log" || { echo "report_e2e: no verdict printed" >&2; exit 1; }
node "$HERE/report_browser_test.mjs" "$OUT/report/report.html" "$OUT/report.png"
"$HERE/run.sh" "$OUT/fixtures"
