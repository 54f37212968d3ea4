#!/usr/bin/env bash
# Installs what the web console needs to build and to be tested end to end:
#  - Debian's chromium (only if /usr/bin/chromium is missing), for tests/e2e;
#  - the console's npm packages (npm ci in web/, skipped when node_modules
#    already matches package-lock.json).
# Idempotent. Never downloads a browser of its own (no `npx playwright install`):
# the e2e test drives /usr/bin/chromium through playwright-core.
set -euo pipefail

repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"

# --no-browser: only the npm packages (enough to build and serve the console).
if [[ "${1:-}" == "--no-browser" ]]; then
  :
elif [[ ! -x /usr/bin/chromium ]]; then
  echo "install-web-deps: installing Debian chromium"
  sudo_cmd=()
  if [[ "$(id -u)" != 0 ]]; then sudo_cmd=(sudo); fi
  export DEBIAN_FRONTEND=noninteractive
  "${sudo_cmd[@]}" apt-get update -o DPkg::Lock::Timeout=600
  "${sudo_cmd[@]}" apt-get install -y --no-install-recommends -o DPkg::Lock::Timeout=600 \
    chromium fonts-dejavu-core
else
  echo "install-web-deps: chromium present ($(/usr/bin/chromium --version 2>/dev/null || echo '?'))"
fi

if ! command -v npm >/dev/null; then
  echo "install-web-deps: npm not found (Node.js 20 and npm are needed)" >&2
  exit 1
fi

cd "$repo/web"
# npm ci wipes and reinstalls node_modules; skip it when the lock file that npm
# wrote into node_modules is identical to package-lock.json (already in sync).
if [[ -f node_modules/.package-lock.json ]] && node -e '
     const a = require("./package-lock.json").packages, b = require("./node_modules/.package-lock.json").packages;
     for (const k of Object.keys(a)) { if (k === "") continue;
       if (!b[k]) { if (a[k].optional) continue; process.exit(1); }
       if (b[k].version !== a[k].version) process.exit(1); }
     process.exit(0);' 2>/dev/null; then
  echo "install-web-deps: web/node_modules is up to date"
else
  echo "install-web-deps: npm ci in web/"
  npm ci --no-audit --no-fund
fi
