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
# Simulator renders (rendered in process, labelled from their truth) are
# trained on and held out as SKYWATCH_CLASSIFIER_SIM says (default below;
# set it to "" for the real clips alone); the mono renders train the
# mono-visible weight group.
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
# The committed model's renders: trained on seeds 1-3 of mixed, 1 of the
# others; seeds 4-5 of mixed and 2 of the others held out (report only).
default_sim="--sim mixed:1,2,3 --sim swarm:1 --sim crossing:1 --sim weather:1 --sim-weight 0.25"
default_sim+=" --sim-test mixed:4,5 --sim-test swarm:2 --sim-test crossing:2 --sim-test weather:2"
read -r -a sim <<<"${SKYWATCH_CLASSIFIER_SIM-$default_sim}"
# The detector per modality, recorded in the model (the run time detects
# each modality's cameras with it): the adaptive radius for visible and
# mono-visible cameras, the fixed radius for thermal (docs/classification.md
# "Modalities"). SKYWATCH_CLASSIFIER_ADAPTIVE overrides ("" for none).
read -r -a adaptive <<<"${SKYWATCH_CLASSIFIER_ADAPTIVE-visible,mono-visible}"
args=(--data "$data" --out "$model" --report "$report" "${sim[@]}")
if [[ ${#adaptive[@]} -gt 0 ]]; then args+=(--adaptive-radius "${adaptive[@]}"); fi
# The point targets (docs/detection.md "Point targets") per modality, recorded
# in the model like the adaptive radius: SKYWATCH_CLASSIFIER_POINT_TARGETS
# (default none).
read -r -a points <<<"${SKYWATCH_CLASSIFIER_POINT_TARGETS-}"
if [[ ${#points[@]} -gt 0 ]]; then args+=(--point-targets "${points[@]}"); fi
if [[ -f "$dev/V_DRONE_106.mp4" ]]; then args+=(--dev "$dev"); fi
"$build/engine/classification/skywatch_train_classifier" "${args[@]}"
echo "model: $model"
echo "report: $report"
