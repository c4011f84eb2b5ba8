#!/usr/bin/env bash
# Installs the browser viewer's npm packages (three.js, esbuild, puppeteer-core for the browser
# test) into viewer/node_modules, exactly as viewer/package-lock.json pins them (npm ci), when they
# are missing or older than the lock file. Needs Node.js and npm (the machine's, or Debian's
# nodejs and npm) and the npm registry. Idempotent. SYNERGY_VIEWER=OFF skips it.
set -euo pipefail
cd "$(dirname "$0")/../viewer"
if [[ "${SYNERGY_VIEWER:-AUTO}" == OFF ]]; then
  echo "setup-viewer: skipped (SYNERGY_VIEWER=OFF)"
  exit 0
fi
if ! command -v npm >/dev/null || ! command -v node >/dev/null; then
  msg="setup-viewer: Node.js and npm not found (Debian: apt-get install nodejs npm); the viewer bundle will not be built"
  if [[ "${CI:-}" == true ]]; then echo "$msg" >&2; exit 1; fi
  echo "$msg"
  exit 0
fi
stamp=node_modules/.package-lock.json
if [[ -f "$stamp" && "$stamp" -nt package-lock.json && -x node_modules/.bin/esbuild ]]; then
  echo "setup-viewer: viewer/node_modules up to date"
  exit 0
fi
echo "setup-viewer: npm ci in viewer/ (three.js, esbuild, puppeteer-core)"
# puppeteer-core never downloads a browser (the test drives Debian's chromium); esbuild's binary
# comes from its platform package, so no install script is needed.
npm ci --no-audit --no-fund --ignore-scripts
