#!/usr/bin/env bash
# Installs armtrack's npm packages (package.json, pinned exactly by package-lock.json) into
# node_modules/: the portal's front-end libraries, which the build copies into the portal's assets
# (nothing is fetched at run time), and the reference implementations the tests check our outputs
# with (@mcap/core, @foxglove/ws-protocol, playwright-core driving Debian's chromium, axe-core).
# Idempotent: runs `npm ci` only when node_modules/ is missing or older than the lock file.
# No browser is ever downloaded (PLAYWRIGHT_SKIP_BROWSER_DOWNLOAD): the tests use /usr/bin/chromium.
set -euo pipefail
cd "$(dirname "$0")/.."
command -v npm >/dev/null || { echo "armtrack: npm is missing (Node.js 20 with npm is expected on this machine)" >&2; exit 1; }
stamp=node_modules/.armtrack-installed
if [ -f "$stamp" ] && [ "$stamp" -nt package-lock.json ] && [ "$stamp" -nt package.json ]; then
  exit 0
fi
echo "armtrack: installing npm packages (npm ci)" >&2
PLAYWRIGHT_SKIP_BROWSER_DOWNLOAD=1 npm ci --no-audit --no-fund --loglevel=error >/dev/null
touch "$stamp"
