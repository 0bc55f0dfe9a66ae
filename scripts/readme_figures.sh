#!/usr/bin/env bash
# Regenerates the figures table in README.md (between <!-- figures:begin ... --> and
# <!-- figures:end -->) from a fresh run of the default `build/apps/tihdp eval`.
#   scripts/readme_figures.sh           rewrite the table
#   scripts/readme_figures.sh --check   exit 1, with a diff, if the README differs (ctest runs this)
# Deterministic: the default eval (128 episodes, seed 1, the four evaluation scenarios) gives
# the same numbers on every run and thread count; only a code change moves them.
#   TIHDP=path          the tihdp binary (default build/apps/tihdp)
#   README_FIGURES=path the table program (default build/tests/readme_figures)
#   README=path         the file to check or rewrite (default README.md)
set -euo pipefail
cd "$(dirname "$0")/.."
mode=--write
case "${1:-}" in
  "") ;;
  --check) mode=--check ;;
  *) echo "usage: scripts/readme_figures.sh [--check]" >&2; exit 2 ;;
esac
TIHDP=${TIHDP:-build/apps/tihdp}
README_FIGURES=${README_FIGURES:-build/tests/readme_figures}
README=${README:-README.md}
for bin in "$TIHDP" "$README_FIGURES"; do
  if [ ! -x "$bin" ]; then
    echo "readme_figures: $bin not found; build first (scripts/build.sh)" >&2
    exit 2
  fi
done

work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
echo "readme_figures: running $TIHDP eval (the default run)"
if ! "$TIHDP" eval -q -o "$work/eval" > "$work/eval.log" 2>&1; then
  echo "readme_figures: $TIHDP eval failed:" >&2
  tail -n 30 "$work/eval.log" >&2
  exit 1
fi
"$README_FIGURES" "$work/eval/results.json" "$README" "$mode"
