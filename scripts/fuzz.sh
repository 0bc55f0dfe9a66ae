#!/usr/bin/env bash
# Runs every fuzz target in build-fuzz/ for SECONDS each (default 60), starting from the seed
# corpus in tests/fuzz/corpus/<name>/ (new inputs go to a scratch copy, not into git).
# A crash, leak or timeout fails the run and leaves the input as build-fuzz/<artifact>.
# Longer runs: scripts/fuzz.sh 3600   (or run a target by hand with -jobs=2 -workers=2).
set -euo pipefail
cd "$(dirname "$0")/.."
SECONDS_EACH=${1:-60}
status=0
for bin in build-fuzz/tests/fuzz/fuzz_*; do
  [ -x "$bin" ] || continue
  name=$(basename "$bin"); short=${name#fuzz_}
  work="build-fuzz/corpus/$short"
  mkdir -p "$work"
  [ -d "tests/fuzz/corpus/$short" ] && cp -n tests/fuzz/corpus/"$short"/* "$work"/ 2>/dev/null || true
  echo "fuzz: $name for ${SECONDS_EACH}s"
  if ! "$bin" "$work" -max_total_time="$SECONDS_EACH" -rss_limit_mb=2048 -timeout=10 \
      -print_final_stats=1 -artifact_prefix=build-fuzz/ > "build-fuzz/$name.log" 2>&1; then
    echo "fuzz: $name FAILED"; tail -40 "build-fuzz/$name.log"; status=1
  else
    grep -E "^stat::number_of_executed_units|^#[0-9]+.*DONE" "build-fuzz/$name.log" | tail -2 || true
  fi
done
exit $status
