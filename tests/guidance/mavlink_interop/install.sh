#!/usr/bin/env bash
# Installs the interop peer's npm packages (node-mavlink, pinned by
# package-lock.json) into DIR, next to a copy of peer.mjs. Run by
# mavlink_interop_test before it talks to the peer; needs the npm registry
# the first time, then skips (a stamp holds the lock file it installed).
# Serialised with flock: ctest may start several of its tests at once.
set -euo pipefail
src="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
dir="${1:?usage: install.sh DIR}"
mkdir -p "$dir"
exec 9>"$dir/.install.lock"
flock 9
cp "$src/package.json" "$src/package-lock.json" "$src/peer.mjs" "$dir/"
if [[ -f "$dir/node_modules/.skywatch-stamp" ]] && cmp -s "$src/package-lock.json" "$dir/node_modules/.skywatch-stamp"; then
  exit 0
fi
if ! command -v npm >/dev/null; then
  echo "mavlink_interop/install.sh: npm not found (Node.js 20 and npm are needed)" >&2
  exit 1
fi
(cd "$dir" && npm ci --no-audit --no-fund --loglevel=error >/dev/null)
cp "$src/package-lock.json" "$dir/node_modules/.skywatch-stamp"
