#!/usr/bin/env bash
# Hashes what `skywatch track` and `skywatch calibrate extrinsics` write on
# the simulator's presets, to show that a refactor of the tracker
# (engine/tracking) or of the extrinsic self-calibration (engine/calibration)
# changes no output byte (issue 23). The simulator's own outputs are
# tests/sim/preset_outputs.sh's; here they are only inputs, hashed too so
# that a difference can be told apart from a simulator change.
#
#   tests/cli/refactor_outputs.sh SKYWATCH --write REF   record the hashes
#   tests/cli/refactor_outputs.sh SKYWATCH --check REF   compare (exit 1 on a difference)
#
# REF is tests/cli/refactor_outputs.sha256 (recorded on the code before the
# refactor). Per preset P (from `simulate --list-presets`), all with seed 1:
#   P input <file>   `simulate --preset P --seed 1 --observations-only`: observations.csv, rig.json
#   P track <file>   `track --rig rig.json --observations observations.csv --out tracks.csv
#                    --points-out points.csv` (localiser + tracker + single-view bearings,
#                    engine/tracking/frame_fusion.h): tracks.csv, points.csv, stdout.txt
# On the calibration-flight preset's simulated lamp spots (its observations.csv) with the
# rig's intrinsics only (rig_intrinsics.json, poses removed; hashed as an input) and the
# baselines cam1:cam2=12.01, cam1:cam3=11.99 (the calibration_flight_test's), per variant V:
#   calibrate-V <file>   `calibrate extrinsics ... --out rig.json --report report.json
#                        --progress`: rig.json, report.json, stdout.txt, stderr.txt
#   V = default; refine (--refine-intrinsics); seed3 (--seed 3 --inlier-threshold-px 2);
#       unlinked (--min-common-spots 100000: no camera but the reference calibrated).
# --check verifies every line of REF; an output that REF does not know is listed as unchecked.
set -euo pipefail
source "$(dirname "$0")/../testing/output_hashes.sh"
hashes_begin "$@"

hash_files() {  # preset, run kind, folder, files...
  local p=$1 kind=$2 dir=$3 f
  shift 3
  for f in "$@"; do hash_file "$p" "$kind" "$dir" "$f"; done
}

"$bin" simulate --list-presets >"$work/list.txt"
for p in $(cut -f1 "$work/list.txt"); do
  d="$work/$p"
  "$bin" simulate --preset "$p" --seed 1 --out "$d" --observations-only >"$work/summary-$p.txt"
  hash_files "$p" input "$d" observations.csv rig.json
  mkdir "$d/track"
  "$bin" track --rig "$d/rig.json" --observations "$d/observations.csv" \
    --out "$d/track/tracks.csv" --points-out "$d/track/points.csv" >"$d/track/stdout.txt"
  hash_files "$p" track "$d/track" tracks.csv points.csv stdout.txt
done

cf="$work/calibration-flight"
python3 - "$cf/rig.json" "$cf/rig_intrinsics.json" <<'PY'
import json, sys
rig = json.load(open(sys.argv[1]))
for cam in rig["cameras"]:
    cam.pop("pose", None)
rig.pop("world_from_reference", None)
json.dump(rig, open(sys.argv[2], "w"), indent=2)
PY
hash_files calibration-flight input "$cf" rig_intrinsics.json
calibrate() {  # variant, extra flags...
  local v=$1 d="$cf/calibrate-$1"
  shift
  mkdir "$d"
  "$bin" calibrate extrinsics --rig "$cf/rig_intrinsics.json" --observations "$cf/observations.csv" \
    --baseline cam1:cam2=12.01 --baseline cam1:cam3=11.99 --out "$d/rig.json" \
    --report "$d/report.json" --progress "$@" >"$d/stdout.txt" 2>"$d/stderr.txt"
  hash_files calibration-flight "calibrate-$v" "$d" rig.json report.json stdout.txt stderr.txt
}
calibrate default
calibrate refine --refine-intrinsics
calibrate seed3 --seed 3 --inlier-threshold-px 2
calibrate unlinked --min-common-spots 100000

hashes_finish
