#!/usr/bin/env bash
# Hashes everything `skywatch simulate` writes for every built-in preset, to
# show that a change to the simulator or its presets changes no output byte
# (issue 23: presets as data files; issue 18: new fields are opt-in).
#
#   tests/sim/preset_outputs.sh SKYWATCH --write REF   record the hashes
#   tests/sim/preset_outputs.sh SKYWATCH --check REF   compare (exit 1 on a difference)
#
# Per preset P (from `simulate --list-presets`):
#   P list    line          sha256 of P's line of `simulate --list-presets` (name, description)
#   P print   preset.json   sha256 of `simulate --print-preset P` (the exact text)
#   P obs     <file>        `simulate --preset P --seed 1 --out DIR --observations-only`, every file
#   P render  <file>        a rendered run of the preset's first 6 frames: the printed preset with
#                           duration_s = 6 / frame_rate, `simulate --scenario ... --seed 1`
#                           (videos, rig.json, gt*.csv)
# --check verifies every line of REF; a preset that REF does not know is
# listed as unchecked.
set -euo pipefail
source "$(dirname "$0")/../testing/output_hashes.sh"
hashes_begin "$@"

hash_dir() {  # preset, run kind, folder
  local f
  for f in $(cd "$3" && ls); do hash_file "$1" "$2" "$3" "$f"; done
}

"$bin" simulate --list-presets >"$work/list.txt"
for p in $(cut -f1 "$work/list.txt"); do
  echo "$p list line $(grep "^$p	" "$work/list.txt" | sha256sum | cut -d' ' -f1)" >>"$out"
  "$bin" simulate --print-preset "$p" >"$work/$p.json"
  echo "$p print preset.json $(sha256sum "$work/$p.json" | cut -d' ' -f1)" >>"$out"
  (cd "$work" && "$bin" simulate --preset "$p" --seed 1 --out "obs-$p" --observations-only \
    >"summary-obs-$p.txt")
  hash_dir "$p" obs "$work/obs-$p"
  python3 - "$work/$p.json" "$work/short-$p.json" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
s["duration_s"] = 6 / s.get("frame_rate", 25)
json.dump(s, open(sys.argv[2], "w"), indent=2)
PY
  (cd "$work" && "$bin" simulate --scenario "short-$p.json" --seed 1 --out "render-$p" \
    >"summary-render-$p.txt")
  hash_dir "$p" render "$work/render-$p"
done

hashes_finish
