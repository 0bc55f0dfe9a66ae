#!/usr/bin/env bash
# Configures and builds the Release tree in build/ (or $BUILD_DIR). Usage: scripts/build.sh
#   TARGETS="a b"   build only those targets
#   BUILD_LOG=path  send the compiler output to that file and show only the progress: one
#                   updating line on a terminal, else a line every 10 %; on failure, the tail
#                   of the log. Without BUILD_LOG the output is Ninja's own (as CI shows it).
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD_DIR=${BUILD_DIR:-build}
JOBS=${JOBS:-$(nproc)}
BUILD_LOG=${BUILD_LOG:-}

[ -n "$BUILD_LOG" ] && echo "build: configuring $BUILD_DIR (log: $BUILD_DIR.configure.log)"
cmake -S . -B "$BUILD_DIR" -G Ninja -DCMAKE_BUILD_TYPE=Release "$@" > "$BUILD_DIR.configure.log" 2>&1 \
  || { cat "$BUILD_DIR.configure.log"; exit 1; }

# shellcheck disable=SC2086
build() { cmake --build "$BUILD_DIR" -j "$JOBS" ${TARGETS:+--target $TARGETS}; }

if [ -z "$BUILD_LOG" ]; then
  build
  exit 0
fi

# Reads Ninja's output ("[n/N] Building ..."), copies it to the log, shows the progress.
progress() {
  local tty=0 next=10 line n total pct
  [ -t 1 ] && tty=1
  while IFS= read -r line; do
    printf '%s\n' "$line" >> "$BUILD_LOG"
    [[ $line =~ ^\[([0-9]+)/([0-9]+)\] ]] || continue
    n=${BASH_REMATCH[1]}; total=${BASH_REMATCH[2]}
    pct=$((100 * n / total))
    if [ "$tty" = 1 ]; then
      printf '\rbuild: %3d%% [%d/%d]\033[K' "$pct" "$n" "$total"
    elif [ "$pct" -ge "$next" ] || [ "$n" = "$total" ]; then
      echo "build: $pct% [$n/$total]"
      next=$(( (pct / 10 + 1) * 10 ))
    fi
  done
  [ "$tty" = 1 ] && echo
  return 0
}

: > "$BUILD_LOG"
echo "build: compiling (log: $BUILD_LOG)"
set +e
build 2>&1 | progress
rc=${PIPESTATUS[0]}
set -e
if [ "$rc" -ne 0 ]; then
  echo "build: FAILED (exit $rc); last lines of $BUILD_LOG:" >&2
  tail -n 40 "$BUILD_LOG" >&2
  exit "$rc"
fi
grep -q "^ninja: no work to do" "$BUILD_LOG" && echo "build: up to date"
echo "build: done"
