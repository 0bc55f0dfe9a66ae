#!/usr/bin/env bash
# Browser test of the HTML report: checks the web setup (no installs), assembles the full and the
# minimal fixture with the template and runs the headless Chromium test on each.
# Usage: tests/browser/run.sh [--seed-faults] [OUTDIR]   (default ${TMPDIR:-/tmp}/tihdp-browser-test)
#   --seed-faults  also check that ten seeded faults each make the test fail (about 1 min more)
set -euo pipefail
HERE=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
ROOT=$(cd "$HERE/../.." && pwd)
SEED=0
if [ "${1:-}" = "--seed-faults" ]; then SEED=1; shift; fi
OUT=${1:-${TMPDIR:-/tmp}/tihdp-browser-test}
mkdir -p "$OUT"
"$ROOT/scripts/setup_web.sh" --check
node "$HERE/assemble.mjs" "$HERE/fixture_report.json" "$OUT/report.html"
node "$HERE/assemble.mjs" "$HERE/fixture_minimal.json" "$OUT/report_minimal.html"
node "$HERE/report_browser_test.mjs" "$OUT/report.html" "$OUT/report.png"
node "$HERE/report_browser_test.mjs" "$OUT/report_minimal.html" "$OUT/report_minimal.png" --expect-minimal
if [ "$SEED" -eq 1 ]; then
  node "$HERE/seed_faults.mjs" "$OUT/report.html" "$OUT/report_minimal.html" "$OUT"
fi
echo "browser test: PASS (pages and screenshots in $OUT)"
