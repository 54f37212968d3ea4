#!/usr/bin/env bash
# Installs what is needed, builds with warnings as errors, checks formatting,
# and runs every test. This is the README's test command and what CI runs.
# The web console's tests (Vitest, type check, Vite build, the Chromium e2e
# test against a real `skywatch serve`) are ctest tests too (tests/e2e/):
# SKYWATCH_WEB_TESTS=ON makes a missing Node/npm/Chromium a failure, not a skip.
# Then the ASan + UBSan job (deploy/sanitize.sh asan: the unit and server
# tests in the clang tree) and each libFuzzer target for a short run in the
# same tree (docs/reliability.md), then the ThreadSanitizer job
# (deploy/sanitize.sh tsan: the capture, pipeline, store and server tests in
# its own GCC tree). SKYWATCH_ASAN=0, SKYWATCH_FUZZ_SECONDS=0 and
# SKYWATCH_TSAN=0 skip them (a quick local run). Every tree keeps line tables
# only (SKYWATCH_LINE_TABLES_ONLY): enough for stack traces, and the build is
# most of the run's time.
set -euo pipefail
cd "$(dirname "$0")/.."
./deploy/install-deps.sh
./deploy/install-web-deps.sh
./deploy/check-format.sh
BUILD_DIR=${BUILD_DIR:-build/ci}
cmake -S . -B "$BUILD_DIR" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DSKYWATCH_WERROR=ON \
  -DSKYWATCH_WEB_TESTS=ON -DSKYWATCH_LINE_TABLES_ONLY=ON >/dev/null
cmake --build "$BUILD_DIR" -j"$(nproc)"
echo "test.sh: built at ${SECONDS} s"
ctest --test-dir "$BUILD_DIR" --output-on-failure -j"$(nproc)"
echo "test.sh: tests passed at ${SECONDS} s"
if [ "${SKYWATCH_ASAN:-1}" != 0 ]; then
  ./deploy/sanitize.sh asan
  echo "test.sh: asan+ubsan tests passed at ${SECONDS} s"
fi
if [ "${SKYWATCH_FUZZ_SECONDS:-15}" != 0 ]; then
  ./deploy/fuzz.sh all "${SKYWATCH_FUZZ_SECONDS:-15}"
  echo "test.sh: fuzz targets passed at ${SECONDS} s"
fi
if [ "${SKYWATCH_TSAN:-1}" != 0 ]; then
  ./deploy/sanitize.sh tsan
  echo "test.sh: tsan tests passed at ${SECONDS} s"
fi
