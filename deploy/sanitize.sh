#!/usr/bin/env bash
# The sanitizer jobs (issue 20, docs/reliability.md "Sanitizers"):
#   deploy/sanitize.sh asan   AddressSanitizer + UndefinedBehaviorSanitizer +
#                             LeakSanitizer: the engine's unit tests (TESTS
#                             below), in the clang tree the fuzz targets share
#                             (build/fuzz, deploy/clang-tree.sh). CI runs it
#                             (deploy/test.sh).
#   deploy/sanitize.sh tsan   ThreadSanitizer (GCC, its own tree build/tsan):
#                             the capture, pipeline, event bus, hub, store and
#                             server tests. CI runs it (deploy/test.sh).
# Each builds only the test executables it runs and runs their tests with
# ctest, selected by label (every test is labelled with its executable's
# name, cmake/SkywatchHelpers.cmake) minus the tests named in EXCLUDE below.
# Any report fails the test that made it: ASan and LSan abort, UBSan is
# compiled not to recover, TSan halts on the first race. The full ctest
# output is in <tree>/sanitize-<kind>.log; on failure the failed tests' output
# is printed. Suppressions (uninstrumented system libraries only) are in
# deploy/sanitizers/.
set -euo pipefail
cd "$(dirname "$0")/.."
if [ $# -ne 1 ] || { [ "$1" != asan ] && [ "$1" != tsan ]; }; then
  echo "usage: deploy/sanitize.sh asan|tsan" >&2
  exit 2
fi
KIND=$1
SUPP="$PWD/deploy/sanitizers"
if [ "$KIND" = asan ]; then
  BUILD_DIR=$(./deploy/clang-tree.sh)
  # Executables: the engine's unit tests and the store and in-process
  # server tests that have passed in this tree (docs/reliability.md
  # "Sanitizers" says which are not here yet and why: the pipeline's
  # real-time tests, classification and calibration, and every test that
  # starts `skywatch`).
  TESTS="core_test camera_test io_test geometry_test geo_test c2_test alerts_test detection_test
         localization_test sim_test tracking_test guidance_test display_test evidence_test
         planning_test db_test server_test recovery_api_test site_layout_test scaleout_test
         site_aravis_test"
  # Tests of those executables that cannot run under ASan, each with its
  # reason: both run the demo site against the wall clock, which the
  # instrumented engine cannot keep up with (3-8x slower): the demo renders
  # one frame per clip instead of >= 2 (incident clips), and the recovery
  # controller sees the drone late and aborts the landing. Neither gave a
  # sanitizer report.
  EXCLUDE="^(Incidents\.DemoAlertGivesSnapshotAndClipPerCameraThatSawTheTrack|RecoveryApi\.TheDemoDroneLandsOnThePadPhasesStreamed)\$"
  export ASAN_OPTIONS="detect_leaks=1:abort_on_error=1:strict_string_checks=1"
  export LSAN_OPTIONS="suppressions=$SUPP/lsan.supp:print_suppressions=0"
  export UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1"
else
  BUILD_DIR=$(realpath -m "${SANITIZE_BUILD_DIR:-build/tsan}")
  TESTS="capture_test pipeline_test surveillance_pipeline_test db_test server_test"
  # Tests that cannot run under TSan (5-15x slower), each with its reason:
  # the first two time real streams (Aravis's fake camera at its own rate
  # against a camera opened 300 ms later: the id offset it checks needs the
  # first camera to have streamed 4 frames by then; 35 sets from a 40-tick
  # clock within 5 s); the third runs the demo site against the wall clock
  # (as under ASan). None of them gave a TSan report.
  EXCLUDE="^(AravisSource\.FrameIdSetsAlignCamerasThatStartedLater|PipelineFaults\.CameraThatNeverOpensDoesNotStallTheOthers|Incidents\.DemoAlertGivesSnapshotAndClipPerCameraThatSawTheTrack)\$"
  export TSAN_OPTIONS="halt_on_error=1:second_deadlock_stack=1:suppressions=$SUPP/tsan.supp"
  # -O1 (TSan's documented level; a quarter less compile time than -O2),
  # line tables only: the race reports' stacks need no more.
  if [ ! -f "$BUILD_DIR/CMakeCache.txt" ]; then
    cmake -S . -B "$BUILD_DIR" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DSKYWATCH_TSAN=ON \
      -DSKYWATCH_WERROR=ON -DSKYWATCH_BUILD_BENCHMARKS=OFF -DSKYWATCH_LINE_TABLES_ONLY=ON \
      "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O1 -DNDEBUG" >/dev/null
  fi
fi
start=$SECONDS
# shellcheck disable=SC2086  # TESTS is a list of target names
cmake --build "$BUILD_DIR" -j"$(nproc)" --target $TESTS
built=$SECONDS
# shellcheck disable=SC2086  # unquoted: the list on one line, one space apart
labels="^($(echo $TESTS | tr ' ' '|'))\$"
log="$BUILD_DIR/sanitize-$KIND.log"
exclude=()
if [ -n "$EXCLUDE" ]; then exclude=(-E "$EXCLUDE"); fi
if ctest --test-dir "$BUILD_DIR" -L "$labels" "${exclude[@]}" -j"$(nproc)" --output-on-failure \
    --no-tests=error >"$log" 2>&1; then
  echo "sanitize.sh $KIND: $(grep -o "[0-9]*% tests passed.*" "$log" | head -1 || true)" \
    "(build $((built - start)) s, tests $((SECONDS - built)) s)"
else
  grep -v ' Passed \| Start ' "$log" | tail -300 >&2
  echo "sanitize.sh $KIND: FAILED (log $log)" >&2
  exit 1
fi
