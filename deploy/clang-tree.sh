#!/usr/bin/env bash
# Configures the clang tree (ASan + UBSan + libFuzzer's coverage
# instrumentation, tests on) for both jobs that build in it: deploy/fuzz.sh
# (the fuzz targets) and deploy/sanitize.sh asan (the unit and server tests),
# so that its libraries compile once for both. Prints the tree's folder.
#   deploy/clang-tree.sh          build/fuzz, or $FUZZ_BUILD_DIR
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD_DIR=$(realpath -m "${FUZZ_BUILD_DIR:-build/fuzz}")
# A tree configured before the tests were on (SKYWATCH_BUILD_TESTS=OFF) is
# configured again; otherwise it is left as it is. Line tables only: the
# sanitizers' stacks need no more.
if ! grep -qs '^SKYWATCH_BUILD_TESTS:BOOL=ON$' "$BUILD_DIR/CMakeCache.txt"; then
  cmake -S . -B "$BUILD_DIR" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_COMPILER=clang++ \
    -DSKYWATCH_FUZZ=ON -DSKYWATCH_BUILD_TESTS=ON -DSKYWATCH_BUILD_BENCHMARKS=OFF \
    -DSKYWATCH_LINE_TABLES_ONLY=ON >/dev/null
fi
echo "$BUILD_DIR"
