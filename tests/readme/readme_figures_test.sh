#!/usr/bin/env bash
# Tests of tests/readme/readme_figures.cpp on fixed inputs (no tihdp run):
#   readme_figures_test.sh PATH_TO_readme_figures
set -euo pipefail
bin=$1
data="$(dirname "$0")/data"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

# --print: one row per scenario, random left out, three decimals.
"$bin" "$data/results.json" "$data/README_fresh.md" --print > "$work/table"
sed -n '/^| scenario/,/^| 3L/p' "$data/README_fresh.md" | diff -u - "$work/table" \
  || fail "--print differs from the table in README_fresh.md"

# --check passes on a current README and fails, with a diff, on a stale one.
"$bin" "$data/results.json" "$data/README_fresh.md" --check > /dev/null || fail "fresh README rejected"
if "$bin" "$data/results.json" "$data/README_stale.md" --check 2> "$work/err"; then
  fail "stale README accepted"
fi
grep -qF -- "- | 2L 1M 1H, 3 robots | 0.594 / 0.008 | 0.599 / 0.086 |" "$work/err" || fail "no '-' line"
grep -qF -- "+ | 2L 1M 1H, 3 robots | 0.594 / 0.008 | 0.600 / 0.086 |" "$work/err" || fail "no '+' line"

# --write turns the stale README into the fresh one, text outside the markers unchanged, and
# is a fixed point.
cp "$data/README_stale.md" "$work/README.md"
"$bin" "$data/results.json" "$work/README.md" --write > /dev/null
diff -u "$data/README_fresh.md" "$work/README.md" || fail "--write result differs"
"$bin" "$data/results.json" "$work/README.md" --write | grep -q "already up to date" \
  || fail "--write is not a fixed point"

# Missing or misplaced markers are errors naming the file.
grep -v "figures:end" "$data/README_fresh.md" > "$work/no_end.md"
set +e
"$bin" "$data/results.json" "$work/no_end.md" --check 2> "$work/err"; rc=$?
set -e
[ "$rc" = 2 ] || fail "missing end marker: exit $rc, not 2"
grep -q "no_end.md: expected exactly one line starting with '<!-- figures:begin' and one line" \
  "$work/err" || fail "missing end marker: message"

# The README says the random team delivers nothing: a results file where it does fails.
awk '/"team": "random"/ && !done { print; getline; sub(/"cor": \{"value": 0,/, "\"cor\": {\"value\": 0.25,"); done = 1 }
     { print }' "$data/results.json" > "$work/random.json"
grep -q '"value": 0.25' "$work/random.json" || fail "fixture edit did not apply"
if "$bin" "$work/random.json" "$data/README_fresh.md" --check 2> "$work/err"; then
  fail "random team scoring was not flagged"
fi
grep -q "says the random team delivers nothing, but in .* it scores above 0 on 2L 1M 1H, 3 robots" \
  "$work/err" || fail "random team message"
echo "readme_figures_test: all checks passed"
