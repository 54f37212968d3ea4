#!/usr/bin/env bash
# The sanitizer jobs of CI (issue 20, docs/reliability.md "Sanitizers"):
#   deploy/sanitize.sh asan   AddressSanitizer + UndefinedBehaviorSanitizer (GCC):
#                             the engine's unit tests, the store's and the server's
#   deploy/sanitize.sh tsan   ThreadSanitizer (GCC): the pipeline, event bus,
#                             hub, store and server tests
# Each builds its own tree (build/asan, build/tsan) with only the test
# executables it runs, runs them, and fails on the first report (a
# sanitizer report aborts the test executable). Suppressions for
# uninstrumented system libraries are in deploy/sanitizers/.
set -euo pipefail
cd "$(dirname "$0")/.."
if [ $# -ne 1 ] || { [ "$1" != asan ] && [ "$1" != tsan ]; }; then
  echo "usage: deploy/sanitize.sh asan|tsan" >&2
  exit 2
fi
KIND=$1
BUILD_DIR=$(realpath -m "${SANITIZE_BUILD_DIR:-build/$KIND}")  # absolute: each test runs in its own folder
SUPP="$PWD/deploy/sanitizers"
if [ "$KIND" = asan ]; then
  OPTION=-DSKYWATCH_SANITIZE=ON
  TESTS="core_test camera_test io_test geometry_test localization_test tracking_test alerts_test
         detection_test classification_test guidance_test display_test pipeline_test db_test
         server_test recovery_api_test"
  export ASAN_OPTIONS="detect_leaks=1:abort_on_error=1:strict_string_checks=1"
  export LSAN_OPTIONS="suppressions=$SUPP/lsan.supp:print_suppressions=0"
  export UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1"
else
  OPTION=-DSKYWATCH_TSAN=ON
  TESTS="pipeline_test surveillance_pipeline_test db_test server_test"
  export TSAN_OPTIONS="halt_on_error=1:second_deadlock_stack=1:suppressions=$SUPP/tsan.supp"
fi
cmake -S . -B "$BUILD_DIR" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo "$OPTION" -DSKYWATCH_WERROR=ON \
  -DSKYWATCH_BUILD_BENCHMARKS=OFF >/dev/null
cmake --build "$BUILD_DIR" -j"$(nproc)" --target $TESTS
failed=0
for t in $TESTS; do
  exe=$(find "$BUILD_DIR" -name "$t" -type f -executable | head -1)
  start=$(date +%s)
  if (cd "$(dirname "$exe")" && "$exe" --gtest_brief=1 >"$BUILD_DIR/$t.log" 2>&1); then
    echo "sanitize.sh $KIND: $t passed ($(($(date +%s) - start)) s)"
  else
    tail -60 "$BUILD_DIR/$t.log" >&2
    echo "sanitize.sh $KIND: $t FAILED (log $BUILD_DIR/$t.log)" >&2
    failed=1
  fi
done
exit $failed
