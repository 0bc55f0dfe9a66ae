#!/usr/bin/env bash
# Sets up the browser side of the HTML report: Debian's chromium (apt-get, only when missing)
# and reports/html/node_modules (npm ci, only when missing or older than package-lock.json).
# Idempotent; uses sudo when not root. Usage: scripts/setup_web.sh [--check]
#   --check  install nothing: only verify node, npm, chromium and node_modules (exit 1 if not ready)
# Prints one line per stage; apt's and npm's output goes to a log (SETUP_WEB_LOG, default
# ${TMPDIR:-/tmp}/tihdp-setup-web.log) whose path and last lines are shown if a stage fails.
set -euo pipefail

ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
WEB="$ROOT/reports/html"
CHECK_ONLY=0
[ "${1:-}" = "--check" ] && CHECK_ONLY=1
CHROMIUM_BIN=${CHROMIUM:-/usr/bin/chromium}
LOG=${SETUP_WEB_LOG:-${TMPDIR:-/tmp}/tihdp-setup-web.log}

die() { echo "setup_web: $*" >&2; exit 1; }
# Runs one stage with its output in the log; on failure shows where and why.
stage() {
  local what=$1; shift
  echo "setup_web: $what"
  if ! "$@" >> "$LOG" 2>&1; then
    echo "setup_web: '$what' failed; last lines of $LOG:" >&2
    tail -n 25 "$LOG" | sed 's/^/  | /' >&2
    exit 1
  fi
}

SUDO=()
if [ "$(id -u)" -ne 0 ] && command -v sudo > /dev/null; then SUDO=(sudo); fi
export DEBIAN_FRONTEND=noninteractive
if ! command -v node > /dev/null || ! command -v npm > /dev/null; then
  # Machines of this kind come with Node.js 20; elsewhere Debian 12's nodejs (18) will do.
  [ "$CHECK_ONLY" -eq 1 ] && die "node or npm is missing (run scripts/setup_web.sh)"
  : > "$LOG"
  stage "apt-get update (log: $LOG)" "${SUDO[@]}" apt-get update
  stage "installing nodejs npm" "${SUDO[@]}" apt-get install -y --no-install-recommends nodejs npm
fi
node_major=$(node -p 'process.versions.node.split(".")[0]')
[ "$node_major" -ge 18 ] || die "node $(node --version) is too old (need >= 18)"
echo "setup_web: node $(node --version), npm $(npm --version) (log: $LOG)"
: > "$LOG"

if [ -x "$CHROMIUM_BIN" ]; then
  echo "setup_web: chromium present ($CHROMIUM_BIN)"
elif [ "$CHECK_ONLY" -eq 1 ]; then
  die "no chromium at $CHROMIUM_BIN (run scripts/setup_web.sh, or set CHROMIUM)"
else
  if [ "$(id -u)" -ne 0 ] && [ ${#SUDO[@]} -eq 0 ]; then
    die "chromium is missing; run this as root or install sudo"
  fi
  stage "apt-get update" "${SUDO[@]}" apt-get update
  stage "installing chromium" "${SUDO[@]}" apt-get install -y --no-install-recommends chromium
  [ -x "$CHROMIUM_BIN" ] || die "chromium still missing at $CHROMIUM_BIN after apt-get install (log: $LOG)"
fi

lock="$WEB/package-lock.json"
stamp="$WEB/node_modules/.package-lock.json"   # npm writes it on every install
[ -f "$lock" ] || die "no $lock"
if [ -d "$WEB/node_modules" ] && [ -f "$stamp" ] && [ ! "$lock" -nt "$stamp" ]; then
  echo "setup_web: reports/html/node_modules up to date"
elif [ "$CHECK_ONLY" -eq 1 ]; then
  die "reports/html/node_modules missing or older than package-lock.json (run scripts/setup_web.sh)"
else
  stage "npm ci in reports/html" npm ci --prefix "$WEB" --no-audit --no-fund
fi
for f in vega/build/vega.min.js vega-lite/build/vega-lite.min.js vega-embed/build/vega-embed.min.js puppeteer-core/package.json; do
  [ -f "$WEB/node_modules/$f" ] || die "reports/html/node_modules/$f is missing (delete node_modules and rerun)"
done
echo "setup_web: ready"
