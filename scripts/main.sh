#!/usr/bin/env bash
# The main job on its default: set up, build, and audit the policy that ships for deployment
# under the safety shield (policies/tihdp_shield/policy.pt, trained under it; --policy or
# --team among the arguments audits another) as it would be deployed (--shield, every team
# shielded), beside the scripted teams and the oracle on the paper's four
# evaluation scenarios (128 episodes each): Table III, optimality gaps, collisions,
# specifications, falsification, monitors and proofs, in one report (out/report/report.html,
# self-contained; report.md, report.json). Prints the verdict per gate and the report's path;
# the exit code follows the verdict (0 pass, 1 a gate failed, 2 bad input).
# Extra arguments go to `tihdp report` (see `build/apps/tihdp report --help`).
# Each stage prints one line per step (setup) or its progress (build); the full output of
# apt, npm and the compiler goes to log files named on screen, whose tail is shown on failure.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
scripts/setup_web.sh
BUILD_LOG=build.log scripts/build.sh
audited=(--policy policies/tihdp_shield/policy.pt)
for a in "$@"; do
  case "$a" in --policy|--policy=*|--team|--team=*|-t) audited=() ;; esac
done
echo "report: build/apps/tihdp report --shield ${audited[*]} $*"
exec build/apps/tihdp report --shield "${audited[@]}" "$@"
