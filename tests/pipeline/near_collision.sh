#!/usr/bin/env bash
# Issue 21's near-collision family (docs/tracking.md "From rendered video:
# near-collisions"): two UAVs (650 and 350 mm, 8 m/s) whose straight paths
# cross at a shallow angle, one passing 0.1-0.3 m above the other, so that
# they are one blob in every camera for 2-4 s; the crossing scenarios' rig
# (tests/pipeline/scenarios/crossing_2x30.json: three 1024 px 160-degree
# fisheyes) plus a fourth camera, its bird, mast light and clouds.
#
#   near_collision.sh scenario SKYWATCH SEED CAMERAS DURATION_S [SIM_SEED] > file.json
#       the scenario of SEED (heading, angle 4-8 deg, offset 0.1-0.3 m,
#       crossing point and altitude drawn from it), CAMERAS (2-4) cameras,
#       DURATION_S seconds at 20 fps; they pass near mid-time. The paths are
#       corrected (observation runs of SKYWATCH simulate --seed SIM_SEED,
#       default SEED) until the flown UAVs, which the simulator's gusts move
#       by decimetres, pass at that offset, the 350 mm one above.
#   near_collision.sh measure SKYWATCH OUT SEED...
#       per seed: renders the 4-camera scenario of 10 s (`simulate --scenario
#       --seed SEED`), `track --video` (no option) on the 4 cameras, then
#       replays that det.csv through `track --observations` on cameras 1-2
#       and 1-3 (rig.json cut to them): OUT/seed<S>/cams<N>/ with sim/gt*.csv,
#       tracks.csv, points.csv (the layout of the track_video fixtures). The
#       videos are deleted once detected. Replaying det.csv gives the tracks
#       of `--video` (docs/tracking.md "From rendered video: the presets").
#       Scored by `pipeline_crossing_video_test
#       --gtest_also_run_disabled_tests --gtest_filter='*NearCollisionFamily*'`
#       with SKYWATCH_NEAR_COLLISION_DIR=OUT.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"

scenario() {  # skywatch seed cameras duration [sim_seed]
  python3 - "$here/scenarios/crossing_2x30.json" "$@" <<'PY'
import csv, json, math, os, random, subprocess, sys, tempfile
base_file, skywatch = sys.argv[1], sys.argv[2]
seed, cameras, duration = int(sys.argv[3]), int(sys.argv[4]), float(sys.argv[5])
sim_seed = int(sys.argv[6]) if len(sys.argv) > 6 else seed
rng = random.Random(seed)
heading = rng.uniform(0, 360)
angle = rng.uniform(4, 8)
offset = rng.uniform(0.1, 0.3)
cx, cy = 7 + rng.uniform(-3, 3), 6 + rng.uniform(-3, 3)
alt = rng.uniform(33, 37)
speed, t_cross = 8.0, duration / 2

def path(h_deg, shift):
    d = (math.cos(math.radians(h_deg)), math.sin(math.radians(h_deg)))
    a = [cx - speed * t_cross * d[0], cy - speed * t_cross * d[1], 0]
    b = [cx + speed * (duration - t_cross + 2) * d[0], cy + speed * (duration - t_cross + 2) * d[1], 0]
    return {"type": "waypoints", "speed_mps": speed, "loop": False,
            "points": [[round(p[k] + shift[k], 4) for k in range(3)] for p in (a, b)]}

def build(shift):
    s = json.load(open(base_file))
    rig = s["rig"]["cameras"]
    cam4 = json.loads(json.dumps(rig[0]))
    cam4["id"] = "cam4"
    cam4["mount"] = {"position": [14, 12, 0], "tilt_deg": 6, "tilt_azimuth_deg": 225, "roll_deg": 0}
    rig = (rig + [cam4])[:cameras]
    s["name"] = "near_collision_s%d_c%d" % (seed, cameras)
    s["duration_s"] = duration
    s["rig"]["cameras"] = rig
    s["uavs"][0]["path"] = path(heading, [0, 0, alt])
    s["uavs"][1]["path"] = path(heading + angle, [shift[0], shift[1], alt + offset + shift[2]])
    s["observations"]["false_targets"] = [f for f in s["observations"]["false_targets"]
                                          if f["camera"] in [c["id"] for c in rig]]
    return s

def closest(s):
    # Closest approach of the two UAVs as the simulator flies them (its
    # gusts move each by decimetres): distance, uav2 - uav1 then, time.
    with tempfile.TemporaryDirectory() as tmp:
        json.dump(s, open(tmp + "/s.json", "w"))
        subprocess.run([skywatch, "simulate", "--scenario", tmp + "/s.json", "--seed", str(sim_seed),
                        "--observations-only", "--out", tmp + "/o"], check=True,
                       stdout=subprocess.DEVNULL)
        frames = {}
        for r in csv.DictReader(open(tmp + "/o/gt.csv")):
            frames.setdefault(r["frame"], {})[r["uav_id"]] = [float(r[k]) for k in "xyz"]
    best = None
    for f, u in frames.items():
        if "uav1" in u and "uav2" in u:
            r = [b - a for a, b in zip(u["uav1"], u["uav2"])]
            dist = math.sqrt(sum(x * x for x in r))
            if best is None or dist < best[0]:
                best = (dist, r, int(f) / s["frame_rate"])
    return best

# uav2's path is shifted until it passes `offset` above uav1 in the flown
# (gusty) trajectories, not only in the waypoints.
shift = [0.0, 0.0, 0.0]
for _ in range(6):
    s = build(shift)
    dist, r, t = closest(s)
    if abs(dist - offset) < 0.01:
        break
    error = [r[0], r[1], r[2] - offset]
    shift = [shift[k] - error[k] for k in range(3)]
s["description"] = (
    "Issue 21's near-collision family, seed %d: 2 UAVs (650 and 350 mm, 8 m/s) on straight paths "
    "heading %.1f and %.1f deg (0 = east, counter-clockwise) crossing over (%.2f, %.2f) at about "
    "%.2f m; as flown (simulate --seed %d) the 350 mm one passes %.3f m from the other at t = %.2f s; "
    "%d 1024 px cameras (the crossing scenarios' cam1-cam3, then cam4 at (14, 12)); %.0f s at 20 fps "
    "(tests/pipeline/near_collision.sh, docs/tracking.md)."
    % (seed, heading, heading + angle, cx, cy, alt, sim_seed, dist, t, cameras, duration))
print(json.dumps(s, indent=2))
PY
}

