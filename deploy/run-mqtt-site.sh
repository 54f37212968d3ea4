#!/usr/bin/env bash
# A scaled-out site on one machine (docs/scale-out.md): a loopback mosquitto
# with password authentication (its own port, config and password file in a
# temporary folder), N `skywatch edge` nodes sharing the demo preset's four
# cameras (simulated detections on one wall-clock trigger), and the fusion
# node, `skywatch serve` with the "mqtt" source, in the foreground.
#   deploy/run-mqtt-site.sh [--edges N] [--port BROKER_PORT] [--listen ADDR:PORT]
#                           [--build DIR] [--record FILE]
# Ctrl-C stops everything (the edges publish "offline", the broker goes).
set -euo pipefail
cd "$(dirname "$0")/.."
EDGES=3
PORT=18883
LISTEN=127.0.0.1:8080
BUILD_DIR=${BUILD_DIR:-build/dev}
RECORD=""
while [ $# -gt 0 ]; do
  case "$1" in
    --edges) EDGES=$2; shift 2 ;;
    --port) PORT=$2; shift 2 ;;
    --listen) LISTEN=$2; shift 2 ;;
    --build) BUILD_DIR=$2; shift 2 ;;
    --record) RECORD=$(realpath -m "$2"); shift 2 ;;
    *) echo "run-mqtt-site.sh: unknown option '$1' (see the header)" >&2; exit 2 ;;
  esac
done
if ! [[ "$EDGES" =~ ^[1-4]$ ]]; then
  echo "run-mqtt-site.sh: --edges must be 1 to 4 (the demo preset has 4 cameras)" >&2
  exit 2
fi
SKYWATCH=$BUILD_DIR/server/skywatch
MOSQUITTO=${MOSQUITTO:-/usr/sbin/mosquitto}
for tool in "$SKYWATCH" "$MOSQUITTO" /usr/bin/mosquitto_passwd; do
  if [ ! -x "$tool" ]; then
    echo "run-mqtt-site.sh: $tool missing (build skywatch; ./deploy/install-deps.sh for mosquitto)" >&2
    exit 2
  fi
done
DIR=$(mktemp -d -t skywatch-mqtt-site.XXXXXX)
PIDS=()
cleanup() {
  for ((i = ${#PIDS[@]} - 1; i >= 0; i--)); do kill "${PIDS[$i]}" 2>/dev/null || true; done
  wait 2>/dev/null || true
  rm -rf "$DIR"
}
trap cleanup EXIT INT TERM

# The broker: loopback only, no anonymous clients, one user for the site.
PASSWORD=$(head -c 18 /dev/urandom | base64 | tr -d '/+=')
printf '%s\n' "$PASSWORD" >"$DIR/password"
chmod 600 "$DIR/password"
/usr/bin/mosquitto_passwd -b -c "$DIR/mosquitto.passwd" skywatch "$PASSWORD" >/dev/null 2>&1
cat >"$DIR/mosquitto.conf" <<CONF
listener $PORT 127.0.0.1
allow_anonymous false
password_file $DIR/mosquitto.passwd
persistence false
log_dest file $DIR/broker.log
CONF
[ "$(id -u)" -eq 0 ] && echo "user root" >>"$DIR/mosquitto.conf"
"$MOSQUITTO" -c "$DIR/mosquitto.conf" &
PIDS+=($!)
for _ in $(seq 50); do (echo >"/dev/tcp/127.0.0.1/$PORT") 2>/dev/null && break; sleep 0.1; done

BROKER="{\"host\": \"127.0.0.1\", \"port\": $PORT, \"username\": \"skywatch\", \"password_file\": \"$DIR/password\"}"
"$SKYWATCH" simulate --preset demo --observations-only --out "$DIR/sim" >/dev/null
CAMERAS=(cam1 cam2 cam3 cam4)
START_MS=$(($(date +%s%3N) + 2000))  # one trigger epoch for every edge
NODES=""
for ((e = 1; e <= EDGES; e++)); do
  list=""
  for ((c = e - 1; c < 4; c += EDGES)); do list+="${list:+, }\"${CAMERAS[$c]}\""; done
  NODES+="${NODES:+, }\"edge$e\": [$list]"
  cat >"$DIR/edge$e.json" <<JSON
{"node": "edge$e", "site": "local", "broker": $BROKER,
 "source": {"type": "demo"}, "cameras": [$list],
 "clock": {"start_unix_ms": $START_MS}}
JSON
  "$SKYWATCH" edge --config "$DIR/edge$e.json" &
  PIDS+=($!)
done
RECORD_JSON=""
[ -n "$RECORD" ] && RECORD_JSON=", \"record\": \"$RECORD\""
cat >"$DIR/fusion.json" <<JSON
{"name": "local-scaleout", "rig": "$DIR/sim/rig.json",
 "source": {"type": "mqtt", "broker": $BROKER, "site": "local",
            "nodes": {$NODES}$RECORD_JSON}}
JSON
echo "run-mqtt-site.sh: broker 127.0.0.1:$PORT, $EDGES edges, fusion on http://$LISTEN (configs in $DIR)" >&2
"$SKYWATCH" serve --config "$DIR/fusion.json" --listen "$LISTEN" --db "$DIR/fusion.db" &
PIDS+=($!)
wait "${PIDS[-1]}"
