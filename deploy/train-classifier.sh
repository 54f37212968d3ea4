#!/usr/bin/env bash
# Trains the tracklet classifier (engine/classification) on the shared
# Halmstad class clips and writes the committed model and its report:
#
#   ./deploy/train-classifier.sh [DATA_DIR] [MODEL_OUT] [REPORT_OUT]
#
# DATA_DIR   clips + index.csv (default ../shared/data/real/detection/halmstad-classes)
# MODEL_OUT  default engine/classification/models/halmstad.yml
# REPORT_OUT default build/classifier/report.md (cross-validated confusion per modality)
# The held-out dev clips V_DRONE_106 / IR_DRONE_145 of
# ../shared/data/real/detection/halmstad are scored too when present.
# Deterministic: the same data give a byte-identical model (docs/classification.md).
set -euo pipefail
cd "$(dirname "$0")/.."
root=$(pwd)
data=${1:-$root/../shared/data/real/detection/halmstad-classes}
model=${2:-$root/engine/classification/models/halmstad.yml}
build=${SKYWATCH_BUILD_DIR:-$root/build/classifier}
report=${3:-$build/report.md}
dev=$root/../shared/data/real/detection/halmstad
cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DSKYWATCH_BUILD_TESTS=OFF -DSKYWATCH_BUILD_BENCHMARKS=OFF > /dev/null
cmake --build "$build" -j2 --target skywatch_train_classifier
args=(--data "$data" --out "$model" --report "$report")
if [[ -f "$dev/V_DRONE_106.mp4" ]]; then args+=(--dev "$dev"); fi
"$build/engine/classification/skywatch_train_classifier" "${args[@]}"
echo "model: $model"
echo "report: $report"