cut_rig() {  # rig.json cameras out.json
  python3 - "$@" <<'PY'
import json, sys
r = json.load(open(sys.argv[1]))
r["cameras"] = r["cameras"][:int(sys.argv[2])]
json.dump(r, open(sys.argv[3], "w"), indent=2)
PY
}

measure() {  # skywatch out seeds...
  local bin="$1" out="$2" seed dir n ids
  shift 2
  for seed in "$@"; do
    dir="$out/seed$seed"
    rm -rf "$dir" && mkdir -p "$dir/cams4"
    scenario "$bin" "$seed" 4 10 >"$dir/scenario.json"
    "$bin" simulate --scenario "$dir/scenario.json" --seed "$seed" --out "$dir/cams4/sim" >/dev/null
    "$bin" track --rig "$dir/cams4/sim/rig.json" --out "$dir/cams4/tracks.csv" \
      --points-out "$dir/cams4/points.csv" --detections-out "$dir/det.csv" \
      $(for c in 1 2 3 4; do echo --video "cam$c=$dir/cams4/sim/cam$c.avi"; done) \
      >"$dir/cams4/track.txt"
    rm -f "$dir"/cams4/sim/*.avi
    for n in 2 3; do
      mkdir -p "$dir/cams$n"
      cp -r "$dir/cams4/sim" "$dir/cams$n/sim"
      cut_rig "$dir/cams4/sim/rig.json" "$n" "$dir/cams$n/sim/rig.json"
      ids="$(seq -s'|' -f 'cam%g' 1 "$n")"
      awk -F, -v ids="^($ids)\$" 'NR == 1 || $3 ~ ids' "$dir/det.csv" >"$dir/cams$n/det.csv"
      "$bin" track --rig "$dir/cams$n/sim/rig.json" --observations "$dir/cams$n/det.csv" \
        --out "$dir/cams$n/tracks.csv" --points-out "$dir/cams$n/points.csv" >"$dir/cams$n/track.txt"
    done
    echo "seed $seed: $(cat "$dir/cams4/track.txt" | tail -1)"
  done
}

case "${1:-}" in
  scenario) shift && scenario "$@" ;;
  measure) shift && measure "$@" ;;
  *) echo "usage: $0 scenario SKYWATCH SEED CAMERAS DURATION_S [SIM_SEED] | measure SKYWATCH OUT SEED..." >&2 && exit 2 ;;
esac
