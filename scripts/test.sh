#!/usr/bin/env bash
# Everything that must pass: set up, build, run the test suite, the sanitizer build of the
# test suite (ASan + UBSan), and a bounded run of every fuzz target.
#   FUZZ_SECONDS=60  seconds per fuzz target (default 60)
#   SKIP_SANITIZE=1  / SKIP_FUZZ=1 to leave a stage out locally (CI runs everything)
set -euo pipefail
cd "$(dirname "$0")/.."
JOBS=${JOBS:-$(nproc)}
FUZZ_SECONDS=${FUZZ_SECONDS:-60}

stage() { echo; echo "=== $* ==="; }
LOGDIR=$(mktemp -d)
trap 'rm -rf "$LOGDIR"' EXIT
# Runs ctest, keeps its summary line for the closing count.
run_ctest() {
  local name=$1; shift
  set +e
  "$@" 2>&1 | tee "$LOGDIR/$name.log"
  local rc=${PIPESTATUS[0]}
  set -e
  return "$rc"
}

stage "setup"
scripts/setup.sh
scripts/setup_web.sh   # the report page's pinned Vega builds and Chromium (browser test)

stage "release build + tests"
BUILD_DIR=build scripts/build.sh
run_ctest release ctest --test-dir build -j "$JOBS" --output-on-failure --timeout 300

if [ "${SKIP_SANITIZE:-0}" != 1 ]; then
  stage "sanitizer build (ASan + UBSan) + tests"
  BUILD_DIR=build-asan scripts/build.sh -DCMAKE_BUILD_TYPE=RelWithDebInfo -DTIHDP_SANITIZE=ON \
    -DTIHDP_BENCHMARKS=OFF
  # Every test but one learning test: it took 212 s under the sanitizers (18 s in release, where
  # it runs and must pass above), which put the two stages over the 10-minute budget; its code
  # (MakeTrainer, RunIteration on one robot) runs here in the other trainer tests, e.g.
  # TrainerTest.LowerLayerReturnRisesWellAboveTheRandomPolicy.
  ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1 \
    run_ctest asan ctest --test-dir build-asan -j "$JOBS" --output-on-failure --timeout 600 \
    -E '^TrainerTest[.]ShippedRewardLearnsToDeliverOnOneRobotAndOneObject$'
fi

if [ "${SKIP_FUZZ:-0}" != 1 ]; then
  stage "fuzz targets (${FUZZ_SECONDS}s each)"
  fuzz_targets=$(for f in tests/fuzz/fuzz_*.cpp; do basename "$f" .cpp; done | tr '\n' ' ')
  BUILD_DIR=build-fuzz TARGETS="$fuzz_targets" scripts/build.sh -DCMAKE_CXX_COMPILER=clang++ -DTIHDP_FUZZ=ON \
    -DTIHDP_BENCHMARKS=OFF -DTIHDP_TESTS=ON
  scripts/fuzz.sh "$FUZZ_SECONDS"
fi

stage "all stages passed"
# One closing count over both test-suite runs (ctest prints "... N tests failed out of T").
passed=0; failed=0
for f in "$LOGDIR"/*.log; do
  line=$(grep -E "tests failed out of [0-9]+" "$f" | tail -1) || continue
  t=$(echo "$line" | sed -E 's/.*out of ([0-9]+).*/\1/')
  x=$(echo "$line" | sed -E 's/.* ([0-9]+) tests failed.*/\1/')
  passed=$((passed + t - x)); failed=$((failed + x))
done
echo "tests: $passed passed, $failed failed"
