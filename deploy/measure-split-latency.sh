#!/usr/bin/env bash
# The added latency of the split measured on real processes (docs/scale-out.md
# "Added latency of the split"): deploy/run-mqtt-site.sh's loopback broker,
# N `skywatch edge` processes on the demo preset and the fusion node; after
# the run, the fusion node's own statistic (GET /api/v1/health
# "split_latency": the set's last message published -> the set handed to
# fusion, over the last 1024 frame sets, i.e. the run's end without its
# start-up when it lasts long enough) with the load average.
#   deploy/measure-split-latency.sh [--edges N] [--seconds S] [--build DIR]
# S defaults to 80: at the demo's 15 Hz the last 1024 sets are the last 68 s.
set -euo pipefail
cd "$(dirname "$0")/.."
EDGES=3
SECONDS_RUN=80
BUILD_ARGS=()
while [ $# -gt 0 ]; do
  case "$1" in
    --edges) EDGES=$2; shift 2 ;;
    --seconds) SECONDS_RUN=$2; shift 2 ;;
    --build) BUILD_ARGS=(--build "$2"); shift 2 ;;
    *) echo "measure-split-latency.sh: unknown option '$1' (see the header)" >&2; exit 2 ;;
  esac
done
if ! [[ "$SECONDS_RUN" =~ ^[0-9]+$ ]] || [ "$SECONDS_RUN" -lt 5 ]; then
  echo "measure-split-latency.sh: --seconds must be a whole number >= 5" >&2
  exit 2
fi
free_port() { python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1",0)); print(s.getsockname()[1])'; }
BROKER_PORT=$(free_port)
HTTP_PORT=$(free_port)
LOG=$(mktemp -t skywatch-split-latency.XXXXXX)
setsid deploy/run-mqtt-site.sh --edges "$EDGES" --port "$BROKER_PORT" \
  --listen "127.0.0.1:$HTTP_PORT" "${BUILD_ARGS[@]}" >"$LOG" 2>&1 &
SITE=$!
stop() { kill -TERM -- "-$SITE" 2>/dev/null || true; wait "$SITE" 2>/dev/null || true; }
trap 'stop; rm -f "$LOG"' EXIT INT TERM
for _ in $(seq 100); do
  curl -sf "http://127.0.0.1:$HTTP_PORT/api/v1/health" >/dev/null 2>&1 && break
  kill -0 "$SITE" 2>/dev/null || { cat "$LOG" >&2; exit 1; }
  sleep 0.2
done
sleep "$SECONDS_RUN"
HEALTH=$(curl -sf "http://127.0.0.1:$HTTP_PORT/api/v1/health") || { cat "$LOG" >&2; exit 1; }
LOAD=$(cut -d' ' -f1-3 /proc/loadavg)
python3 - "$HEALTH" "$LOAD" "$EDGES" "$SECONDS_RUN" <<'PY'
import json, sys
h, load, edges, seconds = json.loads(sys.argv[1]), sys.argv[2], sys.argv[3], sys.argv[4]
s = h.get("split_latency")
if not s:
    sys.exit("measure-split-latency.sh: no split_latency in /health: " + sys.argv[1][:300])
nodes = ", ".join(f'{n["id"]} {n["state"]} {n["messages"]} msgs' for n in h.get("nodes", []))
print(f"{edges} edges, {seconds} s: split latency over the last {min(s['sets'], 1024)} of "
      f"{s['sets']} sets: p50 {s['p50_ms']:.2f} ms, p99 {s['p99_ms']:.2f} ms, max "
      f"{s['max_ms']:.2f} ms; fps {h['fps']:.1f}; load average {load}; {nodes}")
PY
