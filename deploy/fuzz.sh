#!/usr/bin/env bash
# Runs one libFuzzer target (or all) for SECONDS each:
#   deploy/fuzz.sh TARGET SECONDS      e.g. deploy/fuzz.sh rig 60
#   deploy/fuzz.sh all SECONDS         every target in fuzz/CMakeLists.txt
# Builds in the clang tree (build/fuzz, ASan + UBSan + libFuzzer;
# deploy/clang-tree.sh), which deploy/sanitize.sh asan shares. The committed
# seeds in fuzz/corpus/TARGET are read, never written: what the run finds goes
# to build/fuzz/corpus/TARGET. A crash, leak or UB report fails the
# script (exit 1) and leaves the input as build/fuzz/crash-*; the last line
# per target says how many executions it survived (docs/reliability.md).
set -euo pipefail
cd "$(dirname "$0")/.."
if [ $# -ne 2 ]; then
  echo "usage: deploy/fuzz.sh TARGET|all SECONDS" >&2
  exit 2
fi
TARGET=$1
SECONDS_EACH=$2
ALL=$(sed -n 's/^skywatch_fuzzer(\([a-z_]*\) .*/\1/p' fuzz/CMakeLists.txt)
if [ "$TARGET" = all ]; then TARGETS=$ALL; else TARGETS=$TARGET; fi
for t in $TARGETS; do
  if ! grep -qx "$t" <<<"$ALL"; then
    echo "fuzz.sh: unknown target '$t' (targets: $(echo $ALL))" >&2
    exit 2
  fi
done
BUILD_DIR=$(./deploy/clang-tree.sh)
cmake --build "$BUILD_DIR" -j"$(nproc)" --target $(for t in $TARGETS; do echo "fuzz_$t"; done)
export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
for t in $TARGETS; do
  work="$BUILD_DIR/corpus/$t"
  mkdir -p "$work"
  log="$BUILD_DIR/fuzz_$t.log"
  if ! "$BUILD_DIR/fuzz/fuzz_$t" -max_total_time="$SECONDS_EACH" -rss_limit_mb=2048 -timeout=10 \
      -max_len=65536 -print_final_stats=1 -artifact_prefix="$BUILD_DIR/crash-$t-" \
      "$work" "fuzz/corpus/$t" >"$log" 2>&1; then
    tail -40 "$log" >&2
    echo "fuzz.sh: $t FAILED (log $log)" >&2
    exit 1
  fi
  runs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log")
  echo "fuzz.sh: $t survived $runs executions in ${SECONDS_EACH} s"
done
