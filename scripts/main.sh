#!/usr/bin/env bash
# The main job on its default: set up, build, evaluate the scripted teams on the paper's
# evaluation scenarios (128 episodes each), print Table III and write the report.
# Extra arguments go to `tihdp eval` (see `build/apps/tihdp eval --help`).
# Each stage prints one line per step (setup) or its progress (build); the full output of
# apt and of the compiler goes to log files named on screen, whose tail is shown on failure.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
BUILD_LOG=build.log scripts/build.sh
echo "eval: build/apps/tihdp eval $*"
exec build/apps/tihdp eval "$@"
