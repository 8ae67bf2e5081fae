#!/usr/bin/env bash
# Browser end-to-end test (part of ./check.sh): builds dist/ with scripts/serve.sh, serves it on
# 127.0.0.1, and drives headless Chromium through scripts/e2e.mjs. Installs npm's
# playwright-core into the tools cache if missing; needs a Chromium (CHROMIUM, default
# /usr/bin/chromium; .ci/run installs Debian's).
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
tools="${LATENTPLAN_TOOLS:-${XDG_CACHE_HOME:-$HOME/.cache}/latentplan-tools}"
out="${E2E_OUT:-${CARGO_TARGET_DIR:-$HOME/.cache/latentplan-target}/e2e}"
chromium="${CHROMIUM:-/usr/bin/chromium}"
die() { printf 'error: %s\n' "$*" >&2; exit 1; }

[ -x "$chromium" ] || die "no Chromium at $chromium (apt-get install chromium, or set CHROMIUM)"
command -v node >/dev/null || die "node not found (apt-get install nodejs npm)"
if [ ! -d "$tools/node/node_modules/playwright-core" ]; then
    mkdir -p "$tools/node"
    npm install --loglevel=error --no-audit --no-fund --prefix "$tools/node" playwright-core@1 ||
        die "npm could not install playwright-core"
fi

bash scripts/serve.sh build
port="$(python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')"
python3 -m http.server "$port" --bind 127.0.0.1 --directory dist >/dev/null 2>&1 &
server=$!
trap 'kill "$server" 2>/dev/null || true' EXIT
for _ in $(seq 50); do
    curl -fs -o /dev/null "http://127.0.0.1:$port/" && break
    sleep 0.1
done
CHROMIUM="$chromium" NODE_PATH="$tools/node/node_modules" node scripts/e2e.mjs "http://127.0.0.1:$port/" "$out"
echo "screenshots and e2e.json in $out"
