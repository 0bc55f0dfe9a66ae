#!/usr/bin/env bash
# The main job on its default: set up, build, evaluate the scripted teams on the paper's
# evaluation scenarios (128 episodes each), print Table III and write the report.
# Extra arguments go to `tihdp eval` (see `build/apps/tihdp eval --help`).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
scripts/build.sh > build.log 2>&1 || { tail -50 build.log; exit 1; }
exec build/apps/tihdp eval "$@"
