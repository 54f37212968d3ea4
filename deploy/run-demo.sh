#!/usr/bin/env bash
# Installs what is needed, builds, and starts `skywatch serve` on the demo site.
set -euo pipefail
cd "$(dirname "$0")/.."
./deploy/install-deps.sh
BUILD_DIR=${BUILD_DIR:-build/release}
cmake -S . -B "$BUILD_DIR" -DCMAKE_BUILD_TYPE=Release -DSKYWATCH_BUILD_TESTS=OFF -DSKYWATCH_BUILD_BENCHMARKS=OFF >/dev/null
cmake --build "$BUILD_DIR" -j"$(nproc)" --target skywatch
# The browser console (Vite build to web/dist, served by skywatch serve).
./deploy/install-web-deps.sh --no-browser
(cd web && npm run build --silent)
exec "$BUILD_DIR/server/skywatch" serve --listen 127.0.0.1:8080 --db "${SKYWATCH_DB:-skywatch.db}" --web web/dist "$@"
