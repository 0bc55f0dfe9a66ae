#!/usr/bin/env bash
# Installs every Debian 12 package the project needs. Idempotent: installs only what is
# missing; uses sudo when not root. Usage: scripts/setup.sh
# Prints one line per stage; apt's own output goes to a log (SETUP_LOG, default
# ${TMPDIR:-/tmp}/tihdp-setup.log) whose path and last lines are shown if a stage fails.
set -euo pipefail

PACKAGES=(
  build-essential cmake ninja-build pkg-config git
  clang libclang-rt-14-dev          # libFuzzer + sanitizers for the fuzz targets
  libeigen3-dev libyaml-cpp-dev nlohmann-json3-dev libcli11-dev
  libgtest-dev libgmock-dev googletest librapidcheck-dev libbenchmark-dev
  libz3-dev catch2                  # SMT proofs of the priority layer; user-facing property suite
  coinor-libcbc-dev coinor-libipopt-dev  # coalition ILP; team sizes from contact mechanics
  libfcl-dev                        # collision audit of rollouts (analysis/collisions)
  libnlopt-dev                      # falsification of safety specifications (analysis/falsification)
  python3-scipy                     # side-by-side assignment benchmark (BENCHMARKS.md)
  libtorch-dev libopenblas0-openmp  # learned policies + MAPPO; OpenBLAS: ~20x faster GEMM than
                                    # Debian's default reference BLAS (GUIDE.md)
)

installed() {
  dpkg-query -W -f='${Status}' "$1" 2>/dev/null | grep -q "install ok installed"
}

echo "setup: checking ${#PACKAGES[@]} packages"
missing=()
for p in "${PACKAGES[@]}"; do
  installed "$p" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "setup: all ${#PACKAGES[@]} packages present"
  exit 0
fi

SUDO=()
if [ "$(id -u)" -ne 0 ]; then
  if ! command -v sudo > /dev/null; then
    echo "setup: ${#missing[@]} packages missing (${missing[*]}); run this as root or install sudo" >&2
    exit 1
  fi
  SUDO=(sudo)
fi

LOG=${SETUP_LOG:-${TMPDIR:-/tmp}/tihdp-setup.log}
: > "$LOG"
# Runs one stage with its output in the log; on failure shows where and why.
stage() {
  local what=$1; shift
  echo "setup: $what"
  if ! "$@" >> "$LOG" 2>&1; then
    echo "setup: '$what' failed; last lines of $LOG:" >&2
    tail -n 25 "$LOG" | sed 's/^/  | /' >&2
    exit 1
  fi
}

export DEBIAN_FRONTEND=noninteractive
stage "apt-get update (log: $LOG)" "${SUDO[@]}" apt-get update
noun=packages; [ ${#missing[@]} -eq 1 ] && noun=package
stage "installing ${#missing[@]} $noun: ${missing[*]}" \
  "${SUDO[@]}" apt-get install -y --no-install-recommends "${missing[@]}"

still=()
for p in "${missing[@]}"; do
  installed "$p" || still+=("$p")
done
if [ ${#still[@]} -ne 0 ]; then
  echo "setup: still missing after apt-get install: ${still[*]} (log: $LOG)" >&2
  exit 1
fi
echo "setup: done, ${#missing[@]} $noun installed"
