#!/usr/bin/env bash
# Installs what is needed, builds with warnings as errors, checks formatting,
# and runs every test. This is the README's test command and what CI runs.
# The web console's tests (Vitest, type check, Vite build, the Chromium e2e
# test against a real `skywatch serve`) are ctest tests too (tests/e2e/):
# SKYWATCH_WEB_TESTS=ON makes a missing Node/npm/Chromium a failure, not a skip.
set -euo pipefail
cd "$(dirname "$0")/.."
./deploy/install-deps.sh
./deploy/install-web-deps.sh
./deploy/check-format.sh
BUILD_DIR=${BUILD_DIR:-build/ci}
cmake -S . -B "$BUILD_DIR" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DSKYWATCH_WERROR=ON \
  -DSKYWATCH_WEB_TESTS=ON >/dev/null
cmake --build "$BUILD_DIR" -j"$(nproc)"
ctest --test-dir "$BUILD_DIR" --output-on-failure -j"$(nproc)"
